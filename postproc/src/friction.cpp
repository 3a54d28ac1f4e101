// Stick-slip catalogue and loading slopes (friction.hpp; README "Friction").
#include "gouge/postproc/friction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gouge::postproc {

FrictionAnalysis analyze_friction(const std::vector<double>& t, const std::vector<double>& mu,
                                  const std::vector<double>& u, const StickSlipParams& p) {
  FrictionAnalysis r;
  const std::size_t n = std::min(t.size(), mu.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (n == 0) {
    r.mean_mu = r.mean_loading_slope = nan;
    return r;
  }
  double s = 0;
  for (std::size_t i = 0; i < n; ++i)
    s += mu[i];
  r.mean_mu = s / double(n);

  // Zig-zag: `peak` is the running maximum since the last trough; once mu is
  // below peak (1 - min_drop) we are in a drop, tracking its minimum, which
  // ends when mu rises rebound x mu_peak above that minimum (or at the end).
  std::size_t peak = 0, trough = 0;
  bool dropping = false;
  auto close = [&](std::size_t ip, std::size_t it) {
    StickSlipEvent e;
    e.i_start = ip;
    e.i_end = it;
    e.t_start = t[ip];
    e.t_end = t[it];
    e.mu_before = mu[ip];
    e.mu_after = mu[it];
    e.drop_rel = mu[ip] != 0 ? (mu[ip] - mu[it]) / std::fabs(mu[ip]) : 0;
    e.duration = t[it] - t[ip];
    e.slip = u.size() >= n ? u[it] - u[ip] : nan;
    if (e.drop_rel >= p.min_drop && mu[ip] >= p.min_mu_share * r.mean_mu) r.events.push_back(e);
  };
  for (std::size_t i = 1; i < n; ++i) {
    if (!dropping) {
      if (mu[i] >= mu[peak])
        peak = i;
      else if (mu[peak] > 0 &&
               mu[i] < mu[peak] * (1 - p.min_drop)) { // relative drops need mu_p > 0
        dropping = true;
        trough = i;
      }
    } else {
      if (mu[i] < mu[trough])
        trough = i;
      else if (mu[i] > mu[trough] + p.rebound * std::fabs(mu[peak])) {
        close(peak, trough);
        dropping = false;
        peak = i;
        for (std::size_t j = trough; j <= i; ++j)
          if (mu[j] >= mu[peak]) peak = j;
      }
    }
  }
  if (dropping) close(peak, trough);

  // Loading segments: from the end of one drop (or the start) to the start of
  // the next (or the end of the record), fitted by least squares.
  std::vector<std::pair<std::size_t, std::size_t>> seg;
  std::size_t a = 0;
  for (const auto& e : r.events) {
    seg.emplace_back(a, e.i_start);
    a = e.i_end;
  }
  seg.emplace_back(a, n - 1);
  double ss = 0;
  std::size_t ns = 0;
  for (auto [i0, i1] : seg) {
    if (i1 < i0 + 2) continue;
    double st = 0, sm = 0;
    const double m = double(i1 - i0 + 1);
    for (std::size_t i = i0; i <= i1; ++i) {
      st += t[i];
      sm += mu[i];
    }
    st /= m;
    sm /= m;
    double num = 0, den = 0;
    for (std::size_t i = i0; i <= i1; ++i) {
      num += (t[i] - st) * (mu[i] - sm);
      den += (t[i] - st) * (t[i] - st);
    }
    if (den <= 0) continue;
    r.loading.push_back({t[i0], t[i1], num / den});
    ss += num / den;
    ++ns;
  }
  r.mean_loading_slope = ns ? ss / double(ns) : nan;
  for (const auto& e : r.events)
    r.max_drop_rel = std::max(r.max_drop_rel, e.drop_rel);
  return r;
}

double drop_in_window(const std::vector<double>& mu, std::size_t i0, std::size_t i1) {
  if (mu.empty()) return 0;
  i1 = std::min(i1, mu.size() - 1);
  double best = 0, mx = -std::numeric_limits<double>::infinity();
  for (std::size_t i = i0; i <= i1; ++i) {
    mx = std::max(mx, mu[i]);
    if (mx != 0) best = std::max(best, (mx - mu[i]) / std::fabs(mx));
  }
  return best;
}

std::vector<Phase> phase_labels(const std::vector<double>& t, double t_ramp_end,
                                std::size_t i_plateau, const std::vector<StickSlipEvent>& drops) {
  const std::size_t n = t.size();
  std::vector<Phase> l(n, Phase::stick);
  for (const auto& e : drops)
    for (std::size_t i = e.i_start; i <= e.i_end && i < n; ++i)
      l[i] = Phase::slip;
  // The ramp and the run-in take precedence: their samples are neither stick nor slip.
  for (std::size_t i = 0; i < n; ++i) {
    if (t[i] < t_ramp_end)
      l[i] = Phase::ramp;
    else if (i < i_plateau)
      l[i] = Phase::run_in;
  }
  return l;
}

PhaseMeans phase_means(const std::vector<Phase>& label, Phase which, const std::vector<double>& vT,
                       const std::vector<double>& vB) {
  PhaseMeans m;
  const std::size_t n = std::min({label.size(), vT.size(), vB.size()});
  double sT = 0, sB = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (label[i] == which) {
      sT += vT[i];
      sB += vB[i];
      ++m.samples;
    }
  if (!m.samples) {
    m.v_top = m.v_bottom = m.shear_rate = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  m.v_top = sT / double(m.samples);
  m.v_bottom = sB / double(m.samples);
  m.shear_rate = m.v_top - m.v_bottom;
  return m;
}

std::size_t count_drops(const std::vector<double>& t, const std::vector<double>& mu,
                        double min_drop, StickSlipParams p) {
  p.min_drop = min_drop;
  return analyze_friction(t, mu, {}, p).events.size();
}

} // namespace gouge::postproc
