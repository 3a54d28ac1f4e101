// The run guards (guards.hpp; docs/verification.md, "Run guards"), each
// provoked on purpose: once on a crafted state through the Guards class, so
// that the threshold itself is tested, and once end to end through
// Solver::run(), so that a real failure of its kind stops the run with its
// message. tests/cli/guard_run.sh checks the exit code and the files.
#include "stability.hpp"

#include "gouge/solver/guards.hpp"

#include <catch2/catch.hpp>

#include <limits>
#include <string>

using namespace gouge;
using namespace gouge::solver;

namespace {

/// Two 24-fan disks r = 1 mm with flat rim edges facing; b's centre x offset
/// 2 r cos(pi/24) + gap (a negative gap overlaps them).
struct Fans {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene();
  explicit Fans(double gap = 10e-6, double v = 1, double alpha = 100) {
    const double r = 1e-3, rot = M_PI / 24;
    S.contact.penalty_factor = alpha;
    test::add_fan(M, S, "a", 0, 0, r, 24, rot);
    test::add_fan(M, S, "b", 2 * r * std::cos(rot) + gap, 0, r, 24, rot);
    S.bodies[0].velocity = {v, 0};
    S.bodies[1].velocity = {-v, 0};
    S.run.duration = 4e-5;
    S.run.threads = 1;
  }
};

std::string run_msg(Solver& sv) {
  RunOptions o;
  o.progress = false;
  try {
    sv.run(o);
  } catch (const SolverError& e) {
    return e.what();
  }
  return "";
}

std::string guard_msg(const std::function<void()>& f) {
  try {
    f();
  } catch (const SolverError& e) {
    return e.what();
  }
  return "";
}

} // namespace

// ---- the thresholds, on crafted states ---------------------------------------------

TEST_CASE("guards: the dissipation guard fires past C_d (omega dt)^2 E_scale, not below",
          "[stability][guards]") {
  Fans T;
  Solver sv(T.M, T.S);
  const Model& M = sv.model();
  State S = sv.state();
  S.book.friction = S.book.damping = 1e-3;
  Guards g(M, S);
  const double tol = M.prm.guards.dissipation * g.omega_dt() * Guards::energy_scale(S);
  REQUIRE(tol > 0);
  S.book.friction -= 0.9 * tol; // within the tolerance: an O(dt^2) wobble
  CHECK(guard_msg([&] { g.after_step(M, S); }).empty());
  S.book.friction -= 0.2 * tol; // 1.1 x below the maximum
  const std::string f = guard_msg([&] { g.after_step(M, S); });
  std::printf("[guards dissipation, crafted] %s\n", f.c_str());
  CHECK_THAT(f, Catch::Contains("energy created by friction") &&
                    Catch::Contains("solver.guard_dissipation") && Catch::Contains("step 0") &&
                    Catch::Contains("lower run.dt_safety"));
  State S2 = sv.state();
  S2.book.damping = 1e-3;
  Guards g2(M, S2);
  S2.book.damping -= 1.1 * tol;
  CHECK_THAT(guard_msg([&] { g2.after_step(M, S2); }),
             Catch::Contains("energy created by damping") &&
                 Catch::Contains("lower contact.normal_damping"));
  // off
  SolverParams p(T.S);
  p.guards.dissipation = 0;
  Solver off(T.M, T.S, p);
  State S3 = off.state();
  Guards g3(off.model(), S3);
  S3.book.friction = -1;
  CHECK(guard_msg([&] { g3.after_step(off.model(), S3); }).empty());
  CHECK(g3.report().friction_drop > 0);
}

TEST_CASE("guards: the residual guard fires past C (omega dt)^2 E_scale, not below",
          "[stability][guards]") {
  Fans T;
  Solver sv(T.M, T.S);
  const Model& M = sv.model();
  State S = sv.state();
  S.nstep = 10; // past the first step
  Guards g(M, S);
  Energies E = sv.energies();
  const double tol = M.prm.guards.residual * g.omega_dt() * Guards::energy_scale(S);
  REQUIRE(tol > 0);
  E.kinetic -= E.residual(); // the book closes exactly
  E.kinetic += 0.9 * tol;
  CHECK(guard_msg([&] { g.at_sample(M, S, E); }).empty());
  E.kinetic += 0.2 * tol;
  const std::string m = guard_msg([&] { g.at_sample(M, S, E); });
  std::printf("[guards residual, crafted] %s\n", m.c_str());
  CHECK_THAT(m, Catch::Contains("energy book does not close") &&
                    Catch::Contains("solver.guard_residual") && Catch::Contains("step 10") &&
                    Catch::Contains("lower run.dt_safety"));
}

TEST_CASE("guards: non-finite forces and energies are named", "[stability][guards]") {
  Fans T;
  Solver sv(T.M, T.S);
  const Model& M = sv.model();
  State S = sv.state();
  S.nstep = 7;
  Guards g(M, S);
  S.fy[30] = std::numeric_limits<double>::quiet_NaN();
  const std::string f = guard_msg([&] { g.scan(M, S); });
  std::printf("[guards NaN force, crafted] %s\n", f.c_str());
  CHECK_THAT(f, Catch::Contains("node 30") && Catch::Contains("body b") &&
                    Catch::Contains("non-finite force") && Catch::Contains("step 7"));
  Energies E = sv.energies();
  E.elastic = HUGE_VAL;
  CHECK_THAT(guard_msg([&] { g.at_sample(M, S, E); }),
             Catch::Contains("elastic energy is not finite"));
  S.fy[30] = 0;
  S.book.friction = std::numeric_limits<double>::quiet_NaN();
  CHECK_THAT(guard_msg([&] { g.after_step(M, S); }),
             Catch::Contains("friction dissipation is not finite"));
}

// Two fans overlapping flat on flat by d = frac h, h = r cos(pi/24) the
// wedges' altitude over their rims: a vertex of a's facing rim edge lies just
// outside b's facing wedge, in its neighbour, whose rim is turned by 15
// degrees: its depth there is d cos(pi/12), the deepest of the pair.
TEST_CASE("guards: penetration depth is the fraction of the partner's altitude; the guard fires "
          "past solver.guard_penetration",
          "[stability][guards]") {
  const double r = 1e-3, h = r * std::cos(M_PI / 24);
  for (double frac : {0.05, 0.3}) {
    Fans T(0, 0);
    Solver sv(T.M, T.S);
    std::vector<double> x = sv.state().x, y = sv.state().y;
    for (int32_t i : T.M.node_sets.at("b.all"))
      x[i] -= frac * h;
    sv.set_positions(x, y);
    sv.forces(); // the touching flags
    const Penetration P = deepest_penetration(sv.model(), sv.state(), boundary_edges(sv.model()));
    std::printf("[guards penetration] overlap %.3g h: measured depth %.6g of the altitude\n", frac,
                P.depth);
    CHECK(P.depth == Approx(frac * std::cos(M_PI / 12)).epsilon(1e-9));
    Guards g(sv.model(), sv.state());
    const std::string m = guard_msg([&] { g.scan(sv.model(), sv.state()); });
    if (frac < sv.model().prm.guards.penetration) {
      CHECK(m.empty());
    } else {
      std::printf("[guards penetration, crafted] %s\n", m.c_str());
      CHECK_THAT(m, Catch::Contains("penetration too deep") && Catch::Contains("body a") &&
                        Catch::Contains("body b") &&
                        Catch::Contains("raise contact.penalty_factor"));
    }
  }
}

// A periodic seam is not a boundary: tiny.toml's blocks are periodic.
TEST_CASE("guards: boundary edges exclude periodic seams", "[stability][guards]") {
  mesh::Mesh M;
  auto S = test::bodies_scene();
  test::add_rect(M, S, "r", 0, 0, 4e-3, 1e-3, 4, 1);
  Solver open(M, S);
  int n_open = 0;
  for (uint8_t b : boundary_edges(open.model()))
    n_open += __builtin_popcount(b);
  CHECK(n_open == 2 * 4 + 2 * 1); // the rectangle's perimeter in cell edges
  // the same rectangle periodic in x: its left and right edges are one seam
  M.periodic_x = true;
  M.period = 4e-3;
  const auto& L = M.node_sets.at("r.left");
  const auto& R = M.node_sets.at("r.right");
  for (std::size_t k = 0; k < L.size(); ++k)
    M.periodic_pairs.push_back({R[k], L[k]});
  Solver per(M, S);
  int n_per = 0;
  for (uint8_t b : boundary_edges(per.model()))
    n_per += __builtin_popcount(b);
  CHECK(n_per == 2 * 4);
}

// ---- end to end, through run() -------------------------------------------------------

// A fan at 20 m/s onto a block with a penalty 1000 times too soft: it sinks
// in without inverting an element, and the penetration guard stops it.
TEST_CASE("guards: a soft penalty lets a grain sink in: the penetration guard stops the run",
          "[stability][guards]") {
  mesh::Mesh M;
  auto S = test::bodies_scene();
  S.run.threads = 1;
  S.contact.penalty_factor = 0.01;
  test::add_rect(M, S, "block", 0, 0, 10e-3, 2e-3, 20, 4);
  test::add_fan(M, S, "grain", 5e-3, 2e-3 + 1e-3 + 10e-6, 1e-3);
  S.bodies[1].velocity = {0, -20};
  S.run.duration = 1e-4;
  Solver sv(M, S);
  const std::string m = run_msg(sv);
  std::printf("[guards penetration, run] %s\n", m.c_str());
  CHECK_THAT(m, Catch::Contains("penetration too deep") && Catch::Contains("body grain") &&
                    Catch::Contains("body block") && Catch::Contains("step "));
}

// Undamped, frictionless flat-on-flat collision at 4 x dt_stable, beyond the
// contact's exact limit (the static bound is 1.3-1.9x below it for two fans):
// the contact is unstable; with no dissipation terms the book's residual is
// where it shows.
TEST_CASE("guards: an unstable undamped collision: the residual guard stops the run",
          "[stability][guards]") {
  Fans T(10e-6, 1, 100);
  Solver probe(T.M, T.S);
  SolverParams p(T.S);
  p.dt_override = 4 * probe.model().dt_stable;
  Solver sv(T.M, T.S, p);
  const std::string m = run_msg(sv);
  std::printf("[guards residual, run] %s\n", m.c_str());
  CHECK_THAT(m, Catch::Contains("energy book does not close") && Catch::Contains("step "));
}

// A damped flat-on-flat collision at 4 x dt_stable with heavy damping: the
// dashpot, evaluated at v(t - dt/2), pumps energy in; its cumulative
// dissipation falls and the dissipation guard stops the run.
TEST_CASE("guards: an unstable damped collision: the dissipation guard stops the run",
          "[stability][guards]") {
  Fans T(10e-6, 1, 100);
  T.S.contact.normal_damping = 0.5;
  Solver probe(T.M, T.S);
  SolverParams p(T.S);
  p.dt_override = 4 * probe.model().dt_stable;
  Solver sv(T.M, T.S, p);
  const std::string m = run_msg(sv);
  std::printf("[guards dissipation, run] %s\n", m.c_str());
  CHECK_THAT(m, Catch::Contains("energy created by") && Catch::Contains("contact of element") &&
                    Catch::Contains("step "));
}

// A NaN external force on a fixed body's node: the node's velocity is
// prescribed, so the NaN shows only in its force (and the boundary work).
TEST_CASE("guards: a NaN force on a fixed node is named", "[stability][guards]") {
  mesh::Mesh M;
  auto S = test::bodies_scene();
  S.run.threads = 1;
  test::add_rect(M, S, "base", 0, 0, 4e-3, 1e-3, 4, 1, true);
  scene::Load l;
  l.nodes = "base.top";
  l.type = "force";
  l.value = {0, std::numeric_limits<double>::quiet_NaN()};
  l.time_function = "constant";
  l.components = {true, true};
  S.loads = {l};
  S.run.duration = 1e-5;
  Solver sv(M, S);
  const std::string m = run_msg(sv);
  std::printf("[guards NaN, run] %s\n", m.c_str());
  CHECK_THAT(m, (Catch::Contains("non-finite force") || Catch::Contains("not finite")) &&
                    Catch::Contains("body base") && Catch::Contains("step "));
}
