// Shear-stage benchmark (see bench.hpp).
#include "gouge/solver/bench.hpp"

#include <omp.h>

#include <chrono>
#include <fstream>
#include <string>

namespace gouge::solver {

template <class T> static std::size_t vb(const std::vector<T>& v) { return v.capacity() * sizeof(T); }

std::size_t solver_bytes(const Solver& s) {
  std::size_t b = 0;
  b += vb(s.x) + vb(s.y) + vb(s.vx) + vb(s.vy) + vb(s.fx) + vb(s.fy) + vb(s.mass) + vb(s.fext_x) + vb(s.fext_y);
  b += vb(s.fix) + vb(s.pvx) + vb(s.pvy) + vb(s.slave_of);
  b += vb(s.tri) + vb(s.ref) + vb(s.emu) + vb(s.elam) + vb(s.eks) + vb(s.erho) + vb(s.eE) + vb(s.exi) + vb(s.eh);
  b += vb(s.group) + vb(s.side) + vb(s.celems);
  b += vb(s.pa) + vb(s.pb) + vb(s.pshift) + vb(s.pft) + vb(s.pfn) + vb(s.pnx) + vb(s.pny) + vb(s.ptouch) +
       vb(s.pslide) + vb(s.plaw) + vb(s.pforce);
  b += s.private_bytes();
  return b;
}

std::size_t peak_rss_bytes() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

BenchResult bench_shear(const mesh::Mesh& m, const scene::Scene& s, long warmup, long steps, int threads) {
  omp_set_num_threads(threads);
  Solver sv(m, s);
  for (long i = 0; i < warmup; ++i) sv.step();
  sv.set_stage(1);
  sv.timing = Timings{};
  double pairs = 0, touch = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < steps; ++i) {
    sv.step();
    pairs += double(sv.pa.size());
    if ((i & 15) == 0) {
      std::size_t c = 0;
      for (auto t : sv.ptouch) c += t;
      touch += 16.0 * double(c);
    }
  }
  const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BenchResult r;
  r.threads = threads;
  r.steps = steps;
  r.elements = sv.ne;
  r.nodes = sv.nn;
  for (std::size_t e = 0; e < sv.ne; ++e) r.grain_elements += sv.side[e] == 0;
  r.wall_s = w;
  r.elem_steps_per_s = double(steps) * double(sv.ne) / w;
  r.grain_elem_steps_per_s = double(steps) * double(r.grain_elements) / w;
  r.pairs_per_step = pairs / double(steps);
  r.touching_per_step = touch / double(steps);
  r.time = sv.timing;
  r.bytes_per_element = double(solver_bytes(sv)) / double(sv.ne);
  return r;
}

} // namespace gouge::solver
