// Contiguous ranges of fixed blocks for the threads of the step's parallel
// region, balanced by what each thread's range cost at the last steps.
//
// Why measured and not modelled: a block's cost depends on the scene and the
// state (touching pairs cost about 30 box tests; grain elements gather more
// contacts than block elements; the master thread also runs the contact
// law's serial part) and on the machine (another process sharing a core).
// Why contiguous and not dynamic: a thread that computes the same blocks at
// every step finds their data in its own cache; handing blocks out
// dynamically (OpenMP's dynamic schedule by 1 or 4 blocks, or guided)
// measured 0.48-0.73x of a static split on the 4x demo tile on the 2-core
// machine, whose caches below the last level are per core.
//
// A split never changes a bit: every block's sum is formed by one thread in
// the block's own order and the blocks' sums are added in block order after
// the region, whoever computed them. So the split may follow the clock.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace gouge::solver {

class ThreadSplit {
public:
  /// Ranges of `n` blocks for `threads` threads. A change of `threads`
  /// forgets the learned costs; a change of `n` (a rebuilt contact list)
  /// stretches them over the new blocks (the list keeps its spatial order).
  void prepare(std::size_t n, int threads);
  int threads() const { return int(tau_.size()); }
  /// Thread t's blocks [lo(t), hi(t)).
  std::size_t lo(int t) const { return cut_[std::size_t(t)]; }
  std::size_t hi(int t) const { return cut_[std::size_t(t) + 1]; }
  /// Thread t's busy time for its range at this step [s] (each thread its own).
  void record(int t, double seconds) {
    tau_[std::size_t(t)] = seconds;
    busy_[std::size_t(t)] += seconds;
  }
  /// Each thread's busy time summed over the recorded steps [s] (benchmarks).
  const std::vector<double>& busy() const { return busy_; }
  void reset_busy() { std::fill(busy_.begin(), busy_.end(), 0.0); }
  /// On one thread, after every thread recorded: each range's blocks take
  /// the measured over the predicted cost (damped: its square root, held to
  /// [1/2, 2] a step, so one preempted step moves a cut only part of the
  /// way), and the cuts move to equal predicted costs.
  void learn();
  /// The learned cost of block b, relative (the mean is 1).
  double cost(std::size_t b) const { return w_[b]; }

private:
  void cut();
  std::vector<double> w_;        // cost per block, mean 1
  std::vector<std::size_t> cut_; // threads + 1 cuts, cut_[0] = 0, cut_.back() = n
  std::vector<double> tau_;      // each thread's time at this step, < 0: none
  std::vector<double> busy_;     // each thread's recorded time, summed
};

} // namespace gouge::solver
