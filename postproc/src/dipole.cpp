// Dipole field, events and tether separation (dipole.hpp; README "Dipoles").
#include "gouge/postproc/dipole.hpp"
#include "gouge/postproc/common.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>

namespace gouge::postproc {
namespace {
const double nan = std::numeric_limits<double>::quiet_NaN();

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

} // namespace

DipoleField dipole_field(const SensorGrid& g, const PairingParams& p) {
  const std::size_t nt = g.nt, ns = g.ns;
  if (g.top_vx.size() < nt * ns || g.bot_vx.size() < nt * ns || g.top_x.size() < nt * ns ||
      g.bot_x.size() < nt * ns)
    throw std::invalid_argument("dipole_field: sensor arrays smaller than nt x ns");
  DipoleField f;
  f.nt = nt;
  f.ns = ns;
  f.D.assign(nt * ns, nan);
  f.pair.assign(nt * ns, -1);
  double s = p.spacing;
  if (!(s > 0) && ns > 1 && nt > 0) {
    std::vector<double> xs(g.top_x.begin(), g.top_x.begin() + long(ns)), d;
    std::sort(xs.begin(), xs.end());
    for (std::size_t i = 1; i < ns; ++i)
      d.push_back(xs[i] - xs[i - 1]);
    s = median(d);
  }
  f.spacing = s;
  const double tol = p.max_distance * (s > 0 ? s : 1.0);
  const double L = p.period;
  std::vector<std::pair<double, int32_t>> bx(ns);
  for (std::size_t t = 0; t < nt; ++t) {
    const double* xb = &g.bot_x[t * ns];
    for (std::size_t j = 0; j < ns; ++j)
      bx[j] = {wrap(xb[j], L), int32_t(j)};
    std::sort(bx.begin(), bx.end());
    for (std::size_t n = 0; n < ns; ++n) {
      const double xt = wrap(g.top_x[t * ns + n], L);
      auto it = std::lower_bound(bx.begin(), bx.end(), std::make_pair(xt, int32_t(-1)));
      // Candidates: the neighbours of the insertion point, with wrap-around.
      int32_t best = -1;
      double bd = std::numeric_limits<double>::infinity();
      const long k = long(it - bx.begin());
      for (long c : {k - 1, k, 0L, long(ns) - 1}) {
        if (c < 0 || c >= long(ns)) continue;
        const double d = std::fabs(min_image(bx[std::size_t(c)].first - xt, L));
        if (d < bd) {
          bd = d;
          best = bx[std::size_t(c)].second;
        }
      }
      if (best < 0 || bd > tol) {
        ++f.unpaired;
        continue;
      }
      f.pair[t * ns + n] = best;
      f.D[t * ns + n] = 0.5 * (g.top_vx[t * ns + n] - g.bot_vx[t * ns + std::size_t(best)]);
    }
  }
  return f;
}

std::vector<int8_t> dipole_bands(const std::vector<double>& D, const double edges[3]) {
  std::vector<int8_t> b(D.size(), -1);
  for (std::size_t i = 0; i < D.size(); ++i) {
    if (!std::isfinite(D[i])) continue;
    const double a = std::fabs(D[i]);
    b[i] = a >= edges[2] ? 3 : a >= edges[1] ? 2 : a >= edges[0] ? 1 : 0;
  }
  return b;
}

std::vector<DipoleEvent> find_events(const DipoleField& f, const EventParams& p,
                                     std::vector<int32_t>* label) {
  if (!(p.threshold > 0)) throw std::invalid_argument("find_events: threshold must be > 0");
  const std::size_t nt = f.nt, ns = f.ns, N = nt * ns;
  std::vector<int32_t> id(N, -1);
  std::vector<std::size_t> pts;
  for (std::size_t i = 0; i < N; ++i)
    if (std::isfinite(f.D[i]) && std::fabs(f.D[i]) >= p.threshold) {
      id[i] = int32_t(pts.size());
      pts.push_back(i);
    }
  UnionFind uf(pts.size());
  const long gt = std::max(0, p.gap_t), gn = std::max(0, p.gap_n);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const long t = long(pts[k] / ns), n = long(pts[k] % ns);
    // Link to every earlier neighbour (previous rows, or this row to the left).
    for (long dt = -gt; dt <= 0; ++dt) {
      const long tt = t + dt;
      if (tt < 0) continue;
      for (long dn = -gn; dn <= gn; ++dn) {
        if (dt == 0 && dn >= 0) break;
        const long nn = n + dn;
        if (nn < 0 || nn >= long(ns)) continue;
        const int32_t o = id[std::size_t(tt) * ns + std::size_t(nn)];
        if (o >= 0) uf.join(int32_t(k), o);
      }
    }
  }
  // Gather clusters in order of their first point (= start row, then sensor).
  std::vector<int32_t> ev_of_root(pts.size(), -1);
  std::vector<DipoleEvent> ev;
  std::vector<double> wsum, wn;
  std::vector<std::vector<uint8_t>> used;
  std::vector<int32_t> ev_of_pt(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const int32_t r = uf.find(int32_t(k));
    if (ev_of_root[r] < 0) {
      ev_of_root[r] = int32_t(ev.size());
      DipoleEvent e;
      e.t0 = e.t1 = pts[k] / ns;
      e.n0 = e.n1 = int(pts[k] % ns);
      ev.push_back(e);
      wsum.push_back(0);
      wn.push_back(0);
      used.emplace_back(ns, 0);
    }
    const int32_t q = ev_of_root[r];
    ev_of_pt[k] = q;
    DipoleEvent& e = ev[q];
    const std::size_t t = pts[k] / ns;
    const int n = int(pts[k] % ns);
    const double a = std::fabs(f.D[pts[k]]);
    e.t0 = std::min(e.t0, t);
    e.t1 = std::max(e.t1, t);
    e.n0 = std::min(e.n0, n);
    e.n1 = std::max(e.n1, n);
    ++e.points;
    if (!used[q][n]) {
      used[q][n] = 1;
      ++e.sensors;
    }
    if (a > e.peak) {
      e.peak = a;
      e.t_peak = t;
      e.n_peak = n;
    }
    wsum[q] += a;
    wn[q] += a * n;
  }
  std::vector<int32_t> remap(ev.size(), -1);
  std::vector<DipoleEvent> out;
  for (std::size_t q = 0; q < ev.size(); ++q) {
    if (ev[q].points < p.min_points || ev[q].t1 - ev[q].t0 + 1 < p.min_rows) continue;
    ev[q].centre_n = wn[q] / wsum[q];
    remap[q] = int32_t(out.size());
    out.push_back(ev[q]);
  }
  if (label) {
    label->assign(N, -1);
    for (std::size_t k = 0; k < pts.size(); ++k)
      (*label)[pts[k]] = remap[ev_of_pt[k]];
  }
  return out;
}

Tether tether_separation(const SensorGrid& g, const DipoleField& f, const DipoleEvent& e,
                         const TetherParams& p) {
  Tether r;
  if (!(p.layer_thickness > 0))
    throw std::invalid_argument("tether_separation: layer_thickness must be > 0");
  const std::size_t ns = g.ns, nt = g.nt;
  const double s = f.spacing > 0 ? f.spacing : 1.0, L = p.period;
  if (e.sensors > p.max_sensors) {
    r.reason = "not small: too many sensors";
    return r;
  }
  const double dur = g.time[e.t1] - g.time[e.t0];
  if (p.max_duration > 0 && dur > p.max_duration) {
    r.reason = "not small: too long";
    return r;
  }
  if (e.t0 < p.baseline + p.pad) {
    r.reason = "too close to the start for a baseline";
    return r;
  }
  const std::size_t w0 = e.t0 - p.pad, w1 = std::min(nt - 1, e.t1 + p.pad);
  const std::size_t b0 = w0 - p.baseline;
  // Event centre and x extent from the T sensors' current x at the peak row,
  // unwrapped about the centre.
  const std::size_t tp = e.t_peak;
  const int nc = int(std::lround(e.centre_n));
  r.x_centre = g.top_x[tp * ns + std::size_t(nc)];
  double lo = 0, hi = 0;
  for (int n = e.n0; n <= e.n1; ++n) {
    const double d = min_image(g.top_x[tp * ns + std::size_t(n)] - r.x_centre, L);
    lo = std::min(lo, d);
    hi = std::max(hi, d);
  }
  lo -= p.margin * s;
  hi += p.margin * s;
  // d_X^*(n) = sum over the window of (V - baseline) dt, for the sensors of
  // each side whose x (at the peak row) falls inside the extent; positions
  // are kept relative to x_centre, in spacings, for the cross-correlation.
  struct Side {
    std::vector<double> u, d; ///< position (x - x_centre) / s, displacement [m]
  } sT, sB;
  auto side = [&](const std::vector<double>& V, const std::vector<double>& X, Side& sd,
                  double& centroid, double& sum, double& opposite, std::size_t& used) {
    std::vector<double> xs, ds;
    for (std::size_t n = 0; n < ns; ++n) {
      const double rel = min_image(X[tp * ns + n] - r.x_centre, L);
      if (rel < lo || rel > hi) continue;
      double base = 0;
      for (std::size_t t = b0; t < w0; ++t)
        base += V[t * ns + n];
      base /= double(w0 - b0);
      double d = 0;
      for (std::size_t t = w0; t <= w1; ++t) {
        const double dt = t + 1 < nt ? g.time[t + 1] - g.time[t] : g.time[t] - g.time[t - 1];
        d += (V[t * ns + n] - base) * dt;
      }
      xs.push_back(r.x_centre + rel);
      ds.push_back(d);
      sd.u.push_back(rel / s);
      sd.d.push_back(d);
    }
    used = ds.size();
    if (p.noise_k > 0 && ds.size() >= 4) {
      std::vector<double> dev(ds);
      const double m = median(dev);
      for (double& v : dev)
        v = std::fabs(v - m);
      const double cut = p.noise_k * 1.4826 * median(dev);
      std::size_t k = 0;
      for (std::size_t i = 0; i < ds.size(); ++i)
        if (std::fabs(ds[i]) >= cut) {
          ds[k] = ds[i];
          xs[k] = xs[i];
          ++k;
        }
      ds.resize(k);
      xs.resize(k);
    }
    sum = 0;
    double a = 0;
    for (double d : ds) {
      sum += d;
      a += std::fabs(d);
    }
    double against = 0;
    for (double d : ds)
      if ((d > 0) != (sum > 0) && d != 0) against += std::fabs(d);
    opposite = a > 0 ? against / a : 1.0;
    // Weights must share a sign: drop the minority-sign entries (their share
    // is bounded by max_opposite).
    std::vector<double> xk, wk;
    for (std::size_t i = 0; i < ds.size(); ++i)
      if ((ds[i] > 0) == (sum > 0) && ds[i] != 0) {
        xk.push_back(xs[i]);
        wk.push_back(std::fabs(ds[i]));
      }
    centroid = (circular_mean(xk, wk, L, r.x_centre) - r.x_centre) / s;
  };
  double cT, cB;
  side(g.top_vx, g.top_x, sT, cT, r.dT, r.opposite_T, r.used_T);
  side(g.bot_vx, g.bot_x, sB, cB, r.dB, r.opposite_B, r.used_B);
  r.n_T = cT;
  r.n_B = cB;
  // Estimator-free check: slide -d^B along x over d^T and take the best
  // overlap. It assumes nothing about signs or centroids, so it is computed
  // for every event, valid or not.
  {
    const int K = p.xc_max_shift > 0 ? p.xc_max_shift : std::max(1, p.margin);
    std::vector<std::size_t> ord(sB.u.size());
    std::iota(ord.begin(), ord.end(), std::size_t(0));
    std::sort(ord.begin(), ord.end(),
              [&](std::size_t a, std::size_t b) { return sB.u[a] < sB.u[b]; });
    std::vector<double> bu, bd;
    for (std::size_t i : ord) {
      bu.push_back(sB.u[i]);
      bd.push_back(-sB.d[i]);
    }
    auto minus_dB = [&](double u) {
      if (bu.empty() || u < bu.front() || u > bu.back()) return 0.0;
      const auto it = std::upper_bound(bu.begin(), bu.end(), u);
      if (it == bu.end()) return bd.back();
      const std::size_t j = std::size_t(it - bu.begin());
      if (j == 0) return bd.front();
      const double w = (u - bu[j - 1]) / (bu[j] - bu[j - 1]);
      return bd[j - 1] + w * (bd[j] - bd[j - 1]);
    };
    double nT = 0, nB = 0;
    for (double d : sT.d)
      nT += d * d;
    for (double d : sB.d)
      nB += d * d;
    const double norm = std::sqrt(nT * nB);
    r.xc_dn = r.xc_peak = nan;
    if (norm > 0) {
      r.xc_curve.assign(std::size_t(2 * K + 1), 0.0);
      std::size_t best = 0;
      for (int k = -K; k <= K; ++k) {
        double c = 0;
        for (std::size_t i = 0; i < sT.u.size(); ++i)
          c += sT.d[i] * minus_dB(sT.u[i] + k);
        r.xc_curve[std::size_t(k + K)] = c / norm;
        if (r.xc_curve[std::size_t(k + K)] > r.xc_curve[best]) best = std::size_t(k + K);
      }
      double off = 0;
      if (best > 0 && best + 1 < r.xc_curve.size()) {
        const double a = r.xc_curve[best - 1], b = r.xc_curve[best], c = r.xc_curve[best + 1];
        const double den = a - 2 * b + c;
        if (den < 0) off = 0.5 * (a - c) / den;
      }
      r.xc_dn = double(best) - K + off;
      r.xc_peak = r.xc_curve[best];
    }
  }
  if (r.dT == 0 || r.dB == 0 || !std::isfinite(cT) || !std::isfinite(cB)) {
    r.reason = p.noise_k > 0 ? "no displacement above the noise on one side"
                             : "no displacement on one side";
    return r;
  }
  if (r.opposite_T > p.max_opposite || r.opposite_B > p.max_opposite) {
    r.reason = "d_X changes sign inside the window";
    return r;
  }
  r.dn = min_image((cB - cT) * s, L) / s;
  r.r_F = s * r.dn / p.layer_thickness;
  r.valid = true;
  r.reason = "ok";
  return r;
}

} // namespace gouge::postproc
