// Histograms and periodic geometry shared by the analyses (common.hpp).
#include "gouge/postproc/common.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gouge::postproc {
namespace {
Histogram fill(const std::vector<double>& v, std::vector<double> edges, bool logbins) {
  Histogram h;
  const std::size_t nb = edges.size() - 1;
  h.counts.assign(nb, 0.0);
  h.density.assign(nb, 0.0);
  const double lo = edges.front(), hi = edges.back();
  const double a = logbins ? std::log(lo) : lo, b = logbins ? std::log(hi) : hi;
  for (double x : v) {
    if (!std::isfinite(x) || x < lo || x > hi || (logbins && x <= 0)) continue;
    const double u = logbins ? std::log(x) : x;
    std::size_t k = b > a ? std::size_t((u - a) / (b - a) * double(nb)) : 0;
    if (k >= nb) k = nb - 1;
    h.counts[k] += 1;
    ++h.total;
  }
  for (std::size_t k = 0; k < nb; ++k) {
    const double w = edges[k + 1] - edges[k];
    h.density[k] = h.total && w > 0 ? h.counts[k] / (double(h.total) * w) : 0.0;
  }
  h.edges = std::move(edges);
  return h;
}
} // namespace

Histogram histogram_linear(const std::vector<double>& v, std::size_t nbins, double lo, double hi) {
  if (nbins == 0) nbins = 1;
  if (!(hi > lo)) hi = lo + 1;
  std::vector<double> e(nbins + 1);
  for (std::size_t k = 0; k <= nbins; ++k)
    e[k] = lo + (hi - lo) * double(k) / double(nbins);
  return fill(v, std::move(e), false);
}

Histogram histogram_log(const std::vector<double>& v, std::size_t nbins, double lo, double hi) {
  if (nbins == 0) nbins = 1;
  if (!(lo > 0) || !(hi > lo)) {
    double mn = std::numeric_limits<double>::infinity(), mx = 0;
    for (double x : v)
      if (std::isfinite(x) && x > 0) {
        mn = std::min(mn, x);
        mx = std::max(mx, x);
      }
    if (!(mx > 0)) {
      mn = 1;
      mx = 10;
    }
    if (!(mx > mn)) mx = mn * 10;
    lo = mn;
    hi = mx;
  }
  std::vector<double> e(nbins + 1);
  const double a = std::log10(lo), b = std::log10(hi);
  for (std::size_t k = 0; k <= nbins; ++k)
    e[k] = std::pow(10.0, a + (b - a) * double(k) / double(nbins));
  e.front() = lo;
  e.back() = hi;
  return fill(v, std::move(e), true);
}

double wrap(double v, double L) {
  return L > 0 ? v - L * std::floor(v / L) : v;
}

double min_image(double d, double L) {
  if (!(L > 0)) return d;
  return d - L * std::floor(d / L + 0.5);
}

double circular_mean(const std::vector<double>& x, const std::vector<double>& w, double L,
                     double ref) {
  double sw = 0;
  for (double q : w)
    sw += q;
  if (sw == 0 || x.empty()) return std::numeric_limits<double>::quiet_NaN();
  if (!(L > 0)) {
    double s = 0;
    for (std::size_t i = 0; i < x.size(); ++i)
      s += w[i] * x[i];
    return s / sw;
  }
  const double k = 2 * M_PI / L;
  double c = 0, s = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    c += w[i] / sw * std::cos(k * x[i]);
    s += w[i] / sw * std::sin(k * x[i]);
  }
  const double m = std::atan2(s, c) / k;
  return ref + min_image(m - ref, L);
}

void mean_sd(const std::vector<double>& v, double& mean, double& sd) {
  double s = 0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  if (n == 0) {
    mean = sd = std::numeric_limits<double>::quiet_NaN();
    return;
  }
  mean = s / double(n);
  double q = 0;
  for (double x : v)
    if (std::isfinite(x)) q += (x - mean) * (x - mean);
  sd = n > 1 ? std::sqrt(q / double(n - 1)) : 0.0;
}

} // namespace gouge::postproc
