// Measures that put the paper's numbers next to a reference: the end of the
// run-in (plateau of mu), the robust noise of a signal, chance levels of a
// match rate and of a cross-correlation (time-shifted baselines), and stress
// chains followed from frame to frame (distinct chains, not frame counts).
// Definitions: postproc/README.md, "Plateau", "Chance levels", "Distinct chains".
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace gouge::postproc {

/// 1.4826 x the median absolute deviation about the median of the finite
/// entries: the standard deviation of Gaussian noise, insensitive to the
/// rare large values of events (0 for fewer than 2 entries).
double robust_sigma(std::vector<double> v);

/// End of the run-in. mu is cut into `blocks` equal runs of samples; the
/// block means of the last half give the plateau level (their median) and its
/// noise sigma = max(residual sd of a line fitted to them, the sd of the
/// samples about their block means / sqrt(block length)). The run-in ends at
/// the first block whose mean reaches level - n_sigma sigma. The plateau is
/// "reached" when the fitted line changes by at most n_sigma sigma over the
/// last half (mu has stopped rising beyond its noise).
struct PlateauParams {
  std::size_t blocks = 20;
  double n_sigma = 2;
};
struct Plateau {
  bool reached = false;
  std::size_t i_start = 0; ///< first sample of the plateau
  double t_start = 0;      ///< [s]
  double level =
      std::numeric_limits<double>::quiet_NaN(); ///< median of the last half's block means
  double noise = std::numeric_limits<double>::quiet_NaN(); ///< sigma above
  double trend = std::numeric_limits<double>::quiet_NaN(); ///< fitted change over the last half
};
Plateau find_plateau(const std::vector<double>& t, const std::vector<double>& mu,
                     const PlateauParams& p = {});

/// A chance level: the statistic recomputed on `n` time-shifted copies of
/// the data, its mean and 95th percentile.
struct ChanceLevel {
  double mean = std::numeric_limits<double>::quiet_NaN();
  double p95 = std::numeric_limits<double>::quiet_NaN();
  std::size_t n = 0;
};

/// match_rate (ae.hpp) with every event time shifted by the same offset
/// tau_k = g + (k + 1) (T - 2 g) / (n + 1), k = 0 .. n-1, wrapped into the
/// record [t0, t1) (T = t1 - t0, g = travel + 2 tolerance, so that no shift
/// keeps the true alignment): events keep their spacing, lose their timing.
ChanceLevel match_rate_chance(const std::vector<double>& t_event,
                              const std::vector<double>& t_arrival, double travel, double tolerance,
                              double t0, double t1, std::size_t n = 200);

/// The best normalised cross-correlation over lags -max_lag .. max_lag
/// (cross_correlation, ae.hpp) of a against b circularly shifted by offsets
/// beyond max_lag (at most n of them, evenly spread): what a peak of that
/// height means when the two series are unrelated in time.
ChanceLevel xcorr_chance(const std::vector<double>& a, const std::vector<double>& b, int max_lag,
                         std::size_t n = 200);

/// One chain seen in one analysed frame.
struct ChainObservation {
  std::size_t frame = 0;         ///< index of the analysed frame (0, 1, ...; consecutive)
  double t = 0;                  ///< [s]
  std::vector<int32_t> elements; ///< its elements, sorted
  double r_G = 0;
};
/// A chain followed across frames: the observations it was seen in.
struct ChainTrack {
  std::vector<std::size_t> obs; ///< indices into the observations, in frame order
  double t_first = 0, t_last = 0;
  double r_G_mean = 0, r_G_sd = 0;
};
/// An observation continues a track when the track was last seen at most
/// max_gap + 1 frames earlier and they share at least min_overlap of the
/// smaller element set (|A and B| / min(|A|, |B|)). Within a frame, pairs
/// are taken best overlap first, each track and observation at most once;
/// an observation that continues none starts a new track.
struct TrackParams {
  double min_overlap = 0.5;
  std::size_t max_gap = 2;
};
std::vector<ChainTrack> track_chains(const std::vector<ChainObservation>& obs,
                                     const TrackParams& p = {});

} // namespace gouge::postproc
