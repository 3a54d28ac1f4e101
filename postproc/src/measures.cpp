// Plateau, robust noise, chance levels, chain tracking (measures.hpp; README
// "Plateau", "Chance levels", "Distinct chains").
#include "gouge/postproc/measures.hpp"
#include "gouge/postproc/ae.hpp"
#include "gouge/postproc/common.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

namespace gouge::postproc {
namespace {
const double nan = std::numeric_limits<double>::quiet_NaN();

double median_of(std::vector<double> v) {
  if (v.empty()) return nan;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

ChanceLevel summarise(std::vector<double> v) {
  ChanceLevel c;
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  c.n = v.size();
  if (v.empty()) return c;
  double s = 0;
  for (double x : v)
    s += x;
  c.mean = s / double(v.size());
  std::sort(v.begin(), v.end());
  c.p95 = v[std::min(v.size() - 1, std::size_t(std::ceil(0.95 * double(v.size()))) - 1)];
  return c;
}
} // namespace

double robust_sigma(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.size() < 2) return 0;
  const double m = median_of(v);
  for (double& x : v)
    x = std::fabs(x - m);
  return 1.4826 * median_of(v);
}

Plateau find_plateau(const std::vector<double>& t, const std::vector<double>& mu,
                     const PlateauParams& p) {
  Plateau r;
  const std::size_t n = std::min(t.size(), mu.size());
  if (n == 0) return r;
  r.t_start = t[0];
  const std::size_t nb = std::min(p.blocks, n / 2);
  if (nb < 4) return r; // too short to tell a rise from noise
  const std::size_t len = n / nb;
  std::vector<double> m(nb, 0), tc(nb, 0);
  for (std::size_t k = 0; k < nb; ++k) {
    for (std::size_t i = k * len; i < (k + 1) * len; ++i) {
      m[k] += mu[i];
      tc[k] += t[i];
    }
    m[k] /= double(len);
    tc[k] /= double(len);
  }
  // Last half: level, a fitted line and the two noise estimates.
  const std::size_t h = nb / 2;
  std::vector<double> last(m.begin() + long(h), m.end());
  r.level = median_of(last);
  double st = 0, sm = 0;
  for (std::size_t k = h; k < nb; ++k) {
    st += tc[k];
    sm += m[k];
  }
  const double nh = double(nb - h), tb = st / nh, mb = sm / nh;
  double stt = 0, stm = 0;
  for (std::size_t k = h; k < nb; ++k) {
    stt += (tc[k] - tb) * (tc[k] - tb);
    stm += (tc[k] - tb) * (m[k] - mb);
  }
  const double slope = stt > 0 ? stm / stt : 0;
  double res = 0;
  for (std::size_t k = h; k < nb; ++k) {
    const double e = m[k] - (mb + slope * (tc[k] - tb));
    res += e * e;
  }
  const double sd_res = nh > 2 ? std::sqrt(res / (nh - 2)) : 0;
  double within = 0;
  for (std::size_t k = h; k < nb; ++k)
    for (std::size_t i = k * len; i < (k + 1) * len; ++i)
      within += (mu[i] - m[k]) * (mu[i] - m[k]);
  const double sd_within = std::sqrt(within / double((nb - h) * len - 1)) / std::sqrt(double(len));
  r.noise = std::max(sd_res, sd_within);
  r.trend = slope * (tc[nb - 1] - tc[h]);
  r.reached = std::fabs(r.trend) <= p.n_sigma * r.noise;
  for (std::size_t k = 0; k < nb; ++k)
    if (m[k] >= r.level - p.n_sigma * r.noise) {
      r.i_start = k * len;
      r.t_start = t[r.i_start];
      break;
    }
  return r;
}

ChanceLevel match_rate_chance(const std::vector<double>& te, const std::vector<double>& ta,
                              double travel, double tol, double t0, double t1, std::size_t n) {
  // Offsets closer to 0 (or T) than the match window would keep the true
  // alignment: they are left out.
  const double T = t1 - t0, g = travel + 2 * tol;
  if (te.empty() || !(T > 2 * g)) return {};
  std::vector<double> v, s(te.size());
  for (std::size_t k = 0; k < n; ++k) {
    const double tau = g + double(k + 1) * (T - 2 * g) / double(n + 1);
    for (std::size_t i = 0; i < te.size(); ++i)
      s[i] = t0 + std::fmod(te[i] - t0 + tau, T);
    v.push_back(match_rate(s, ta, travel, tol));
  }
  return summarise(v);
}

ChanceLevel xcorr_chance(const std::vector<double>& a, const std::vector<double>& b, int max_lag,
                         std::size_t n) {
  const std::size_t len = std::min(a.size(), b.size());
  const std::size_t lo = std::size_t(std::max(0, max_lag)) + 1;
  if (len < 2 * lo + 1) return {};
  const std::size_t span = len - 2 * lo + 1; // offsets lo .. len - lo
  const std::size_t m = std::min(n, span);
  std::vector<double> v, sb(len);
  for (std::size_t k = 0; k < m; ++k) {
    const std::size_t off = lo + (k * span) / m;
    for (std::size_t i = 0; i < len; ++i)
      sb[i] = b[(i + off) % len];
    v.push_back(
        cross_correlation(std::vector<double>(a.begin(), a.begin() + long(len)), sb, max_lag).best);
  }
  return summarise(v);
}

std::vector<ChainTrack> track_chains(const std::vector<ChainObservation>& obs,
                                     const TrackParams& p) {
  std::vector<ChainTrack> tracks;
  std::vector<std::size_t> last_frame; // per track
  auto overlap = [](const std::vector<int32_t>& a, const std::vector<int32_t>& b) {
    std::size_t i = 0, j = 0, c = 0;
    while (i < a.size() && j < b.size()) {
      if (a[i] < b[j])
        ++i;
      else if (b[j] < a[i])
        ++j;
      else {
        ++c;
        ++i;
        ++j;
      }
    }
    const std::size_t m = std::min(a.size(), b.size());
    return m ? double(c) / double(m) : 0.0;
  };
  std::size_t i = 0;
  while (i < obs.size()) {
    std::size_t j = i;
    while (j < obs.size() && obs[j].frame == obs[i].frame)
      ++j;
    const std::size_t f = obs[i].frame;
    // Candidate (overlap, observation, track) pairs of this frame, best first;
    // ties by observation then track index keep the result independent of sort internals.
    std::vector<std::tuple<double, std::size_t, std::size_t>> cand;
    for (std::size_t q = i; q < j; ++q)
      for (std::size_t k = 0; k < tracks.size(); ++k) {
        if (last_frame[k] >= f || f - last_frame[k] > p.max_gap + 1) continue;
        const double o = overlap(obs[q].elements, obs[tracks[k].obs.back()].elements);
        if (o >= p.min_overlap) cand.emplace_back(-o, q, k);
      }
    std::sort(cand.begin(), cand.end());
    std::vector<uint8_t> used_obs(j - i, 0), used_track(tracks.size(), 0);
    for (const auto& [no, q, k] : cand) {
      if (used_obs[q - i] || used_track[k]) continue;
      used_obs[q - i] = used_track[k] = 1;
      tracks[k].obs.push_back(q);
      last_frame[k] = f;
    }
    for (std::size_t q = i; q < j; ++q)
      if (!used_obs[q - i]) {
        tracks.push_back({});
        tracks.back().obs.push_back(q);
        last_frame.push_back(f);
      }
    i = j;
  }
  for (auto& tr : tracks) {
    tr.t_first = obs[tr.obs.front()].t;
    tr.t_last = obs[tr.obs.back()].t;
    std::vector<double> r;
    for (std::size_t q : tr.obs)
      r.push_back(obs[q].r_G);
    mean_sd(r, tr.r_G_mean, tr.r_G_sd);
  }
  return tracks;
}

} // namespace gouge::postproc
