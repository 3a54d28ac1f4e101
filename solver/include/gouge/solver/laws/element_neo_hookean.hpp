// Element law "neo_hookean": the plane-strain compressible neo-Hookean CST
// with Kelvin-Voigt viscosity (cst.hpp: sigma = mu/J (B - I) + lambda ln(J)/J I
// + k_s D; Munjiza 2004, sec. 4.2-4.3). It declares its per-element
// constants (from the body's material), its stress and forces, its stored
// energy and its dissipated power (CstOut::visc_power); it has no history.
#pragma once

#include "gouge/scene/scene.hpp"
#include "gouge/solver/cst.hpp"

#include <cmath>

namespace gouge::solver::laws {

struct NeoHookeanKelvinVoigt {
  static constexpr const char* name = "neo_hookean";
  struct Params {
    double mu;  ///< shear modulus [Pa]
    double lam; ///< Lame's first constant [Pa]
    double ks;  ///< viscosity [Pa s]
  };
  /// Constants of an element of material `m` with smallest altitude h [m] and
  /// density rho [kg/m^3] (mass scaling included): k_s = 2 h xi sqrt(E rho),
  /// xi the material's damping fraction (Munjiza 2004, eq. 4.76).
  static Params params(const scene::Material& m, double h, double rho) {
    const double E = m.youngs_modulus, nu = m.poisson_ratio;
    return {E / (2 * (1 + nu)), E * nu / ((1 + nu) * (1 - 2 * nu)),
            2 * h * m.damping * std::sqrt(E * rho)};
  }
  static void eval(const double x[3], const double y[3], const double vx[3], const double vy[3],
                   const CstRef& r, const Params& P, CstOut& o) {
    cst_eval(x, y, vx, vy, r, P.mu, P.lam, P.ks, o);
  }
  static double energy(const double x[3], const double y[3], const CstRef& r, const Params& P) {
    return cst_energy(x, y, r, P.mu, P.lam);
  }
};

} // namespace gouge::solver::laws
