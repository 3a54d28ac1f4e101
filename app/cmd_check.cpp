// `gouge check SCENE`: validate a scene, print every resolved value with its
// unit, and the derived figures (counts, wave speeds, regime numbers).
// `gouge check --list` prints every declared parameter.
#include "commands.hpp"

#include "gouge/layout/layout.hpp"
#include "gouge/mesh/build.hpp"
#include "gouge/mesh/estimate.hpp"
#include "gouge/mesh/provenance.hpp"
#include "gouge/mesh/shape.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/scene/schema.hpp"
#include "gouge/solver/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

namespace gouge::app {

namespace {

void list_parameters(bool markdown) {
  if (markdown) {
    std::printf("| key | type | unit | default | allowed | scene kinds | help |\n");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (auto& p : scene::parameters()) {
      std::string range = p.range;
      for (std::size_t i = 0; (i = range.find('|', i)) != std::string::npos; i += 2)
        range.replace(i, 1, "\\|");
      std::printf("| `%s` | %s | %s | `%s` | %s | %s | %s |\n", p.key.c_str(), p.type.c_str(),
                  p.unit.c_str(), p.def.c_str(), range.c_str(), p.kinds.c_str(), p.help.c_str());
    }
    return;
  }
  std::printf("%-36s %-10s %-22s %-16s %s\n", "key", "unit", "default", "allowed", "help");
  for (auto& p : scene::parameters())
    std::printf("%-36s %-10s %-22s %-16s %s [%s]\n", p.key.c_str(), p.unit.c_str(), p.def.c_str(),
                p.range.c_str(), p.help.c_str(), p.kinds.c_str());
}

void print_resolved(const scene::Scene& s) {
  std::map<std::string, std::string> unit;
  for (auto& p : scene::parameters())
    unit[p.key] = p.unit;
  std::istringstream in(s.resolved_toml);
  std::string line, section;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (line[0] == '[') {
      section = line.substr(line.find_first_not_of('['));
      section = section.substr(0, section.find(']'));
      std::printf("%s\n", line.c_str());
      continue;
    }
    std::string key = line.substr(0, line.find(" ="));
    std::string full = section.empty() ? key : section + "." + key;
    if (section.rfind("materials.", 0) == 0) full = "materials.NAME." + key;
    if (section == "body") full = "body[]." + key;
    if (section == "load") full = "load[]." + key;
    auto u = unit.count(full) ? unit[full] : "";
    std::printf("  %-44s %s\n", line.c_str(), u == "-" || u.empty() ? "" : ("# " + u).c_str());
  }
}

// What a truncated block stands for (geometry.block_thickness_equivalent;
// solver/include/gouge/solver/boundary.hpp has the model). The gouge's shear
// stiffness in stick is estimated as 200 N / H: the stick loading slope
// d mu / d(delta / H) of 120 measured on the demo cell with 1.6e9 Pa/m blocks
// (docs/solver-notes.md, "Block compliance") leaves 6e8 Pa/m = 214 N / H for
// the gouge; a frictional granular layer's stiffness scales with its
// pressure. `gouge analyze` measures a run's own loading slope.
void print_truncation(const scene::Scene& s) {
  const auto& g = s.geometry;
  const double hb = g.block_thickness, hf = g.block_thickness_equivalent;
  if (hf == 0 || hf == hb) {
    std::printf("  truncated blocks          off (rigid drive and load edges)\n");
    return;
  }
  const double hr = hf - hb;
  std::printf("  truncated blocks          h_b = %.4g m stands for H_full = %.4g m (removed H_r = "
              "%.4g m as edge springs + dashpots)\n",
              hb, hf, hr);
  double c_blocks = 0; // series shear compliance of the two blocks [m/Pa]
  double cu = 0, cl = 0;
  for (const scene::Material* m : {&s.upper, &s.lower}) {
    const double E = m->youngs_modulus, nu = m->poisson_ratio;
    const double G = E / (2 * (1 + nu)), lam = E * nu / ((1 + nu) * (1 - 2 * nu));
    const auto w = scene::wave_speeds(*m, s.run.mass_scaling);
    std::printf("    %-16s edge springs G/H_r = %.3g Pa/m (shear), (lambda+2mu)/H_r = %.3g Pa/m "
                "(normal); block + edge G/H_full = %.3g Pa/m\n",
                m->name.c_str(), G / hr, (lam + 2 * G) / hr, G / hf);
    std::printf("    %-16s absorbs (|R| <= 5 %%) above 1.6 c/H_r: %.4g Hz (S), %.4g Hz (P); the "
                "removed block's own echoes (after 2 H_r/c_s = %.3g s) are not modelled\n",
                "", 1.6 * w.cs / hr, 1.6 * w.cp / hr, 2 * hr / w.cs);
    (m == &s.upper ? cu : cl) = hf / G;
    c_blocks += hf / G;
  }
  const double kg = 200 * s.drive.normal_stress / g.layer_thickness;
  const double cg = 1 / kg, ct = c_blocks + cg;
  std::printf("    gouge shear stiffness     ~%.3g Pa/m (estimate 200 N/H, measured on the demo "
              "cell; a run's loading slope measures it)\n",
              kg);
  std::printf("    block / gouge stiffness   upper %.3g, lower %.3g %s\n", (1 / cu) / kg,
              (1 / cl) / kg,
              (1 / cu) < kg && (1 / cl) < kg
                  ? "(blocks softer: they take up the drive in stick, faces near V0/2)"
                  : "(WARNING: a block is stiffer than the gouge; the gouge takes up the drive "
                    "and the faces read near V0 and 0, not V0/2)");
  std::printf("    stick-phase estimate      V_T/V0 ~ %.2f, V_B/V0 ~ %.2f (series springs)\n",
              1 - cu / ct, cl / ct);
  if (!g.periodic) std::printf("    lateral edges             free (as the paper's blocks)\n");
}

} // namespace

void print_derived(const scene::Scene& s) {
  auto e = mesh::estimate(s);
  std::printf("\nderived figures\n");
  if (s.kind == "gouge") {
    const auto& g = s.geometry;
    std::printf("  disks (estimate)          %.0f\n", e.disks);
    std::printf("  grain triangles/nodes     %.0f / %.0f\n", e.grain_triangles, e.grain_nodes);
    std::printf("  block triangles/nodes     %.0f / %.0f (graded, estimate)\n", e.block_triangles,
                e.block_nodes);
    std::printf("  interface element size    %.4g m\n", e.interface_size);
    for (auto* m : {&s.grain, &s.upper, &s.lower}) {
      auto w = scene::wave_speeds(*m, s.run.mass_scaling);
      std::printf("  %-16s c_p = %.5g m/s, c_s = %.5g m/s\n", m->name.c_str(), w.cp, w.cs);
    }
    // Regime numbers: inertial number I and stiffness number kappa (GDR MiDi 2004,
    // Eur. Phys. J. E 14, 341; da Cruz et al. 2005, Phys. Rev. E 72, 021309).
    double d = 0.5 * (s.grains.d_small + s.grains.d_large);
    double gdot = s.drive.velocity / g.layer_thickness;
    double P = s.drive.normal_stress;
    double I = gdot * d * std::sqrt(s.grain.density * s.run.mass_scaling / P);
    double kappa = s.grain.youngs_modulus / P;
    std::printf("  shear rate V0/H           %.4g 1/s\n", gdot);
    std::printf("  inertial number I         %.3g %s\n", I,
                I > 1e-3 ? "(WARNING: above 1e-3, not quasi-static)" : "(quasi-static, < 1e-3)");
    std::printf("  stiffness number E/N      %.3g %s\n", kappa,
                kappa < 1e3 ? "(WARNING: below 1e3, grains too soft for a rigid-grain response)"
                            : "(rigid-grain regime, >= 1e3)");
    std::printf("  shear strain of the run   %.4g (slip %.4g m)\n", gdot * s.run.duration,
                s.drive.velocity * s.run.duration);
    // Sensor sampling against the grain transit time t_s = d / c_s (the
    // unit of the analysis' durations), and what it costs on disk: one value
    // per (samples,) series, one per sensor or far-field point for the tables
    // (layout::sensors::all), 8 bytes each, consolidation cap included.
    {
      const double ts = d / scene::wave_speeds(s.grain, s.run.mass_scaling).cs;
      const double dts = s.output.sensor_interval;
      double per = 0;
      for (const auto* ds : layout::sensors::all) {
        const std::string sh = ds->shape;
        if (sh == "(samples,)") per += 1;
        if (sh == "(samples, sensors)") per += double(s.sensors.count);
        if (sh == "(samples, farfield)") per += double(s.sensors.farfield.size());
      }
      const double samples = std::floor((s.drive.consolidation_time + s.run.duration) / dts) + 1;
      std::printf("  sensor interval           %.4g s = %.3g x grain transit time %.4g s%s\n", dts,
                  dts / ts, ts,
                  dts > ts ? " (WARNING: coarser than the transit time; events are not resolved)"
                           : "");
      const double bytes = samples * per * 8;
      std::printf(
          "  sensors.h5 (estimate)     %.4g %s: %.3g samples x %.0f values x 8 B (up to the "
          "consolidation cap)\n",
          bytes >= 1e9 ? bytes / 1e9 : bytes / 1e6, bytes >= 1e9 ? "GB" : "MB", samples, per);
    }
    for (std::size_t i = 0; i < s.sensors.farfield.size(); ++i) {
      auto [x, y] = s.sensors.farfield[i];
      double depth = std::fabs(y) - g.layer_thickness / 2;
      double h = std::min(e.interface_size + g.grading * depth, g.farfield_size);
      auto w = scene::wave_speeds(y > 0 ? s.upper : s.lower, s.run.mass_scaling);
      std::printf("  farfield %zu at (%.4g, %.4g) m: h ~ %.3g m, cutoff ~ %.4g Hz\n", i, x, y, h,
                  w.cs / (10 * h));
    }
    print_truncation(s);
  } else {
    std::printf("  bodies                    %zu\n", s.bodies.size());
    for (auto& [n, m] : s.materials) {
      auto w = scene::wave_speeds(m, s.run.mass_scaling);
      std::printf("  %-16s c_p = %.5g m/s, c_s = %.5g m/s\n", n.c_str(), w.cp, w.cs);
    }
  }
  std::printf("  triangles / nodes         %.0f / %.0f (estimate)\n", e.triangles, e.nodes);
  // What `gouge run` compares with the mesh.msh of a run directory.
  std::printf("  mesh shape hash           %s (mesher version %d)\n",
              mesh::hash_hex(mesh::shape_hash(s)).c_str(), mesh::mesher_version);
}

// Settings for a target error, read from the measured speed/error sweep
// (bench_accuracy, committed as docs/accuracy/accuracy.csv; docs/verification.md
// "Speed versus error"). For each macroscopic quantity of the sheared gouge and
// each target, the cheapest measured setting within the target (whose safer
// neighbours are within it too) gives the inertial number I, alpha and dt
// safety factor to use; I is turned into this scene's V0 and mass
// scaling (I = V0/H d sqrt(rho s / N), so at fixed I mass scaling is not an
// independent saving).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> out(1);
  bool q = false;
  for (char c : line) {
    if (c == '"')
      q = !q;
    else if (c == ',' && !q)
      out.emplace_back();
    else
      out.back() += c;
  }
  return out;
}

void print_recommendations(const scene::Scene& s) {
  const char* env = std::getenv("GOUGE_ACCURACY_CSV");
  const std::string path =
      env ? env : std::string(GOUGE_APP_SOURCE_DIR) + "/docs/accuracy/accuracy.csv";
  std::ifstream f(path);
  std::printf("\nsettings for a target error (measured sweep %s)\n", path.c_str());
  if (!f) {
    std::printf("  not available: the file is missing (make it with build/bench_accuracy -o "
                "docs/accuracy)\n");
    return;
  }
  std::string line;
  std::getline(f, line);
  const auto head = csv_fields(line);
  auto col = [&](const char* n) {
    for (std::size_t i = 0; i < head.size(); ++i)
      if (head[i] == n) return int(i);
    return -1;
  };
  const int cc = col("case"), cq = col("quantity"), ci = col("I"), ca = col("alpha"),
            cs = col("dt_safety"), cw = col("wall_s"), ce = col("error");
  if (std::min({cc, cq, ci, ca, cs, cw, ce}) < 0) {
    std::printf("  not available: %s lacks the columns case, quantity, I, alpha, dt_safety, "
                "wall_s, error\n",
                path.c_str());
    return;
  }
  struct R {
    double I, alpha, safety, wall, err;
  };
  std::map<std::string, std::vector<R>> by_q;
  while (std::getline(f, line)) {
    const auto v = csv_fields(line);
    if (int(v.size()) != int(head.size()) || v[cc] != "gouge") continue;
    by_q[v[cq]].push_back(
        {std::stod(v[ci]), std::stod(v[ca]), std::stod(v[cs]), std::stod(v[cw]), std::stod(v[ce])});
  }
  if (by_q.empty()) {
    std::printf("  not available: no sheared-gouge rows in the file\n");
    return;
  }
  const double d = 0.5 * (s.grains.d_small + s.grains.d_large), H = s.geometry.layer_thickness;
  const double P = s.drive.normal_stress, rho = s.grain.density;
  const double I_here = s.drive.velocity / H * d * std::sqrt(rho * s.run.mass_scaling / P);
  for (const auto& [q, rows] : by_q)
    for (double target : {0.05, 0.10}) {
      // The cheapest setting within the target whose every more conservative
      // neighbour (I no larger, alpha no smaller, dt_safety no larger) is
      // also within it: a setting that passes by chance next to a failing,
      // safer one is not recommended (stick-slip is chaotic).
      const R* best = nullptr;
      for (const auto& r : rows) {
        if (r.err > target) continue;
        bool safe = true;
        for (const auto& o : rows)
          if (o.I <= r.I * (1 + 1e-9) && o.alpha >= r.alpha && o.safety <= r.safety &&
              o.err > target)
            safe = false;
        if (safe && (!best || r.wall < best->wall)) best = &r;
      }
      if (!best) {
        std::printf("  %-20s within %2.0f %%: no measured setting\n", q.c_str(), 100 * target);
        continue;
      }
      if (best->err == 0) { // the reference itself: nothing cheaper stayed within the target
        std::printf("  %-20s within %2.0f %%: no setting cheaper than the reference (I %.2g, "
                    "penalty_factor %.0f, dt_safety %.2g)\n",
                    q.c_str(), 100 * target, best->I, best->alpha, best->safety);
        continue;
      }
      const double v0 = best->I * H / (d * std::sqrt(rho * s.run.mass_scaling / P));
      const double ms = std::pow(best->I / (I_here / std::sqrt(s.run.mass_scaling)), 2);
      std::printf(
          "  %-20s within %2.0f %%: I up to %.2g (here: drive.velocity up to %.3g m/s, or "
          "run.mass_scaling up to %.3g at this V0), penalty_factor %.0f, dt_safety %.2g%s\n",
          q.c_str(), 100 * target, best->I, v0, ms, best->alpha, best->safety,
          I_here > best->I * (1 + 1e-9) || s.contact.penalty_factor < best->alpha ||
                  s.run.dt_safety > best->safety
              ? "  <- this scene is beyond it"
              : "");
    }
  std::printf("  (measured on tiny.toml against its most accurate setting; a guide, not a bound;\n"
              "   mass scaling s also slows every wave by sqrt(s), so dipole and AE durations "
              "scale with it)\n");
}

// The time step comes from the mesh (each element's own eigenvalue and the
// contact frequency), so this builds the mesh in memory, writes nothing, and
// times a short burst of steps on this machine for the cost estimate.
void print_cost(const scene::Scene& s) {
  auto t0 = std::chrono::steady_clock::now();
  mesh::Built b = mesh::build_mesh(s);
  solver::Solver sv(b.mesh, s);
  double mesh_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const long probe = 200;
  auto t1 = std::chrono::steady_clock::now();
  for (long i = 0; i < probe; ++i)
    sv.step();
  double per_step =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count() / probe;
  const bool gouge = s.kind == "gouge";
  // Gouge runs: consolidation may end early, so its cap is an upper bound.
  double t_total = gouge ? s.drive.consolidation_time + s.run.duration : s.run.duration;
  double steps = t_total / sv.dt();
  std::printf("\ntime step and cost (mesh built in memory in %.2f s; nothing written)\n", mesh_s);
  std::printf("  elements / nodes          %zu / %zu\n", sv.model().ne, sv.model().nn);
  std::printf("  dt                        %.4g s = %.2f x stable estimate %.4g s\n", sv.dt(),
              s.run.dt_safety, sv.model().dt_stable);
  std::printf("  dt of the elements alone  %.4g s (critical element %d)\n", sv.model().dt_element,
              int(sv.model().dt_bound.element_critical));
  {
    // The bound's parts (solver/include/gouge/solver/timestep.hpp).
    const auto& B = sv.model().dt_bound;
    const auto dt_of = [](double lam) { return lam > 0 ? 2 / std::sqrt(lam) : 0.0; };
    std::printf("  time-step bound           dt_stable = 2/omega (sqrt(1 + xi^2) - xi), xi = %.3g, "
                "omega^2 <= %.4g 1/s^2\n",
                B.xi, B.lambda);
    std::printf("    elements at contact     A_c   = %.4g 1/s^2 (alone: 2/omega = %.4g s)\n",
                B.lambda_elem_c, dt_of(B.lambda_elem_c));
    if (B.lambda_contact > 0)
      std::printf(
          "    contact (Gershgorin)    B     = %.4g 1/s^2 (normal %.4g + stick %.4g; alone: "
          "2/omega = %.4g s)\n",
          B.lambda_contact, B.lambda_normal, B.lambda_tangential, dt_of(B.lambda_contact));
    else
      std::printf("    contact (Gershgorin)    B     = 0 (no two contact groups that can touch)\n");
    std::printf("    elements elsewhere      A_far = %.4g 1/s^2 (alone: 2/omega = %.4g s)\n",
                B.lambda_far, dt_of(B.lambda_far));
    if (B.lambda_edges > 0)
      std::printf("    truncated-block edges   %.4g 1/s^2 (added to both)\n", B.lambda_edges);
    const int32_t ce = B.critical_element;
    const std::string body = ce >= 0 ? sv.model().body_names[sv.model().body[ce]] : "-";
    if (B.critical == "contact")
      std::printf("    binds                   contact: A_c + B (mass share beta = %.3f), critical "
                  "node %d on element %d of body '%s'\n",
                  B.beta, int(B.critical_node), int(ce), body.c_str());
    else
      std::printf("    binds                   element %d of body '%s'\n", int(ce), body.c_str());
  }
  {
    std::size_t ni = 0;
    for (uint8_t q : sv.model().body_inertia_lumped)
      ni += q;
    if (ni > 0)
      std::printf("  mass lumping              inertia-preserving on %zu of %zu bodies: stable dt "
                  "%.4g s against %.4g s with the standard lumping (x %.3f)\n",
                  ni, sv.model().body_inertia_lumped.size(), sv.model().dt_stable,
                  sv.model().dt_stable_standard,
                  sv.model().dt_stable / sv.model().dt_stable_standard);
    else
      std::printf("  mass lumping              standard (rho A / 3 per vertex)\n");
  }
  if (gouge)
    std::printf("  steps                     %.3g (consolidation up to %.3g + shear %.3g)\n", steps,
                s.drive.consolidation_time / sv.dt(), s.run.duration / sv.dt());
  else
    std::printf("  steps                     %.3g\n", steps);
  std::printf("  cost                      %.3g s of wall time at %.3g s/step (timed over %ld "
              "steps here, 1 thread)\n",
              steps * per_step, per_step, probe);
}

void add_check(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("check", "validate a scene and print every resolved value and "
                                          "the derived figures");
  static std::string scene_path;
  static bool list = false, markdown = false, cost = false, no_cost = false;
  cmd->add_option("scene", scene_path, "scene file (TOML)");
  cmd->add_flag("--list", list, "list every parameter: key, unit, default, range, help");
  cmd->add_flag("--markdown", markdown,
                "with --list: as the markdown table of docs/scene-format.md");
  cmd->add_flag("--cost", cost, "build the mesh in memory for dt and the cost even if it is large");
  cmd->add_flag("--no-cost", no_cost, "skip dt and the cost (no meshing)");
  cmd->callback([&action] {
    action = [] {
      if (list) {
        list_parameters(markdown);
        return int(ok);
      }
      if (scene_path.empty()) throw std::invalid_argument("check needs a SCENE file (or --list)");
      scene::Scene s = scene::load(scene_path);
      mesh::check_size(s);
      std::printf("scene %s is valid (kind = %s)\n\n", scene_path.c_str(), s.kind.c_str());
      print_resolved(s);
      print_derived(s);
      if (s.kind == "gouge") print_recommendations(s);
      // Meshing the paper scene takes half a minute: only small scenes get
      // dt and the cost without asking.
      const bool small = mesh::estimate(s).triangles < 3e4;
      if (!no_cost && (cost || small))
        print_cost(s);
      else if (!no_cost)
        std::printf("\ntime step and cost: the scene is large; `gouge check --cost` meshes it in "
                    "memory to report them\n");
      return int(ok);
    };
  });
}

} // namespace gouge::app
