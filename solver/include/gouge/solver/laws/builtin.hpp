// The contact laws gouge ships, by name (scene key contact.law).
#pragma once

#include "gouge/solver/contact_law.hpp"
#include "gouge/solver/laws/damping_critical.hpp"
#include "gouge/solver/laws/normal_munjiza.hpp"
#include "gouge/solver/laws/tangential_coulomb.hpp"

namespace gouge::solver::laws {

/// "munjiza": Munjiza potential + critical-fraction normal damping + Coulomb spring.
using Munjiza = ContactLaw<MunjizaPotential, CriticalFractionDamping, CoulombSpring>;

} // namespace gouge::solver::laws
