// Figures derived from one material (scene.hpp).
#include "gouge/scene/scene.hpp"

#include <cmath>

namespace gouge::scene {

WaveSpeeds wave_speeds(const Material& m, double mass_scaling) {
  const double E = m.youngs_modulus, nu = m.poisson_ratio, rho = m.density * mass_scaling;
  if (!(rho > 0)) return {};
  // Isotropic elasticity in plane strain: lambda + 2 mu is the P-wave
  // (constrained) modulus, mu the shear modulus.
  const double lambda = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  return {std::sqrt((lambda + 2 * mu) / rho), std::sqrt(mu / rho)};
}

} // namespace gouge::scene
