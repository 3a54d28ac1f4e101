// Benchmark of the shear stage: element-steps per second, pairs per step,
// time split and memory (used by `gouge bench` and bench/bench_solver).
#pragma once

#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/solver.hpp"

#include <string>

namespace gouge::solver {

struct BenchResult {
  int threads = 1;
  long steps = 0;
  std::size_t elements = 0, grain_elements = 0, nodes = 0;
  double wall_s = 0;
  double elem_steps_per_s = 0, grain_elem_steps_per_s = 0;
  double pairs_per_step = 0, touching_per_step = 0;
  Timings time;
  double bytes_per_element = 0; ///< solver state + mesh, counted from the arrays
};

/// Runs `warmup` consolidation steps (untimed), switches to shear and times
/// `steps` steps on `threads` OpenMP threads.
BenchResult bench_shear(const mesh::Mesh& m, const scene::Scene& s, long warmup, long steps, int threads);

/// Bytes held by the solver's arrays (state, model, contact list).
std::size_t solver_bytes(const Solver& s);

/// Peak resident set of this process [bytes] (VmHWM), 0 if unknown.
std::size_t peak_rss_bytes();

} // namespace gouge::solver
