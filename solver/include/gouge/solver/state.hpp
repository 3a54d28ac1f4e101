// The State: everything that changes in time, listed explicitly.
//
// A Model and a State are the whole solver: a checkpoint is a State written
// in global-id order (nodes and elements in mesh order, contacts sorted by
// their element pair (a, b), a < b), and a run restored from it continues to
// the same bits. Derived caches (adjacency of the contact list, per-pair law
// constants, scratch sums) are rebuilt from Model + State and are not part of
// it.
#pragma once

#include "gouge/solver/boundary.hpp"

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gouge::solver {

/// Fixed reduction block: every global sum is a sum over blocks of this many
/// items, each summed in index order, then the blocks in order, so the bits
/// do not depend on the thread count, nor on the rank count: MPI ranks own
/// whole blocks (solver/README.md, "Ranks"). 64 lets tiny.toml's 375 nodes
/// go to 6 ranks and the 107k elements of paper.toml to 1600.
constexpr std::size_t kReduceBlock = 64;
inline std::size_t reduce_blocks(std::size_t n) {
  return (n + kReduceBlock - 1) / kReduceBlock;
}

/// The candidate triangle pairs, sorted by (a, b): the canonical contact order.
struct ContactList {
  std::vector<int32_t> a, b; ///< contactor and target element, a < b
  std::vector<double> shift; ///< x offset added to b's nodes (periodic image) [m]
  int history_size = 1;      ///< doubles of tangential history per pair (the law's)
  std::vector<double> hist;  ///< tangential history, history_size per pair (state)
  // ---- results of the last force evaluation (outputs, energy book) ----------
  std::vector<double> fn;     ///< normal force on a, potential + damping, >= 0 [N/m]
  std::vector<double> ft;     ///< tangential force along (-ny, nx) [N/m]
  std::vector<double> nx, ny; ///< unit normal from b towards a
  std::vector<double> fd;     ///< normal damping force along n [N/m]
  std::vector<double> vn, vt; ///< relative velocity at the contact point [m/s]
  std::vector<double> ds;     ///< change of the tangential stored energy this step [J/m]
  std::vector<double> w;      ///< 6 per pair: contact-point weights in a, then in b
  std::vector<uint8_t> touch, slide;
  std::vector<double> force; ///< 12 per pair: forces on a's nodes then b's [N/m]
  std::size_t size() const { return a.size(); }
};

/// Grain-level contacts (law "grain", grain_contact.hpp): the touching
/// triangle pairs of two contact parts (grains, or bodies not split into
/// grains), clustered into connected contacts, each
/// with one normal, one damping dashpot and one Coulomb spring. Rebuilt every
/// step, in canonical order (by each contact's lowest pair index). The
/// tangential history travels with the pairs: ContactList::hist of a
/// touching pair holds 1 + the index of its contact at the last step.
struct GrainContacts {
  // ---- state (read by the next step) ------------------------------------------
  std::vector<int32_t> part_a, part_b; ///< contact parts (Model::part) of the a and b sides
  std::vector<double> shift;           ///< periodic x offset of b's side [m]
  std::vector<double> ft;              ///< tangential spring force along (-ny, nx) [N/m]
  std::vector<double> kt;              ///< tangential stiffness [Pa]; stored energy ft^2/(2 kt)
  std::vector<double> px, py;          ///< contact point [m]
  // ---- results of the last evaluation (outputs) -----------------------------
  std::vector<int32_t> start; ///< contact c's pairs are pairs[start[c] .. start[c+1])
  std::vector<int32_t> pairs; ///< pair indices, ascending within a contact
  std::vector<double> fn;     ///< normal force (potential + damping) >= 0 [N/m]
  std::vector<double> fd;     ///< normal damping force along n [N/m]
  std::vector<double> nx, ny; ///< unit normal from b's body towards a's
  std::vector<double>
      kn; ///< normal stiffness n . K n, K its pairs' tangent tensors (contact.hpp) [Pa]
  std::vector<double> vn, vt;  ///< relative velocity, pair velocities weighted by force share [m/s]
  std::vector<uint8_t> slide;  ///< at the Coulomb cap
  std::vector<uint8_t> capped; ///< dashpot held at its explicit stability limit
  std::size_t size() const { return ft.size(); }
};

/// Cumulative terms of the energy book [J/m] (Energies gives the stored ones).
struct EnergyAccumulators {
  double boundary = 0;     ///< work of constraints and external forces from t = 0
  double boundary_abs = 0; ///< sum of |work| per step (the blow-up check's scale)
  double damping = 0;      ///< dissipated by every damping term
  double friction = 0;     ///< dissipated by friction (incl. released springs)
  double initial = 0;      ///< mechanical energy at t = 0
  double contact0 = 0;     ///< contact energy of the initial overlaps (part of initial)
};

/// Where the run driver is in its output schedule and its stage criterion.
struct Schedule {
  double next_sample = 0, next_frame = 0; ///< simulated times [s]
  long nsamples = 0;
  double last_fn = 0; ///< normal force on the blocks at the last sample [N/m]
  bool started = false;
  long sampled_step = -1; ///< step of the last sample (the end sample is not written twice)
};

struct State {
  // ---- nodes ---------------------------------------------------------------
  std::vector<double> x, y, vx, vy;   ///< position at t, velocity at t - dt/2 [m, m/s]
  std::vector<double> fx, fy;         ///< last total nodal force [N/m]
  std::vector<double> fext_x, fext_y; ///< external nodal force this step [N/m]
  std::vector<double> pvx, pvy;       ///< prescribed velocities this step [m/s]
  // ---- time and stage ---------------------------------------------------------
  double t = 0;
  long nstep = 0;
  int stage = 0;            ///< 0 consolidation, 1 shear
  double load_v = 0;        ///< load-edge rigid velocity [m/s]
  double mass_damping = 0;  ///< mass-proportional damping rate now [1/s]
  double local_damping = 0; ///< local damping alpha now [-]
  double drive_v = 0;       ///< drive-edge velocity now [m/s]
  double shear_t0 = -1;     ///< time the shear stage began [s]
  /// Anchors of the truncated-block edges and their radiated energy
  /// (boundary.hpp); all 0 when the scene has none.
  AbsorbingState absorbing;
  /// The contact force the grains put on each block-face node, summed over
  /// the steps since the last sample (sensors.h5 /face: its mean over the
  /// sample interval); 2 per face node, upper face then lower (RunOutput's
  /// face order), and the number of steps summed.
  std::vector<double> face_fsum;
  long face_steps = 0;
  // ---- contacts ---------------------------------------------------------------
  ContactList contacts;
  GrainContacts grains; ///< empty unless the contact law is "grain"
  long rebuilds = 0;
  double skin_acc = 1e300; ///< displacement bound since the last rebuild [m]
  // ---- energy and schedule -----------------------------------------------------
  EnergyAccumulators book;
  Schedule schedule;
};

} // namespace gouge::solver
