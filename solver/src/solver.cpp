// Model set-up and the leapfrog step (Munjiza 2004, ch. 2 contact, ch. 4 CST,
// ch. 9 explicit integration). See solver.hpp for the determinism contract.
#include "gouge/solver/solver.hpp"

#include <omp.h>

#include "gouge/mesh/check.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>
#include <stdexcept>

namespace gouge::solver {
namespace {
constexpr std::size_t kBlock = 512; // fixed reduction block (independent of thread count)
inline std::size_t nblocks(std::size_t n) {
  return (n + kBlock - 1) / kBlock;
}
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
} // namespace

const scene::Material& body_material(const scene::Scene& s, const mesh::Body& b) {
  if (s.kind == "gouge") {
    if (b.kind == mesh::BodyKind::gouge) return s.grain;
    if (b.name == "formation_upper" || b.material == s.upper.name) return s.upper;
    if (b.name == "formation_lower" || b.material == s.lower.name) return s.lower;
  }
  auto it = s.materials.find(b.material);
  if (it != s.materials.end()) return it->second;
  if (b.material == s.grain.name) return s.grain;
  if (b.material == s.upper.name) return s.upper;
  if (b.material == s.lower.name) return s.lower;
  throw std::runtime_error("body '" + b.name + "' names material '" + b.material +
                           "', which the scene does not define");
}

double time_function(const scene::Load& l, double t) {
  const double tau = t - l.t0;
  if (l.time_function == "constant") return tau >= 0 ? 1.0 : 0.0;
  if (l.time_function == "ramp") {
    if (tau <= 0) return 0;
    return l.duration > 0 ? std::min(1.0, tau / l.duration) : 1.0;
  }
  if (l.time_function == "halfsine") {
    if (tau < 0 || tau > l.duration || l.duration <= 0) return 0;
    return std::sin(M_PI * tau / l.duration);
  }
  if (l.time_function == "ricker") {
    if (l.duration <= 0) return 0;
    const double a = M_PI * tau / l.duration; // peak frequency 1/duration
    return (1 - 2 * a * a) * std::exp(-a * a);
  }
  throw std::runtime_error("unknown time_function '" + l.time_function +
                           "' (constant, ramp, ricker or halfsine)");
}

SolverParams::SolverParams() : SolverParams(scene::defaults()) {}

SolverParams::SolverParams(const scene::Scene& s)
    : consolidation_min_fraction(s.solver.consolidation_min_fraction),
      energy_growth_factor(s.solver.energy_growth_factor), check_interval(s.solver.check_interval),
      consolidation_damping(s.solver.consolidation_damping),
      consolidation_local_damping(s.solver.consolidation_local_damping),
      shear_damping(s.solver.shear_damping), parallel_min(long(s.solver.parallel_min)),
      contact_dt_min_altitude(s.solver.contact_dt_min_altitude),
      flush_samples(long(s.solver.flush_samples)) {}

Solver::Solver(const mesh::Mesh& m, const scene::Scene& s) : Solver(m, s, SolverParams(s)) {}

Solver::Solver(const mesh::Mesh& m, const scene::Scene& s, const SolverParams& p)
    : mesh(m), scene(s), prm(p) {
  build(p);
}

void Solver::build(const SolverParams& p) {
  nn = mesh.num_nodes();
  ne = mesh.num_triangles();
  if (ne == 0) throw std::runtime_error("the mesh has no triangles");
  // Every loop below and in step() indexes by tri, body and the node sets unchecked.
  assert(mesh::indices_valid(mesh));
  gouge_kind = scene.kind == "gouge";
  x = mesh.x;
  y = mesh.y;
  vx.assign(nn, 0);
  vy.assign(nn, 0);
  fx.assign(nn, 0);
  fy.assign(nn, 0);
  fext_x.assign(nn, 0);
  fext_y.assign(nn, 0);
  mass.assign(nn, 0);
  fix.assign(nn, 0);
  pvx.assign(nn, 0);
  pvy.assign(nn, 0);
  tri = mesh.tri;
  ref.resize(ne);
  emu.resize(ne);
  elam.resize(ne);
  eks.resize(ne);
  erho.resize(ne);
  eE.resize(ne);
  exi.resize(ne);
  eh.resize(ne);
  group.resize(ne);
  side.resize(ne);
  ef.assign(6 * ne, 0);
  esv.assign(3 * ne, 0);
  const double ms = scene.run.mass_scaling > 0 ? scene.run.mass_scaling : 1.0;
  std::vector<const scene::Material*> bmat;
  for (const auto& b : mesh.bodies)
    bmat.push_back(&body_material(scene, b));
  double lower_mass = 0;
  e_scale = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    const int32_t* t = &tri[3 * e];
    const double X[3] = {x[t[0]], x[t[1]], x[t[2]]}, Y[3] = {y[t[0]], y[t[1]], y[t[2]]};
    if (!cst_reference(X, Y, ref[e]))
      throw std::runtime_error("element " + std::to_string(e) +
                               " is degenerate or clockwise in the mesh");
    const int32_t b = mesh.body[e];
    const scene::Material& mt = *bmat[b];
    const double E = mt.youngs_modulus, nu = mt.poisson_ratio, rho = mt.density * ms;
    emu[e] = E / (2 * (1 + nu));
    elam[e] = E * nu / ((1 + nu) * (1 - 2 * nu));
    erho[e] = rho;
    eE[e] = E;
    exi[e] = mt.damping;
    eh[e] = tri_min_altitude(X, Y);
    eks[e] = 2 * eh[e] * mt.damping * std::sqrt(E * rho); // Munjiza 2004, eq. 4.76
    any_viscous |= eks[e] != 0;
    const double me = rho * ref[e].area / 3;
    for (int k = 0; k < 3; ++k)
      mass[t[k]] += me;
    e_scale += E * ref[e].area;
    const auto& bd = mesh.bodies[b];
    group[e] = mesh.particle[e] >= 0 ? mesh.particle[e] : (1 << 28) + b;
    side[e] = bd.kind == mesh::BodyKind::gouge ? 0
              : bd.name == "formation_upper"   ? 1
              : bd.name == "formation_lower"   ? 2
                                               : 3;
    if (side[e] == 2) lower_mass += rho * ref[e].area;
  }
  // boundary edges -> contact-capable elements
  {
    std::map<std::pair<int32_t, int32_t>, int> cnt;
    for (std::size_t e = 0; e < ne; ++e)
      for (int k = 0; k < 3; ++k) {
        int32_t a = tri[3 * e + k], b = tri[3 * e + (k + 1) % 3];
        ++cnt[{std::min(a, b), std::max(a, b)}];
      }
    hbnd.assign(ne, 0);
    for (std::size_t e = 0; e < ne; ++e) {
      bool bnd = false;
      double hb = 1e300;
      for (int k = 0; k < 3; ++k) {
        int32_t a = tri[3 * e + k], b = tri[3 * e + (k + 1) % 3];
        if (cnt[{std::min(a, b), std::max(a, b)}] == 1) {
          bnd = true;
          hb = std::min(hb, 2 * ref[e].area / std::hypot(x[b] - x[a], y[b] - y[a]));
        }
      }
      if (bnd) {
        celems.push_back(int32_t(e));
        hbnd[e] = hb;
      }
    }
  }
  // node -> element adjacency (fixed order: ascending 3e+local)
  nadj_start.assign(nn + 1, 0);
  for (std::size_t q = 0; q < 3 * ne; ++q)
    ++nadj_start[tri[q] + 1];
  for (std::size_t i = 0; i < nn; ++i)
    nadj_start[i + 1] += nadj_start[i];
  nadj.resize(3 * ne);
  {
    std::vector<int32_t> fill(nadj_start.begin(), nadj_start.end() - 1);
    for (std::size_t q = 0; q < 3 * ne; ++q)
      nadj[fill[tri[q]]++] = int32_t(q);
  }
  // periodicity: slaves (x = L) follow masters (x = 0)
  slave_of.assign(nn, -1);
  period = mesh.periodic_x ? mesh.period : 0;
  for (auto [sl, ma] : mesh.periodic_pairs)
    slave_of[sl] = ma;
  for (std::size_t i = 0; i < nn; ++i)
    if (slave_of[i] >= 0) {
      int32_t m = slave_of[i];
      while (slave_of[m] >= 0)
        m = slave_of[m];
      slave_of[i] = m;
    }
  for (std::size_t i = 0; i < nn; ++i)
    if (slave_of[i] >= 0) {
      mass[slave_of[i]] += mass[i];
      mass[i] = 0;
    }
  auto set_of = [&](const std::string& n) {
    std::vector<int32_t> out;
    auto it = mesh.node_sets.find(n);
    if (it == mesh.node_sets.end()) return out;
    out.assign(it->second.begin(), it->second.end());
    return out;
  };
  auto masters = [&](const std::vector<int32_t>& v) {
    std::vector<int32_t> out;
    out.reserve(v.size());
    for (int32_t i : v)
      out.push_back(slave_of[i] >= 0 ? slave_of[i] : i);
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
  };
  has_gravity = scene.gravity[0] != 0 || scene.gravity[1] != 0;
  double rmin = 0;
  if (gouge_kind) {
    drive_nodes = masters(set_of("drive_edge"));
    load_nodes = masters(set_of("load_edge"));
    if (drive_nodes.empty() || load_nodes.empty())
      throw std::runtime_error("gouge mesh lacks the node sets drive_edge / load_edge");
    for (int32_t i : drive_nodes)
      fix[i] |= 3;
    for (int32_t i : load_nodes)
      fix[i] |= 3 | 4; // 4: y is the rigid load body
    sens_top = set_of("sensors_top");
    sens_bot = set_of("sensors_bottom");
    farfield = set_of("farfield");
    const double L = period > 0 ? period : scene.geometry.layer_length;
    load_force = scene.drive.normal_stress * L;
    load_mass_extra = scene.drive.load_mass > 0 ? scene.drive.load_mass : lower_mass;
    rmin = 0.5 * scene.grains.d_small;
  } else {
    for (const auto& b : scene.bodies) {
      const auto nodes = set_of(b.name + ".all");
      if (nodes.empty()) throw std::runtime_error("mesh lacks node set '" + b.name + ".all'");
      double cx = 0, cy = 0, mt = 0;
      for (int32_t i : nodes) {
        cx += mass[i] * x[i];
        cy += mass[i] * y[i];
        mt += mass[i];
      }
      if (mt > 0) {
        cx /= mt;
        cy /= mt;
      }
      for (int32_t i : nodes) {
        vx[i] = b.velocity[0] - b.angular_velocity * (y[i] - cy);
        vy[i] = b.velocity[1] + b.angular_velocity * (x[i] - cx);
      }
      if (b.fixed)
        for (int32_t i : nodes) {
          fix[i] |= 3;
          vx[i] = vy[i] = 0;
        }
      if (b.shape == "disk") rmin = rmin > 0 ? std::min(rmin, b.radius) : b.radius;
    }
    for (const auto& l : scene.loads) {
      const auto nodes = masters(set_of(l.nodes));
      if (nodes.empty())
        throw std::runtime_error("load names node set '" + l.nodes + "', which the mesh lacks");
      if (l.type == "velocity")
        for (int32_t i : nodes) {
          if (l.components[0]) fix[i] |= 1;
          if (l.components[1]) fix[i] |= 2;
        }
      else if (l.type != "force")
        throw std::runtime_error("load type '" + l.type + "' is not velocity or force");
      (void)time_function(l, 0); // validates the name
    }
    if (rmin <= 0) {
      double hmin = 1e300;
      for (int32_t e : celems)
        hmin = std::min(hmin, eh[e]);
      rmin = 4 * hmin;
    }
  }
  for (std::size_t i = 0; i < nn; ++i)
    if (fix[i]) constrained.push_back(int32_t(i));
  // advance() divides by the lumped mass of every node that is not a periodic
  // slave and keeps the result for each free component. A node that is no
  // triangle's vertex has none, and would turn the first step into NaN; a mesh
  // file can hold such a node, so this is a check, not an assert.
  for (std::size_t i = 0; i < nn; ++i)
    if (slave_of[i] < 0 && (fix[i] & 3) != 3 && !(mass[i] > 0))
      throw std::runtime_error("node " + std::to_string(i) +
                               " has no mass: it is the vertex of no triangle (or its "
                               "material's density is 0); every mesh node must belong to a "
                               "triangle");
#ifndef NDEBUG
  for (std::size_t i = 0; i < nn; ++i)
    assert(slave_of[i] < 0 || mass[i] == 0); // slaves hand their mass to the master
  for (std::size_t e = 0; e < ne; ++e)
    assert(ref[e].area > 0 && eh[e] > 0 && erho[e] > 0);
#endif
  skin = scene.contact.buffer * rmin;
  // ---- time step: each element's own highest frequency --------------------
  std::vector<uint8_t> is_c(ne, 0);
  for (int32_t e : celems)
    is_c[e] = 1;
  const double alpha = scene.contact.penalty_factor, xin = scene.contact.normal_damping;
  dt_stable = 1e300;
  dt_element = 1e300;
  for (std::size_t e = 0; e < ne; ++e) {
    const int32_t* t = &tri[3 * e];
    const double X[3] = {mesh.x[t[0]], mesh.x[t[1]], mesh.x[t[2]]},
                 Y[3] = {mesh.y[t[0]], mesh.y[t[1]], mesh.y[t[2]]};
    const double nu = elam[e] / (2 * (elam[e] + emu[e]));
    const double we = cst_omega_max(X, Y, erho[e], eE[e], nu);
    double w2 = we * we, xi = exi[e];
    if (is_c[e]) {
      const double hc = p.contact_dt_min_altitude ? eh[e] : hbnd[e];
      const double wc = 2.0 / hc * std::sqrt(alpha * eE[e] / erho[e]);
      w2 += wc * wc * std::max(1.0, scene.contact.tangential_ratio);
      xi = std::max(xi, xin);
    }
    dt_element = std::min(dt_element, 2.0 / we);
    const double d = 2.0 / std::sqrt(w2) * (std::sqrt(1 + xi * xi) - xi);
    if (d < dt_stable) {
      dt_stable = d;
      dt_critical_element = int32_t(e);
    }
  }
  if (!(p.dt_override > 0) && !(scene.run.dt_safety > 0 && scene.run.dt_safety <= 1))
    throw std::runtime_error("run.dt_safety must lie in (0, 1], got " +
                             fmt("%g", scene.run.dt_safety));
  dt = p.dt_override > 0 ? p.dt_override : scene.run.dt_safety * dt_stable;
  // initial energy
  e0 = 0;
  for (std::size_t i = 0; i < nn; ++i)
    e0 += 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i]);
  // Undriven scenes: nothing does work, so the stored energy can only fall;
  // a tighter growth check catches contact instabilities that stay below the
  // general factor (docs/verification.md, finding 1).
  if (!gouge_kind && scene.loads.empty() && !has_gravity)
    prm.energy_growth_factor = std::min(prm.energy_growth_factor, p.undriven_growth_factor);
  // Initial overlaps: the contact list at t = 0 (the first step reuses it).
  // A deep overlap is refused: the penalty would release an energy far beyond
  // the scene's and fling the bodies apart. A shallow one is accepted and its
  // potential energy counted in the initial energy, so that the book closes.
  rebuild_contacts();
  e_contact0 = 0;
  double worst = 0;
  std::size_t kw = 0;
  for (std::size_t k = 0; k < pa.size(); ++k) {
    const int32_t a = pa[k], b = pb[k];
    double cx[3], cy[3], tx[3], ty[3];
    for (int q = 0; q < 3; ++q) {
      cx[q] = x[tri[3 * a + q]];
      cy[q] = y[tri[3 * a + q]];
      tx[q] = x[tri[3 * b + q]] + pshift[k];
      ty[q] = y[tri[3 * b + q]];
    }
    const double ov = overlap_area(cx, cy, tx, ty);
    if (!(ov > 0)) continue;
    e_contact0 += potential_energy(cx, cy, tx, ty, plaw[k].p);
    const double frac = ov / std::min(ref[a].area, ref[b].area);
    if (frac > worst) {
      worst = frac;
      kw = k;
    }
  }
  if (worst > p.max_initial_overlap) {
    const int32_t a = pa[kw], b = pb[kw];
    throw std::invalid_argument(
        "initial overlap: body " + mesh.bodies[mesh.body[a]].name + " and body " +
        mesh.bodies[mesh.body[b]].name + " overlap at t = 0 (elements " + std::to_string(a) +
        " and " + std::to_string(b) + " by " + fmt("%.3g", 100 * worst) +
        " % of the smaller one's area; limit " + fmt("%.3g", 100 * p.max_initial_overlap) +
        " %); the penalty contact would release " + fmt("%.3g", e_contact0) +
        " J/m (initial kinetic energy " + fmt("%.3g", e0) + " J/m); move the bodies apart");
  }
  e0 += e_contact0;
  set_stage(0);
}

void Solver::set_stage(int s) {
  stage = s;
  if (s == 0) {
    double c = prm.consolidation_damping;
    if (c < 0 && gouge_kind && scene.drive.consolidation_time > 0)
      c = 50.0 / scene.drive.consolidation_time;
    mass_damping = std::max(0.0, c);
    local_damping = gouge_kind ? prm.consolidation_local_damping : 0.0;
  } else {
    mass_damping = prm.shear_damping;
    local_damping = 0;
  }
  drive_v = (gouge_kind && s == 1) ? scene.drive.velocity : 0.0;
  if (s == 1) shear_t0 = t;
}

void Solver::rebuild_contacts() {
  std::vector<int32_t> na, nb;
  std::vector<double> ns;
  bp.find(celems, group, tri.data(), x.data(), y.data(), skin, period, na, nb, ns);
  const std::size_t n = na.size();
  std::vector<double> nft(n, 0);
  // carry the friction history by element pair (both lists sorted)
  std::size_t j = 0;
  for (std::size_t k = 0; k < pa.size(); ++k) {
    while (j < n && (na[j] < pa[k] || (na[j] == pa[k] && nb[j] < pb[k])))
      ++j;
    if (j < n && na[j] == pa[k] && nb[j] == pb[k])
      nft[j] = pft[k];
    else if (pft[k] != 0 && plaw[k].kt > 0)
      acc_fric += 0.5 * pft[k] * pft[k] / plaw[k].kt;
  }
  pa.swap(na);
  pb.swap(nb);
  pshift.swap(ns);
  pft.swap(nft);
  pfn.assign(n, 0);
  pnx.assign(n, 0);
  pny.assign(n, 0);
  ptouch.assign(n, 0);
  pslide.assign(n, 0);
  pfd.assign(n, 0);
  pvn.assign(n, 0);
  pvt.assign(n, 0);
  pds.assign(n, 0);
  pw.assign(6 * n, 0);
  pforce.assign(12 * n, 0);
  plaw.resize(n);
  const auto& c = scene.contact;
  for (std::size_t k = 0; k < n; ++k) {
    const int32_t a = pa[k], b = pb[k];
    PairLaw& L = plaw[k];
    L.p = c.penalty_factor * std::min(eE[a], eE[b]);
    L.kt = c.tangential_ratio * L.p;
    const double ma = erho[a] * ref[a].area, mb = erho[b] * ref[b].area;
    L.cn = 2 * c.normal_damping * std::sqrt(L.p * ma * mb / (ma + mb));
    const auto ka = mesh.bodies[mesh.body[a]].kind, kb = mesh.bodies[mesh.body[b]].kind;
    // friction_block is the grain-formation value; every other pair (grains,
    // and the bodies of a verification scene) takes friction_grain.
    const bool formation = ka == mesh::BodyKind::formation || kb == mesh::BodyKind::formation;
    L.mu = formation ? c.friction_block : c.friction_grain;
  }
  cadj_start.assign(ne + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    ++cadj_start[pa[k] + 1];
    ++cadj_start[pb[k] + 1];
  }
  for (std::size_t e = 0; e < ne; ++e)
    cadj_start[e + 1] += cadj_start[e];
  cadj.resize(2 * n);
  std::vector<int32_t> fill(cadj_start.begin(), cadj_start.end() - 1);
  for (std::size_t k = 0; k < n; ++k) {
    cadj[fill[pa[k]]++] = int32_t(2 * k);
    cadj[fill[pb[k]]++] = int32_t(2 * k + 1);
  }
  assert(cadj_start[ne] == int32_t(2 * n)); // each pair gathered once per side
  disp_acc = 0;
  ++rebuilds;
}

void Solver::apply_loads() {
  if (gouge_kind) {
    if (stage == 1 && scene.drive.ramp_time > 0) {
      // Smooth start, evaluated at the half step the new velocities belong to.
      const double s = (t + 0.5 * dt - shear_t0) / scene.drive.ramp_time;
      drive_v = s >= 1 ? scene.drive.velocity
                       : scene.drive.velocity * 0.5 * (1 - std::cos(M_PI * std::max(0.0, s)));
    }
    for (int32_t i : drive_nodes) {
      pvx[i] = drive_v;
      pvy[i] = 0;
    }
    for (int32_t i : load_nodes)
      pvx[i] = 0;
    return;
  }
  const bool any_force = std::any_of(scene.loads.begin(), scene.loads.end(),
                                     [](const scene::Load& l) { return l.type == "force"; });
  if (any_force) {
    std::fill(fext_x.begin(), fext_x.end(), 0);
    std::fill(fext_y.begin(), fext_y.end(), 0);
  }
  for (const auto& l : scene.loads) {
    const auto it = mesh.node_sets.find(l.nodes);
    const double g = time_function(l, t);
    if (l.type == "velocity") {
      for (int32_t i : it->second) {
        const int32_t m = slave_of[i] >= 0 ? slave_of[i] : i;
        if (l.components[0]) pvx[m] = g * l.value[0];
        if (l.components[1]) pvy[m] = g * l.value[1];
      }
    } else {
      std::size_t cnt = 0;
      for (int32_t i : it->second)
        cnt += slave_of[i] < 0;
      for (int32_t i : it->second)
        if (slave_of[i] < 0) {
          if (l.components[0]) fext_x[i] += g * l.value[0] / double(cnt);
          if (l.components[1]) fext_y[i] += g * l.value[1] / double(cnt);
        }
    }
  }
}

std::string Solver::cause() const {
  return "likely cause: the time step (dt = " + fmt("%.3g", dt) + " s, stable estimate " +
         fmt("%.3g", dt_stable) + " s) is too large, or the contact penalty (alpha = " +
         fmt("%.3g", scene.contact.penalty_factor) +
         ") is too low so that grains pass through each other; lower run.dt_safety or raise "
         "contact.penalty_factor";
}

void Solver::fail_element(int32_t e, const std::string& what) const {
  const auto& b = mesh.bodies[mesh.body[e]];
  throw SolverError("element " + std::to_string(e) + " (body " + b.name + ", particle " +
                    std::to_string(mesh.particle[e]) + ") " + what + " at t = " + fmt("%.6g", t) +
                    " s (step " + std::to_string(nstep) + "); " + cause());
}

void Solver::fail_node(int32_t n, const std::string& what) const {
  int32_t e = nadj_start[n] < nadj_start[n + 1] ? nadj[nadj_start[n]] / 3 : -1;
  std::string where = "node " + std::to_string(n);
  if (e >= 0)
    where += " (element " + std::to_string(e) + ", body " + mesh.bodies[mesh.body[e]].name + ")";
  throw SolverError(where + " " + what + " at t = " + fmt("%.6g", t) + " s (step " +
                    std::to_string(nstep) + "); " + cause());
}

void Solver::step() {
  forces();
  advance();
}

void Solver::forces() {
  double t0 = now();
  if (disp_acc > skin) rebuild_contacts();
  double t1 = now();
  timing.detection += t1 - t0;
  // ---- contact forces: one pair at a time, fixed blocks ---------------------
  apply_loads();
  const std::size_t np = pa.size();
  const std::size_t nbp = nblocks(np);
  const std::size_t nbe = nblocks(ne);
  std::vector<double>& part_dd = scratch[0];
  std::vector<double>& part_df = scratch[1];
  std::vector<double>& part_v = scratch[2];
  part_dd.assign(nbp, 0);
  part_df.assign(nbp, 0);
  part_v.assign(nbe, 0);
  part_bad.assign(nbe, -1);
  const bool have_c = !cadj_start.empty();
  double t2 = 0, t3 = 0;
#pragma omp parallel if (ne > std::size_t(prm.parallel_min))
  {
#pragma omp for schedule(static)
    for (std::size_t blk = 0; blk < nbp; ++blk) {
      double sdd = 0, sdf = 0;
      const std::size_t k1 = std::min(np, (blk + 1) * kBlock);
      for (std::size_t k = blk * kBlock; k < k1; ++k) {
        const int32_t* ta = &tri[3 * pa[k]];
        const int32_t* tb = &tri[3 * pb[k]];
        const double s = pshift[k];
        double cx[3], cy[3], cvx[3], cvy[3], tx[3], ty[3], tvx[3], tvy[3];
        for (int q = 0; q < 3; ++q) {
          cx[q] = x[ta[q]];
          cy[q] = y[ta[q]];
          cvx[q] = vx[ta[q]];
          cvy[q] = vy[ta[q]];
          tx[q] = x[tb[q]] + s;
          ty[q] = y[tb[q]];
          tvx[q] = vx[tb[q]];
          tvy[q] = vy[tb[q]];
        }
        // quick reject on boxes before the exact test
        const double ax0 = std::min(cx[0], std::min(cx[1], cx[2])),
                     ax1 = std::max(cx[0], std::max(cx[1], cx[2]));
        const double bx0 = std::min(tx[0], std::min(tx[1], tx[2])),
                     bx1 = std::max(tx[0], std::max(tx[1], tx[2]));
        const double ay0 = std::min(cy[0], std::min(cy[1], cy[2])),
                     ay1 = std::max(cy[0], std::max(cy[1], cy[2]));
        const double by0 = std::min(ty[0], std::min(ty[1], ty[2])),
                     by1 = std::max(ty[0], std::max(ty[1], ty[2]));
        double* f = &pforce[12 * k];
        const double ft_prev = pft[k];
        if (ax0 > bx1 || bx0 > ax1 || ay0 > by1 || by0 > ay1) {
          if (ptouch[k] || ft_prev != 0) {
            for (int q = 0; q < 12; ++q)
              f[q] = 0;
            if (plaw[k].kt > 0) sdf += 0.5 * ft_prev * ft_prev / plaw[k].kt; // spring released
            pft[k] = 0;
            pfn[k] = 0;
            ptouch[k] = 0;
            pslide[k] = 0;
            pfd[k] = 0;
          }
          continue;
        }
        PairOut o;
        pair_eval(cx, cy, cvx, cvy, tx, ty, tvx, tvy, plaw[k], ft_prev, dt, o);
        for (int q = 0; q < 12; ++q)
          f[q] = o.f[q];
        pft[k] = o.ft;
        pfn[k] = o.fn;
        pnx[k] = o.nx;
        pny[k] = o.ny;
        ptouch[k] = o.touching;
        pslide[k] = o.sliding;
        pfd[k] = o.fd;
        pvn[k] = o.vn;
        pvt[k] = o.vt;
        for (int q = 0; q < 3; ++q) {
          pw[6 * k + q] = o.lc[q];
          pw[6 * k + 3 + q] = o.lt[q];
        }
        if (!o.touching) {
          if (plaw[k].kt > 0) sdf += 0.5 * ft_prev * ft_prev / plaw[k].kt;
          pds[k] = 0;
        } else {
          pds[k] = plaw[k].kt > 0 ? 0.5 * (o.ft * o.ft - ft_prev * ft_prev) / plaw[k].kt : 0;
        }
      }
      part_dd[blk] = sdd;
      part_df[blk] = sdf;
    }
#pragma omp master
    t2 = now();
    // ---- element forces + contact gather --------------------------------------
#pragma omp for schedule(static)
    for (std::size_t blk = 0; blk < nbe; ++blk) {
      double sv = 0;
      int32_t bad = -1;
      const std::size_t e1 = std::min(ne, (blk + 1) * kBlock);
      for (std::size_t e = blk * kBlock; e < e1; ++e) {
        const int32_t* tn = &tri[3 * e];
        const double X[3] = {x[tn[0]], x[tn[1]], x[tn[2]]}, Y[3] = {y[tn[0]], y[tn[1]], y[tn[2]]};
        const double VX[3] = {vx[tn[0]], vx[tn[1]], vx[tn[2]]},
                     VY[3] = {vy[tn[0]], vy[tn[1]], vy[tn[2]]};
        CstOut o;
        cst_eval(X, Y, VX, VY, ref[e], emu[e], elam[e], eks[e], o);
        if (!(o.J > 0) && bad < 0) bad = int32_t(e);
        double* g = &ef[6 * e];
        for (int q = 0; q < 6; ++q)
          g[q] = o.f[q];
        sv += o.visc_power;
        if (eks[e] != 0) {
          const double a = X[1] - X[0], b = X[2] - X[0], c = Y[1] - Y[0], d = Y[2] - Y[0];
          const double J = (a * d - b * c) / (2 * ref[e].area);
          // viscous part of the stress, kept for the work over the step
          double sxx = 0, syy = 0, sxy = 0;
          if (J > 0) {
            const double F00 = a * ref[e].dinv[0] + b * ref[e].dinv[2],
                         F01 = a * ref[e].dinv[1] + b * ref[e].dinv[3];
            const double F10 = c * ref[e].dinv[0] + d * ref[e].dinv[2],
                         F11 = c * ref[e].dinv[1] + d * ref[e].dinv[3];
            const double iJ = 1.0 / J, lnJ = std::log(J), mJ = emu[e] * iJ,
                         vol = elam[e] * lnJ * iJ;
            sxx = o.s[0] - (mJ * (F00 * F00 + F01 * F01 - 1.0) + vol);
            syy = o.s[1] - (mJ * (F10 * F10 + F11 * F11 - 1.0) + vol);
            sxy = o.s[2] - mJ * (F00 * F10 + F01 * F11);
          }
          esv[3 * e] = sxx;
          esv[3 * e + 1] = syy;
          esv[3 * e + 2] = sxy;
        }
        if (have_c)
          for (int32_t q = cadj_start[e]; q < cadj_start[e + 1]; ++q) {
            const double* cf = &pforce[12 * (cadj[q] >> 1) + 6 * (cadj[q] & 1)];
            for (int r = 0; r < 6; ++r)
              g[r] += cf[r];
          }
      }
      part_v[blk] = 0.5 * sv * dt; // first half of the trapezoid in v
      part_bad[blk] = bad;
    }
#pragma omp master
    t3 = now();
    // ---- nodal forces ------------------------------------------------------------
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < nn; ++i) {
      double sx = fext_x[i], sy = fext_y[i];
      for (int32_t q = nadj_start[i]; q < nadj_start[i + 1]; ++q) {
        sx += ef[2 * nadj[q]];
        sy += ef[2 * nadj[q] + 1];
      }
      fx[i] = sx;
      fy[i] = sy;
    }
  } // omp parallel
  timing.contact += t2 - t1;
  timing.elements += t3 - t2;
  for (std::size_t b = 0; b < nbp; ++b) {
    acc_damp += part_dd[b];
    acc_fric += part_df[b];
  }
  for (std::size_t b = 0; b < nbe; ++b) {
    acc_damp += part_v[b];
    if (part_bad[b] >= 0) {
      const int32_t e = part_bad[b];
      const int32_t* tn = &tri[3 * e];
      const double X[3] = {x[tn[0]], x[tn[1]], x[tn[2]]}, Y[3] = {y[tn[0]], y[tn[1]], y[tn[2]]};
      const double a = X[1] - X[0], bb = X[2] - X[0], c = Y[1] - Y[0], d = Y[2] - Y[0];
      const double J = (a * d - bb * c) / (2 * ref[e].area);
      fail_element(e, std::isfinite(J) ? "inverted (J = " + fmt("%.3g", J) + ")"
                                       : "has a non-finite position");
    }
  }
  if (period > 0)
    for (std::size_t i = 0; i < nn; ++i)
      if (slave_of[i] >= 0) {
        fx[slave_of[i]] += fx[i];
        fy[slave_of[i]] += fy[i];
        fx[i] = 0;
        fy[i] = 0;
      }
  timing.update += now() - t3;
}

void Solver::advance() {
  const double t3 = now();
  const double gx = scene.gravity[0], gy = scene.gravity[1];
  // load edge: one rigid body in y (Newton with N L and the block reaction)
  if (gouge_kind) {
    double F = load_force, M = load_mass_extra;
    for (int32_t i : load_nodes) {
      F += fy[i] + mass[i] * gy;
      M += mass[i];
    }
    const double vold = load_v;
    F -= mass_damping * M * vold;
    const double Fl = -local_damping * std::fabs(F) * (vold > 0 ? 1.0 : vold < 0 ? -1.0 : 0.0);
    F += Fl;
    load_v = vold + dt * F / M;
    for (int32_t i : load_nodes)
      pvy[i] = load_v;
    acc_boundary += load_force * 0.5 * (vold + load_v) * dt;
    acc_boundary_abs += std::fabs(load_force * 0.5 * (vold + load_v) * dt);
    acc_damp += (mass_damping * M * vold - Fl) * 0.5 * (vold + load_v) * dt;
    if (gy != 0) acc_boundary += load_mass_extra * gy * 0.5 * (vold + load_v) * dt;
  }
  // ---- update ------------------------------------------------------------------
  const std::size_t nbn = nblocks(nn);
  std::vector<double>& part_w = scratch[3];
  std::vector<double>& part_wa = scratch[4];
  std::vector<double>& part_vm = scratch[5];
  std::vector<double>& part_md = scratch[6];
  part_w.assign(nbn, 0);
  part_wa.assign(nbn, 0);
  part_vm.assign(nbn, 0);
  part_md.assign(nbn, 0);
  const std::size_t nbp = nblocks(pa.size()), nbe = nblocks(ne);
  scratch[7].assign(nbp, 0);
  scratch[8].assign(nbp, 0);
  scratch[9].assign(nbe, 0);
  const double h = dt, cm = mass_damping, al = local_damping;
#pragma omp parallel if (ne > std::size_t(prm.parallel_min))
  {
#pragma omp for schedule(static)
    for (std::size_t blk = 0; blk < nbn; ++blk) {
      double sw = 0, swa = 0, vm = 0, smd = 0;
      const std::size_t i1 = std::min(nn, (blk + 1) * kBlock);
      for (std::size_t i = blk * kBlock; i < i1; ++i) {
        if (slave_of[i] >= 0) continue;
        const double m = mass[i];
        const double ox = vx[i], oy = vy[i];
        double ftx = fx[i] + m * gx - cm * m * ox, fty = fy[i] + m * gy - cm * m * oy;
        double lx = 0, ly = 0; // local damping forces
        if (al != 0) {
          lx = -al * std::fabs(ftx) * (ox > 0 ? 1.0 : ox < 0 ? -1.0 : 0.0);
          ly = -al * std::fabs(fty) * (oy > 0 ? 1.0 : oy < 0 ? -1.0 : 0.0);
          ftx += lx;
          fty += ly;
        }
        double nxv = ox + h * ftx / m, nyv = oy + h * fty / m;
        double w = 0;
        const uint8_t fb = fix[i];
        if (fb & 1) {
          nxv = pvx[i];
          w += (m * (nxv - ox) - h * (fx[i] - fext_x[i])) * 0.5 * (ox + nxv);
        } else {
          w += h * (fext_x[i] + m * gx) * 0.5 * (ox + nxv);
        }
        if (fb & 2) {
          nyv = pvy[i];
          if (!(fb & 4)) w += (m * (nyv - oy) - h * (fy[i] - fext_y[i])) * 0.5 * (oy + nyv);
        } else {
          w += h * (fext_y[i] + m * gy) * 0.5 * (oy + nyv);
        }
        vx[i] = nxv;
        vy[i] = nyv;
        if (cm != 0 || al != 0) {
          if (!(fb & 1)) smd += (cm * m * ox - lx) * 0.5 * (ox + nxv) * h;
          if (!(fb & 2)) smd += (cm * m * oy - ly) * 0.5 * (oy + nyv) * h;
        }
        sw += w;
        swa += std::fabs(w);
        // std::max drops a NaN (it compares false), so a non-finite velocity
        // is flagged on its own; the scan after the step then names the node.
        vm = std::isfinite(nxv) && std::isfinite(nyv)
                 ? std::max(vm, std::max(std::fabs(nxv), std::fabs(nyv)))
                 : HUGE_VAL;
      }
      part_w[blk] = sw;
      part_wa[blk] = swa;
      part_vm[blk] = vm;
      part_md[blk] = smd;
    }
    if (period > 0) {
#pragma omp for schedule(static)
      for (std::size_t i = 0; i < nn; ++i)
        if (slave_of[i] >= 0) {
          vx[i] = vx[slave_of[i]];
          vy[i] = vy[slave_of[i]];
        }
    }
    dissipation_work(); // orphaned worksharing: runs inside this region
#pragma omp for schedule(static)
    for (std::size_t i = 0; i < nn; ++i) {
      x[i] += h * vx[i];
      y[i] += h * vy[i];
    }
  } // omp parallel
  double vmax = 0;
  for (std::size_t b = 0; b < nbn; ++b) {
    acc_boundary += part_w[b];
    acc_boundary_abs += part_wa[b];
    acc_damp += part_md[b];
    vmax = std::max(vmax, part_vm[b]);
  }
  for (std::size_t b = 0; b < nbp; ++b) {
    acc_damp += scratch[7][b];
    acc_fric += scratch[8][b];
  }
  for (std::size_t b = 0; b < scratch[9].size(); ++b)
    acc_damp += scratch[9][b];
  if (period > 0)
    for (std::size_t i = 0; i < nn; ++i)
      if (slave_of[i] >= 0) {
        const int32_t m = slave_of[i];
        x[i] = x[m] + (mesh.x[i] - mesh.x[m]);
        y[i] = y[m] + (mesh.y[i] - mesh.y[m]);
      }
  t += dt;
  ++nstep;
  disp_acc += 2 * std::sqrt(2.0) * vmax * dt;
  if (!(vmax < 1e300)) {
    for (std::size_t i = 0; i < nn; ++i)
      if (!std::isfinite(vx[i]) || !std::isfinite(vy[i]))
        fail_node(int32_t(i), "has a non-finite velocity");
  }
#ifndef NDEBUG
  // A step that returns leaves finite velocities: the scan above caught any other.
  for (std::size_t i = 0; i < nn; ++i)
    assert(std::isfinite(vx[i]) && std::isfinite(vy[i]));
#endif
  if (prm.check_interval > 0 && nstep % prm.check_interval == 0) {
    for (std::size_t i = 0; i < nn; ++i)
      if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
        fail_node(int32_t(i), "has a non-finite position");
  }
  timing.update += now() - t3;
}

// Work of the damping and friction forces over the step, with the trapezoid
// (v(t - dt/2) + v(t + dt/2)) / 2 of the leapfrog energy identity, on the
// geometry at t. Contact damping and the viscous stress go to scratch[7] and
// scratch[9] (block sums), the friction force's work less the change of its
// spring energy to scratch[8]. Called inside advance()'s parallel region.
void Solver::dissipation_work() {
  const std::size_t np = pa.size(), nbp = nblocks(np);
  std::vector<double>& pd = scratch[7];
  std::vector<double>& pf = scratch[8];
#pragma omp for schedule(static) nowait
  for (std::size_t blk = 0; blk < nbp; ++blk) {
    double sd = 0, sf = 0;
    const std::size_t k1 = std::min(np, (blk + 1) * kBlock);
    for (std::size_t k = blk * kBlock; k < k1; ++k) {
      if (!ptouch[k]) continue;
      const int32_t* ta = &tri[3 * pa[k]];
      const int32_t* tb = &tri[3 * pb[k]];
      const double* w = &pw[6 * k];
      double rx = 0, ry = 0;
      for (int q = 0; q < 3; ++q) {
        rx += w[q] * vx[ta[q]] - w[3 + q] * vx[tb[q]];
        ry += w[q] * vy[ta[q]] - w[3 + q] * vy[tb[q]];
      }
      const double vn = rx * pnx[k] + ry * pny[k], vt = -rx * pny[k] + ry * pnx[k];
      sd -= pfd[k] * 0.5 * (pvn[k] + vn) * dt;
      sf -= pft[k] * 0.5 * (pvt[k] + vt) * dt + pds[k];
    }
    pd[blk] = sd;
    pf[blk] = sf;
  }
  const std::size_t nbe = any_viscous ? nblocks(ne) : 0;
  std::vector<double>& pe = scratch[9];
#pragma omp for schedule(static)
  for (std::size_t blk = 0; blk < nbe; ++blk) {
    double s = 0;
    const std::size_t e1 = std::min(ne, (blk + 1) * kBlock);
    for (std::size_t e = blk * kBlock; e < e1; ++e) {
      if (eks[e] == 0) continue;
      const int32_t* tn = &tri[3 * e];
      const double a = x[tn[1]] - x[tn[0]], b = x[tn[2]] - x[tn[0]], c = y[tn[1]] - y[tn[0]],
                   d = y[tn[2]] - y[tn[0]];
      const double det = a * d - b * c;
      if (!(det > 0)) continue;
      const double id = 1.0 / det;
      const double ua = vx[tn[1]] - vx[tn[0]], ub = vx[tn[2]] - vx[tn[0]],
                   va = vy[tn[1]] - vy[tn[0]], vb = vy[tn[2]] - vy[tn[0]];
      const double L00 = (ua * d - ub * c) * id, L01 = (-ua * b + ub * a) * id;
      const double L10 = (va * d - vb * c) * id, L11 = (-va * b + vb * a) * id;
      const double* sv = &esv[3 * e];
      s += 0.5 * det * (sv[0] * L00 + sv[1] * L11 + sv[2] * (L01 + L10));
    }
    pe[blk] = 0.5 * s * dt;
  }
}

std::size_t Solver::private_bytes() const {
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  return b(nadj_start) + b(nadj) + b(cadj_start) + b(cadj) + b(ef) + b(pfd) + b(pvn) + b(pvt) +
         b(pds) + b(pw) + b(esv) + b(bp.cell_start) + b(bp.cell_items) + b(bp.bx0) + b(bp.by0) +
         b(bp.bx1) + b(bp.by1);
}

Energies Solver::energies() const {
  Energies E;
  for (std::size_t i = 0; i < nn; ++i)
    E.kinetic += 0.5 * mass[i] * (vx[i] * vx[i] + vy[i] * vy[i]);
  if (gouge_kind) E.kinetic += 0.5 * load_mass_extra * load_v * load_v;
  for (std::size_t e = 0; e < ne; ++e) {
    const int32_t* tn = &tri[3 * e];
    const double X[3] = {x[tn[0]], x[tn[1]], x[tn[2]]}, Y[3] = {y[tn[0]], y[tn[1]], y[tn[2]]};
    E.elastic += cst_energy(X, Y, ref[e], emu[e], elam[e]);
  }
  for (std::size_t k = 0; k < pa.size(); ++k) {
    if (!ptouch[k]) continue;
    const int32_t* ta = &tri[3 * pa[k]];
    const int32_t* tb = &tri[3 * pb[k]];
    double cx[3], cy[3], tx[3], ty[3];
    for (int q = 0; q < 3; ++q) {
      cx[q] = x[ta[q]];
      cy[q] = y[ta[q]];
      tx[q] = x[tb[q]] + pshift[k];
      ty[q] = y[tb[q]];
    }
    E.contact += potential_energy(cx, cy, tx, ty, plaw[k].p);
    if (plaw[k].kt > 0) E.contact += 0.5 * pft[k] * pft[k] / plaw[k].kt;
  }
  E.boundary_work = acc_boundary;
  E.initial = e0;
  E.damping = acc_damp;
  E.friction = acc_fric;
  return E;
}

} // namespace gouge::solver
