// The static time-step bound (timestep.hpp; docs/verification.md,
// "Time-step bound").
#include "gouge/solver/timestep.hpp"

#include "gouge/solver/cst.hpp"
#include "gouge/solver/model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <tuple>
#include <vector>

namespace gouge::solver {
namespace {

// The largest value of a per-element quantity over the contact elements, and
// the largest over those of another contact group than the first's: the worst
// admissible partner of an element of group g (same group never touches).
struct Worst {
  double v1 = 0, v2 = 0;
  int32_t g1 = -1;
  void add(double v, int32_t g) {
    if (v > v1) {
      if (g != g1) v2 = v1;
      v1 = v;
      g1 = g;
    } else if (g != g1 && v > v2) {
      v2 = v;
    }
  }
  double for_group(int32_t g) const { return g == g1 ? v2 : v1; }
};

// Central-difference limit of an oscillator of frequency sqrt(lambda) damped
// at the fraction xi of critical: dt <= 2 / omega (sqrt(1 + xi^2) - xi).
double damped_dt(double lambda, double xi) {
  return lambda > 0 ? 2.0 / std::sqrt(lambda) * (std::sqrt(1 + xi * xi) - xi) : 1e300;
}

} // namespace

TimeStepBound time_step_bound(const Model& M, bool standard_lumping) {
  TimeStepBound B;
  const std::size_t nn = M.nn, ne = M.ne;
  const auto master = [&](int32_t i) { return M.slave_of[i] >= 0 ? M.slave_of[i] : i; };
  std::vector<double> m(nn, 0);
  for (std::size_t i = 0; i < nn; ++i) {
    const int32_t q = master(int32_t(i));
    m[i] = M.mass[q] / (standard_lumping ? M.lump_scale[q] : 1.0);
  }
  const double alpha = M.contact.penalty_factor, rho_t = M.contact.tangential_ratio;
  const bool stick = rho_t > 0 && (M.contact.friction_grain > 0 || M.contact.friction_block > 0);
  const bool grain_law = M.contact.law != "pair";
  // The deepest penetration the run admits, as a fraction of the target's
  // altitude: the penetration guard's (guards.hpp), or 1/3 (where Munjiza's
  // force stops pushing a vertex out) when it is off.
  const double f = M.prm.guards.penetration > 0 ? M.prm.guards.penetration : 1.0 / 3.0;

  // ---- boundary edges of the contact elements ------------------------------
  // (an edge of exactly one triangle, as Model finds its contact elements)
  std::vector<std::tuple<int32_t, int32_t, int32_t>> edges; // (lo, hi, element)
  edges.reserve(3 * ne);
  for (std::size_t e = 0; e < ne; ++e)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = M.tri[3 * e + k], b = M.tri[3 * e + (k + 1) % 3];
      edges.emplace_back(std::min(a, b), std::max(a, b), int32_t(e));
    }
  std::sort(edges.begin(), edges.end());
  struct BEdge {
    int32_t e, a, b;
    double len;
  };
  std::vector<BEdge> bedges;
  for (std::size_t k = 0; k < edges.size();) {
    std::size_t j = k + 1;
    while (j < edges.size() && std::get<0>(edges[j]) == std::get<0>(edges[k]) &&
           std::get<1>(edges[j]) == std::get<1>(edges[k]))
      ++j;
    if (j == k + 1) {
      const auto [a, b, e] = edges[k];
      bedges.push_back({e, a, b, std::hypot(M.x0[b] - M.x0[a], M.y0[b] - M.y0[a])});
    }
    k = j;
  }
  std::vector<uint8_t> is_c(ne, 0), support(nn, 0);
  for (int32_t e : M.celems) {
    is_c[e] = 1;
    for (int k = 0; k < 3; ++k)
      support[M.tri[3 * e + k]] = 1;
  }

  // ---- the diagonal scaling D and each side's largest d_j / sqrt(m_j) --------
  // d = 1 on boundary nodes; on a contact element's other nodes (a fan's
  // centre) d_j = sqrt(m_j) s_j, s_j the largest 1/sqrt(m) of the boundary
  // nodes of its contact elements, so that d_j / sqrt(m_j) = s_j: a heavy
  // interior node then neither dominates its own row nor its neighbours'.
  std::vector<double> sb(ne, 0), sint(nn, 0), S(ne, 0);
  for (int32_t e : M.celems)
    for (int k = 0; k < 3; ++k) {
      const int32_t i = M.tri[3 * e + k];
      if (M.bnode[master(i)] && m[i] > 0) sb[e] = std::max(sb[e], 1 / std::sqrt(m[i]));
    }
  for (int32_t e : M.celems)
    for (int k = 0; k < 3; ++k) {
      const int32_t i = M.tri[3 * e + k];
      if (!M.bnode[master(i)]) sint[master(i)] = std::max(sint[master(i)], sb[e]);
    }
  const auto dsm = [&](int32_t i) { // d_i / sqrt(m_i)
    return M.bnode[master(i)] ? (m[i] > 0 ? 1 / std::sqrt(m[i]) : 0.0) : sint[master(i)];
  };
  for (int32_t e : M.celems)
    for (int k = 0; k < 3; ++k)
      S[e] = std::max(S[e], dsm(M.tri[3 * e + k]));

  // ---- the worst admissible partner of each contact group --------------------
  // Any element of another contact group, except that in a gouge scene the
  // two formation blocks never touch each other (the layer lies between
  // them): a block's partners are the grains.
  const auto h_of = [&](int32_t e) { return M.prm.contact_dt_min_altitude ? M.eh[e] : M.hbnd[e]; };
  struct Partners {
    Worst inv_h, E_over_h, E_max, S_max;
  } grains, others;
  for (int32_t e : M.celems) {
    const int32_t g = M.group[e];
    Partners& P = M.role[e] == Role::grain ? grains : others;
    P.inv_h.add(1 / h_of(e), g);
    P.E_over_h.add(M.eE[e] / h_of(e), g);
    P.E_max.add(M.eE[e], g);
    P.S_max.add(S[e], g);
  }
  const auto partner = [&](Worst Partners::*q, int32_t e) {
    const int32_t g = M.group[e];
    const double vg = (grains.*q).for_group(g);
    const bool block = M.role[e] == Role::upper_block || M.role[e] == Role::lower_block;
    return M.gouge_kind && block ? vg : std::max(vg, (others.*q).for_group(g));
  };
  // Segment stiffness per unit length [Pa/m] (contact.cpp, edges_against):
  // 3 p |grad lambda . n| <= 3 p / h with p = alpha min(E_own, E_partner).
  const auto kappa_partner = [&](int32_t e) { // own edges in the partner's potential
    return 3 * alpha *
           std::min(M.eE[e] * partner(&Partners::inv_h, e), partner(&Partners::E_over_h, e));
  };
  const auto kappa_own = [&](int32_t e) { // partner edges in e's potential
    return 3 * alpha * std::min(M.eE[e], partner(&Partners::E_max, e)) / h_of(e);
  };

  // ---- rows: N normal, T tangential (sum over springs of k w_i) --------------
  std::vector<double> N(nn, 0), T(nn, 0), Sown(nn, 0), Sp(nn, 0);
  std::vector<int32_t> ncel(nn, 0), crit_e(nn, -1);
  std::vector<double> pmax(nn, 0);
  // Rows are a periodic master's: its slaves' springs act on it.
  for (int32_t e : M.celems)
    for (int k = 0; k < 3; ++k) {
      const int32_t i = master(M.tri[3 * e + k]);
      Sown[i] = std::max(Sown[i], S[e]);
      Sp[i] = std::max(Sp[i], partner(&Partners::S_max, e));
      ++ncel[i];
      pmax[i] = std::max(pmax[i], alpha * std::min(M.eE[e], partner(&Partners::E_max, e)));
      if (crit_e[i] < 0) crit_e[i] = e;
    }
  for (const BEdge& E : bedges) {
    if (!is_c[E.e]) continue;
    const double kp = kappa_partner(E.e), ko = kappa_own(E.e), kk = (kp + ko) * E.len;
    // The edge's own nodes: hat weights (1 - s, s), integral L / 2 each, for
    // both the edge in the partner's potential and the partner's edge in e's.
    for (int32_t i : {master(E.a), master(E.b)})
      N[i] += 0.5 * kk;
    // The opposite vertex: barycentric weight <= f on the partner's edge
    // inside e (the fan's centre at a penetration of f of the altitude).
    const int32_t* t = &M.tri[3 * E.e];
    for (int q = 0; q < 3; ++q) {
      if (t[q] == E.a || t[q] == E.b) continue;
      const int32_t i = master(t[q]);
      N[i] += f * ko * E.len;
    }
  }
  if (stick && grain_law)
    // The grain contact's stick spring k_t = ratio k_n, spread by the pairs'
    // shares: with shares that follow the pairs' stiffness (uniform
    // penetration) it adds ratio times the normal rows (timestep.hpp).
    for (std::size_t i = 0; i < nn; ++i)
      T[i] = rho_t * N[i];
  if (stick && !grain_law)
    // Per-pair springs k_t = ratio p at weight <= 1 (f at an interior node);
    // at most two partner triangles per own contact element.
    for (std::size_t i = 0; i < nn; ++i)
      if (ncel[i]) T[i] += (M.bnode[i] ? 1.0 : f) * 2 * ncel[i] * rho_t * pmax[i];

  double lambda_c = 0;
  int32_t crit_node = -1;
  for (std::size_t i = 0; i < nn; ++i) {
    if (!(N[i] > 0) || M.slave_of[i] >= 0 || (M.fix[i] & 3) == 3 || !(m[i] > 0)) continue;
    // Gershgorin row of D^-1 M^-1/2 K_c M^-1/2 D: sum_s k_s w_si sum_j w_sj
    // (d_j / sqrt(m_j)) / (d_i sqrt(m_i)), each side's weights summing to 1.
    const double di_sqm = M.bnode[i] ? std::sqrt(m[i]) : m[i] * sint[i];
    if (!(di_sqm > 0)) continue;
    const double side = (Sown[i] + Sp[i]) / di_sqm;
    const double r = (N[i] + T[i]) * side;
    if (r > lambda_c) {
      lambda_c = r;
      crit_node = int32_t(i);
      B.lambda_normal = N[i] * side;
      B.lambda_tangential = T[i] * side;
    }
  }

  // ---- elements ------------------------------------------------------------
  // Kelvin-Voigt viscosity sigma_v = k_s D (cst.hpp) is bounded by the
  // stiffness: v' C_e v = k_s A D:D <= k_s / (2 mu) v' K_e v, since C - 2 mu
  // diag(1, 1, 1/2) = lambda (1 1 0)'(1 1 0) is positive semi-definite (Voigt
  // form, engineering shear). With K_e <= omega_e^2 M_e per element, a mode of
  // frequency omega has the damping fraction xi <= Gamma / (2 omega),
  // Gamma = max_e k_s omega_e^2 / (2 mu) (several times the material's
  // damping at the element's highest mode, for which k_s = 2 h xi sqrt(E rho)
  // is sized only roughly).
  double lam_all = 0, Gamma = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    const int32_t* t = &M.tri[3 * e];
    const double X[3] = {M.x0[t[0]], M.x0[t[1]], M.x0[t[2]]},
                 Y[3] = {M.y0[t[0]], M.y0[t[1]], M.y0[t[2]]};
    const double nu = M.elam[e] / (2 * (M.elam[e] + M.emu[e]));
    const double sc[3] = {M.lump_scale[t[0]], M.lump_scale[t[1]], M.lump_scale[t[2]]};
    const bool scaled = !standard_lumping && (sc[0] != 1 || sc[1] != 1 || sc[2] != 1);
    const double we = cst_omega_max(X, Y, M.erho[e], M.eE[e], nu, scaled ? sc : nullptr);
    const double w2 = we * we;
    if (w2 > lam_all) {
      lam_all = w2;
      B.element_critical = int32_t(e);
    }
    Gamma = std::max(Gamma, M.eks[e] / (2 * M.emu[e]) * w2);
    const bool at_contact = support[t[0]] || support[t[1]] || support[t[2]];
    if (at_contact) {
      B.lambda_elem_c = std::max(B.lambda_elem_c, w2);
    } else if (w2 > B.lambda_far) {
      B.lambda_far = w2;
      B.critical_far = int32_t(e);
    }
  }
  B.dt_element = lam_all > 0 ? 2 / std::sqrt(lam_all) : 1e300;
  B.lambda_contact = lambda_c;
  B.lambda_edges = M.absorbing.omega2;
  // omega^2 <= max(A_far, A_c + B) (the mass split), plus the edge springs.
  const double lam_c = B.lambda_elem_c + lambda_c;
  B.lambda = std::max(B.lambda_far, lam_c) + M.absorbing.omega2;
  B.beta = lambda_c > 0 ? lambda_c / (B.lambda_elem_c + lambda_c) : 0;
  // Damping: the elements' viscosity at the highest frequency, plus the
  // contact dashpots' fraction of critical where any contact can happen.
  // (2/omega)(sqrt(1 + xi^2) - xi) with xi = Gamma / (2 omega) + xi_n
  // decreases with omega, so omega_max is the worst mode.
  const double omega = std::sqrt(B.lambda);
  B.xi = (omega > 0 ? Gamma / (2 * omega) : 0) + (lambda_c > 0 ? M.contact.normal_damping : 0);
  B.dt_stable = damped_dt(B.lambda, B.xi);
  if (lam_c >= B.lambda_far && lambda_c > 0) {
    B.critical = "contact";
    B.critical_node = crit_node;
    B.critical_element = crit_e[crit_node];
  } else {
    B.critical = "element";
    B.critical_element = lam_c >= B.lambda_far ? B.element_critical : B.critical_far;
  }
  return B;
}

} // namespace gouge::solver
