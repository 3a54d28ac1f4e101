// Verification case 7: the energy balance of a sheared gouge. Over a
// demo-like run (tiny.toml's cell with demo.toml's materials, contact and
// drive), the boundary work equals kinetic + elastic + contact + damping +
// friction dissipation within 1 % of the work, from t = 0 through
// consolidation and shear (the book: solver/README.md "Energy book").
#include "verif.hpp"

#include <catch2/catch.hpp>

using namespace gouge;

TEST_CASE("sheared gouge: boundary work = stored + dissipated within 1 %",
          "[verification][gouge_energy]") {
  scene::Scene s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  const scene::Scene demo = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/demo.toml");
  // demo's physics on tiny's cell (names of the materials stay tiny's)
  for (auto [dst, src] : {std::pair{&s.grain, &demo.grain}, std::pair{&s.upper, &demo.upper},
                          std::pair{&s.lower, &demo.lower}}) {
    const std::string name = dst->name;
    *dst = *src;
    dst->name = name;
  }
  s.contact = demo.contact;
  s.drive.velocity = demo.drive.velocity;
  s.drive.ramp_time = 1e-3;
  s.run.duration = 4e-3; // 40 um of slip after the ramp
  verif::Case C(s);
  auto& sv = *C.sv;
  solver::RunOptions o;
  o.progress = false;
  const auto r = sv.run(o);
  REQUIRE(r.t_shear_start > 0);
  const solver::Energies& E = r.energy;
  const double W = E.boundary_work + E.initial;
  const double stored = E.kinetic + E.elastic + E.contact, diss = E.damping + E.friction;
  std::printf("[gouge_energy] %ld steps, shear from %.4g s to %.4g s\n", r.steps, r.t_shear_start,
              r.t_end);
  std::printf("[gouge_energy] work %.6g J/m = kinetic %.4g + elastic %.4g + contact %.4g + "
              "damping %.4g + friction %.4g J/m\n",
              W, E.kinetic, E.elastic, E.contact, E.damping, E.friction);
  const double tol_book = 0.01; // of the boundary work
  CHECK(verif::report("gouge_energy", "stored + dissipated energy [J/m]", stored + diss, W,
                      std::fabs(W - stored - diss) / W, tol_book));
  CHECK(E.friction > 0.01 * W); // the shear stage really slid (a threshold, not a tolerance)
}
