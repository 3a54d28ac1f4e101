// Verification case: slide-to-roll (data/verification/rolling.toml). A disk
// launched at v0 without spin on a frictional floor slides, decelerating at
// mu g while friction spins it up, until its contact point stops slipping:
//   t_roll = v0 / (mu g (1 + m h^2 / I)),  v_roll = v0 / (1 + I / (m h^2)),
// I the polar moment of the meshed n-gon, I = m r^2 (2 + cos(2 pi / n)) / 6,
// and h = r cos(pi / n) its inradius (it rolls on its edges). The standard
// lumping gives a 24-fan I = (2/3) m r^2; "inertia" keeps the polygon's.
#include "verif.hpp"

#include <catch2/catch.hpp>

using namespace gouge;

namespace {

struct Roll {
  double t_roll = -1, v_roll = 0; ///< first time the slip falls below 1 % of v0
  double t_touch = -1;            ///< first contact
  double I_lumped = 0, m = 0;     ///< of the disk's lumped masses about its centroid
  long steps = 0;
};

Roll roll(const std::string& pattern, int triangles, const std::string& lumping, int n_rim) {
  scene::Scene s = verif::load_scene("rolling");
  scene::BodySpec& d = s.bodies[1];
  d.pattern = pattern;
  d.triangles = triangles;
  d.mass_lumping = lumping;
  // a rim edge down (n_rim divisible by 4), 10 nm clear of the floor
  d.rotation = M_PI / n_rim;
  d.center[1] = d.radius * std::cos(M_PI / n_rim) + 1e-8;
  verif::Case C(s);
  auto& sv = *C.sv;
  const auto& D = C.set("disk.all");
  const double v0 = d.velocity[0];
  Roll out;
  const auto& mass = sv.model().mass;
  while (sv.t() < s.run.duration) {
    sv.step();
    if (out.t_touch < 0 && !sv.state().grains.fn.empty()) out.t_touch = sv.t();
    if (out.t_touch < 0) continue;
    double m = 0, cx = 0, cy = 0, vx = 0, vy = 0;
    for (int32_t i : D) {
      m += mass[i];
      cx += mass[i] * sv.state().x[i];
      cy += mass[i] * sv.state().y[i];
      vx += mass[i] * sv.state().vx[i];
      vy += mass[i] * sv.state().vy[i];
    }
    cx /= m;
    cy /= m;
    vx /= m;
    vy /= m;
    double L = 0, I = 0;
    for (int32_t i : D) {
      const double rx = sv.state().x[i] - cx, ry = sv.state().y[i] - cy;
      L += mass[i] * (rx * (sv.state().vy[i] - vy) - ry * (sv.state().vx[i] - vx));
      I += mass[i] * (rx * rx + ry * ry);
    }
    const double w = L / I;
    const double slip = vx + w * cy; // the floor's face is y = 0
    if (slip < 0.01 * v0) {
      out.t_roll = sv.t() - out.t_touch;
      out.v_roll = vx;
      out.I_lumped = I;
      out.m = m;
      break;
    }
  }
  out.steps = sv.nstep();
  return out;
}

/// Runs one case, prints its figures (asserted within 3 % when `asserted`)
/// and returns the relative errors of v_roll and t_roll.
std::pair<double, double> check_roll(const std::string& pattern, int triangles,
                                     const std::string& lumping, int n_rim, bool asserted) {
  const scene::Scene s = verif::load_scene("rolling");
  const double r = s.bodies[1].radius, v0 = s.bodies[1].velocity[0];
  const double mu = s.contact.friction_grain, g = -s.gravity[1];
  const double Ir = (2 + std::cos(2 * M_PI / n_rim)) / 6; // I / (m r^2) of the n-gon
  const double h = r * std::cos(M_PI / n_rim);
  const double q = Ir * r * r / (h * h); // I / (m h^2)
  const double t_ref = v0 / (mu * g * (1 + 1 / q)), v_ref = v0 / (1 + q);
  const Roll R = roll(pattern, triangles, lumping, n_rim);
  char tag[96];
  std::snprintf(tag, sizeof tag, "rolling %s %d %s", pattern.c_str(), triangles, lumping.c_str());
  REQUIRE(R.t_touch >= 0);
  REQUIRE(R.t_roll > 0);
  std::cout << "[" << tag << "] " << R.steps << " steps; lumped I / (m r^2) "
            << R.I_lumped / (R.m * r * r) << ", polygon's " << Ir << std::endl;
  const double ev = std::fabs(R.v_roll - v_ref) / v_ref, et = std::fabs(R.t_roll - t_ref) / t_ref;
  if (asserted) {
    CHECK(verif::report(tag, "rolling speed v_roll [m/s]", R.v_roll, v_ref, ev, 0.03));
    CHECK(verif::report(tag, "time to roll t_roll [s]", R.t_roll, t_ref, et, 0.03));
  } else {
    verif::figure(tag, "rolling speed v_roll [m/s]", R.v_roll, v_ref);
    verif::figure(tag, "time to roll t_roll [s]", R.t_roll, t_ref);
  }
  return {ev, et};
}

} // namespace

// A 96-gon rolls like a disk to well under 1 %: the case isolates the lumping.
TEST_CASE("slide to roll: a 96-triangle fan with inertia-preserving lumping",
          "[verification][rolling]") {
  check_roll("fan", 96, "inertia", 96, true);
  check_roll("fan", 96, "standard", 96, false);
}

// A 24-gon is not a disk: under a friction torque it tips onto its leading
// vertex, where the normal force has a lever arm of up to r sin(pi / n)
// against the spin-up (0.13 r against mu h = 0.3 r here): a rolling
// resistance the disk formula lacks, whatever the lumping. The 48-gon rim of
// the ring has half of it. These are figures; the lumping must still bring
// the 24-fan closer to the reference than the standard lumping does.
TEST_CASE("slide to roll: the 24-triangle fan and the 384-triangle ring (figures)",
          "[verification][rolling]") {
  const auto std24 = check_roll("fan", 24, "standard", 24, false);
  const auto in24 = check_roll("fan", 24, "inertia", 24, false);
  check_roll("ring", 384, "standard", 48, false);
  check_roll("ring", 384, "inertia", 48, false);
  CHECK(in24.first < std24.first);
  CHECK(in24.second < std24.second);
}
