// Hidden diagnostic ("[.diag]"): the run guards' figures on the verification
// and stability scenes and short runs of the shipped scenes, with every
// guard measuring but none firing. docs/verification.md, "Run guards",
// quotes its output: the largest figures set the guards' defaults. Run with
//   build/tests/stability/test_stability "[.diag][guards_diag]" -s | grep '^\[guards'
#include "stability.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"

#include <chrono>

using namespace gouge;
using namespace gouge::solver;

namespace {

// Runs `s` through Solver::run() with the guards measuring only, sampling
// `samples` times over the run so that the residual is seen densely (0: the
// scene's own sensor interval).
void measure(const std::string& label, scene::Scene s, double until = -1, int samples = 2000) {
  s.run.threads = 1;
  s.solver.check_interval = 1; // the penetration scan every step: an impact lasts a few dozen
  const double T = until > 0 ? until : s.run.duration;
  if (samples > 0) s.output.sensor_interval = T / samples; // else the scene's own
  const mesh::Built b = mesh::build_mesh(s);
  SolverParams p(s);
  p.guards.dissipation = p.guards.residual = 0; // off: measure only
  p.guards.penetration = 0;
  Solver sv(b.mesh, s, p);
  RunOptions o;
  o.progress = false;
  o.until = until;
  const auto t0 = std::chrono::steady_clock::now();
  std::string err;
  RunSummary r;
  try {
    r = sv.run(o);
  } catch (const SolverError& e) {
    err = e.what();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "[guards %s] %s dt/dt_stable %.3g omega dt %.3g: residual %.3g (t %.3g s), friction drop "
      "%.3g, damping drop %.3g (x omega dt E_scale), penetration %.3g; %ld steps, "
      "%.1f s%s%s\n",
      label.c_str(), s.name.c_str(), sv.dt() / sv.model().dt_stable,
      2 * sv.dt() / sv.model().dt_stable, r.guards.residual, r.guards.residual_t,
      r.guards.friction_drop, r.guards.damping_drop, r.guards.penetration, r.steps, wall,
      err.empty() ? "" : " ERROR: ", err.substr(0, 200).c_str());
  std::fflush(stdout);
}

scene::Scene load(const std::string& dir, const std::string& name) {
  return scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/" + dir + "/" + name + ".toml");
}

} // namespace

TEST_CASE("diag: run guards' figures on the verification scenes", "[.diag][guards_diag]") {
  for (const char* n : {"brazilian", "collision", "collision_damped", "hertz", "incline", "penalty",
                        "rolling", "waves_p", "waves_s"})
    measure("verification", load("verification", n));
  // the collision test's variants: alpha 10, 100, 1000, vertex on vertex and
  // (alpha 10, within its tolerance) edge on edge; the damped restitutions
  for (double alpha : {10.0, 100.0, 1000.0}) {
    auto s = load("verification", "collision");
    s.contact.penalty_factor = alpha;
    measure("verification collision alpha " + std::to_string(int(alpha)), s);
  }
  {
    auto s = load("verification", "collision");
    s.contact.penalty_factor = 10;
    const double r = s.bodies[0].radius, rot = M_PI / 24;
    s.bodies[0].rotation = s.bodies[1].rotation = rot;
    s.bodies[1].center[0] = s.bodies[0].center[0] + 2 * r * std::cos(rot) + 10e-6;
    measure("verification collision edge-edge alpha 10", s);
  }
  for (double xi : {0.05, 0.2, 0.4}) {
    auto s = load("verification", "collision_damped");
    s.contact.normal_damping = xi;
    measure("verification collision_damped xi " + std::to_string(xi), s);
  }
}

TEST_CASE("diag: run guards' figures on the stability and shipped scenes", "[.diag][guards_diag]") {
  for (const char* n : {"impact", "stiff_penalty"})
    measure("stability", load("stability", n));
  // the gouge energy case (verification 7): tiny's cell with demo's physics
  {
    scene::Scene s = load("scenes", "tiny");
    const scene::Scene demo = load("scenes", "demo");
    for (auto [dst, src] : {std::pair{&s.grain, &demo.grain}, std::pair{&s.upper, &demo.upper},
                            std::pair{&s.lower, &demo.lower}}) {
      const std::string name = dst->name;
      *dst = *src;
      dst->name = name;
    }
    s.contact = demo.contact;
    s.drive.velocity = demo.drive.velocity;
    s.drive.ramp_time = 1e-3;
    s.run.duration = 4e-3;
    measure("verification gouge_energy", s, -1, 0);
  }
  {
    auto s = load("scenes", "tiny");
    measure("scenes", s, -1, 0);
  }
  {
    auto s = load("scenes", "demo");
    measure("scenes", s, 1e-3, 1000); // consolidation's first millisecond
  }
}

// How the residual figure scales with the step: the half-step offset of the
// kinetic energy is first order in the excited mode's omega dt, so the
// figure (over omega dt) should not change with dt_safety.
TEST_CASE("diag: run guards' figures against dt_safety", "[.diag][guards_dt]") {
  for (double f : {0.5, 0.25, 0.1, 0.05}) {
    auto s = load("verification", "collision");
    s.contact.penalty_factor = 10;
    const double r = s.bodies[0].radius, rot = M_PI / 24;
    s.bodies[0].rotation = s.bodies[1].rotation = rot;
    s.bodies[1].center[0] = s.bodies[0].center[0] + 2 * r * std::cos(rot) + 10e-6;
    s.run.dt_safety = f;
    measure("dt collision edge-edge alpha 10 dt_safety " + std::to_string(f), s);
    auto c = load("verification", "collision");
    c.run.dt_safety = f;
    measure("dt collision alpha 100 dt_safety " + std::to_string(f), c);
    auto i = load("stability", "impact");
    i.run.dt_safety = f;
    measure("dt impact dt_safety " + std::to_string(f), i);
    auto p = load("verification", "penalty");
    p.run.dt_safety = f;
    measure("dt penalty dt_safety " + std::to_string(f), p);
  }
}
