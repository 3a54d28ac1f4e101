// Cross-correlation, bursts, match rate, b-value (ae.hpp; README "AE link").
#include "gouge/postproc/ae.hpp"

#include <algorithm>
#include <cmath>

namespace gouge::postproc {

XCorr cross_correlation(const std::vector<double>& a, const std::vector<double>& b, int max_lag) {
  XCorr r;
  const long n = long(std::min(a.size(), b.size()));
  max_lag = std::max(0, std::min(max_lag, int(n) - 1));
  double ma = 0, mb = 0;
  for (long i = 0; i < n; ++i) {
    ma += a[i];
    mb += b[i];
  }
  ma /= double(std::max(1L, n));
  mb /= double(std::max(1L, n));
  double va = 0, vb = 0;
  for (long i = 0; i < n; ++i) {
    va += (a[i] - ma) * (a[i] - ma);
    vb += (b[i] - mb) * (b[i] - mb);
  }
  const double den = std::sqrt(va * vb);
  r.best = -2;
  for (int k = -max_lag; k <= max_lag; ++k) {
    double s = 0;
    for (long i = std::max(0L, -long(k)); i < n && i + k < n; ++i)
      s += (a[i] - ma) * (b[i + k] - mb);
    const double c = den > 0 ? s / den : 0.0;
    r.lag.push_back(k);
    r.c.push_back(c);
    if (c > r.best) {
      r.best = c;
      r.best_lag = k;
    }
  }
  if (r.lag.empty()) r.best = 0;
  return r;
}

std::vector<Burst> find_bursts(const std::vector<double>& s, double threshold, std::size_t gap) {
  std::vector<Burst> out;
  std::size_t last_above = 0;
  bool open = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (!(s[i] >= threshold)) continue;
    if (open && i - last_above <= gap + 1) {
      Burst& b = out.back();
      b.i1 = i;
      if (s[i] > b.peak) {
        b.peak = s[i];
        b.i_peak = i;
      }
    } else {
      out.push_back({i, i, i, s[i]});
      open = true;
    }
    last_above = i;
  }
  return out;
}

double match_rate(const std::vector<double>& te, const std::vector<double>& ta, double travel,
                  double tol) {
  if (te.empty()) return std::nan("");
  std::vector<double> a(ta);
  std::sort(a.begin(), a.end());
  std::size_t hit = 0;
  for (double t : te) {
    auto it = std::lower_bound(a.begin(), a.end(), t - tol);
    if (it != a.end() && *it <= t + travel + tol) ++hit;
  }
  return double(hit) / double(te.size());
}

BValue b_value(const std::vector<double>& M, BValueParams p) {
  BValue r;
  if (std::isnan(p.m_c)) {
    p.m_c = HUGE_VAL;
    for (double m : M)
      if (std::isfinite(m)) p.m_c = std::min(p.m_c, m);
  }
  r.m_c = p.m_c;
  double s = 0;
  for (double m : M)
    if (std::isfinite(m) && m >= p.m_c) {
      s += m;
      ++r.n;
    }
  if (r.n < 2) {
    r.b = r.sigma = r.a = std::nan("");
    return r;
  }
  const double mean = s / double(r.n), d = mean - (p.m_c - 0.5 * p.bin);
  r.b = d > 0 ? std::log10(std::exp(1.0)) / d : std::nan("");
  r.sigma = r.b / std::sqrt(double(r.n));
  r.a = std::log10(double(r.n)) + r.b * p.m_c;
  r.reliable = r.n >= p.min_events && std::isfinite(r.b);
  return r;
}

} // namespace gouge::postproc
