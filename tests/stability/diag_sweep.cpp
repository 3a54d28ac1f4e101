// Hidden diagnostics ("[.diag]"): dt sweeps behind the figures in
// docs/verification.md, "Stability suite". Run with
//   build-stab/tests/stability/test_stability "[.diag]" -s
#include "stability.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"

using namespace gouge;
using namespace gouge::solver;

TEST_CASE("diag: collision dt sweep", "[.diag]") {
  for (double rot : {0.0, M_PI / 24})
    for (double alpha : {100.0, 1000.0})
      for (double f : {0.2, 0.3, 0.4, 0.45, 0.5, 0.6, 0.8, 1.0, 1.5}) {
        mesh::Mesh M;
        auto S = test::bodies_scene();
        S.contact.penalty_factor = alpha;
        const double r = 1e-3;
        test::add_fan(M, S, "a", 0, 0, r, 24, rot);
        test::add_fan(M, S, "b", 2 * r * std::cos(rot) + 10e-6, 0, r, 24, rot);
        S.bodies[0].velocity = {1, 0};
        S.bodies[1].velocity = {-1, 0};
        Solver probe(M, S);
        SolverParams p;
        p.dt_override = f * probe.model().dt_stable;
        Solver sv(M, S, p);
        const auto o = stab::drive(sv, long(4e-5 / p.dt_override), 1);
        std::printf("rot %.3f alpha %g f %.2f: dt %.3g, %s, max|dE|/E0 %.3g, end %.3g %s\n", rot,
                    alpha, f, p.dt_override, o.error ? "ERROR" : "ok", o.de_max, o.de_end,
                    o.error ? o.msg.substr(0, 60).c_str() : "");
      }
}

TEST_CASE("diag: block on block face-on dt sweep", "[.diag]") {
  for (double f : {0.2, 0.3, 0.4, 0.45, 0.5, 0.6, 0.8, 1.0}) {
    mesh::Mesh M;
    auto S = test::bodies_scene();
    test::add_rect(M, S, "a", 0, 0, 4e-3, 2e-3, 4, 2);
    test::add_rect(M, S, "b", 0, 2e-3 + 10e-6, 4e-3, 2e-3, 4, 2);
    S.bodies[0].velocity = {0, 1};
    S.bodies[1].velocity = {0, -1};
    Solver probe(M, S);
    SolverParams p;
    p.dt_override = f * probe.model().dt_stable;
    Solver sv(M, S, p);
    const auto o = stab::drive(sv, long(4e-5 / p.dt_override), 1);
    std::printf("blocks f %.2f: dt %.3g, %s, max|dE|/E0 %.3g, end %.3g %s\n", f, p.dt_override,
                o.error ? "ERROR" : "ok", o.de_max, o.de_end,
                o.error ? o.msg.substr(0, 60).c_str() : "");
  }
}

TEST_CASE("diag: the initial-overlap check accepts the shipped gouge scenes", "[.diag][scenes]") {
  for (const char* n : {"tiny", "demo"}) {
    auto s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/" + n + ".toml");
    const auto b = mesh::build_mesh(s);
    Solver sv(b.mesh, s);
    std::printf("%s: %zu elements, initial contact energy %.3g J/m, dt %.3g s\n", n, sv.model().ne,
                sv.state().book.contact0, sv.dt());
  }
}
