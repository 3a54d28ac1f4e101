// Contact law "grain": Munjiza's potential force per triangle pair, with
// damping and friction per grain contact.
//
// A grain contact is a connected set of touching triangle pairs between the
// same two parts (Model::part: two grains, a grain and a block, two bodies of
// a verification scene) and the same periodic image: two pairs belong to the same
// contact when their a-side elements are equal or share a boundary node, and
// so are their b-side elements. A disk in a sawtooth valley touches the block
// in two places: two contacts. Per contact, every step:
//
//   F_c  = Sum_k F_k            resultant potential force on a's body (pairs k)
//   n    = F_c / |F_c|          its normal; t = (-n_y, n_x)
//   s_k  = max(0, F_k . n) / Sum_j max(0, F_j . n)   the pairs' shares
//   v    = Sum_k s_k v_k        relative velocity, each v_k at the pair's point
//   k_n  = Sum_k k_n,k          tangent normal stiffness (contact.hpp)
//   c_n  = 2 xi sqrt(k_n m*)    m* = m_a m_b / (m_a + m_b) of the two parts
//   f_d  = -c_n v.n, capped so that |F_c| + f_d >= 0 (never pulls)
//   f_n  = |F_c| + f_d
//   k_t  = tangential_ratio k_n
//   f_t  = clamp(f_t,old - k_t v.t dt, -mu f_n, mu f_n)   (Coulomb)
//
// and f_d n + f_t t is spread on the pairs by s_k, each share applied at its
// pair's contact point in both triangles (barycentric weights), so linear
// and angular momentum are conserved. Stored tangential energy
// f_t^2 / (2 k_t); damping and friction work enter the energy book through
// the pairs' outputs like the pair law's.
//
// History. A touching pair remembers the contact it belonged to at the last
// step (ContactList::hist = 1 + index). The contacts an old contact's pairs
// now belong to are its successors; each successor j inherits
//   f_t,old(j) = Sum_i f_t(i) f_n(j) / Sum_{j' successor of i} f_n(j')
// over its predecessors i (and the same shares of their stored energy): a
// contact that moves from pair to pair keeps its spring, two contacts that
// merge add their springs, a contact that splits shares its spring by normal
// force. A new contact with no predecessor takes over an old one of the same
// two bodies that lost all its pairs this step, if their contact points lie
// within the sum of the two elements' smallest altitudes (a contact that hops
// to the next triangle in one step); otherwise it starts at f_t = 0. An old
// contact left with no successor ends: its stored energy is released as
// friction.
//
// Reduced mass: the two parts' (a fixed body counts as infinite). The
// damping ratio is then the restitution's: a collision of two grains as rigid
// bodies on the contact spring has e = exp(-pi xi / sqrt(1 - xi^2)) without
// the no-pull cap (Schwager and Poeschel 2007 give e with it). The dashpot
// acts explicitly on the few nodes at the contact; it is held at its
// stability limit c dt Sum w_i^2 / m_i = 1 where a stiff contact between
// heavy parts asks for more (GrainContacts::capped), and is damped below xi
// there.
#pragma once

#include "gouge/solver/contact_law.hpp"

#include <memory>

namespace gouge::solver {

/// The kernel of law "grain".
std::unique_ptr<ContactKernel> make_grain_kernel();

} // namespace gouge::solver
