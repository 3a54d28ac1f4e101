// Shear-stage benchmark (see bench.hpp).
#include "gouge/solver/bench.hpp"

#include "gouge/mesh/build.hpp"

#include <omp.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <string>

namespace gouge::solver {

template <class T> static std::size_t vb(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

std::size_t solver_bytes(const Solver& s) {
  std::size_t b = 0;
  b += vb(s.x) + vb(s.y) + vb(s.vx) + vb(s.vy) + vb(s.fx) + vb(s.fy) + vb(s.mass) + vb(s.fext_x) +
       vb(s.fext_y);
  b += vb(s.fix) + vb(s.pvx) + vb(s.pvy) + vb(s.slave_of);
  b += vb(s.tri) + vb(s.ref) + vb(s.emu) + vb(s.elam) + vb(s.eks) + vb(s.erho) + vb(s.eE) +
       vb(s.exi) + vb(s.eh);
  b += vb(s.group) + vb(s.side) + vb(s.celems);
  b += vb(s.pa) + vb(s.pb) + vb(s.pshift) + vb(s.pft) + vb(s.pfn) + vb(s.pnx) + vb(s.pny) +
       vb(s.ptouch) + vb(s.pslide) + vb(s.plaw) + vb(s.pforce);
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

void consolidate(Solver& sv, double max_time) {
  RunOptions o;
  o.progress = false;
  o.stop_at_shear = true;
  o.until = max_time;
  sv.run(o);
  sv.set_stage(1);
}

BenchResult bench_shear(const Solver& base, long steps, int threads) {
  omp_set_num_threads(threads);
  Solver sv(base);
  sv.prm.parallel_min = 0; // time what the threads really give, at any size
  sv.timing = Timings{};
  double pairs = 0, touch = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < steps; ++i) {
    sv.step();
    pairs += double(sv.pa.size());
    if ((i & 15) == 0) {
      std::size_t c = 0;
      for (auto t : sv.ptouch)
        c += t;
      touch += 16.0 * double(c);
    }
  }
  const double w = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  BenchResult r;
  r.threads = threads;
  r.consolidated_at = base.t;
  r.steps = steps;
  r.elements = sv.ne;
  r.nodes = sv.nn;
  for (std::size_t e = 0; e < sv.ne; ++e)
    r.grain_elements += sv.side[e] == 0;
  r.wall_s = w;
  r.elem_steps_per_s = double(steps) * double(sv.ne) / w;
  r.grain_elem_steps_per_s = double(steps) * double(r.grain_elements) / w;
  r.pairs_per_step = pairs / double(steps);
  r.touching_per_step = touch / double(steps);
  r.time = sv.timing;
  r.bytes_per_element = double(solver_bytes(sv)) / double(sv.ne);
  return r;
}

mesh::Mesh tile(const Solver& sv, int k, std::vector<double> state[4]) {
  const mesh::Mesh& m = sv.mesh;
  if (!m.periodic_x || k < 1) throw std::runtime_error("tile() needs a periodic mesh and k >= 1");
  const double L = m.period;
  const std::size_t nn = m.num_nodes(), ne = m.num_triangles();
  int32_t npart = 0;
  for (int32_t p : m.particle)
    npart = std::max(npart, p + 1);
  mesh::Mesh t;
  t.bodies = m.bodies;
  t.periodic_x = true;
  t.period = k * L;
  for (int c = 0; c < 4; ++c)
    state[c].clear();
  for (int r = 0; r < k; ++r) {
    for (std::size_t i = 0; i < nn; ++i) {
      t.x.push_back(m.x[i] + r * L);
      t.y.push_back(m.y[i]);
      state[0].push_back(sv.x[i] + r * L);
      state[1].push_back(sv.y[i]);
      state[2].push_back(sv.vx[i]);
      state[3].push_back(sv.vy[i]);
    }
    for (std::size_t q = 0; q < 3 * ne; ++q)
      t.tri.push_back(m.tri[q] + int32_t(r * nn));
    for (std::size_t e = 0; e < ne; ++e) {
      t.body.push_back(m.body[e]);
      t.particle.push_back(m.particle[e] >= 0 ? m.particle[e] + r * npart : -1);
    }
    for (const auto& [name, v] : m.node_sets)
      for (int32_t i : v)
        t.node_sets[name].push_back(i + int32_t(r * nn));
    for (auto [sl, ma] : m.periodic_pairs)
      t.periodic_pairs.emplace_back(sl + int32_t(r * nn), ma + int32_t(((r + 1) % k) * nn));
  }
  return t;
}

void bench_table(const scene::Scene& s, long steps, const std::vector<int>& scales,
                 const std::vector<int>& threads, double max_cons) {
  std::printf("%ld timed shear steps after an untimed consolidation (criterion or t = %.3g s)\n",
              steps, max_cons);
  const mesh::Built b = mesh::build_mesh(s);
  Solver base(b.mesh, s);
  consolidate(base, max_cons);
  std::printf("consolidated 1x cell to t = %.4g s (stage %d), dt = %.4g s\n", base.t, base.stage,
              base.dt);
  std::printf("%-6s %-8s %-7s %-7s %-12s %-12s %-9s %-9s %-34s %s\n", "scale", "elements", "disks",
              "threads", "elem-st/s", "grain-el/s", "pairs/st", "touch/st",
              "elements/detect/contact/update %", "B/elem");
  for (int k : scales) {
    std::vector<double> st[4];
    const mesh::Mesh tm = tile(base, k, st);
    scene::Scene sk = s;
    sk.geometry.layer_length *= k;
    Solver sv(tm, sk);
    sv.x = st[0];
    sv.y = st[1];
    sv.vx = st[2];
    sv.vy = st[3];
    sv.set_stage(1);
    for (int t : threads) {
      const auto r = bench_shear(sv, steps, t);
      const double tot = r.time.elements + r.time.detection + r.time.contact + r.time.update;
      std::printf("%-6d %-8zu %-7zu %-7d %-12.3g %-12.3g %-9.0f %-9.0f %5.1f / %5.1f / %5.1f / "
                  "%5.1f        %.0f\n",
                  k, r.elements, b.disks.size() * std::size_t(k), t, r.elem_steps_per_s,
                  r.grain_elem_steps_per_s, r.pairs_per_step, r.touching_per_step,
                  100 * r.time.elements / tot, 100 * r.time.detection / tot,
                  100 * r.time.contact / tot, 100 * r.time.update / tot, r.bytes_per_element);
      std::fflush(stdout);
    }
  }
  std::printf("peak RSS %.1f MB\n", double(peak_rss_bytes()) / 1048576.0);
}

} // namespace gouge::solver
