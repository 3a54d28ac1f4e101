// Run guards (guards.hpp): read-only checks on the State at three cadences,
// each stopping the run with a SolverError that names what, where, when and
// what to change. docs/verification.md, "Run guards", has the tolerances and
// the measured figures they were chosen from.
#include "gouge/solver/guards.hpp"

#include "gouge/solver/contact_law.hpp"
#include "gouge/solver/solver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

namespace gouge::solver {
namespace {

std::string num(double v, const char* f = "%.4g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string element_name(const Model& M, int32_t e) {
  std::string s = "element " + std::to_string(e) + " (body " + M.body_names[M.body[e]];
  if (M.particle[e] >= 0) s += ", particle " + std::to_string(M.particle[e]);
  return s + ")";
}

std::string when(const State& S) {
  return "at t = " + num(S.t, "%.6g") + " s (step " + std::to_string(S.nstep) + ")";
}

std::string step_advice(const Model& M) {
  return "the time step (dt = " + num(M.dt, "%.3g") + " s, stable estimate " +
         num(M.dt_stable, "%.3g") +
         " s) is too large for the stiffest contact: lower run.dt_safety";
}

[[noreturn]] void fail(const std::string& what) {
  throw SolverError(what);
}

// The contact pair with the most negative friction (which = 1) or damping
// (which = 0) work in the step just taken: the same per-pair terms as
// Solver::dissipation_work, from the law's outputs at t and the velocities
// at t + dt/2 (both still in the State after the step).
std::string worst_pair(const Model& M, const State& S, int which) {
  const ContactList& C = S.contacts;
  double worst = 0;
  std::size_t kw = C.size();
  for (std::size_t k = 0; k < C.size(); ++k) {
    if (!C.touch[k]) continue;
    const int32_t* ta = &M.tri[3 * C.a[k]];
    const int32_t* tb = &M.tri[3 * C.b[k]];
    const double* w = &C.w[6 * k];
    double rx = 0, ry = 0;
    for (int q = 0; q < 3; ++q) {
      rx += w[q] * S.vx[ta[q]] - w[3 + q] * S.vx[tb[q]];
      ry += w[q] * S.vy[ta[q]] - w[3 + q] * S.vy[tb[q]];
    }
    const double vn = rx * C.nx[k] + ry * C.ny[k], vt = -rx * C.ny[k] + ry * C.nx[k];
    const double d = which == 1 ? -C.ft[k] * 0.5 * (C.vt[k] + vt) * M.dt - C.ds[k]
                                : -C.fd[k] * 0.5 * (C.vn[k] + vn) * M.dt;
    if (d < worst) {
      worst = d;
      kw = k;
    }
  }
  if (kw == C.size()) return "no single contact pair gave negative work in this step";
  return "the most negative contribution of this step, " + num(worst) + " J/m, is the contact of " +
         element_name(M, C.a[kw]) + " and " + element_name(M, C.b[kw]);
}

} // namespace

GuardParams::GuardParams(const scene::Scene& s)
    : dissipation(s.solver.guard_dissipation), residual(s.solver.guard_residual),
      penetration(s.solver.guard_penetration) {}

std::vector<uint8_t> boundary_edges(const Model& M) {
  // Edges keyed by their nodes' periodic masters, so that the two halves of
  // a periodic seam count as one interior edge.
  auto master = [&](int32_t i) { return M.slave_of[i] >= 0 ? M.slave_of[i] : i; };
  std::vector<std::pair<std::pair<int32_t, int32_t>, int32_t>> edges; // (nodes), 3e + k
  edges.reserve(3 * M.ne);
  for (std::size_t e = 0; e < M.ne; ++e)
    for (int k = 0; k < 3; ++k) {
      const int32_t a = master(M.tri[3 * e + k]), b = master(M.tri[3 * e + (k + 1) % 3]);
      edges.push_back({{std::min(a, b), std::max(a, b)}, int32_t(3 * e + k)});
    }
  std::sort(edges.begin(), edges.end());
  std::vector<uint8_t> bits(M.ne, 0);
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].first == edges[i].first)
      ++j;
    if (j == i + 1) bits[edges[i].second / 3] |= uint8_t(1u << (edges[i].second % 3));
    i = j;
  }
  return bits;
}

Penetration deepest_penetration(const Model& M, const State& S, const std::vector<uint8_t>& bedges,
                                std::size_t k0, std::size_t k1) {
  const ContactList& C = S.contacts;
  Penetration P;
  // A vertex counts as inside when its smallest barycentric coordinate is
  // above -1e-9: a vertex on a partner's interior edge (two pressed fans with
  // aligned rims) lies in both triangles that share the edge.
  constexpr double kInside = -1e-9;
  for (std::size_t k = k0; k < std::min(k1, C.size()); ++k) {
    if (!C.touch[k]) continue;
    double cx[3], cy[3], tx[3], ty[3];
    pair_coords(M, S, k, cx, cy, tx, ty);
    for (int side = 0; side < 2; ++side) {
      const double* px = side == 0 ? cx : tx;
      const double* py = side == 0 ? cy : ty;
      const double* qx = side == 0 ? tx : cx;
      const double* qy = side == 0 ? ty : cy;
      const int32_t owner = side == 0 ? C.a[k] : C.b[k], host = side == 0 ? C.b[k] : C.a[k];
      const uint8_t bits = bedges[host];
      if (!bits) continue;
      for (int v = 0; v < 3; ++v) {
        double l[3];
        barycentric(qx, qy, px[v], py[v], l);
        if (!(std::min(l[0], std::min(l[1], l[2])) > kInside)) continue;
        // depth below the nearest boundary edge k of the host, over the
        // altitude on that edge: the coordinate of the vertex opposite it
        double d = 1e300;
        for (int e = 0; e < 3; ++e)
          if (bits & (1u << e)) d = std::min(d, l[(e + 2) % 3]);
        if (d > P.depth) {
          P.depth = d;
          P.element = owner;
          P.partner = host;
          P.node = M.tri[3 * owner + v];
          P.pair = k;
        }
      }
    }
  }
  return P;
}

double Guards::energy_scale(const State& S) {
  return S.book.initial + S.book.boundary_abs;
}

Guards::Guards(const Model& M, const State& S)
    : p_(M.prm.guards), fric_max_(S.book.friction), damp_max_(S.book.damping),
      bedges_(boundary_edges(M)) {
  wdt_ = 2.0 * M.dt / M.dt_stable;
}

void Guards::after_step(const Model& M, const State& S, const std::function<void()>& whole) {
  const EnergyAccumulators& B = S.book;
  if (!std::isfinite(B.friction) || !std::isfinite(B.damping))
    fail("the energy book's " + std::string(std::isfinite(B.friction) ? "damping" : "friction") +
         " dissipation is not finite " + when(S) + "; " + step_advice(M));
  // Each step's friction term is the trapezoidal work of the spring force
  // less the change of the spring's energy, and each damping term the
  // trapezoidal work of a force evaluated at v(t - dt/2): both differ from
  // the exact dissipation by O(dt^2) per step, of either sign. In a stable
  // run these errors oscillate with the contact and add up over at most half
  // its period, about 1 / (omega dt) steps: an amplitude of order omega dt
  // times the energy involved. A fall below the running maximum by more than
  // C_d omega dt E_scale is therefore energy that the step created, not that
  // the physics returned (measured: docs/verification.md, "Run guards").
  fric_max_ = std::max(fric_max_, B.friction);
  damp_max_ = std::max(damp_max_, B.damping);
  const double scale = wdt_ * energy_scale(S);
  const double df = fric_max_ - B.friction, dd = damp_max_ - B.damping;
  // the floor keeps round-off of a scene with (almost) no energy from counting
  const double floor = 1e-14 * M.e_scale;
  if (scale > 0) {
    if (df > floor) rep_.friction_drop = std::max(rep_.friction_drop, df / scale);
    if (dd > floor) rep_.damping_drop = std::max(rep_.damping_drop, dd / scale);
  }
  if (!(p_.dissipation > 0)) return;
  const double tol = p_.dissipation * scale + floor;
  for (int which = 1; which >= 0; --which) {
    const double drop = which ? df : dd, top = which ? fric_max_ : damp_max_;
    if (!(drop > tol)) continue;
    if (whole) whole(); // (several ranks: the message reads every pair and node)
    const char* name = which ? "friction" : "damping";
    fail(std::string("energy created by ") + name + ": the cumulative " + name +
         " dissipation fell from " + num(top) + " J/m (its maximum so far) to " + num(top - drop) +
         " J/m, by " + num(drop) + " J/m, more than the tolerance " + num(tol) +
         " J/m (solver.guard_dissipation " + num(p_.dissipation) + " x omega dt " + num(wdt_) +
         " x energy scale " + num(energy_scale(S)) + " J/m) " + when(S) + "; " +
         worst_pair(M, S, which) + "; a stable step can only dissipate: " + step_advice(M) +
         (which ? "" : ", or lower contact.normal_damping"));
  }
}

void Guards::at_sample(const Model& M, const State& S, const Energies& E) {
  const std::pair<const char*, double> terms[] = {
      {"kinetic", E.kinetic},          {"elastic", E.elastic},
      {"contact", E.contact},          {"boundary work", E.boundary_work},
      {"damping", E.damping},          {"friction", E.friction},
      {"edge-spring", E.edge_springs}, {"radiated", E.radiated},
      {"initial", E.initial}};
  for (const auto& [name, v] : terms) {
    if (std::isfinite(v)) continue;
    std::string where;
    if (std::string(name) == "kinetic") {
      for (std::size_t i = 0; i < M.nn && where.empty(); ++i)
        if (!std::isfinite(S.vx[i]) || !std::isfinite(S.vy[i]))
          where = "; node " + std::to_string(i) + " has a non-finite velocity";
    } else if (std::string(name) == "elastic") {
      for (std::size_t e = 0; e < M.ne && where.empty(); ++e) {
        const int32_t* tn = &M.tri[3 * e];
        const double X[3] = {S.x[tn[0]], S.x[tn[1]], S.x[tn[2]]},
                     Y[3] = {S.y[tn[0]], S.y[tn[1]], S.y[tn[2]]};
        if (!std::isfinite(ElementLaw::energy(X, Y, M.ref[e], {M.emu[e], M.elam[e], M.eks[e]})))
          where = "; " + element_name(M, int32_t(e)) + " has a non-finite strain energy";
      }
    } else if (std::string(name) == "boundary work") {
      for (std::size_t i = 0; i < M.nn && where.empty(); ++i)
        if (!std::isfinite(S.fx[i]) || !std::isfinite(S.fy[i])) {
          const int32_t e =
              M.nadj_start[i] < M.nadj_start[i + 1] ? M.nadj[M.nadj_start[i]] / 3 : -1;
          where = "; node " + std::to_string(i) + (e >= 0 ? " (" + element_name(M, e) + ")" : "") +
                  " has a non-finite force";
        }
    } else if (std::string(name) == "contact") {
      const ContactList& C = S.contacts;
      for (std::size_t k = 0; k < C.size() && where.empty(); ++k)
        if (C.touch[k] && (!std::isfinite(C.fn[k]) || !std::isfinite(C.ft[k])))
          where = "; the contact of " + element_name(M, C.a[k]) + " and " +
                  element_name(M, C.b[k]) + " has a non-finite force";
    }
    fail(std::string("the energy book's ") + name + " energy is not finite (" + num(v) + ") " +
         when(S) + where + "; " + step_advice(M));
  }
  // The book's kinetic energy is at t + dt/2, its potentials at t + dt, so
  // a stable run's residual oscillates with amplitude ~ (omega_m dt / 2) E_m
  // for each excited mode m: first order in omega dt (measured at dt_safety
  // 0.05 ... 0.5: docs/verification.md). A tolerance C omega dt E_scale
  // therefore holds at every dt_safety; an unstable step grows without bound.
  // Before the first step the touching flags are not yet set, so the contact
  // energy of initial overlaps (part of the initial energy) reads 0: nothing
  // has been integrated yet, and there is no residual to judge.
  if (S.nstep == 0) return;
  const double r = E.residual(), scale = wdt_ * energy_scale(S);
  // the floor keeps round-off (of the strain energy's cancellations, of a
  // pulse's first tiny steps) from counting: 1e-12 of sum E A
  const double floor = 1e-14 * M.e_scale;
  if (scale > 0 && std::fabs(r) > floor) {
    if (std::fabs(r) / scale > rep_.residual) rep_.residual_t = S.t;
    rep_.residual = std::max(rep_.residual, std::fabs(r) / scale);
  }
  if (!(p_.residual > 0)) return;
  const double tol = p_.residual * scale + floor;
  if (!(std::fabs(r) > tol)) return;
  fail("the energy book does not close: residual " + num(r) + " J/m (initial " + num(E.initial) +
       " + work " + num(E.boundary_work) + " - kinetic " + num(E.kinetic) + " - elastic " +
       num(E.elastic) + " - contact " + num(E.contact) + " - damping " + num(E.damping) +
       " - friction " + num(E.friction) +
       (M.absorbing.on()
            ? " - edge springs " + num(E.edge_springs) + " - radiated " + num(E.radiated)
            : std::string()) +
       ") exceeds the tolerance " + num(tol) + " J/m (solver.guard_residual " + num(p_.residual) +
       " x omega dt " + num(wdt_) + " x energy scale " + num(energy_scale(S)) + " J/m) " + when(S) +
       "; " + step_advice(M) + " or raise contact.penalty_factor");
}

void Guards::scan(const Model& M, const State& S, const Penetration* ranks) {
  ++rep_.checks;
  for (std::size_t i = 0; !ranks && i < M.nn; ++i)
    if (!std::isfinite(S.fx[i]) || !std::isfinite(S.fy[i])) {
      const int32_t e = M.nadj_start[i] < M.nadj_start[i + 1] ? M.nadj[M.nadj_start[i]] / 3 : -1;
      fail("node " + std::to_string(i) + (e >= 0 ? " (" + element_name(M, e) + ")" : "") +
           " has a non-finite force " + when(S) + "; " + step_advice(M));
    }
  const EnergyAccumulators& B = S.book;
  if (!std::isfinite(B.boundary) || !std::isfinite(B.boundary_abs))
    fail("the energy book's boundary work is not finite " + when(S) +
         " (a constrained node's reaction); " + step_advice(M));
  const Penetration P = ranks ? *ranks : deepest_penetration(M, S, bedges_);
  rep_.penetration = std::max(rep_.penetration, P.depth);
  if (!(p_.penetration > 0) || !(P.depth > p_.penetration)) return;
  fail("penetration too deep: node " + std::to_string(P.node) + " of " +
       element_name(M, P.element) + " lies " + num(P.depth, "%.3g") + " of the altitude of " +
       element_name(M, P.partner) + " below its boundary edge (limit " +
       num(p_.penetration, "%.3g") +
       ", solver.guard_penetration; past 1/3 Munjiza's contact force no longer pushes it out) " +
       when(S) +
       "; the contact is too soft for the load or the step too large: raise "
       "contact.penalty_factor or lower run.dt_safety");
}

} // namespace gouge::solver
