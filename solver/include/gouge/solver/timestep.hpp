// The static time-step bound: an upper bound on the highest frequency of the
// linearised system M u'' = -(K_e + K_c + K_a) u, computed once at set-up so
// that dt stays constant (leapfrog, the energy book and restarts rely on it).
//
// Parts (docs/verification.md, "Time-step bound"):
// - elements K_e: the element-by-element bound (Irons 1970; Fried 1972):
//   lambda_max(K_e, M) <= max_e lambda_max(K_e^e, M^e), M^e the element's
//   share of the lumped masses (cst_omega_max);
// - contact K_c: Gershgorin's theorem on D^-1 M^-1/2 K_c M^-1/2 D for a
//   positive diagonal D (the same eigenvalues), bounded row by row with the
//   worst admissible partner of every boundary edge: the stiffest
//   (p = alpha min(E_a, E_b) over the partner's altitude) and the lightest
//   (in a gouge scene the two formation blocks are not each other's
//   partners); the tangential (stick) spring included;
// - truncated-block edge springs K_a: max k / m (boundary.hpp), added by
//   Weyl's inequality;
// - the elements and the contact share the nodes' masses: a fraction beta of
//   every contact node's mass carries K_c, 1 - beta the elements (the
//   element-by-element argument again), so that with A_c the largest element
//   value at contact nodes and B the contact bound, lambda <= A_c + B at the
//   best beta = B / (A_c + B); elements away from contact keep their own
//   value A_far.
// dt_stable = 2 / omega (sqrt(1 + xi^2) - xi), the central-difference limit
// of an oscillator damped at the fraction xi of critical, at omega_max with
// xi the elements' Kelvin-Voigt viscosity at that frequency (bounded through
// the stiffness) plus the contact dashpots' fraction.
//
// Assumptions (what "bound" means here): the bound is on the linearised,
// positive part of Munjiza's contact Hessian, which is neither constant nor
// positive-definite in general; the contact's segment stiffness
// 3 p |grad lambda . n| uses the altitude over the partner's boundary edge
// (the smallest barycentric coordinate near a boundary edge is the opposite
// vertex's; solver.contact_dt_min_altitude uses the smallest altitude instead,
// which holds at any depth); a penetration stays within the penetration
// guard's fraction of the target's altitude (solver.guard_penetration; 1/3
// when the guard is off), which bounds the weight a contact point gives the
// vertex opposite a boundary edge; a partner's boundary inside
// a triangle is no longer than the triangle's boundary edge; a grain
// contact's stick spring is spread by shares that follow its pairs'
// stiffness (exact for uniform penetration; the measured states, deep and
// perturbed ones included, stay within it).
// The tightness of the bound against exact eigenvalues is measured by
// bench/bench_dt_bound.cpp.
#pragma once

#include <cstdint>
#include <string>

namespace gouge::solver {

struct Model;

struct TimeStepBound {
  double dt_stable = 0;      ///< [s] the bound's step, before the safety factor
  double lambda_far = 0;     ///< [1/s^2] largest element omega^2 away from contact
  double lambda_elem_c = 0;  ///< [1/s^2] largest element omega^2 at contact nodes
  double lambda_contact = 0; ///< [1/s^2] contact Gershgorin bound B (at beta = 1)
  double lambda_edges = 0;   ///< [1/s^2] truncated-block edge springs
  double lambda = 0;         ///< [1/s^2] the bound on omega_max^2 (no damping)
  double beta = 0;           ///< the contact's share of the contact nodes' masses
  double xi = 0;             ///< damping fraction the step was reduced for
  double dt_element = 0; ///< [s] 2 / omega of the stiffest element alone (no contact, no damping)
  int32_t element_critical = -1;                   ///< that element
  double lambda_normal = 0, lambda_tangential = 0; ///< B's parts at its critical node
  /// What binds: "contact" (critical node and element), "element" (critical element).
  std::string critical;
  int32_t critical_element = -1, critical_node = -1;
  int32_t critical_far = -1; ///< the stiffest element away from contact
};

/// The bound for `m` (its masses, elements, contact elements and settings).
/// `standard_lumping`: with every node's mass divided by its lump_scale (the
/// standard rho A / 3 lumping), for the report of what inertia lumping costs.
TimeStepBound time_step_bound(const Model& m, bool standard_lumping = false);

} // namespace gouge::solver
