// The acoustic-emission link: cross-correlation with lag, bursts in a far-field
// signal, the event match rate, and the Gutenberg-Richter b-value (Aki 1965).
#pragma once

#include <cstddef>
#include <limits>
#include <vector>

namespace gouge::postproc {

/// Normalised cross-correlation c(k) = sum_i a'(i) b'(i + k) / (n sigma_a sigma_b)
/// for k in [-max_lag, max_lag] (a', b' with their means removed, over the
/// overlap). A positive best lag means b follows a.
struct XCorr {
  std::vector<int> lag;
  std::vector<double> c;
  int best_lag = 0;
  double best = 0;
};
XCorr cross_correlation(const std::vector<double>& a, const std::vector<double>& b, int max_lag);

/// Bursts: maximal runs of samples with s >= threshold, merged across gaps of
/// at most `gap` samples.
struct Burst {
  std::size_t i0 = 0, i1 = 0, i_peak = 0;
  double peak = 0;
};
std::vector<Burst> find_bursts(const std::vector<double>& s, double threshold, std::size_t gap = 2);

/// Share of the event times t_e followed by an arrival t_a in
/// [t_e - tolerance, t_e + travel + tolerance]. NaN when there are no events.
double match_rate(const std::vector<double>& t_event, const std::vector<double>& t_arrival,
                  double travel, double tolerance);

/// Maximum-likelihood b-value of magnitudes M >= m_c (Aki 1965; Utsu's
/// half-bin correction when bin > 0): b = log10(e) / (mean(M) - (m_c - bin/2)).
struct BValue {
  double b = 0, sigma = 0; ///< sigma = b / sqrt(n) (Aki 1965)
  double a = 0;            ///< log10 N(>= M) = a - b M
  double m_c = 0;
  std::size_t n = 0;
  bool reliable = false; ///< n >= min_events
};
struct BValueParams {
  double m_c =
      std::numeric_limits<double>::quiet_NaN(); ///< completeness; NaN = the smallest magnitude
  double bin = 0;                               ///< magnitude binning [-]; 0 = continuous
  std::size_t min_events = 50;
};
BValue b_value(const std::vector<double>& M, BValueParams p);

} // namespace gouge::postproc
