// Stress-chain graph, spanning and isolation tests, r_G (chains.hpp; README
// "Stress chains").
#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/common.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace gouge::postproc {
namespace {

// Number of separate intervals after merging those closer than gap; with a
// period L > 0 the intervals lie on a circle. Fills the strand centres.
int count_strands(std::vector<std::pair<double, double>> iv, double gap, double L,
                  std::vector<double>* centres) {
  if (iv.empty()) return 0;
  if (L > 0)
    for (auto& q : iv) {
      const double w = q.second - q.first, a = wrap(q.first, L);
      q = {a, a + w};
    }
  std::sort(iv.begin(), iv.end());
  std::vector<std::pair<double, double>> m{iv[0]};
  for (std::size_t i = 1; i < iv.size(); ++i) {
    if (iv[i].first <= m.back().second + gap)
      m.back().second = std::max(m.back().second, iv[i].second);
    else
      m.push_back(iv[i]);
  }
  if (L > 0 && m.size() > 1 && m.back().second + gap >= m.front().first + L) {
    m.front().first = m.back().first - L;
    m.front().second = std::max(m.front().second, m.back().second - L);
    m.pop_back();
  }
  if (centres)
    for (auto& q : m)
      centres->push_back(wrap(0.5 * (q.first + q.second), L));
  return int(m.size());
}
} // namespace

ChainAnalysis find_chains(const ChainInput& in, const ChainParams& p) {
  if (!(p.layer_thickness > 0))
    throw std::invalid_argument("find_chains: layer_thickness must be > 0");
  const std::size_t ne = in.particle.size();
  if (in.tri.size() < 3 * ne || in.s_comp.size() < ne || in.block.size() < ne)
    throw std::invalid_argument("find_chains: per-element arrays of different sizes");
#ifndef NDEBUG
  // Callers pass a frame of FramesFile, whose reader checks the connectivity.
  assert(in.y.size() == in.x.size() && in.contact_b.size() == in.contact_a.size());
  for (std::size_t q = 0; q < 3 * ne; ++q)
    assert(in.tri[q] >= 0 && std::size_t(in.tri[q]) < in.x.size());
#endif
  const double L = p.period;
  ChainAnalysis r;
  r.threshold = p.threshold_over_N > 0 ? p.threshold_over_N * p.normal_stress : p.threshold;

  // Element geometry, each element made compact about its first node.
  std::vector<double> cx(ne), cy(ne), xlo(ne), xhi(ne), ylo(ne), yhi(ne), h(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const int32_t* t = &in.tri[3 * e];
    const double x0 = in.x[t[0]];
    double X[3], Y[3];
    for (int q = 0; q < 3; ++q) {
      X[q] = x0 + min_image(in.x[t[q]] - x0, L);
      Y[q] = in.y[t[q]];
    }
    cx[e] = (X[0] + X[1] + X[2]) / 3;
    cy[e] = (Y[0] + Y[1] + Y[2]) / 3;
    xlo[e] = std::min({X[0], X[1], X[2]});
    xhi[e] = std::max({X[0], X[1], X[2]});
    ylo[e] = std::min({Y[0], Y[1], Y[2]});
    yhi[e] = std::max({Y[0], Y[1], Y[2]});
    h[e] = std::sqrt(std::fabs((X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0])));
  }
  std::vector<uint8_t> above(ne, 0);
  std::vector<double> hs;
  for (std::size_t e = 0; e < ne; ++e)
    if (in.particle[e] >= 0) {
      hs.push_back(h[e]);
      above[e] = in.s_comp[e] >= r.threshold;
    }
  double gap = p.strand_gap;
  if (!(gap > 0) && !hs.empty()) {
    std::nth_element(hs.begin(), hs.begin() + long(hs.size() / 2), hs.end());
    gap = 0.25 * hs[hs.size() / 2];
  }

  // Links: shared nodes (within a grain: grains share no nodes), contacts.
  UnionFind uf(ne);
  std::vector<int32_t> node_last(in.x.size(), -1);
  for (std::size_t e = 0; e < ne; ++e) {
    if (!above[e]) continue;
    for (int q = 0; q < 3; ++q) {
      int32_t& l = node_last[in.tri[3 * e + q]];
      if (l >= 0) uf.join(int32_t(e), l);
      l = int32_t(e);
    }
  }
  std::vector<int8_t> touch(ne, 0); // bit 1 top, bit 2 bottom
  for (std::size_t k = 0; k < in.contact_a.size(); ++k) {
    if (k < in.contact_fn.size() && !(in.contact_fn[k] > 0)) continue;
    const int32_t a = in.contact_a[k], b = in.contact_b[k];
    if (a < 0 || b < 0 || std::size_t(a) >= ne || std::size_t(b) >= ne) continue;
    if (above[a] && above[b]) uf.join(a, b);
    for (auto [g, o] : {std::pair{a, b}, std::pair{b, a}})
      if (above[g] && in.block[o] != 0) touch[g] |= in.block[o] > 0 ? 1 : 2;
  }

  // Chains, largest first (ties by lowest element).
  std::vector<int32_t> root_id(ne, -1);
  std::vector<std::vector<int32_t>> members;
  for (std::size_t e = 0; e < ne; ++e) {
    if (!above[e]) continue;
    const int32_t rt = uf.find(int32_t(e));
    if (root_id[rt] < 0) {
      root_id[rt] = int32_t(members.size());
      members.emplace_back();
    }
    members[root_id[rt]].push_back(int32_t(e));
  }
  std::vector<std::size_t> order(members.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return members[a].size() > members[b].size();
  });
  r.chain_of.assign(ne, -1);
  for (std::size_t c = 0; c < order.size(); ++c) {
    const auto& mem = members[order[c]];
    Chain ch;
    ch.elements = mem.size();
    std::vector<double> xt, wt, xb, wb;
    double yt = 0, yb = 0;
    for (int32_t e : mem) {
      r.chain_of[e] = int32_t(c);
      if (touch[e] & 1) {
        xt.push_back(cx[e]);
        wt.push_back(1);
        yt += cy[e];
      }
      if (touch[e] & 2) {
        xb.push_back(cx[e]);
        wb.push_back(1);
        yb += cy[e];
      }
    }
    ch.touches_top = !xt.empty();
    ch.touches_bottom = !xb.empty();
    ch.spanning = ch.touches_top && ch.touches_bottom;
    const double ref = ch.touches_top ? circular_mean(xt, wt, L, xt[0]) : cx[mem[0]];
    ch.x_min = ch.x_max = ref;
    for (int32_t e : mem) {
      const double d = ref + min_image(cx[e] - ref, L);
      ch.x_min = std::min(ch.x_min, d);
      ch.x_max = std::max(ch.x_max, d);
    }
    if (ch.touches_top) ch.x_top = wrap(ref, L);
    if (ch.touches_bottom) ch.x_bottom = wrap(circular_mean(xb, wb, L, ref), L);
    if (ch.spanning) {
      ch.r_G = min_image(ch.x_bottom - ch.x_top, L) / p.layer_thickness;
      yt /= double(xt.size());
      yb /= double(xb.size());
      ch.max_strands = 0;
      for (int k = 0; k < std::max(1, p.levels); ++k) {
        const double yk = yb + (k + 0.5) / std::max(1, p.levels) * (yt - yb);
        std::vector<std::pair<double, double>> iv;
        for (int32_t e : mem)
          if (ylo[e] <= yk && yhi[e] >= yk) {
            const double sh = ref + min_image(cx[e] - ref, L) - cx[e];
            iv.emplace_back(xlo[e] + sh, xhi[e] + sh);
          }
        ch.max_strands = std::max(ch.max_strands, count_strands(iv, gap, 0.0, nullptr));
      }
      ch.isolated = ch.max_strands <= 1;
    }
    r.spanning += ch.spanning;
    r.isolated += ch.isolated;
    r.chains.push_back(ch);
  }

  // Strands crossing the mid-plane, over all above-threshold grain elements.
  std::vector<std::pair<double, double>> iv;
  for (std::size_t e = 0; e < ne; ++e)
    if (above[e] && ylo[e] <= p.y_mid && yhi[e] >= p.y_mid) iv.emplace_back(xlo[e], xhi[e]);
  r.strands_mid = std::size_t(count_strands(iv, gap, L, &r.strand_x));
  std::sort(r.strand_x.begin(), r.strand_x.end());
  const std::size_t m = r.strand_x.size();
  if (m >= 2) {
    r.mean_spacing =
        L > 0 ? L / double(m) : (r.strand_x.back() - r.strand_x.front()) / double(m - 1);
  } else {
    r.mean_spacing = std::nan("");
  }
  return r;
}

} // namespace gouge::postproc
