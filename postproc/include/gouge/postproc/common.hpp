// Small shared pieces of the analysis: errors, histograms on linear and
// logarithmic bins, periodic (circular) geometry along x.
#pragma once

#include <cstddef>
#include <cstdint>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

namespace gouge::postproc {

/// Bad input (missing file, no frames, mismatched sensor counts). Derives from
/// std::invalid_argument so that the front end maps it to exit code 2.
struct InputError : std::invalid_argument {
  using std::invalid_argument::invalid_argument;
};

/// A histogram: bin edges (size nbins + 1), counts, and the probability
/// density count / (n_total * width), so that sum(density * width) = 1.
struct Histogram {
  std::vector<double> edges, counts, density;
  std::size_t total = 0; ///< values that fell inside [edges.front(), edges.back()]
};

/// Linear bins on [lo, hi]; values outside are ignored, NaNs skipped.
Histogram histogram_linear(const std::vector<double>& v, std::size_t nbins, double lo, double hi);
/// Logarithmic bins on [lo, hi] (lo > 0); non-positive values are ignored.
/// lo <= 0 or hi <= lo: taken from the positive data (min, max).
Histogram histogram_log(const std::vector<double>& v, std::size_t nbins, double lo = 0,
                        double hi = 0);

/// v mapped into [0, L) (identity when L <= 0).
double wrap(double v, double L);
/// The minimum periodic image of a difference: in [-L/2, L/2) (identity when L <= 0).
double min_image(double d, double L);
/// Weighted circular mean of positions x on a period L (ordinary weighted
/// mean when L <= 0). The result is the image nearest to `ref`. Weights must
/// share one sign; returns NaN if their sum is 0.
double circular_mean(const std::vector<double>& x, const std::vector<double>& w, double L,
                     double ref);

/// Mean and sample standard deviation of the finite entries (NaN if none; sd 0 for one).
void mean_sd(const std::vector<double>& v, double& mean, double& sd);

/// Disjoint sets over 0..n-1 with path halving; the smaller index becomes
/// the root, so cluster labels do not depend on the order of joins.
struct UnionFind {
  std::vector<int32_t> p;
  explicit UnionFind(std::size_t n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int32_t find(int32_t a) {
    while (p[a] != a)
      a = p[a] = p[p[a]];
    return a;
  }
  void join(int32_t a, int32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) p[a > b ? a : b] = a < b ? a : b;
  }
};

} // namespace gouge::postproc
