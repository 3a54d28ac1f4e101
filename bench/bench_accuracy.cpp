// bench_accuracy: speed against error (docs/verification.md
// "Speed versus error"). For each verification case it sweeps the knobs a
// user turns to go faster, runs each setting once, and records wall time and
// error against the analytic answer, or, for the sheared gouge, against the
// most accurate setting run in the same sweep. Prints a table and writes
// DIR/accuracy.csv (one row per setting); bench/plot_accuracy.py draws the
// error-against-time plots (Pareto fronts).
//
//   build/bench_accuracy [-o DIR] [--quick] [--seeds N] [--only CASE]
//
// DIR defaults to out/accuracy. --quick drops the slowest settings (for a
// smoke run); the documented figures come from the full sweep. --seeds sets
// the gouge ensemble (packings grains.seed = 1..N, default 3); --only runs
// one case (waves, collision, brazilian, gouge).
#include "../tests/verification/verif.hpp" // the verification cases' shared pieces

#include "gouge/mesh/build.hpp"
#include "gouge/postproc/friction.hpp"
#include "gouge/postproc/io.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

using namespace gouge;
namespace fs = std::filesystem;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Row {
  std::string case_name, setting, quantity;
  double knob_dt_safety, knob_alpha, knob_triangles, knob_refine, knob_V0, inertial_number;
  long steps;
  double wall_s, value, reference, error;
  double scatter = 0; ///< standard error of the paired error over the ensemble (gouge)
  int seeds = 1;      ///< runs per setting (wall_s and steps are per run)
};
std::vector<Row> rows;

void record(Row r) {
  std::printf("%-10s %-34s %-22s %10ld steps %8.2f s  value %-12.6g ref %-12.6g error %.3g %%\n",
              r.case_name.c_str(), r.setting.c_str(), r.quantity.c_str(), r.steps, r.wall_s,
              r.value, r.reference, 100 * r.error);
  std::fflush(stdout);
  rows.push_back(std::move(r));
}

// ---- case 1: P-wave speed (data/verification/waves_p.toml) -------------------
// Arrival pick: time of the pulse peak at receiver lines x = 10 and 30 mm,
// refined by a parabola (verif::peak_time, as tests/verification/test_waves.cpp).
void waves(bool quick) {
  for (double safety : {0.3, 0.5, 0.9})
    for (int refine : {1, 2, 4}) {
      if (quick && refine == 4) continue;
      scene::Scene s = verif::load_scene("waves_p");
      s.run.dt_safety = safety;
      auto& plate = s.bodies.at(0);
      plate.cells = {plate.cells[0] * refine, plate.cells[1] * refine};
      const auto& m = s.materials.begin()->second;
      const double E = m.youngs_modulus, nu = m.poisson_ratio, rho = m.density;
      const double c_ref = std::sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * rho));
      verif::Case S(s);
      auto& sv = *S.sv;
      const double xr[2] = {0.010, 0.030};
      std::vector<int32_t> rec[2];
      for (int32_t i : S.built.mesh.node_sets.at("plate.all"))
        for (int r = 0; r < 2; ++r)
          if (std::fabs(S.built.mesh.x[i] - xr[r]) < 1e-9) rec[r].push_back(i);
      std::vector<double> t, v[2];
      const double w0 = now();
      while (sv.t() < s.run.duration) {
        sv.step();
        t.push_back(sv.t() - 0.5 * sv.dt());
        for (int r = 0; r < 2; ++r) {
          double vx, vy;
          verif::mean_velocity(sv, rec[r], vx, vy);
          v[r].push_back(vx);
        }
      }
      const double wall = now() - w0;
      const double c = (xr[1] - xr[0]) / (verif::peak_time(t, v[1]) - verif::peak_time(t, v[0]));
      const double h = plate.size[0] / plate.cells[0];
      const double epl = c_ref * s.loads.at(0).duration / h;
      char set[96];
      std::snprintf(set, sizeof set, "%.0f el/wavelength, dt_safety %.1f", epl, safety);
      record({"waves_p", set, "P-wave speed [m/s]", safety, 0, 0, double(refine), 0, 0, sv.nstep(),
              wall, c, c_ref, std::fabs(c - c_ref) / c_ref});
    }
}

// ---- case 4: undamped collision (data/verification/collision.toml) -----------
// Error: |E_end - E0| / E0 after separation, E = kinetic + strain + contact.
void collision(bool quick) {
  for (double alpha : {10.0, 100.0, 1000.0})
    for (double safety : {0.25, 0.5, 0.9}) {
      if (quick && alpha == 1000) continue;
      scene::Scene s = verif::load_scene("collision");
      s.contact.penalty_factor = alpha;
      s.run.dt_safety = safety;
      verif::Case S(s);
      auto& sv = *S.sv;
      const double E0 = sv.energies().initial;
      const double w0 = now();
      std::string fail;
      try {
        while (sv.t() < s.run.duration)
          sv.step();
      } catch (const std::exception& e) {
        fail = e.what();
      }
      const double wall = now() - w0;
      const solver::Energies E = sv.energies();
      const double mech = E.kinetic + E.elastic + E.contact;
      char set[96];
      std::snprintf(set, sizeof set, "alpha %.0f, dt_safety %.2f%s", alpha, safety,
                    fail.empty() ? "" : " (stopped)");
      record({"collision", set, "total energy [J/m]", safety, alpha, 24, 0, 0, 0, sv.nstep(), wall,
              mech, E0, fail.empty() ? std::fabs(mech - E0) / E0 : 1.0});
    }
}

// ---- case 2: Brazilian disk (data/verification/brazilian.toml) ----------------
// Error of the centre sigma_yy (area-weighted over the triangles at the centre
// node, averaged over the last 1 ms) against -6P/(pi D).
void brazilian(bool quick) {
  const std::pair<int, const char*> meshes[] = {{12, "fan"},  {24, "fan"},   {48, "fan"},
                                                {96, "ring"}, {216, "ring"}, {384, "ring"},
                                                {864, "ring"}};
  for (auto [n, pattern] : meshes) {
    if (quick && n > 216) continue;
    scene::Scene s = verif::load_scene("brazilian");
    auto& d = s.bodies.at(0);
    d.triangles = n;
    d.pattern = pattern;
    solver::SolverParams p;
    p.consolidation_damping = 4e4; // as the test (the scene's header explains it)
    verif::Case S(s, p);
    auto& sv = *S.sv;
    const auto& M = S.built.mesh;
    const int32_t c = M.node_sets.at("disk.center").at(0);
    const std::vector<int32_t> els = verif::elements_at(M, c);
    const double P = std::fabs(s.loads.at(0).value[1]), D = 2 * d.radius;
    const double ref = -6 * P / (M_PI * D);
    double acc = 0, cnt = 0;
    const double w0 = now();
    while (sv.t() < s.run.duration) {
      sv.step();
      if (sv.t() < s.run.duration - 1e-3) continue;
      double a = 0, syy = 0;
      for (int32_t e : els) {
        double st[3];
        verif::element_stress(sv, e, st);
        syy += sv.model().ref[e].area * st[1];
        a += sv.model().ref[e].area;
      }
      acc += syy / a;
      cnt += 1;
    }
    const double wall = now() - w0, v = acc / cnt;
    char set[96];
    std::snprintf(set, sizeof set, "%s, %d triangles", pattern, n);
    record({"brazilian", set, "centre sigma_yy [Pa]", s.run.dt_safety, s.contact.penalty_factor,
            double(n), 0, 0, 0, sv.nstep(), wall, v, ref, std::fabs(v - ref) / std::fabs(ref)});
  }
}

// ---- case 7 (macroscopic): the sheared tiny gouge ------------------------------
// Knobs in dimensionless terms: the inertial number I (through V0), the
// stiffness alpha (contact) and the dt safety factor; the number of steps to a
// fixed slip scales as sqrt(alpha kappa) / I. Each setting shears the same
// slip on an ensemble of packings (grains.seed = 1..seeds): stick-slip is
// chaotic, so one run per setting measures the chaos as much as the knob.
// Errors are paired per packing against the most accurate setting (lowest I,
// alpha = 100, dt_safety 0.5) and averaged; `scatter` is their standard error.
struct GougeOut {
  double mean_mu = 0, mean_drop = 0, vtop_stick = 0;
  long steps = 0;
  double wall = 0;
};

GougeOut gouge_run(double V0, double alpha, double safety, double slip, int seed,
                   const fs::path& dir) {
  scene::Scene s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  s.grains.seed = seed;
  s.drive.velocity = V0;
  s.contact.penalty_factor = alpha;
  s.run.dt_safety = safety;
  s.drive.ramp_time = 0.1 * slip / V0;
  s.run.duration = slip / V0 + 0.5 * s.drive.ramp_time; // the same slip with the ramp
  s.output.sensor_interval = s.run.duration / 2000;
  s.output.frame_interval = s.run.duration; // frames are not used here
  fs::create_directories(dir);
  verif::Case S(s);
  solver::RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  const double w0 = now();
  const auto r = S.sv->run(o);
  GougeOut g;
  g.wall = now() - w0;
  g.steps = r.steps;
  const postproc::SensorData d = postproc::read_sensors((dir / "sensors.h5").string());
  std::vector<double> t, mu, u;
  std::vector<double> vt;
  for (std::size_t k = 0; k < d.nt; ++k) {
    if (d.stage[k] != 1 || d.time[k] < r.t_shear_start + s.drive.ramp_time) continue;
    t.push_back(d.time[k]);
    mu.push_back(d.friction[k]);
    double a = 0;
    for (std::size_t n = 0; n < d.ns; ++n)
      a += d.top_vx[k * d.ns + n];
    vt.push_back(a / double(d.ns) / V0);
  }
  const postproc::FrictionAnalysis F = postproc::analyze_friction(t, mu, u, {});
  g.mean_mu = F.mean_mu;
  double sd = 0;
  for (const auto& e : F.events)
    sd += e.drop_rel;
  g.mean_drop = F.events.empty() ? 0 : sd / double(F.events.size());
  std::sort(vt.begin(), vt.end());
  g.vtop_stick = vt.empty() ? 0 : vt[vt.size() / 2]; // median: the background
  return g;
}

void gouge_case(bool quick, int seeds, const fs::path& out) {
  const double slip = 5e-5; // m
  struct Setting {
    double V0, alpha, safety;
  };
  std::vector<Setting> set = {{1e-3, 100, 0.5}, {1e-3, 10, 0.5}, {2e-3, 10, 0.5}, {5e-3, 10, 0.5},
                              {1e-2, 10, 0.5},  {2e-2, 10, 0.5}, {5e-3, 10, 0.9}, {5e-3, 100, 0.5}};
  if (quick) set = {{5e-3, 100, 0.5}, {1e-2, 10, 0.5}, {2e-2, 10, 0.5}};
  const scene::Scene tiny = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  const double dmean = 0.5 * (tiny.grains.d_small + tiny.grains.d_large);
  const double kappa = tiny.grain.youngs_modulus / tiny.drive.normal_stress;
  // Every setting runs on the same packings; errors are paired: for packing k,
  // e_ik = |q_ik - q_0k| / |q_0k| against the reference run on that packing,
  // averaged over the packings (what one run of this setting is off by, on
  // average), with its standard error as `scatter`. Packing-to-packing
  // differences cancel; chaotic divergence does not, and sets the floor.
  std::vector<std::vector<GougeOut>> res(set.size());
  for (std::size_t i = 0; i < set.size(); ++i)
    for (int sd = 1; sd <= seeds; ++sd) {
      res[i].push_back(
          gouge_run(set[i].V0, set[i].alpha, set[i].safety, slip, sd,
                    out / ("gouge_" + std::to_string(i) + "_seed" + std::to_string(sd))));
      const GougeOut& g = res[i].back();
      std::printf("  gouge setting %zu seed %d: %ld steps, %.1f s, mean mu %.4f, mean drop %.4f, "
                  "median Vbar_T/V0 %.4f\n",
                  i, sd, g.steps, g.wall, g.mean_mu, g.mean_drop, g.vtop_stick);
      std::fflush(stdout);
    }
  auto q = [](const GougeOut& g, int k) {
    return k == 0 ? g.mean_mu : k == 1 ? g.mean_drop : g.vtop_stick;
  };
  const char* names[3] = {"mean friction", "mean drop dmu/mu", "median Vbar_T / V0"};
  for (std::size_t i = 0; i < set.size(); ++i) {
    const auto& S = set[i];
    const double I = S.V0 / tiny.geometry.layer_thickness * dmean *
                     std::sqrt(tiny.grain.density / tiny.drive.normal_stress);
    char lab[160];
    std::snprintf(lab, sizeof lab, "I %.2g, alpha %.0f, dt_safety %.1f, sqrt(alpha kappa)/I %.2g%s",
                  I, S.alpha, S.safety, std::sqrt(S.alpha * kappa) / I,
                  i == 0 ? " (reference)" : "");
    double wall = 0;
    long steps = 0;
    for (const auto& g : res[i]) {
      wall += g.wall / double(seeds);
      steps += g.steps / long(seeds);
    }
    for (int k = 0; k < 3; ++k) {
      std::vector<double> e;
      double val = 0, ref = 0;
      for (int sd = 0; sd < seeds; ++sd) {
        const double a = q(res[i][sd], k), b = q(res[0][sd], k);
        val += a / double(seeds);
        ref += b / double(seeds);
        if (b != 0) e.push_back(std::fabs(a - b) / std::fabs(b));
      }
      double m = 0, ss = 0;
      for (double x : e)
        m += x / double(e.size());
      for (double x : e)
        ss += (x - m) * (x - m);
      Row row{"gouge", lab, names[k], S.safety, S.alpha, 24, 0, S.V0, I, steps, wall, val, ref, m};
      row.scatter = e.size() > 1 ? std::sqrt(ss / double(e.size() - 1) / double(e.size())) : 0.0;
      row.seeds = seeds;
      record(row);
    }
  }
}

} // namespace

int main(int argc, char** argv) {
  fs::path out = "out/accuracy";
  bool quick = false;
  int seeds = 3;
  std::string only;
  auto usage = [] {
    std::fprintf(stderr, "usage: bench_accuracy [-o DIR] [--quick] [--seeds N (1-20, gouge "
                         "ensemble; default 3)] [--only waves|collision|brazilian|gouge]\n");
    return 2;
  };
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else if (!std::strcmp(argv[i], "-o") && i + 1 < argc)
      out = argv[++i];
    else if (!std::strcmp(argv[i], "--seeds") && i + 1 < argc) {
      seeds = std::atoi(argv[++i]);
      if (seeds < 1 || seeds > 20) return usage();
    } else if (!std::strcmp(argv[i], "--only") && i + 1 < argc) {
      only = argv[++i];
      if (only != "waves" && only != "collision" && only != "brazilian" && only != "gouge")
        return usage();
    } else
      return usage();
  }
  fs::create_directories(out);
  std::printf("bench_accuracy: one thread; wall times are single runs on a shared machine\n");
  if (only.empty() || only == "waves") waves(quick);
  if (only.empty() || only == "collision") collision(quick);
  if (only.empty() || only == "brazilian") brazilian(quick);
  if (only.empty() || only == "gouge") gouge_case(quick, seeds, out / "runs");
  const fs::path csv = out / "accuracy.csv", tmp = out / "accuracy.csv.tmp";
  {
    std::ofstream f(tmp);
    f << "case,setting,quantity,dt_safety,alpha,triangles,refine,V0,I,steps,wall_s,value,reference,"
         "error,scatter,seeds\n";
    for (const auto& r : rows) {
      char b[1024];
      std::snprintf(
          b, sizeof b,
          "%s,\"%s\",%s,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%ld,%.6g,%.10g,%.10g,%.6g,%.6g,%d\n",
          r.case_name.c_str(), r.setting.c_str(), r.quantity.c_str(), r.knob_dt_safety,
          r.knob_alpha, r.knob_triangles, r.knob_refine, r.knob_V0, r.inertial_number, r.steps,
          r.wall_s, r.value, r.reference, r.error, r.scatter, r.seeds);
      f << b;
    }
    if (!f) {
      std::fprintf(stderr, "bench_accuracy: cannot write %s\n", tmp.c_str());
      return 1;
    }
  }
  fs::rename(tmp, csv);
  std::printf("wrote %s (%zu rows); plot with: /usr/bin/python3 bench/plot_accuracy.py %s\n",
              csv.c_str(), rows.size(), csv.c_str());
  return 0;
}
