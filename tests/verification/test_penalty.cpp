// Verification case 6: penetration against the penalty factor
// (data/verification/penalty.toml). Reference: d = sigma h / p, p = alpha E
// (Munjiza 2004, The Combined Finite-Discrete Element Method, ch. 2), so the penetration falls as
// 1/alpha.
#include "verif.hpp"

#include <catch2/catch.hpp>

using namespace gouge;

namespace {

double penetration(double alpha) {
  scene::Scene s = verif::load_scene("penalty");
  s.contact.penalty_factor = alpha;
  solver::SolverParams p;
  p.consolidation_damping = 5e4; // mass-proportional damping [1/s] (see the scene header)
  verif::Case C(s, p);
  auto& sv = *C.sv;
  const auto& bottom = C.set("block.bottom");
  const double t_avg = s.run.duration - 0.5e-3;
  double d = 0, n = 0;
  while (sv.t() < s.run.duration) {
    sv.step();
    if (sv.t() < t_avg) continue;
    double y = 0;
    for (int32_t i : bottom)
      y += sv.state().y[i];
    d += -y / double(bottom.size());
    n += 1;
  }
  return d / n;
}

} // namespace

TEST_CASE("penetration falls as 1/alpha", "[verification][penalty]") {
  const scene::Scene s = verif::load_scene("penalty");
  const auto& blk = s.bodies.at(1);
  const double E = s.materials.at(blk.material).youngs_modulus;
  const double sigma = std::fabs(s.loads.at(0).value[1]) / blk.size[0];
  const double h = blk.size[1] / blk.cells[1];
  std::vector<double> la, ld;
  for (double alpha : {10.0, 100.0, 1000.0}) {
    const double d = penetration(alpha);
    char tag[64];
    std::snprintf(tag, sizeof tag, "penalty alpha %g", alpha);
    verif::figure(tag, "penetration d [m]", d, sigma * h / (alpha * E));
    verif::figure(tag, "d p / (sigma h)", d * alpha * E / (sigma * h), 1);
    REQUIRE(d > 0);
    la.push_back(std::log(alpha));
    ld.push_back(std::log(d));
  }
  const double k = verif::slope(la, ld);
  const double tol_slope = 0.02;
  CHECK(verif::report("penalty", "log-log slope of d against alpha", k, -1, std::fabs(k + 1),
                      tol_slope));
}
