// Stability suite (docs/verification.md, "Stability suite"). Each hard case
// either runs stably (a bounded energy error, stated in the assertion) or stops
// with the solver's SolverError whose message names the cause; which one is
// asserted per case. Every case prints its measured figure as
// "[stability CASE] what: measured M (bound B)".
#include "stability.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"

#include <chrono>
#include <memory>

using namespace gouge;
using namespace gouge::solver;

namespace {

void figure(const char* tag, const char* what, double v, const char* bound) {
  std::printf("[stability %s] %s: measured %.4g (%s)\n", tag, what, v, bound);
  std::fflush(stdout);
}

// A figure with a bound: prints it like figure() and returns v < bound, so
// that a case asserts CHECK(bounded(...)) and writes each bound once.
bool bounded(const char* tag, const char* what, double v, double bound) {
  char b[32];
  std::snprintf(b, sizeof b, "bound %g", bound);
  figure(tag, what, v, b);
  return v < bound;
}

scene::Scene load(const std::string& name) {
  auto s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/stability/" + name + ".toml");
  s.run.threads = 1;
  return s;
}

/// A scene and its mesh kept alive next to the solver that references them.
struct Built {
  scene::Scene scene;
  mesh::Built built;
  explicit Built(const scene::Scene& s) : scene(s), built(mesh::build_mesh(scene)) {
    scene.run.threads = 1;
  }
};

/// Runs Solver::run() (no files) to the scene's end; returns the error message
/// or "" and the final energies.
std::string run_to_end(Solver& sv, Energies* E = nullptr) {
  RunOptions o;
  o.progress = false;
  try {
    sv.run(o);
  } catch (const SolverError& e) {
    return e.what();
  }
  if (E) *E = sv.energies();
  return "";
}

double momentum_error(const Solver& sv, double px0, double py0, double scale) {
  double px = 0, py = 0;
  for (std::size_t i = 0; i < sv.model().nn; ++i) {
    px += sv.model().mass[i] * sv.state().vx[i];
    py += sv.model().mass[i] * sv.state().vy[i];
  }
  return std::hypot(px - px0, py - py0) / scale;
}

/// Two 24-fan disks r = 1 mm, E = 1 GPa, closing at 2 m/s, gap 10 um; rotation
/// pi/24 puts a flat edge against a flat edge.
struct TwoFans {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene();
  TwoFans(double alpha, double rot, double gap = 10e-6, double v = 1) {
    const double r = 1e-3;
    S.contact.penalty_factor = alpha;
    test::add_fan(M, S, "a", 0, 0, r, 24, rot);
    test::add_fan(M, S, "b", 2 * r * std::cos(rot) + gap, 0, r, 24, rot);
    S.bodies[0].velocity = {v, 0};
    S.bodies[1].velocity = {-v, 0};
    S.run.duration = 4e-5;
    S.run.threads = 1;
  }
};

} // namespace

// ---- 1 ------------------------------------------------------------------------
TEST_CASE("stability 1: a grain hits a block at 50 m/s: stable, energy within 6 %",
          "[stability][impact]") {
  Built B(load("impact"));
  Solver sv(B.built.mesh, B.scene);
  double px0 = 0, py0 = 0, m = 0;
  for (std::size_t i = 0; i < sv.model().nn; ++i) {
    px0 += sv.model().mass[i] * sv.state().vx[i];
    py0 += sv.model().mass[i] * sv.state().vy[i];
    m += sv.model().mass[i];
  }
  const long n = long(B.scene.run.duration / sv.dt());
  const auto o = stab::drive(sv, n, 1);
  INFO(o.msg);
  REQUIRE_FALSE(o.error);
  const double dp = momentum_error(sv, px0, py0, m * 50);
  figure("1 impact 50 m/s", "steps", double(o.steps), "");
  CHECK(bounded("1 impact 50 m/s", "max |E - E0| / E0 (K centred)", o.de_max, 0.06));
  figure("1 impact 50 m/s", "E_end / E0 - 1", o.de_end, "");
  CHECK(bounded("1 impact 50 m/s", "|p - p0| / (M v)", dp, 1e-12));
  double vy = 0, mg = 0;
  for (int32_t i : B.built.mesh.node_sets.at("grain.all")) {
    vy += sv.model().mass[i] * sv.state().vy[i];
    mg += sv.model().mass[i];
  }
  figure("1 impact 50 m/s", "grain vy after the impact [m/s]", vy / mg, "rebound: > 0");
  CHECK(vy / mg > 0);
}

// ---- 2 ------------------------------------------------------------------------
TEST_CASE("stability 2: alpha = 1e4, vertex on vertex: stable, energy within 1 %",
          "[stability][penalty]") {
  Built B(load("stiff_penalty"));
  Solver sv(B.built.mesh, B.scene);
  const auto o = stab::drive(sv, long(B.scene.run.duration / sv.dt()), 1);
  INFO(o.msg);
  REQUIRE_FALSE(o.error);
  figure("2 alpha 1e4 vertex-vertex", "dt [s]", sv.dt(), "");
  figure("2 alpha 1e4 vertex-vertex", "steps", double(o.steps), "");
  CHECK(bounded("2 alpha 1e4 vertex-vertex", "max |E - E0| / E0 (K centred)", o.de_max, 0.01));
  figure("2 alpha 1e4 vertex-vertex", "E_end / E0 - 1", o.de_end, "");
}

// Edge on edge, the stiffest contact: within the static time-step bound
// (timestep.hpp) it runs; the energy at the end is a stability figure (the
// flat impact's onset and release error, docs/verification.md case 4), an
// unstable contact would multiply it.
TEST_CASE("stability 2: alpha = 1e4, flat edge on flat edge: stable at the default step",
          "[stability][penalty]") {
  auto s = load("stiff_penalty");
  const double r = s.bodies[0].radius, rot = M_PI / 24;
  s.bodies[0].rotation = s.bodies[1].rotation = rot;
  s.bodies[1].center[0] = 2 * r * std::cos(rot) + 10e-6;
  Built B(s);
  Solver sv(B.built.mesh, B.scene);
  Energies E;
  const std::string msg = run_to_end(sv, &E);
  std::printf("[stability 2 alpha 1e4 edge-edge] run(): %s\n",
              msg.empty() ? "completed" : msg.c_str());
  REQUIRE(msg.empty());
  CHECK(bounded("2 alpha 1e4 edge-edge", "|E_end / E0 - 1|",
                std::fabs((E.kinetic + E.elastic + E.contact) / E.initial - 1), 0.1));
}

// ---- 3 ------------------------------------------------------------------------
namespace {
struct OneElement {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene();
  OneElement() {
    test::add_single_element(M, S);
    // nothing to touch: a negligible penalty keeps the contact frequency out of
    // the estimate, so that dt_stable is the element's own limit
    S.contact.penalty_factor = 1e-9;
    S.run.threads = 1;
  }
};
} // namespace

TEST_CASE("stability 3: a single undamped element at 0.95 x dt_stable stays bounded, at 1.05 x "
          "stops with a clear error",
          "[stability][dt]") {
  OneElement T;
  Solver probe(T.M, T.S);
  figure("3 single element", "dt_stable / dt_element",
         probe.model().dt_stable / probe.model().dt_element, "");
  const double v[6] = {1e-3, -0.5e-3, -0.7e-3, 0.9e-3, 0.2e-3, -0.3e-3};
  const double f[2] = {0.95, 1.05};
  stab::Outcome early[2], late[2];
  for (int c = 0; c < 2; ++c) {
    SolverParams p;
    p.dt_override = f[c] * probe.model().dt_stable;
    Solver sv(T.M, T.S, p);
    std::vector<double> vxs(3), vys(3);
    for (int k = 0; k < 3; ++k) {
      vxs[k] = v[2 * k];
      vys[k] = v[2 * k + 1];
    }
    sv.set_velocities(vxs, vys); // the book restarts from this velocity field
    early[c] = stab::drive(sv, 1000, 1);
    if (!early[c].error) late[c] = stab::drive(sv, 1000, 1);
  }
  // Near the limit the time-centred kinetic energy itself oscillates by several
  // times the energy (the highest mode at omega dt = 1.9); what must not happen
  // is growth: the error over steps 1000-2000 stays that of steps 0-1000.
  figure("3 single element 0.95 dt_stable", "max |E - E0| / E0, steps 0-1000 (K centred)",
         early[0].de_max, "");
  CHECK(bounded("3 single element 0.95 dt_stable", "max |E - E0| / E0, steps 1000-2000 (K centred)",
                late[0].de_max, 1e-2));
  // and no growth: below 1.1 x the figure of steps 0-1000
  std::printf("[stability 3 single element 1.05 dt_stable] %s\n", early[1].msg.c_str());
  figure("3 single element 1.05 dt_stable", "steps before the error", double(early[1].steps), "");
  CHECK_FALSE(early[0].error);
  CHECK_FALSE(late[0].error);
  CHECK(late[0].de_max < 1.1 * early[0].de_max);
  REQUIRE(early[1].error);
  CHECK_THAT(early[1].msg, Catch::Contains("inverted") && Catch::Contains("time step"));
}

// The static bound is conservative (docs/verification.md, "Time-step bound"):
// vertex on vertex and edge on edge both run at 0.95 and 1.05 x dt_stable.
// Well beyond the exact limit (4 x dt_stable, about 2.5 x the exact limit of
// the edge-on-edge contact) the contact gains energy and run() stops on the
// residual guard (guards.hpp).
TEST_CASE("stability 3: two-disk collisions at 0.95 and 1.05 x dt_stable", "[stability][dt]") {
  for (double f : {0.95, 1.05}) {
    TwoFans T(100, 0);
    Solver probe(T.M, T.S);
    SolverParams p;
    p.dt_override = f * probe.model().dt_stable;
    Solver sv(T.M, T.S, p);
    const auto o = stab::drive(sv, long(4e-5 / p.dt_override), 1);
    char tag[64];
    std::snprintf(tag, sizeof tag, "3 collision vertex-vertex %.2f dt_stable", f);
    CHECK(bounded(tag, "max |E - E0| / E0 (K centred)", o.de_max, 0.01));
    CHECK_FALSE(o.error);
  }
  for (double f : {0.95, 1.05, 4.0}) {
    TwoFans T(100, M_PI / 24);
    Solver probe(T.M, T.S);
    SolverParams p(T.S);
    p.dt_override = f * probe.model().dt_stable;
    Solver sv(T.M, T.S, p);
    Energies E;
    const std::string msg = run_to_end(sv, &E);
    char tag[64];
    std::snprintf(tag, sizeof tag, "3 collision edge-edge %.2f dt_stable", f);
    std::printf("[stability %s] run(): %s\n", tag, msg.empty() ? "completed" : msg.c_str());
    if (f < 2) {
      // stable; at omega dt near 2 the flat contact's onset and release cost
      // up to a fifth of the energy (18 % at 0.95, 0.6 % at 1.05: not smooth
      // in dt, docs/verification.md case 4), an unstable one multiplies it
      REQUIRE(msg.empty());
      CHECK(bounded(tag, "|E_end / E0 - 1|",
                    std::fabs((E.kinetic + E.elastic + E.contact) / E.initial - 1), 0.3));
    } else {
      CHECK_THAT(msg,
                 Catch::Contains("energy book does not close") && Catch::Contains("time step"));
    }
  }
}

// ---- 4 ------------------------------------------------------------------------
// 20 % of a radius is refused at construction (std::invalid_argument, exit 2
// from the CLI); 0.1 % of a radius is accepted, its contact energy is part of
// the initial energy, and the disks are pushed apart.
TEST_CASE("stability 4: an initial overlap of 20 % of a radius is refused; 0.1 % is pushed apart",
          "[stability][overlap]") {
  {
    TwoFans T(100, 0, -0.2e-3, 0);
    std::string msg;
    try {
      Solver sv(T.M, T.S);
    } catch (const std::invalid_argument& e) {
      msg = e.what();
    }
    std::printf("[stability 4 overlap 0.2 r] %s\n", msg.c_str());
    CHECK_THAT(msg, Catch::Contains("initial overlap") && Catch::Contains("body a") &&
                        Catch::Contains("body b") && Catch::Contains("move the bodies apart"));
  }
  {
    TwoFans T(100, 0, -0.001e-3, 0);
    Solver sv(T.M, T.S);
    const double ec = sv.state().book.contact0;
    const auto o = stab::drive(sv, long(4e-5 / sv.dt()), 1);
    INFO(o.msg);
    REQUIRE_FALSE(o.error);
    double va = 0, vb = 0, ma = 0;
    for (int32_t i : T.M.node_sets.at("a.all")) {
      va += sv.model().mass[i] * sv.state().vx[i];
      ma += sv.model().mass[i];
    }
    for (int32_t i : T.M.node_sets.at("b.all"))
      vb += sv.model().mass[i] * sv.state().vx[i];
    const auto E = sv.energies();
    figure("4 overlap 0.001 r", "released contact energy [J/m]", ec, "");
    figure("4 overlap 0.001 r", "separation speed [m/s]", (vb - va) / ma, "> 0");
    figure("4 overlap 0.001 r", "translational KE after / released energy",
           0.5 * ma * 2 * std::pow(0.5 * (vb - va) / ma, 2) / ec, "");
    CHECK(bounded("4 overlap 0.001 r", "max |E - E0| / E0 (K centred)", o.de_max, 0.05));
    figure("4 overlap 0.001 r", "E_end / E0 - 1 (K at the half step)",
           (E.kinetic + E.elastic + E.contact) / ec - 1, "");
    CHECK(ec > 0);
    CHECK((vb - va) / ma > 0);
  }
}

// ---- 5 ------------------------------------------------------------------------
// A 24-fan disk at 5 m/s onto a block meshed into slivers: the element
// estimate follows the sliver's smallest altitude (dt_element c_p / h_min =
// 0.82, the lumped CST's value), and the impact stays within 1 %.
TEST_CASE("stability 5: slivers of aspect ratio 20: stable, energy within 1 %",
          "[stability][sliver]") {
  mesh::Mesh M;
  auto S = test::bodies_scene();
  S.run.threads = 1;
  // 10 x 1 mm in 5 x 10 cells: 2 mm x 0.1 mm cells, triangles of aspect 20
  test::add_rect(M, S, "sliver", 0, 0, 10e-3, 1e-3, 5, 10);
  test::add_fan(M, S, "grain", 5e-3, 1e-3 + 1e-3 + 10e-6, 1e-3);
  S.bodies[1].velocity = {0, -5};
  Solver sv(M, S);
  double hmin = 1e300, amax = 0;
  for (std::size_t e = 0; e < sv.model().ne; ++e) {
    hmin = std::min(hmin, sv.model().eh[e]);
    const int32_t* t = &sv.model().tri[3 * e];
    double L = 0;
    for (int k = 0; k < 3; ++k)
      L = std::max(L, std::hypot(M.x[t[k]] - M.x[t[(k + 1) % 3]], M.y[t[k]] - M.y[t[(k + 1) % 3]]));
    amax = std::max(amax, L / sv.model().eh[e]);
  }
  const double E = 1e9, nu = 0.25, rho = 2500;
  const double cp = std::sqrt(E * (1 - nu) / ((1 + nu) * (1 - 2 * nu) * rho));
  figure("5 sliver", "largest aspect ratio (longest edge / smallest altitude)", amax, "");
  figure("5 sliver", "dt_element c_p / h_min", sv.model().dt_element * cp / hmin, "");
  const auto o = stab::drive(sv, long(6e-5 / sv.dt()), 1);
  INFO(o.msg);
  figure("5 sliver", "steps", double(o.steps), "");
  CHECK(bounded("5 sliver", "max |E - E0| / E0 (K centred)", o.de_max, 0.01));
  CHECK_FALSE(o.error);
  CHECK(amax > 19.9);
}

// ---- 6 ------------------------------------------------------------------------
// 1e6 steps (about 11 turns at 1000 rad/s, rim speed 1 m/s) of a free 24-fan
// disk: leapfrog is symplectic, so the energy error must not drift.
TEST_CASE("stability 6: a free spinning undamped disk, 1e6 steps: energy drift below 1e-6",
          "[stability][spin]") {
  mesh::Mesh M;
  auto S = test::bodies_scene();
  S.run.threads = 1;
  test::add_fan(M, S, "d", 0, 0, 1e-3);
  S.bodies[0].angular_velocity = 1000;
  Solver sv(M, S);
  const long n = 1000000;
  const auto t0 = std::chrono::steady_clock::now();
  const auto o = stab::drive(sv, n, 10000);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  figure("6 spin", "steps", double(o.steps), "");
  figure("6 spin", "wall [s]", wall, "");
  figure("6 spin", "turns", 1000 * sv.t() / (2 * M_PI), "");
  CHECK(bounded("6 spin", "max |E - E0| / E0 (K centred, every 1e4 steps)", o.de_max, 1e-6));
  figure("6 spin", "E_end / E0 - 1", o.de_end, "");
  CHECK_FALSE(o.error);
}

// ---- 7 ------------------------------------------------------------------------
// tiny.toml with drive.normal_stress x 10 (280 kPa), consolidation only:
// stable, no inverted element (min J > 0.9), KE below 20 % of the work, energy
// book closed to 1e-3 of the work.
TEST_CASE("stability 7: tiny.toml consolidated under 10 x its normal stress: stable",
          "[stability][pack]") {
  auto s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  s.drive.normal_stress *= 10;
  Built B(s);
  Solver sv(B.built.mesh, B.scene);
  RunOptions o;
  o.progress = false;
  o.stop_at_shear = true;
  double ke_max = 0, jmin = 1e300;
  o.on_sample = [&](const Solver& v) { ke_max = std::max(ke_max, v.energies().kinetic); };
  std::string msg;
  RunSummary r;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    r = sv.run(o);
  } catch (const SolverError& e) {
    msg = e.what();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (std::size_t e = 0; e < sv.model().ne; ++e) {
    const int32_t* t = &sv.model().tri[3 * e];
    const double a = sv.state().x[t[1]] - sv.state().x[t[0]],
                 b = sv.state().x[t[2]] - sv.state().x[t[0]],
                 c = sv.state().y[t[1]] - sv.state().y[t[0]],
                 d = sv.state().y[t[2]] - sv.state().y[t[0]];
    jmin = std::min(jmin, (a * d - b * c) / (2 * sv.model().ref[e].area));
  }
  const auto E = sv.energies();
  std::printf("[stability 7 tiny x10] %s\n", msg.empty() ? "consolidated" : msg.c_str());
  figure("7 tiny x10", "steps", double(r.steps), "");
  figure("7 tiny x10", "wall [s]", wall, "");
  figure("7 tiny x10", "t settled [s]", sv.t(), "");
  figure("7 tiny x10", "min J", jmin, "");
  figure("7 tiny x10", "max KE / work", ke_max / (E.boundary_work + E.initial), "");
  CHECK(bounded("7 tiny x10", "|energy residual| / work",
                std::fabs(E.residual()) / (E.boundary_work + E.initial), 1e-3));
  CHECK(msg.empty());
  // settled by the criterion (kinetic energy and normal force), not by the cap
  CHECK(r.t_shear_start > 0);
  CHECK(r.t_shear_start < s.drive.consolidation_time);
  CHECK(jmin > 0.9);
  CHECK(ke_max < 0.2 * (E.boundary_work + E.initial));
}

// ---- finding 1 -------------------------------------------------------------------
// docs/verification.md finding 1: edge on edge at alpha = 100 the old
// per-element estimate's step (6.98e-8 s at dt_safety 0.5) tripled the energy
// and finished silently. At the static bound's step it runs; at the old step
// the residual guard (guards.hpp) stops it, and with the guards off the
// growth check of undriven scenes does.
TEST_CASE("stability finding 1: edge on edge at alpha = 100: runs at the bound's step, stops "
          "with a clear error at the old estimate's",
          "[stability][finding1]") {
  TwoFans T(100, M_PI / 24);
  {
    Solver sv(T.M, T.S);
    Energies E;
    const std::string msg = run_to_end(sv, &E);
    std::printf("[stability finding 1] default step %.3g s, run(): %s\n", sv.dt(),
                msg.empty() ? "completed" : msg.c_str());
    REQUIRE(msg.empty());
    CHECK(bounded("finding 1", "|E_end / E0 - 1| at the default step",
                  std::fabs((E.kinetic + E.elastic + E.contact) / E.initial - 1), 0.1));
  }
  const double dt_old = 6.98e-8; // the old estimate's step for this scene
  Energies E;
  SolverParams p0(T.S);
  p0.dt_override = dt_old;
  Solver sv(T.M, T.S, p0);
  const std::string msg = run_to_end(sv, &E);
  std::printf("[stability finding 1] old step, run(): %s\n",
              msg.empty() ? "completed" : msg.c_str());
  CHECK_THAT(msg, Catch::Contains("energy book does not close") && Catch::Contains("time step"));
  // with the guards off, the growth check of undriven scenes stops it
  SolverParams q(T.S);
  q.guards = GuardParams{};
  q.dt_override = dt_old;
  Solver sv1(T.M, T.S, q);
  const std::string msg1 = run_to_end(sv1, &E);
  std::printf("[stability finding 1] old step, guards off, run(): %s\n",
              msg1.empty() ? "completed" : msg1.c_str());
  CHECK_THAT(msg1, Catch::Contains("energy grew without work input") && Catch::Contains("1.5") &&
                       Catch::Contains("time step"));
  // the same run with the general factor completes with about 3 E0: the
  // figure that was silent garbage
  SolverParams p(T.S);
  p.guards = GuardParams{};
  p.undriven_growth_factor = 1e30;
  p.dt_override = dt_old;
  Solver sv2(T.M, T.S, p);
  const std::string msg2 = run_to_end(sv2, &E);
  if (msg2.empty())
    figure("finding 1", "old step, with the general factor 10: E_end / E0",
           (E.kinetic + E.elastic + E.contact) / E.initial, "");
}
