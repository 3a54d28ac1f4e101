// The [solver] table of a scene reaches the solver, and SolverParams() carries
// the declared defaults (scene/src/schema.cpp is the only declaration).
#include "gouge/scene/scene.hpp"
#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>

TEST_CASE("the scene's [solver] table sets the solver parameters", "[solver][unit]") {
  auto s = gouge::scene::parse("[solver]\nparallel_min = 0\ncheck_interval = 7\n"
                               "contact_dt_min_altitude = true\nshear_damping = 12.5\n");
  gouge::solver::SolverParams p(s);
  CHECK(p.parallel_min == 0);
  CHECK(p.check_interval == 7);
  CHECK(p.contact_dt_min_altitude);
  CHECK(p.shear_damping == 12.5);
  gouge::solver::SolverParams d;
  CHECK(d.parallel_min == 8192);
  CHECK(d.check_interval == 50);
  CHECK(!d.contact_dt_min_altitude);
  CHECK(d.consolidation_damping == 0);
  CHECK(d.dt_override == 0);
  CHECK_THROWS_WITH(gouge::scene::parse("[solver]\ncheck_interval = 0\n"),
                    Catch::Contains("solver.check_interval") && Catch::Contains("[1, 1000000]"));
}
