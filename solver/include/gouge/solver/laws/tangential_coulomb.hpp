// Tangential law "coulomb": an elastic-plastic spring k_t = ratio p on the
// tangential slip, capped at mu f_n (Coulomb); the history is the spring
// force. Stored energy f_t^2 / (2 k_t); the rest of the friction force's work
// is dissipated. mu is friction_block when one side is a formation block,
// else friction_grain.
#pragma once

#include "gouge/solver/laws/pair_props.hpp"

#include <cmath>

namespace gouge::solver::laws {

struct CoulombSpring {
  static constexpr const char* name = "coulomb";
  static constexpr int history = 1; ///< the spring force f_t [N/m]
  struct Params {
    double kt; ///< tangential spring [Pa]
    double mu; ///< Coulomb coefficient [-]
  };
  static Params params(const PairProps& q, double p) {
    return {q.settings->tangential_ratio * p,
            q.formation ? q.settings->friction_block : q.settings->friction_grain};
  }
  /// New history and force from the old history and the tangential velocity
  /// vt over dt under the normal force fn >= 0; returns the force.
  static double update(const double* h_old, double* h_new, double vt, double fn, double dt,
                       const Params& P, bool& sliding) {
    const double trial = h_old[0] - P.kt * vt * dt;
    const double cap = P.mu * fn;
    double ft = trial;
    sliding = false;
    if (std::fabs(trial) > cap) {
      ft = trial > 0 ? cap : -cap;
      sliding = true;
    }
    h_new[0] = ft;
    return ft;
  }
  /// Energy stored in the history [J/m] (released as friction when the pair parts).
  static double stored(const double* h, const Params& P) {
    return P.kt > 0 ? 0.5 * h[0] * h[0] / P.kt : 0;
  }
  /// stored(h_new) - stored(h_old), in one rounding.
  static double stored_change(const double* h_new, const double* h_old, const Params& P) {
    return P.kt > 0 ? 0.5 * (h_new[0] * h_new[0] - h_old[0] * h_old[0]) / P.kt : 0;
  }
};

} // namespace gouge::solver::laws
