// Run guards: checks that stop a run whose numbers can no longer be trusted,
// with a SolverError naming what failed, where (element, contact, node,
// bodies), when (time, step) and what to change. They only read the Model
// and the State, so a run that passes them keeps its bits.
//
// - Dissipation: the cumulative friction and damping dissipation (the
//   energy book's accumulators) may fall only by what the O(dt^2)-per-step
//   difference between a force's trapezoidal work and the change of its
//   spring energy adds up to over a contact, C_d omega dt of the running
//   energy scale; a larger fall is energy created by an unstable step.
// - Residual: the energy book's |residual| at a sensor sample beyond
//   C omega dt of the running energy scale (the book's kinetic energy lags
//   its potentials by half a step: a first-order, oscillating error).
// - Penetration: a vertex of a touching triangle deeper inside its partner
//   than a fraction of the partner's altitude over its boundary edge.
// - Non-finite values: forces, the book's accumulators and the energies.
//
// Cadence: dissipation after every step (two comparisons), residual and
// energies at every sensor sample (the energies are computed there anyway),
// penetration and forces every solver.check_interval steps (a pass over the
// touching pairs and the nodes). docs/verification.md, "Run guards", has the
// tolerances and the measurements behind them.
#pragma once

#include "gouge/scene/scene.hpp"

#include <cstdint>
#include <functional>
#include <vector>

namespace gouge::solver {

struct Model;
struct State;
struct Energies;

/// The guards' settings (scene keys solver.guard_*); 0 turns a guard off.
struct GuardParams {
  double dissipation = 0; ///< C_d [-]
  double residual = 0;    ///< C [-]
  double penetration = 0; ///< fraction of the partner's altitude [-]
  GuardParams() = default;
  explicit GuardParams(const scene::Scene& s);
};

/// The largest figure each guard saw in a run (whether or not it is on),
/// each as a ratio to its tolerance's scale: what docs/verification.md
/// measures C and C_d from.
struct GuardReport {
  /// max |residual| / (omega dt E_scale) over the sensor samples
  double residual = 0;
  double residual_t = 0; ///< when [s]
  /// max (running max - current) / (omega dt E_scale) of the friction
  /// and of the damping dissipation, over the steps
  double friction_drop = 0, damping_drop = 0;
  double penetration = 0; ///< deepest vertex, fraction of the partner's altitude
  long checks = 0;        ///< penetration scans done
};

/// The deepest vertex of a touching pair inside its partner.
struct Penetration {
  double depth = 0;     ///< fraction of the partner's altitude over its nearest boundary edge
  int32_t element = -1; ///< the element whose vertex it is
  int32_t partner = -1; ///< the element it lies in
  int32_t node = -1;    ///< the vertex
  std::size_t pair = 0; ///< index in State::contacts
};

/// Per element, bit k set when edge k (tri[3e+k], tri[3e+(k+1)%3]) lies on a
/// body's boundary (in one triangle only, periodic seams excluded).
std::vector<uint8_t> boundary_edges(const Model& M);

/// The deepest penetration among the touching pairs [k0, k1) of the
/// current state (the first of the deepest, in list order).
Penetration deepest_penetration(const Model& M, const State& S, const std::vector<uint8_t>& bedges,
                                std::size_t k0 = 0, std::size_t k1 = SIZE_MAX);

/// The guards of one Solver::run(); holds only what it compares against.
class Guards {
public:
  Guards(const Model& M, const State& S);
  /// After every step: the dissipation accumulators against their maxima.
  /// `whole` (collective, every rank fails alike) makes the State whole
  /// before the message reads it.
  void after_step(const Model& M, const State& S, const std::function<void()>& whole = {});
  /// At a sensor sample: finite energies, the residual against C omega dt E_scale.
  void at_sample(const Model& M, const State& S, const Energies& E);
  /// Every solver.check_interval steps: penetration depth, finite forces and book.
  /// `ranks`: on several ranks, the ranks' verdict (Solver::check_ranks),
  /// which found every force finite and this deepest penetration; the
  /// nodes are then not whole on any rank and are not read.
  void scan(const Model& M, const State& S, const Penetration* ranks = nullptr);
  const GuardReport& report() const { return rep_; }
  /// omega dt with omega = 2 / dt_stable, the frequency dt was chosen for.
  double omega_dt() const { return wdt_; }
  /// The running energy scale: initial energy + sum of |work| so far [J/m].
  static double energy_scale(const State& S);

private:
  GuardParams p_;
  double wdt_ = 0;
  double fric_max_ = 0, damp_max_ = 0;
  std::vector<uint8_t> bedges_;
  GuardReport rep_;
};

} // namespace gouge::solver
