// ThreadSplit (balance.hpp): the threads' contiguous block ranges follow the
// measured cost, stay a partition of the blocks, and survive a noisy step.
#include "gouge/solver/balance.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

using gouge::solver::ThreadSplit;

namespace {
// The ranges cover [0, n) in order, without gaps or overlaps.
void check_partition(const ThreadSplit& s, std::size_t n) {
  REQUIRE(s.lo(0) == 0);
  REQUIRE(s.hi(s.threads() - 1) == n);
  for (int t = 0; t < s.threads(); ++t) {
    REQUIRE(s.lo(t) <= s.hi(t));
    if (t > 0) REQUIRE(s.lo(t) == s.hi(t - 1));
  }
}
// One step of a synthetic pass: each thread's time is the true cost of its
// range (`noise[t]` times it), then learn().
std::vector<double> step(ThreadSplit& s, const std::vector<double>& cost,
                         const std::vector<double>& noise = {}) {
  std::vector<double> tau(std::size_t(s.threads()), 0);
  for (int t = 0; t < s.threads(); ++t) {
    for (std::size_t b = s.lo(t); b < s.hi(t); ++b)
      tau[std::size_t(t)] += cost[b];
    if (!noise.empty()) tau[std::size_t(t)] *= noise[std::size_t(t)];
    s.record(t, tau[std::size_t(t)]);
  }
  s.learn();
  return tau;
}
double imbalance(const std::vector<double>& tau) {
  return *std::max_element(tau.begin(), tau.end()) / *std::min_element(tau.begin(), tau.end());
}
} // namespace

TEST_CASE("thread split: a partition of the blocks for any count", "[solver][unit]") {
  for (std::size_t n : {0, 1, 3, 7, 64, 1000})
    for (int T : {1, 2, 3, 8}) {
      ThreadSplit s;
      s.prepare(n, T);
      REQUIRE(s.threads() == T);
      check_partition(s, n);
      if (n >= std::size_t(T)) // uniform costs: ranges within one block of each other
        for (int t = 0; t < T; ++t)
          CHECK(s.hi(t) - s.lo(t) >= n / std::size_t(T) - 1);
    }
}

TEST_CASE("thread split: converges to equal times on uneven blocks", "[solver][unit]") {
  // the second half of the blocks costs 3 times the first (grain elements
  // after block elements, say)
  const std::size_t n = 400;
  std::vector<double> cost(n, 1.0);
  for (std::size_t b = n / 2; b < n; ++b)
    cost[b] = 3.0;
  for (int T : {2, 3, 4}) {
    ThreadSplit s;
    s.prepare(n, T);
    const double first = imbalance(step(s, cost));
    CHECK(first > 1.9); // the uniform start is far off
    double last = first;
    for (int k = 0; k < 40; ++k) {
      last = imbalance(step(s, cost));
      check_partition(s, n);
    }
    CHECK(last < 1.05);
    // once balanced, the threads' times agree to within a block or two
  }
}

TEST_CASE("thread split: one preempted step moves a cut only part of the way", "[solver][unit]") {
  const std::size_t n = 200;
  const std::vector<double> cost(n, 1.0);
  ThreadSplit s;
  s.prepare(n, 2);
  for (int k = 0; k < 5; ++k)
    step(s, cost);
  REQUIRE(s.hi(0) == 100);
  step(s, cost, {1.0, 10.0}); // thread 1 lost its core for most of a step
  // held to a factor 2 of cost a step: thread 1 keeps at least a third
  CHECK(s.hi(0) <= 140);
  CHECK(s.hi(0) > 100);
  for (int k = 0; k < 40; ++k)
    step(s, cost);
  CHECK(s.hi(0) >= 98);
  CHECK(s.hi(0) <= 102);
}

TEST_CASE("thread split: a new block count keeps the learned profile", "[solver][unit]") {
  std::vector<double> cost(300, 1.0);
  for (std::size_t b = 0; b < 100; ++b)
    cost[b] = 4.0; // the first third is expensive
  ThreadSplit s;
  s.prepare(300, 2);
  for (int k = 0; k < 40; ++k)
    step(s, cost);
  const double rel = double(s.hi(0)) / 300.0;
  CHECK(rel < 0.4);  // thread 0 took the expensive blocks and few others
  s.prepare(330, 2); // a rebuilt list with 10 % more blocks, same layout
  check_partition(s, 330);
  CHECK(double(s.hi(0)) / 330.0 == Approx(rel).margin(0.02));
  s.prepare(330, 3); // another thread count starts over, uniform
  check_partition(s, 330);
  CHECK(s.hi(0) == 110);
}
