// The truncated-block (viscous-spring) boundary: set-up, step and energy.
// See boundary.hpp for the model, its limits and the time stepping.
#include "gouge/solver/boundary.hpp"

#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/model.hpp"
#include "gouge/solver/state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace gouge::solver {
namespace {

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// One edge from a node set: tributary lengths from the nodes sorted along the
// edge (half of each neighbouring segment), summed onto periodic masters, so
// that a periodic edge's lengths add up to the period.
AbsorbingEdge make_edge(const std::string& name, const std::vector<int32_t>& set, bool normal_is_y,
                        Anchor anchor, double removed, const scene::Material& mt, double ms,
                        const Model& M) {
  AbsorbingEdge e;
  e.name = name;
  e.anchor = anchor;
  e.normal_is_y = normal_is_y;
  e.removed = removed;
  const double rho = mt.density * ms;
  const ElementLaw::Params p = ElementLaw::params(mt, 1.0, rho);
  e.G = p.mu;
  e.M = p.lam + 2 * p.mu;
  e.rho = rho;
  e.cs = std::sqrt(e.G / rho);
  e.cp = std::sqrt(e.M / rho);
  std::vector<int32_t> v(set.begin(), set.end());
  const std::vector<double>& along = normal_is_y ? M.x0 : M.y0;
  std::sort(v.begin(), v.end(), [&](int32_t a, int32_t b) {
    return along[a] < along[b] || (along[a] == along[b] && a < b);
  });
  std::map<int32_t, double> len;
  for (std::size_t q = 0; q < v.size(); ++q) {
    double l = 0;
    if (q > 0) l += 0.5 * (along[v[q]] - along[v[q - 1]]);
    if (q + 1 < v.size()) l += 0.5 * (along[v[q + 1]] - along[v[q]]);
    const int32_t m = M.slave_of[v[q]] >= 0 ? M.slave_of[v[q]] : v[q];
    len[m] += l;
  }
  for (auto [n, l] : len) {
    e.nodes.push_back(n);
    e.len.push_back(l);
    e.length += l;
    const double kt = e.G * l / removed, kn = e.M * l / removed;
    const double ct = rho * e.cs * l, cn = rho * e.cp * l;
    e.kx.push_back(normal_is_y ? kt : kn);
    e.ky.push_back(normal_is_y ? kn : kt);
    e.cx.push_back(normal_is_y ? ct : cn);
    e.cy.push_back(normal_is_y ? cn : ct);
  }
  return e;
}

} // namespace

double absorbing_reflection(double omega, double removed, double c) {
  const double a = 2 * omega * removed / c;
  return 1 / std::sqrt(1 + a * a);
}

void build_absorbing(const mesh::Mesh& mesh, const scene::Scene& s, Model& M) {
  AbsorbingBoundary& A = M.absorbing;
  A = AbsorbingBoundary{};
  const double ms = s.run.mass_scaling > 0 ? s.run.mass_scaling : 1.0;
  if (M.gouge_kind) {
    const double hb = s.geometry.block_thickness, hf = s.geometry.block_thickness_equivalent;
    if (hf == 0 || hf == hb) return; // off: the rigid edges
    if (!(hf > hb))
      throw std::invalid_argument(
          "geometry.block_thickness_equivalent (" + num(hf) +
          " m) must exceed geometry.block_thickness (" + num(hb) +
          " m): it is the full thickness the meshed block stands for (0 or equal = off)");
    const double hr = hf - hb;
    auto set = [&](const char* n) -> const std::vector<int32_t>& {
      auto it = mesh.node_sets.find(n);
      if (it == mesh.node_sets.end() || it->second.empty())
        throw std::invalid_argument(std::string("geometry.block_thickness_equivalent needs the "
                                                "mesh's node set ") +
                                    n + ", which is missing or empty");
      return it->second;
    };
    // drive edge: the upper block's top; load edge: the lower block's bottom.
    A.edges.push_back(
        make_edge("drive_edge", set("drive_edge"), true, Anchor::drive, hr, s.upper, ms, M));
    A.edges.push_back(
        make_edge("load_edge", set("load_edge"), true, Anchor::load, hr, s.lower, ms, M));
    // The edges replace the kinematic drive and load: their nodes are free,
    // held by the springs and dashpots (bit 8) instead of bits 1, 2, 4.
    for (const AbsorbingEdge& e : A.edges)
      for (int32_t i : e.nodes)
        M.fix[i] = 8;
  } else {
    for (const auto& b : s.bodies) {
      if (b.absorbing_edge.empty() || b.absorbing_edge == "none") continue;
      const std::string key = "body " + b.name + ": absorbing_edge = \"" + b.absorbing_edge + "\"";
      if (b.shape != "rectangle") throw std::invalid_argument(key + " applies only to rectangles");
      if (!(b.absorbing_thickness > 0))
        throw std::invalid_argument(key +
                                    " needs absorbing_thickness > 0 (the removed "
                                    "thickness H_r), got " +
                                    num(b.absorbing_thickness) + " m");
      const std::string n = b.name + "." + b.absorbing_edge;
      auto it = mesh.node_sets.find(n);
      if (it == mesh.node_sets.end() || it->second.empty())
        throw std::invalid_argument(key + ": the mesh lacks node set " + n);
      const bool ny = b.absorbing_edge == "top" || b.absorbing_edge == "bottom";
      const mesh::Body* mb = nullptr;
      for (const auto& x : mesh.bodies)
        if (x.name == b.name) mb = &x;
      if (!mb) throw std::invalid_argument(key + ": the mesh has no body " + b.name);
      AbsorbingEdge e = make_edge(n, it->second, ny, Anchor::ground, b.absorbing_thickness,
                                  body_material(s, *mb), ms, M);
      for (int32_t i : e.nodes) {
        if (M.fix[i] & 3)
          throw std::invalid_argument(key + ": node " + std::to_string(i) +
                                      " of the edge already has a prescribed velocity (a fixed "
                                      "body or a velocity load); an edge node must be free");
        if (M.fix[i] & 8)
          throw std::invalid_argument(key + ": node " + std::to_string(i) +
                                      " belongs to another absorbing edge (a corner); absorb "
                                      "on one edge of a corner only");
        M.fix[i] |= 8;
      }
      A.edges.push_back(std::move(e));
    }
  }
  for (const AbsorbingEdge& e : A.edges)
    for (std::size_t q = 0; q < e.nodes.size(); ++q) {
      const double m = M.mass[e.nodes[q]];
      if (!(m > 0))
        throw std::invalid_argument("absorbing edge " + e.name + ": node " +
                                    std::to_string(e.nodes[q]) + " has no mass");
      A.omega2 = std::max(A.omega2, std::max(e.kx[q], e.ky[q]) / m);
    }
}

namespace {
inline double sgn(double v) {
  return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0;
}
} // namespace

double advance_absorbing(const Model& M, State& S, EnergyAccumulators& B, double cm, double al) {
  const double dt = M.dt, gx = M.gx, gy = M.gy;
  AbsorbingState& A = S.absorbing;
  double vmax = 0, work = 0, work_abs = 0, damp = 0, rad = 0;
  // The load body's y velocity at the half step, vbar_L = (v_L + v_L') / 2,
  // couples the load edge's dashpots to it; solve that first (Schur
  // complement of one unknown), then every node alone.
  double vbarL = 0;
  const bool have_load = M.gouge_kind;
  std::vector<double> fyx; // per load-edge node: explicit y force (spring, gravity, damping)
  if (have_load) {
    const double ML = M.load_mass_extra, vL = S.load_v;
    double P = M.load_force + ML * gy;
    for (const AbsorbingEdge& e : M.absorbing.edges)
      if (e.anchor == Anchor::load)
        for (std::size_t q = 0; q < e.nodes.size(); ++q) {
          const int32_t i = e.nodes[q];
          P += e.ky[q] * ((S.y[i] - M.y0[i]) - A.load_y);
        }
    P -= cm * ML * vL;
    const double Pl = -al * std::fabs(P) * sgn(vL);
    P += Pl;
    double lhs = 2 * ML / dt, rhs = 2 * ML * vL / dt + P;
    fyx.clear();
    for (const AbsorbingEdge& e : M.absorbing.edges)
      if (e.anchor == Anchor::load)
        for (std::size_t q = 0; q < e.nodes.size(); ++q) {
          const int32_t i = e.nodes[q];
          const double m = M.mass[i], oy = S.vy[i], c = e.cy[q];
          double F = S.fy[i] + m * gy - cm * m * oy - e.ky[q] * ((S.y[i] - M.y0[i]) - A.load_y);
          F += -al * std::fabs(F) * sgn(oy);
          fyx.push_back(F);
          const double D = m / dt + 0.5 * c;
          const double alpha = (m * oy / dt + F - 0.5 * c * oy) / D, beta = c / D;
          lhs += c * (1 - 0.5 * beta);
          rhs += 0.5 * c * (oy + alpha);
        }
    vbarL = rhs / lhs;
    const double vL1 = 2 * vbarL - vL;
    const double wl = (M.load_force + ML * gy) * vbarL * dt;
    work += wl;
    work_abs += std::fabs(wl);
    damp += (cm * ML * vL - Pl) * vbarL * dt;
    S.load_v = vL1;
  }
  std::size_t kl = 0;
  for (const AbsorbingEdge& e : M.absorbing.edges) {
    double ax = 0, ay = 0, vax = 0, vay = 0;
    if (e.anchor == Anchor::drive) {
      ax = A.drive_x;
      vax = S.drive_v;
    } else if (e.anchor == Anchor::load) {
      ay = A.load_y;
      vay = vbarL;
    }
    for (std::size_t q = 0; q < e.nodes.size(); ++q) {
      const int32_t i = e.nodes[q];
      const double m = M.mass[i], ox = S.vx[i], oy = S.vy[i];
      const double ex = (S.x[i] - M.x0[i]) - ax, ey = (S.y[i] - M.y0[i]) - ay;
      // x: explicit forces at t (elements, contact, gravity, spring, damping)
      double Fx = S.fx[i] + m * gx - cm * m * ox - e.kx[q] * ex;
      const double lx = -al * std::fabs(Fx) * sgn(ox);
      Fx += lx;
      const double Dx = m / dt + 0.5 * e.cx[q];
      const double nx = (m * ox / dt + Fx - 0.5 * e.cx[q] * ox + e.cx[q] * vax) / Dx;
      double ny, ly;
      if (e.anchor == Anchor::load) {
        const double Fy = fyx[kl++];
        const double c = e.cy[q], D = m / dt + 0.5 * c;
        ny = (m * oy / dt + Fy - 0.5 * c * oy + c * vbarL) / D;
        ly = Fy - (S.fy[i] + m * gy - cm * m * oy - e.ky[q] * ey); // local damping part
      } else {
        double Fy = S.fy[i] + m * gy - cm * m * oy - e.ky[q] * ey;
        ly = -al * std::fabs(Fy) * sgn(oy);
        Fy += ly;
        const double D = m / dt + 0.5 * e.cy[q];
        ny = (m * oy / dt + Fy - 0.5 * e.cy[q] * oy + e.cy[q] * vay) / D;
      }
      const double bx = 0.5 * (ox + nx), by = 0.5 * (oy + ny);
      // work of the external forces on the node (gravity, force loads) and of
      // the anchor on the springs and dashpots (the drive's; ground and load
      // anchors do none: the load body's is inside the system)
      double w = dt * ((S.fext_x[i] + m * gx) * bx + (S.fext_y[i] + m * gy) * by);
      if (e.anchor == Anchor::drive) w += -(e.kx[q] * ex + e.cx[q] * (bx - vax)) * vax * dt;
      work += w;
      work_abs += std::fabs(w);
      damp += ((cm * m * ox - lx) * bx + (cm * m * oy - ly) * by) * dt;
      rad += (e.cx[q] * (bx - vax) * (bx - vax) + e.cy[q] * (by - vay) * (by - vay)) * dt;
      S.vx[i] = nx;
      S.vy[i] = ny;
      vmax = std::isfinite(nx) && std::isfinite(ny)
                 ? std::max(vmax, std::max(std::fabs(nx), std::fabs(ny)))
                 : HUGE_VAL;
    }
  }
  A.drive_x += dt * S.drive_v;
  if (have_load) A.load_y += dt * S.load_v;
  B.boundary += work;
  B.boundary_abs += work_abs;
  B.damping += damp;
  A.radiated += rad;
  return vmax;
}

double absorbing_energy(const Model& M, const State& S) {
  const AbsorbingState& A = S.absorbing;
  double E = 0;
  for (const AbsorbingEdge& e : M.absorbing.edges) {
    const double ax = e.anchor == Anchor::drive ? A.drive_x : 0;
    const double ay = e.anchor == Anchor::load ? A.load_y : 0;
    for (std::size_t q = 0; q < e.nodes.size(); ++q) {
      const int32_t i = e.nodes[q];
      const double ex = (S.x[i] - M.x0[i]) - ax, ey = (S.y[i] - M.y0[i]) - ay;
      E += 0.5 * (e.kx[q] * ex * ex + e.ky[q] * ey * ey);
    }
  }
  return E;
}

} // namespace gouge::solver
