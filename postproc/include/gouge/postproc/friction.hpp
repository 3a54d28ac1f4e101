// Friction series (paper Fig. 2): the stick-slip catalogue of stress drops in
// mu(t), the elastic loading slope between drops, the mean friction.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gouge::postproc {

/// Detection of stress drops ("zig-zag" with hysteresis, postproc/README.md).
/// A drop starts at a running maximum mu_p of mu(t) and is confirmed once mu
/// falls below mu_p (1 - min_drop); it ends at the lowest value reached before
/// mu climbs back by more than `rebound` x mu_p above that minimum. Only
/// peaks with mu_p > 0 open a drop (Delta mu / mu means nothing near mu = 0).
struct StickSlipParams {
  double min_drop = 0.01; ///< [-] smallest Delta mu / mu reported (a 1 % drop)
  double rebound =
      0.005; ///< [-] rise above the running minimum, relative to mu_p, that ends a drop
  /// [-] a drop counts only if mu_p >= this x the record's mean mu: relative
  /// drops while mu is still near 0 (the run-in after the drive starts) mean nothing
  double min_mu_share = 0.5;
};

struct StickSlipEvent {
  std::size_t i_start = 0, i_end = 0; ///< sample indices of the peak and the trough
  double t_start = 0, t_end = 0;      ///< [s]
  double mu_before = 0, mu_after = 0; ///< [-]
  double drop_rel = 0;                ///< (mu_before - mu_after) / mu_before [-]
  double slip = 0;                    ///< u(t_end) - u(t_start) [m], NaN without u
  double duration = 0;                ///< [s]
};

/// Linear least-squares dmu/dt over the stick between two drops.
struct LoadingSegment {
  double t_start = 0, t_end = 0; ///< [s]
  double slope = 0;              ///< dmu/dt [1/s]
};

struct FrictionAnalysis {
  std::vector<StickSlipEvent> events;
  std::vector<LoadingSegment> loading;
  double mean_mu = 0;            ///< over the samples given
  double mean_loading_slope = 0; ///< mean of the segments' slopes [1/s], NaN if none
  double max_drop_rel = 0;       ///< largest Delta mu / mu in the catalogue (0 if none)
};

/// t, mu: n samples. u: optional relative block displacement [m] (same n, or
/// empty), used for the slip of each drop. Loading segments need >= 3 samples.
FrictionAnalysis analyze_friction(const std::vector<double>& t, const std::vector<double>& mu,
                                  const std::vector<double>& u = {}, const StickSlipParams& p = {});

/// Largest drop of mu inside [i0, i1] (inclusive): max over i <= j of mu[i] - mu[j],
/// divided by mu[i]. Used to give each dipole event its Delta mu / mu.
double drop_in_window(const std::vector<double>& mu, std::size_t i0, std::size_t i1);

/// Phases of the shear stage, one label per sample (postproc/README.md,
/// "Stick phases"): the drive's ramp, the run-in before the plateau, and on
/// the plateau the stick (outside every catalogued drop) and the slip (a
/// drop's samples, from its peak to its trough, both included).
enum class Phase : uint8_t { ramp = 0, run_in = 1, stick = 2, slip = 3 };

/// n samples at times t: ramp while t < t_ramp_end, run-in before sample
/// i_plateau, then slip for every sample inside [i_start, i_end] of a drop
/// in `drops` and stick for the rest. The drops are those of the whole stage
/// (analyze_friction of the same samples), so that a drop that began in the
/// run-in still marks its plateau samples as slip.
std::vector<Phase> phase_labels(const std::vector<double>& t, double t_ramp_end,
                                std::size_t i_plateau, const std::vector<StickSlipEvent>& drops);

/// Means of the face velocities over the samples of one phase.
struct PhaseMeans {
  std::size_t samples = 0;
  double v_top = 0, v_bottom = 0; ///< mean V_T, V_B [m/s] (NaN without samples)
  double shear_rate = 0;          ///< mean (V_T - V_B) [m/s]: the layer's shear rate x H
};
PhaseMeans phase_means(const std::vector<Phase>& label, Phase which, const std::vector<double>& vT,
                       const std::vector<double>& vB);

/// Number of drops with Delta mu / mu >= min_drop, detected with that
/// threshold (not picked from a finer catalogue, where a brief rebound inside
/// one large drop would split it into two smaller ones); the other detection
/// settings are those of p.
std::size_t count_drops(const std::vector<double>& t, const std::vector<double>& mu,
                        double min_drop, StickSlipParams p = {});

} // namespace gouge::postproc
