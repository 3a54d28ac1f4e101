// Benchmark of the shear stage: element-steps per second, pairs per step,
// time split and memory (used by `gouge bench` and bench/bench_solver).
#pragma once

#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/solver.hpp"

#include <string>
#include <vector>

namespace gouge::solver {

struct BenchResult {
  int threads = 1;
  long steps = 0;
  std::size_t elements = 0, grain_elements = 0, nodes = 0;
  double wall_s = 0;
  double elem_steps_per_s = 0, grain_elem_steps_per_s = 0;
  double pairs_per_step = 0, touching_per_step = 0;
  Timings time;
  double consolidated_at = 0;   ///< simulated time of the switch to shear [s]
  double bytes_per_element = 0; ///< solver state + mesh, counted from the arrays
  /// User-space instructions retired by the timed steps per element-step
  /// (hardware counter of the calling thread, so 1-thread runs only; 0 where
  /// the counter cannot be opened). Stable where wall times are not.
  double instr_per_elem_step = 0;
  /// Each thread's busy time per step [s] in the balanced passes (pairs,
  /// elements with the contact law's serial part, nodes); empty on one thread.
  std::vector<double> busy[3];
  /// On several ranks, at the end (the shares move with the ranks' times):
  /// this rank's ghost nodes, the ranks it exchanges with, and its element
  /// blocks computed over those it owns.
  std::size_t ghost_nodes = 0, halo_peers = 0;
  double redundancy = 1;
  double law_share = 0;    ///< Solver::law_share() of rank 0 at the end
  std::vector<double> cut; ///< where each rank's share starts, as a fraction (+ 1)
};

/// Consolidates `sv` (untimed) until the scene's criterion settles it or
/// t reaches max_time [s], then switches it to shear.
void consolidate(Solver& sv, double max_time);

/// Times `steps` shear steps of a copy of `sv` on `threads` OpenMP threads.
/// With `phases`, the step's phases are timed too (Timings::phase).
BenchResult bench_shear(const Solver& sv, long steps, int threads, bool phases = false);

/// The mesh and the current state of `sv` repeated k times along x (periodic
/// cell k L): a consolidated pack k times as long without re-consolidating.
/// Returns the tiled mesh; `state` receives x, y, vx, vy of the tiled nodes.
mesh::Mesh tile(const Solver& sv, int k, std::vector<double> state[4]);

/// Peak resident set of this process [bytes] (VmHWM), 0 if unknown.
std::size_t peak_rss_bytes();

/// The whole benchmark behind `gouge bench` and bench/bench_solver: takes the
/// scene's mesh `m` (with `disks` grains; the caller builds it, so the solver
/// does not link the mesher), consolidates it (untimed, up to max_cons [s]),
/// tiles it by each scale and prints one table row per (scale, thread count)
/// to stdout, then the peak memory. With `from` (a checkpoint's State of
/// this scene and mesh) it starts there instead of at t = 0, and consolidates
/// further only if that State is still in consolidation. A periodic cell is
/// tiled by each scale; a finite layer is timed at scale 1 as it is. `order`:
/// the numbering the timed solvers run in (reorder_mesh). `phases`: a line
/// per rank with the step's time by phase (Timings::Phase), which costs a
/// clock read per phase.
void bench_table(const mesh::Mesh& m, std::size_t disks, const scene::Scene& s, long steps,
                 const std::vector<int>& scales, const std::vector<int>& threads, double max_cons,
                 const State* from = nullptr, const std::string& order = "mesh",
                 bool phases = false);

/// The mesh `m` with its elements and nodes renumbered: "mesh" keeps the
/// mesh's order, "hilbert" sorts the elements by the Hilbert index of their
/// centroids and numbers the nodes in the order those elements first use
/// them, "random" shuffles both (fixed seed). node_old[new id] = old id.
/// For the benchmark's locality figures; the solver itself runs in the
/// mesh's numbering.
mesh::Mesh reorder_mesh(const mesh::Mesh& m, const std::string& order,
                        std::vector<int32_t>& node_old);

} // namespace gouge::solver
