// The numerical Green's function of a formation block: the block's response,
// in the run's own mesh, lumped masses, time step and boundary conditions,
// to a unit impulse at a far-field receiver (`gouge green`, docs/farfield.md).
//
// The block is linearised about its rest state: the neo-Hookean CST at F = I
// is linear elasticity with the element's Lame constants (sigma = lambda
// tr(eps) I + 2 mu eps) and its Kelvin-Voigt viscosity k_s sym(grad v). What
// that neglects: the static pre-stress (N / E ~ 3e-5 in the demo: the
// geometric stiffness is that small against the elastic one), finite
// rotations, and the block's rigid motion (a translation does not change the
// linear response; it moves where the forces act by the slip, 0.5 mm in the
// demo against a 15 mm source-receiver distance).
//
// Boundary conditions for the perturbation: nodes the run holds kinematically
// (drive edge in x and y, load edge in x, the load body's shared y) are held
// fixed; truncated-block edges keep their springs and Lysmer-Kuhlemeyer
// dashpots (boundary.hpp) against a fixed anchor, and the anchor's recorded
// motion enters the prediction as the equivalent nodal force
// k a(t) + c da/dt; the run's shear-stage mass damping is kept.
//
// Reciprocity. Mass, stiffness and damping matrices of the linearised block
// are symmetric, and the leapfrog recursion with centred edge dashpots keeps
// the transfer matrix symmetric at every lag, so the velocity at the receiver
// (component i) due to a force at face node a (component j) equals the
// velocity at a (component j) due to the same force at the receiver
// (component i), sample for sample. One impulse run per receiver component
// therefore gives the kernel of every face node at once.
//
// Two face conditions:
//   free    (Neumann): the face as in the run, loaded by the grains. The
//           kernel is the face nodes' velocity; the far field is
//           v_i(t) = sum_a sum_j (G_ij(a) * f_j(a))(t), f the recorded
//           contact forces (the representation theorem with the traction
//           term only: Aki & Richards 2002, eq. 2.41, with a Green's
//           function that satisfies the free-face condition).
//   clamped (Dirichlet): face nodes held. The kernel is the internal force
//           (elastic + viscous) on each held face node; the far field is
//           v_i(t) = sum_a sum_j (F_ij(a) * v_j(a))(t), v the face nodes'
//           velocity (the displacement term only: Aki & Richards eq. 2.41
//           with a Green's function that vanishes on the face, whose face
//           traction is -F). This is the route for a prescribed slip, e.g.
//           the dipole field.
#pragma once

#include "gouge/solver/model.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace gouge::solver {

/// One block, linearised (above). Node arrays are per local node (a master
/// of the block); element arrays per element of the block.
struct LinearBlock {
  Role role = Role::upper_block;
  double dt = 0;              ///< the run's time step [s]
  double cm = 0;              ///< shear-stage mass damping [1/s]
  std::vector<int32_t> node;  ///< local -> global master id
  std::vector<int32_t> local; ///< global id (master or slave) -> local, -1 outside
  std::vector<int32_t> etri;  ///< 3 local nodes per element
  std::vector<double> egrad;  ///< 6 per element: dN_k/dx, dN_k/dy, k = 0..2 [1/m]
  std::vector<double> earea, emu, elam, eks;
  std::vector<double> mass;           ///< lumped [kg/m]
  std::vector<uint8_t> held;          ///< bit 1: x held, bit 2: y held
  std::vector<double> kx, ky, cx, cy; ///< truncated-edge springs [Pa], dashpots [Pa s]
  /// Per node: the component (0 x, 1 y) in which its edge's anchor moves in
  /// the run (drive: x, load: y), -1 for none.
  std::vector<int8_t> anchor_dir;
  bool has_absorbing = false;
  std::vector<int32_t> face; ///< local ids of the face nodes, in the caller's order
};

/// Builds the block of role `role` (upper_block or lower_block) of `M`;
/// `face` are global node ids (masters) of its face. Throws
/// std::invalid_argument when the block has no elements or a face node is
/// not one of its nodes.
LinearBlock linear_block(const Model& M, Role role, const std::vector<int32_t>& face);

enum class FaceCondition { free, clamped };

/// The kernels of one receiver component, sampled every `steps_per_sample`
/// steps, `nsamples` samples, sample m at t = m steps_per_sample dt.
struct ImpulseResponse {
  std::size_t nsamples = 0, nface = 0;
  /// nsamples x nface x 2: free: face node velocity at sample m [m/s per
  /// N s/m]; clamped: internal force on the held face node at the step
  /// before sample m [N/m per N s/m] (the lag at which a face velocity
  /// reaches the receiver, green.cpp).
  std::vector<double> face;
  /// nsamples: sum over the nodes whose anchor moves of k v and c v in that
  /// direction (the kernels of the anchor's equivalent force).
  std::vector<double> gk, gc;
};

/// The response to a unit impulse (1 N s/m) at local node `receiver`,
/// component `comp` (0 x, 1 y), spread as a constant force over the first
/// `steps_per_sample` steps: the same box as a recorded sample-interval mean.
/// `progress(fraction)` is called now and then (may be empty).
ImpulseResponse impulse_response(const LinearBlock& B, int32_t receiver, int comp, FaceCondition fc,
                                 long steps_per_sample, std::size_t nsamples,
                                 const std::function<void(double)>& progress = {});

/// The block's state under direct time stepping (for checks and tests).
struct LinearState {
  std::vector<double> ux, uy, vx, vy; ///< displacement at t, velocity at t - dt/2
  std::vector<double> fx, fy;         ///< internal force at t (after step's evaluation)
};
LinearState linear_state(const LinearBlock& B);

/// One leapfrog step of the linearised block. `fext` (2 per local node, or
/// null): external force this step. Nodes with `clamp[i]` set (may be empty)
/// are held in both components with velocity `vclamp` (2 per node, or null
/// for 0) besides the block's own held components.
void linear_step(const LinearBlock& B, LinearState& s, const double* fext,
                 const std::vector<uint8_t>& clamp, const double* vclamp);

} // namespace gouge::solver
