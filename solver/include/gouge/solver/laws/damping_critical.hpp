// Normal damping law "critical": a dashpot c_n = 2 xi sqrt(p m_eff) on the
// normal relative velocity at the contact point, m_eff = m_a m_b / (m_a + m_b)
// the two elements' masses; it may cancel the potential force but never
// pull (f_n + f_d >= 0).
#pragma once

#include "gouge/solver/laws/pair_props.hpp"

#include <cmath>

namespace gouge::solver::laws {

struct CriticalFractionDamping {
  static constexpr const char* name = "critical";
  struct Params {
    double cn; ///< [Pa s] force per length per m/s
  };
  static Params params(const PairProps& q, double p) {
    return {2 * q.settings->normal_damping * std::sqrt(p * q.m_a * q.m_b / (q.m_a + q.m_b))};
  }
  /// Damping force along n for normal velocity vn, given the potential force fnp >= 0.
  static double force(double vn, double fnp, const Params& P) {
    double fd = -P.cn * vn;
    if (fnp + fd < 0) fd = -fnp;
    return fd;
  }
};

} // namespace gouge::solver::laws
