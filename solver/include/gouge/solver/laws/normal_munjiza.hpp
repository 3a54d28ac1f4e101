// Normal contact law "munjiza": Munjiza's potential contact of two triangles
// (contact.hpp: f = p Int (grad phi_c - grad phi_t) dA, Munjiza 2004,
// sec. 2.4-2.6), with the penalty p = alpha min(E_a, E_b).
#pragma once

#include "gouge/solver/contact.hpp"
#include "gouge/solver/laws/pair_props.hpp"

#include <algorithm>

namespace gouge::solver::laws {

struct MunjizaPotential {
  static constexpr const char* name = "munjiza";
  struct Params {
    double p; ///< normal penalty [Pa]
  };
  static Params params(const PairProps& q) {
    return {q.settings->penalty_factor * std::min(q.E_a, q.E_b)};
  }
  /// The stiffness the damping and tangential laws scale with [Pa].
  static double stiffness(const Params& P) { return P.p; }
  /// Conservative force on the 6 nodes (c then t) and the contact point;
  /// false when the triangles do not overlap.
  static bool force(const double cx[3], const double cy[3], const double tx[3], const double ty[3],
                    const Params& P, double f[12], double& px, double& py) {
    return potential_force(cx, cy, tx, ty, P.p, f, &px, &py);
  }
  /// The same, with the pair's tangent stiffness tensor K [Pa] (contact.hpp).
  static bool force_k(const double cx[3], const double cy[3], const double tx[3],
                      const double ty[3], const Params& P, double f[12], double& px, double& py,
                      double K[4]) {
    return potential_force(cx, cy, tx, ty, P.p, f, &px, &py, K);
  }
  /// Stored energy [J/m]; minus its gradient is `force`.
  static double energy(const double cx[3], const double cy[3], const double tx[3],
                       const double ty[3], const Params& P) {
    return potential_energy(cx, cy, tx, ty, P.p);
  }
};

} // namespace gouge::solver::laws
