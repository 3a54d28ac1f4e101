// The contact laws gouge ships, by name (scene key contact.law).
#pragma once

#include "gouge/solver/contact_law.hpp"
#include "gouge/solver/laws/damping_critical.hpp"
#include "gouge/solver/laws/normal_munjiza.hpp"
#include "gouge/solver/laws/tangential_coulomb.hpp"

namespace gouge::solver::laws {

/// "pair": Munjiza potential + normal damping + Coulomb spring on every
/// triangle pair. (The default, "grain", clusters the pairs: grain_contact.hpp.)
using Munjiza = ContactLaw<MunjizaPotential, CriticalFractionDamping, CoulombSpring>;

} // namespace gouge::solver::laws
