// ThreadSplit (balance.hpp): contiguous block ranges balanced by measured cost.
#include "gouge/solver/balance.hpp"

#include <algorithm>
#include <cmath>

namespace gouge::solver {

void ThreadSplit::prepare(std::size_t n, int threads) {
  const std::size_t T = std::size_t(std::max(1, threads));
  if (T != tau_.size()) {
    tau_.assign(T, -1);
    busy_.assign(T, 0);
    w_.assign(n, 1.0);
    cut();
    return;
  }
  if (n == w_.size()) return;
  // Stretch the learned profile over the new block count: block b of n
  // takes the cost of the old block at the same relative position.
  const std::size_t m = w_.size();
  std::vector<double> w(n, 1.0);
  if (m > 0)
    for (std::size_t b = 0; b < n; ++b)
      w[b] = w_[std::min(m - 1, b * m / std::max<std::size_t>(n, 1))];
  w_.swap(w);
  std::fill(tau_.begin(), tau_.end(), -1.0);
  cut();
}

void ThreadSplit::cut() {
  const std::size_t T = tau_.size(), n = w_.size();
  cut_.assign(T + 1, n);
  cut_[0] = 0;
  double total = 0;
  for (double v : w_)
    total += v;
  // thread t's range ends at the first block whose end reaches (t+1)/T of the cost
  double acc = 0;
  std::size_t b = 0;
  for (std::size_t t = 1; t < T; ++t) {
    const double target = total * double(t) / double(T);
    while (b < n && acc + w_[b] <= target) {
      acc += w_[b];
      ++b;
    }
    // the block that straddles the target goes to the side it mostly lies on
    if (b < n && target - acc > 0.5 * w_[b]) {
      acc += w_[b];
      ++b;
    }
    cut_[t] = std::max(b, cut_[t - 1]);
  }
}

void ThreadSplit::learn() {
  const std::size_t T = tau_.size(), n = w_.size();
  if (T < 2 || n == 0) return;
  // measured over predicted, per range; the mean over the ranges that ran
  std::vector<double> r(T, 0);
  double rs = 0;
  int nr = 0;
  for (std::size_t t = 0; t < T; ++t) {
    double p = 0;
    for (std::size_t b = cut_[t]; b < cut_[t + 1]; ++b)
      p += w_[b];
    if (tau_[t] > 0 && p > 0) {
      r[t] = tau_[t] / p;
      rs += r[t];
      ++nr;
    }
  }
  if (nr < 2) {
    std::fill(tau_.begin(), tau_.end(), -1.0);
    return;
  }
  const double mean = rs / nr;
  for (std::size_t t = 0; t < T; ++t) {
    if (r[t] <= 0) continue;
    const double f = std::clamp(std::sqrt(r[t] / mean), 0.5, 2.0);
    for (std::size_t b = cut_[t]; b < cut_[t + 1]; ++b)
      w_[b] *= f;
  }
  // renormalise to mean 1, so that the costs neither drift nor underflow
  double s = 0;
  for (double v : w_)
    s += v;
  const double k = double(n) / s;
  for (double& v : w_)
    v = std::clamp(v * k, 1e-3, 1e3);
  std::fill(tau_.begin(), tau_.end(), -1.0);
  cut();
}

} // namespace gouge::solver
