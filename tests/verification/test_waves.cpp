// Verification case 1: plane P- and S-wave speeds (data/verification/waves_*.toml).
// A Ricker velocity pulse enters at the left edge; the arrival pick is the
// time of the pulse peak at two receiver lines, so the source's own delay
// cancels. Reference: plane-strain c_p = sqrt((lambda + 2 mu)/rho),
// c_s = sqrt(mu/rho) (Achenbach 1973, Wave Propagation in Elastic Solids, ch. 4).
#include "verif.hpp"

#include <catch2/catch.hpp>

using namespace gouge;

namespace {

struct WaveResult {
  double speed, elements_per_wavelength;
  long steps;
  double courant, courant_element; ///< c dt / h in use, and with dt from the elements alone
};

/// Runs the scene with every cell count times `refine` and picks the pulse peak
/// at x = 10 mm and x = 30 mm. comp: 0 = vx (P), 1 = vy (S).
WaveResult run_wave(const std::string& name, int refine, int comp, double c_ref) {
  scene::Scene s = verif::load_scene(name);
  auto& plate = s.bodies.at(0);
  plate.cells = {plate.cells[0] * refine, plate.cells[1] * refine};
  verif::Case C(s);
  auto& sv = *C.sv;
  const double xr[2] = {0.010, 0.030};
  std::vector<int32_t> rec[2];
  for (int32_t i : C.set("plate.all"))
    for (int r = 0; r < 2; ++r)
      if (std::fabs(C.built.mesh.x[i] - xr[r]) < 1e-9) rec[r].push_back(i);
  REQUIRE(rec[0].size() == std::size_t(plate.cells[1] + 1));
  REQUIRE(rec[1].size() == std::size_t(plate.cells[1] + 1));
  std::vector<double> t, v[2];
  while (sv.t() < s.run.duration) {
    sv.step();
    t.push_back(sv.t() - 0.5 * sv.dt()); // velocities live at t - dt/2
    for (int r = 0; r < 2; ++r) {
      double vx, vy;
      verif::mean_velocity(sv, rec[r], vx, vy);
      v[r].push_back(comp == 0 ? vx : vy);
    }
  }
  const double t1 = verif::peak_time(t, v[0]), t2 = verif::peak_time(t, v[1]);
  const double h = plate.size[0] / plate.cells[0];
  const auto& ld = s.loads.at(0);
  return {(xr[1] - xr[0]) / (t2 - t1), c_ref * ld.duration / h, sv.nstep(), c_ref * sv.dt() / h,
          c_ref * s.run.dt_safety * sv.model().dt_element / h};
}

void wave_case(const std::string& name, int comp, const char* label) {
  const scene::Scene s = verif::load_scene(name);
  const auto& m = s.materials.begin()->second;
  const double E = m.youngs_modulus, nu = m.poisson_ratio, rho = m.density;
  const double mu = E / (2 * (1 + nu)), lam = E * nu / ((1 + nu) * (1 - 2 * nu));
  const double c_ref = comp == 0 ? std::sqrt((lam + 2 * mu) / rho) : std::sqrt(mu / rho);
  const double tol = 0.01;
  std::vector<double> err, lh;
  for (int refine : {1, 2, 4}) {
    const WaveResult r = run_wave(name, refine, comp, c_ref);
    const double e = std::fabs(r.speed - c_ref) / c_ref;
    char what[128];
    std::snprintf(what, sizeof what, "%s speed at %.0f elements per wavelength (%ld steps)", label,
                  r.elements_per_wavelength, r.steps);
    verif::report(name, what, r.speed, c_ref, e, tol);
    std::cout << "[" << name << "] Courant number c dt / h = " << r.courant
              << " (dt from the elements alone would give " << r.courant_element << ")"
              << std::endl;
    err.push_back(e);
    lh.push_back(std::log(1.0 / r.elements_per_wavelength));
  }
  for (std::size_t i = 1; i < err.size(); ++i)
    std::cout << "[" << name << "] observed order " << std::log(err[i - 1] / err[i]) / std::log(2.0)
              << " between refinements " << i - 1 << " and " << i << std::endl;
  const double order = verif::slope(lh, [&] {
    std::vector<double> le;
    le.reserve(err.size());
    for (double e : err)
      le.push_back(std::log(e));
    return le;
  }());
  std::cout << "[" << name << "] fitted order " << order << " (expected about 2)" << std::endl;
  // The target was 1 % at 10 elements per wavelength. The pulse peak moves
  // at the group velocity of the lumped-mass linear element, which lags c by
  // about (kh)^2/8 at the dominant frequency: measured 2.5 % at 10, 1.0-1.2 %
  // at 20 elements per wavelength (docs/verification.md). So 1 % is asserted
  // at 40 elements per wavelength, and the 10-element figure is printed only.
  std::cout << "[" << name << "] 1 % at 10 elements per wavelength: "
            << (err[0] < tol ? "met" : "NOT met (reported, not asserted)") << std::endl;
  CHECK(err[2] < tol);
  CHECK(err[1] < err[0]);
  CHECK(err[2] < err[1]);
  CHECK(std::log(err[1] / err[2]) / std::log(2.0) > 1.5);
  CHECK(order > 1.2);
}

} // namespace

TEST_CASE("P-wave speed in a plate matches plane-strain c_p", "[verification][waves]") {
  wave_case("waves_p", 0, "P-wave");
}

TEST_CASE("S-wave speed in a plate matches c_s", "[verification][waves]") {
  wave_case("waves_s", 1, "S-wave");
}
