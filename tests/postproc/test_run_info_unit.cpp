// The scene numbers the analyses use (postproc::run_info): wave speeds as the
// run sees them, which for a mass-scaled run means the scaled density for the
// grains and the blocks alike.
#include "gouge/postproc/run.hpp"
#include "gouge/scene/scene.hpp"

#include <catch2/catch.hpp>

#include <cmath>

using namespace gouge;

TEST_CASE("run_info: wave speeds include run.mass_scaling for grains and blocks", "[postproc]") {
  const char* base = R"(
[materials.grain]
density = 2500.0
youngs_modulus = 1e9
poisson_ratio = 0.25
[materials.formation_upper]
density = 2700.0
youngs_modulus = 2e9
poisson_ratio = 0.3
)";
  const auto s1 = scene::parse(base, "unscaled.toml");
  const auto i1 = postproc::run_info(s1.resolved_toml);
  const auto i4 = postproc::run_info(
      scene::parse(std::string(base) + "[run]\nmass_scaling = 4.0\n", "scaled.toml").resolved_toml);
  REQUIRE(i1.warnings.empty());
  REQUIRE(i4.warnings.empty());
  const auto up = scene::wave_speeds(s1.upper, 1), gr = scene::wave_speeds(s1.grain, 1);
  CHECK(i1.block_cs == Approx(up.cs).epsilon(1e-14));
  CHECK(i1.block_cp == Approx(up.cp).epsilon(1e-14));
  CHECK(i1.grain_cs() == Approx(gr.cs).epsilon(1e-14));
  // Four times the density: half the speed, in the blocks too.
  CHECK(i4.block_cs == Approx(up.cs / 2).epsilon(1e-14));
  CHECK(i4.block_cp == Approx(up.cp / 2).epsilon(1e-14));
  CHECK(i4.grain_cs() == Approx(gr.cs / 2).epsilon(1e-14));
  CHECK(i4.transit_time() == Approx(2 * i1.transit_time()).epsilon(1e-14));
}
