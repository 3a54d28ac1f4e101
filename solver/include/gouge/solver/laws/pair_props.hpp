// What a contact law may know about one candidate pair when it sets its
// per-pair constants (at each rebuild of the contact list).
#pragma once

#include "gouge/solver/model.hpp"

namespace gouge::solver::laws {

struct PairProps {
  double E_a, E_b; ///< Young's moduli of the two elements [Pa]
  double m_a, m_b; ///< element masses rho A (with mass scaling) [kg/m]
  bool formation;  ///< one side is a formation block
  const ContactSettings* settings;
};

} // namespace gouge::solver::laws
