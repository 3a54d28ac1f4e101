// Verification case 5: block on an incline (data/verification/incline.toml).
// Gravity is turned by theta instead of the geometry. Reference:
// a = g (sin theta - mu cos theta) when tan theta > mu, else the block sticks
// (Coulomb friction; any mechanics text). The acceleration is the slope of a least-squares line
// through the block's mean x-velocity over 5..20 ms.
#include "verif.hpp"

#include <catch2/catch.hpp>

using namespace gouge;

namespace {

// 1 % of the reference acceleration when sliding, of g sin theta when sticking
// (incline.toml, docs/verification.md).
constexpr double kTolAccel = 0.01;

double incline_accel(double theta, double mu_scene) {
  scene::Scene s = verif::load_scene("incline");
  const double g = std::hypot(s.gravity[0], s.gravity[1]);
  s.gravity = {g * std::sin(theta), -g * std::cos(theta)};
  s.contact.friction_grain = mu_scene;
  verif::Case C(s);
  auto& sv = *C.sv;
  const auto& B = C.set("block.all");
  std::vector<double> t, v;
  const double t_fit = 0.25 * s.run.duration;
  while (sv.t() < s.run.duration) {
    sv.step();
    if (sv.t() < t_fit) continue;
    double vx, vy;
    verif::mean_velocity(sv, B, vx, vy);
    t.push_back(sv.t() - 0.5 * sv.dt());
    v.push_back(vx);
  }
  return verif::slope(t, v);
}

} // namespace

TEST_CASE("block on an incline slides with a = g (sin - mu cos) and sticks when tan < mu",
          "[verification][friction]") {
  const scene::Scene s = verif::load_scene("incline");
  const double mu = s.contact.friction_grain;
  const double g = std::hypot(s.gravity[0], s.gravity[1]);
  const double theta_c = std::atan(mu), deg = M_PI / 180;
  for (double theta :
       {std::atan2(s.gravity[0], -s.gravity[1]), theta_c + 3 * deg, theta_c - 3 * deg}) {
    const double a = incline_accel(theta, mu);
    const double a_ref = g * (std::sin(theta) - mu * std::cos(theta));
    char tag[64];
    std::snprintf(tag, sizeof tag, "incline theta %.2f deg", theta / deg);
    if (a_ref > 0) {
      CHECK(verif::report(tag, "sliding acceleration [m/s^2]", a, a_ref,
                          std::fabs(a - a_ref) / a_ref, kTolAccel));
    } else {
      const double scale = g * std::sin(theta);
      CHECK(verif::report(tag, "sticking: |a| / (g sin theta)", std::fabs(a) / scale, 0,
                          std::fabs(a) / scale, kTolAccel));
    }
  }
}

// contact.friction_grain acts between every pair of bodies of a verification
// scene (friction_block is the grain-formation value and cannot be set there).
// This once failed: two rectangles slid with the default friction_block = 0.3.
TEST_CASE("friction_grain is the friction coefficient between two rectangles of a bodies scene",
          "[verification][friction]") {
  const double mu = 0.5, theta = 30 * M_PI / 180;
  const double g =
      std::hypot(verif::load_scene("incline").gravity[0], verif::load_scene("incline").gravity[1]);
  const double a = incline_accel(theta, mu);
  const double a_ref = g * (std::sin(theta) - mu * std::cos(theta));
  CHECK(verif::report("incline mu 0.5", "sliding acceleration [m/s^2]", a, a_ref,
                      std::fabs(a - a_ref) / a_ref, kTolAccel));
}
