// The Model: the scene and mesh resolved once (model.hpp). Everything here
// runs before the first step; the step reads only what this leaves behind.
#include "gouge/solver/model.hpp"
#include "gouge/solver/timestep.hpp"

#include "gouge/mesh/check.hpp"
#include "gouge/solver/cst.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <map>
#include <stdexcept>

namespace gouge::solver {
namespace {
std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
TimeFn parse_time_fn(const std::string& s) {
  if (s == "constant") return TimeFn::constant;
  if (s == "ramp") return TimeFn::ramp;
  if (s == "halfsine") return TimeFn::halfsine;
  if (s == "ricker") return TimeFn::ricker;
  throw std::runtime_error("unknown time_function '" + s +
                           "' (constant, ramp, ricker or halfsine)");
}

// Inertia-preserving lumping of body b (Model::mass holds the standard rho A / 3
// per element vertex). The standard lumping keeps the mass and the centroid
// but not the polar moment: a 24-triangle fan puts m/3 on its centre and 2m/3
// on the rim, I = (2/3) m r^2 against (1/6)(2 + cos(2 pi / n)) m r^2 = 0.494 m r^2
// for the meshed polygon. Here the body's masses are rescaled,
// m_i = m_i^std (a + b r_i^2), r_i the distance to the standard centroid, with
// a and b chosen so that the body's mass and its polar moment about that
// centroid equal those of the meshed polygon (exact per triangle:
// Int_T |x - c|^2 dA = A (|g - c|^2 + Sum_k |v_k - g|^2 / 12), g the triangle's
// centroid). For a fan this is m_rim = I / (n r^2) per rim node and the rest on
// the centre. The centroid is kept exactly when the mesh is symmetric about it
// (fans, rings); the scales must stay positive, else the body is refused.
// `elems`: the elements of one disk (a particle, or a body not split into
// particles); `name` says which in messages.
void inertia_lumping(Model& M, const std::vector<int32_t>& elems, const std::string& name) {
  std::vector<int32_t> nodes;
  double I = 0;
  for (int32_t e : elems)
    for (int k = 0; k < 3; ++k)
      nodes.push_back(M.tri[3 * e + k]);
  std::sort(nodes.begin(), nodes.end());
  nodes.erase(std::unique(nodes.begin(), nodes.end()), nodes.end());
  double m = 0, cx = 0, cy = 0;
  for (int32_t i : nodes) {
    m += M.mass[i];
    cx += M.mass[i] * M.x0[i];
    cy += M.mass[i] * M.y0[i];
  }
  if (!(m > 0)) throw std::invalid_argument(name + " has no mass to lump");
  cx /= m;
  cy /= m;
  for (int32_t e : elems) {
    const int32_t* t = &M.tri[3 * e];
    const double gx = (M.x0[t[0]] + M.x0[t[1]] + M.x0[t[2]]) / 3,
                 gy = (M.y0[t[0]] + M.y0[t[1]] + M.y0[t[2]]) / 3;
    double s = 0;
    for (int k = 0; k < 3; ++k)
      s += (M.x0[t[k]] - gx) * (M.x0[t[k]] - gx) + (M.y0[t[k]] - gy) * (M.y0[t[k]] - gy);
    I += M.erho[e] * M.ref[e].area * ((gx - cx) * (gx - cx) + (gy - cy) * (gy - cy) + s / 12);
  }
  double S1 = 0, S2 = 0;
  for (int32_t i : nodes) {
    const double r2 = (M.x0[i] - cx) * (M.x0[i] - cx) + (M.y0[i] - cy) * (M.y0[i] - cy);
    S1 += M.mass[i] * r2;
    S2 += M.mass[i] * r2 * r2;
  }
  // a m + b S1 = m, a S1 + b S2 = I
  const double det = m * S2 - S1 * S1;
  double a = 1, bb = 0;
  if (std::fabs(det) > 1e-12 * m * S2) {
    a = (m * S2 - S1 * I) / det;
    bb = (m * I - S1 * m) / det;
  } else if (std::fabs(S1 - I) > 1e-9 * I) {
    throw std::invalid_argument(name + ": mass_lumping = \"inertia\" needs nodes at two distances "
                                       "from the centroid at least; use \"standard\"");
  }
  for (int32_t i : nodes) {
    const double r2 = (M.x0[i] - cx) * (M.x0[i] - cx) + (M.y0[i] - cy) * (M.y0[i] - cy);
    const double sc = a + bb * r2;
    if (!(sc > 0.05))
      throw std::invalid_argument(
          name + ": mass_lumping = \"inertia\" would give node " + std::to_string(i) + " " +
          fmt("%.3g", sc) +
          " times its standard mass (allowed: > 0.05); this mesh cannot keep its polar moment "
          "with positive nodal masses, use \"standard\"");
    M.mass[i] *= sc;
    M.lump_scale[i] = sc;
  }
}
} // namespace

Role body_role(const mesh::Body& b, bool gouge_kind) {
  if (b.kind == mesh::BodyKind::gouge) return Role::grain;
  if (gouge_kind && b.name == "formation_upper") return Role::upper_block;
  if (gouge_kind && b.name == "formation_lower") return Role::lower_block;
  return Role::other;
}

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

double time_value(TimeFn fn, double t0, double duration, double t) {
  const double tau = t - t0;
  switch (fn) {
  case TimeFn::constant:
    return tau >= 0 ? 1.0 : 0.0;
  case TimeFn::ramp:
    if (tau <= 0) return 0;
    return duration > 0 ? std::min(1.0, tau / duration) : 1.0;
  case TimeFn::halfsine:
    if (tau < 0 || tau > duration || duration <= 0) return 0;
    return std::sin(M_PI * tau / duration);
  case TimeFn::ricker: {
    if (duration <= 0) return 0;
    const double a = M_PI * tau / duration; // peak frequency 1/duration
    return (1 - 2 * a * a) * std::exp(-a * a);
  }
  }
  return 0;
}

SolverParams::SolverParams() : SolverParams(scene::defaults()) {}

SolverParams::SolverParams(const scene::Scene& s)
    : consolidation_min_fraction(s.solver.consolidation_min_fraction),
      energy_growth_factor(s.solver.energy_growth_factor), check_interval(s.solver.check_interval),
      consolidation_damping(s.solver.consolidation_damping),
      consolidation_local_damping(s.solver.consolidation_local_damping),
      shear_damping(s.solver.shear_damping), parallel_min(long(s.solver.parallel_min)),
      contact_dt_min_altitude(s.solver.contact_dt_min_altitude),
      flush_samples(long(s.solver.flush_samples)), guards(s) {}

Model::Model(const mesh::Mesh& mesh, const scene::Scene& scene, const SolverParams& p) : prm(p) {
  nn = mesh.num_nodes();
  ne = mesh.num_triangles();
  if (ne == 0) throw std::runtime_error("the mesh has no triangles");
  // Every loop below and in the step indexes by tri, body and the node sets unchecked.
  assert(mesh::indices_valid(mesh));
  gouge_kind = scene.kind == "gouge";
  scene_toml = scene.resolved_toml;
  contact.law = scene.contact.law;
  contact.penalty_factor = scene.contact.penalty_factor;
  contact.tangential_ratio = scene.contact.tangential_ratio;
  contact.normal_damping = scene.contact.normal_damping;
  contact.friction_grain = scene.contact.friction_grain;
  contact.friction_block = scene.contact.friction_block;
  x0 = mesh.x;
  y0 = mesh.y;
  tri = mesh.tri;
  body = mesh.body;
  particle = mesh.particle;
  for (const auto& b : mesh.bodies) {
    body_names.push_back(b.name);
    body_roles.push_back(body_role(b, gouge_kind));
  }
  mass.assign(nn, 0);
  fix.assign(nn, 0);
  ref.resize(ne);
  emu.resize(ne);
  elam.resize(ne);
  eks.resize(ne);
  erho.resize(ne);
  eE.resize(ne);
  exi.resize(ne);
  eh.resize(ne);
  group.resize(ne);
  role.resize(ne);
  const double ms = scene.run.mass_scaling > 0 ? scene.run.mass_scaling : 1.0;
  std::vector<const scene::Material*> bmat;
  for (const auto& b : mesh.bodies)
    bmat.push_back(&body_material(scene, b));
  double lower_mass = 0;
  e_scale = 0;
  for (std::size_t e = 0; e < ne; ++e) {
    const int32_t* t = &tri[3 * e];
    const double X[3] = {x0[t[0]], x0[t[1]], x0[t[2]]}, Y[3] = {y0[t[0]], y0[t[1]], y0[t[2]]};
    if (!cst_reference(X, Y, ref[e]))
      throw std::runtime_error("element " + std::to_string(e) +
                               " is degenerate or clockwise in the mesh");
    const int32_t b = mesh.body[e];
    const scene::Material& mt = *bmat[b];
    const double E = mt.youngs_modulus, rho = mt.density * ms;
    erho[e] = rho;
    eE[e] = E;
    exi[e] = mt.damping;
    eh[e] = tri_min_altitude(X, Y);
    // The element law declares its constants; the step reads them as flat arrays.
    const ElementLaw::Params ep = ElementLaw::params(mt, eh[e], rho);
    emu[e] = ep.mu;
    elam[e] = ep.lam;
    eks[e] = ep.ks;
    any_viscous |= eks[e] != 0;
    const double me = rho * ref[e].area / 3;
    for (int k = 0; k < 3; ++k)
      mass[t[k]] += me;
    e_scale += E * ref[e].area;
    group[e] = mesh.particle[e] >= 0 ? mesh.particle[e] : (1 << 28) + b;
    role[e] = body_roles[b];
    if (role[e] == Role::lower_block) lower_mass += rho * ref[e].area;
  }
  lump_scale.assign(nn, 1.0);
  body_inertia_lumped.assign(mesh.bodies.size(), 0);
  for (std::size_t b = 0; b < mesh.bodies.size(); ++b) {
    const mesh::Body& mb = mesh.bodies[b];
    std::string lumping = "standard";
    if (gouge_kind) {
      if (mb.kind == mesh::BodyKind::gouge) lumping = scene.grains.mass_lumping;
    } else {
      for (const auto& bs : scene.bodies)
        if (bs.name == mb.name) lumping = bs.mass_lumping;
    }
    if (lumping == "inertia") {
      // each particle of the body (each grain of the gouge) keeps its own
      // polar moment; a body not split into particles keeps the body's
      std::map<int32_t, std::vector<int32_t>> sets;
      for (std::size_t e = 0; e < ne; ++e)
        if (mesh.body[e] == int32_t(b)) sets[mesh.particle[e]].push_back(int32_t(e));
      for (const auto& [pid, elems] : sets)
        inertia_lumping(*this, elems,
                        pid >= 0 ? "body '" + mb.name + "', particle " + std::to_string(pid)
                                 : "body '" + mb.name + "'");
      body_inertia_lumped[b] = 1;
    } else if (!lumping.empty() && lumping != "standard") {
      throw std::invalid_argument("body '" + mb.name + "': mass_lumping = '" + lumping +
                                  "' is not standard or inertia");
    }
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
          hb = std::min(hb, 2 * ref[e].area / std::hypot(x0[b] - x0[a], y0[b] - y0[a]));
        }
      }
      if (bnd) {
        celems.push_back(int32_t(e));
        hbnd[e] = hb;
      }
    }
    bnode.assign(nn, 0);
    for (const auto& [edge, c] : cnt)
      if (c == 1) bnode[edge.first] = bnode[edge.second] = 1;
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
      if (bnode[i]) bnode[slave_of[i]] = 1;
    }
  // contact parts and their masses (a fixed body, held by kinematic
  // constraints, acts as an infinite mass in a contact's reduced mass)
  {
    part.assign(ne, -1);
    std::map<int32_t, int32_t> of_group;
    for (std::size_t e = 0; e < ne; ++e) {
      const auto it = of_group.find(group[e]);
      if (it != of_group.end()) {
        part[e] = it->second;
        continue;
      }
      const int32_t p = int32_t(part_body.size());
      of_group[group[e]] = p;
      part[e] = p;
      part_body.push_back(body[e]);
      part_particle.push_back(particle[e]);
    }
    part_mass.assign(part_body.size(), 0);
    std::vector<int32_t> npart(nn, -1);
    for (std::size_t e = 0; e < ne; ++e)
      for (int k = 0; k < 3; ++k)
        npart[tri[3 * e + k]] = part[e];
    for (std::size_t i = 0; i < nn; ++i)
      if (npart[i] >= 0) part_mass[npart[i]] += mass[i];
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
  gx = scene.gravity[0];
  gy = scene.gravity[1];
  const bool has_gravity = gx != 0 || gy != 0;
  duration = scene.run.duration;
  sensor_interval = scene.output.sensor_interval;
  frame_interval = scene.output.frame_interval;
  face_record = scene.output.face_record;
  flush_interval = scene.output.flush_interval;
  drive_velocity = scene.drive.velocity;
  ramp_time = scene.drive.ramp_time;
  consolidation_time = scene.drive.consolidation_time;
  consolidation_ke = scene.drive.consolidation_ke;
  normal_stress = scene.drive.normal_stress;
  layer_length = scene.geometry.layer_length;
  layer_thickness = scene.geometry.layer_thickness;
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
      if (b.fixed) {
        for (int32_t i : nodes)
          fix[i] |= 3;
        for (std::size_t q = 0; q < part_body.size(); ++q)
          if (mesh.bodies[part_body[q]].name == b.name) part_mass[q] = HUGE_VAL;
      }
      if (b.shape == "disk") rmin = rmin > 0 ? std::min(rmin, b.radius) : b.radius;
    }
    for (const auto& l : scene.loads) {
      const auto it = mesh.node_sets.find(l.nodes);
      if (it == mesh.node_sets.end() || masters(it->second).empty())
        throw std::runtime_error("load names node set '" + l.nodes + "', which the mesh lacks");
      LoadSpec ls;
      if (l.type == "velocity")
        ls.velocity = true;
      else if (l.type == "force")
        ls.velocity = false;
      else
        throw std::runtime_error("load type '" + l.type + "' is not velocity or force");
      ls.fn = parse_time_fn(l.time_function);
      ls.t0 = l.t0;
      ls.duration = l.duration;
      ls.value = l.value;
      ls.components = l.components;
      // Velocity loads set each set node's master (in set order, as listed);
      // force loads share the value among the set's non-slave nodes.
      for (int32_t i : it->second)
        if (ls.velocity)
          ls.nodes.push_back(slave_of[i] >= 0 ? slave_of[i] : i);
        else if (slave_of[i] < 0)
          ls.nodes.push_back(i);
      if (ls.velocity)
        for (int32_t i : ls.nodes) {
          if (l.components[0]) fix[i] |= 1;
          if (l.components[1]) fix[i] |= 2;
        }
      any_force_load |= !ls.velocity;
      loads.push_back(std::move(ls));
    }
    if (rmin <= 0) {
      double hmin = 1e300;
      for (int32_t e : celems)
        hmin = std::min(hmin, eh[e]);
      rmin = 4 * hmin;
    }
  }
  build_absorbing(mesh, scene, *this); // truncated-block edges (boundary.hpp)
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
  // ---- time step: the static bound (timestep.hpp) -------------------------
  {
    bool any_inertia = false;
    for (uint8_t q : body_inertia_lumped)
      any_inertia |= q != 0;
    dt_bound = time_step_bound(*this);
    dt_stable = dt_bound.dt_stable;
    dt_element = dt_bound.dt_element;
    dt_stable_standard = any_inertia ? time_step_bound(*this, true).dt_stable : dt_stable;
  }
  if (!(p.dt_override > 0) && !(scene.run.dt_safety > 0 && scene.run.dt_safety <= 1))
    throw std::runtime_error("run.dt_safety must lie in (0, 1], got " +
                             fmt("%g", scene.run.dt_safety));
  dt = p.dt_override > 0 ? p.dt_override : scene.run.dt_safety * dt_stable;
  // Undriven scenes: nothing does work, so the stored energy can only fall;
  // a tighter growth check catches contact instabilities that stay below the
  // general factor (docs/verification.md, finding 1).
  if (!gouge_kind && scene.loads.empty() && !has_gravity)
    prm.energy_growth_factor = std::min(prm.energy_growth_factor, p.undriven_growth_factor);
}

} // namespace gouge::solver
