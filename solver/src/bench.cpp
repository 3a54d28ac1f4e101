// Shear-stage benchmark (see bench.hpp).
#include "gouge/solver/bench.hpp"
#include "gouge/solver/comm.hpp"

#include <linux/perf_event.h>
#include <omp.h>
#include <sys/ioctl.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <string>

namespace gouge::solver {

std::size_t peak_rss_bytes() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
  return 0;
}

namespace {
// Instructions retired in user space by the calling thread (perf_event_open);
// -1 where the kernel refuses the counter (perf_event_paranoid > 2, no PMU).
class InstructionCounter {
public:
  InstructionCounter() {
    perf_event_attr a;
    std::memset(&a, 0, sizeof a);
    a.type = PERF_TYPE_HARDWARE;
    a.size = sizeof a;
    a.config = PERF_COUNT_HW_INSTRUCTIONS;
    a.disabled = 1;
    a.exclude_kernel = 1;
    a.exclude_hv = 1;
    fd_ = int(syscall(SYS_perf_event_open, &a, 0, -1, -1, 0));
  }
  ~InstructionCounter() {
    if (fd_ >= 0) close(fd_);
  }
  InstructionCounter(const InstructionCounter&) = delete;
  InstructionCounter& operator=(const InstructionCounter&) = delete;
  void start() {
    if (fd_ < 0) return;
    ioctl(fd_, PERF_EVENT_IOC_RESET, 0);
    ioctl(fd_, PERF_EVENT_IOC_ENABLE, 0);
  }
  /// Count since start(), or -1.
  double stop() {
    if (fd_ < 0) return -1;
    ioctl(fd_, PERF_EVENT_IOC_DISABLE, 0);
    uint64_t n = 0;
    if (read(fd_, &n, sizeof n) != ssize_t(sizeof n)) return -1;
    return double(n);
  }

private:
  int fd_ = -1;
};
} // namespace

void consolidate(Solver& sv, double max_time) {
  RunOptions o;
  o.progress = false;
  o.stop_at_shear = true;
  o.until = max_time;
  sv.run(o);
  sv.set_stage(1);
}

BenchResult bench_shear(const Solver& base, long steps, int threads, bool phases) {
  omp_set_num_threads(threads);
  Solver sv(base);
  sv.set_parallel_min(0); // time what the threads really give, at any size
  sv.set_phase_clock(phases);
  sv.reset_timings();
  // The code path of `gouge run`: run() with its sampling, energy checks and
  // stage logic, only without files and progress output.
  RunOptions o;
  o.progress = false;
  o.max_steps = steps;
  o.until = 1e300;
  InstructionCounter ic;
  ic.start();
  const RunSummary sum = sv.run(o);
  const double instr = ic.stop();
  const Model& M = sv.model();
  BenchResult r;
  r.threads = threads;
  r.consolidated_at = base.t();
  r.steps = sum.steps;
  r.elements = M.ne;
  r.nodes = M.nn;
  for (std::size_t e = 0; e < M.ne; ++e)
    r.grain_elements += M.role[e] == Role::grain;
  r.wall_s = sum.wall_s;
  r.elem_steps_per_s = double(sum.steps) * double(M.ne) / sum.wall_s;
  r.grain_elem_steps_per_s = double(sum.steps) * double(r.grain_elements) / sum.wall_s;
  r.pairs_per_step = sum.mean_pairs;
  r.touching_per_step = sum.mean_touching;
  r.time = sum.time;
  r.bytes_per_element = double(sv.bytes()) / double(M.ne);
  r.ghost_nodes = sv.ghost_nodes();
  r.halo_peers = sv.halo_peers();
  r.redundancy = sv.redundancy();
  r.law_share = sv.law_share();
  r.cut = sv.rank_cuts();
  if (threads == 1 && instr > 0) r.instr_per_elem_step = instr / (double(sum.steps) * double(M.ne));
  for (int q = 0; q < 3; ++q)
    if (sv.thread_busy(q).size() > 1 && sum.steps > 0)
      for (double b : sv.thread_busy(q))
        r.busy[q].push_back(b / double(sum.steps));
  return r;
}

namespace {
// Index of the cell (x, y) of a 2^16 x 2^16 grid along the Hilbert curve
// (Hilbert 1891; the iterative quadrant-by-quadrant form): at each level the
// quadrant gives two bits, and the coordinates are reflected and swapped so
// that the next level is read in the curve's own frame.
uint64_t hilbert_index(uint32_t x, uint32_t y) {
  const uint32_t n = 1u << 16;
  uint64_t d = 0;
  for (uint32_t s = n / 2; s > 0; s /= 2) {
    const uint32_t rx = (x & s) ? 1 : 0, ry = (y & s) ? 1 : 0;
    d += uint64_t(s) * s * ((3 * rx) ^ ry);
    if (ry == 0) {
      if (rx == 1) {
        x = n - 1 - x;
        y = n - 1 - y;
      }
      std::swap(x, y);
    }
  }
  return d;
}
} // namespace

mesh::Mesh reorder_mesh(const mesh::Mesh& m, const std::string& order,
                        std::vector<int32_t>& node_old) {
  const std::size_t nn = m.num_nodes(), ne = m.num_triangles();
  std::vector<int32_t> eorder(ne);
  std::iota(eorder.begin(), eorder.end(), 0);
  node_old.resize(nn);
  std::iota(node_old.begin(), node_old.end(), 0);
  if (order == "mesh") return m;
  if (order == "random") {
    std::mt19937 rng(12345);
    std::shuffle(eorder.begin(), eorder.end(), rng);
    std::shuffle(node_old.begin(), node_old.end(), rng);
  } else if (order == "hilbert") {
    // elements by the Hilbert index of their centroid on a grid over the
    // mesh's box; nodes in the order the elements first use them, so that an
    // element's nodes lie close to its neighbours'
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (std::size_t i = 0; i < nn; ++i) {
      x0 = std::min(x0, m.x[i]);
      x1 = std::max(x1, m.x[i]);
      y0 = std::min(y0, m.y[i]);
      y1 = std::max(y1, m.y[i]);
    }
    const double span = std::max(x1 - x0, y1 - y0), scale = 65535.0 / (span > 0 ? span : 1);
    std::vector<uint64_t> key(ne);
    for (std::size_t e = 0; e < ne; ++e) {
      const int32_t* t = &m.tri[3 * e];
      const double cx = (m.x[t[0]] + m.x[t[1]] + m.x[t[2]]) / 3,
                   cy = (m.y[t[0]] + m.y[t[1]] + m.y[t[2]]) / 3;
      key[e] = hilbert_index(uint32_t((cx - x0) * scale), uint32_t((cy - y0) * scale));
    }
    std::stable_sort(eorder.begin(), eorder.end(),
                     [&](int32_t a, int32_t b) { return key[a] < key[b]; });
    std::vector<char> seen(nn, 0);
    node_old.clear();
    for (int32_t e : eorder)
      for (int k = 0; k < 3; ++k) {
        const int32_t i = m.tri[3 * std::size_t(e) + k];
        if (!seen[i]) {
          seen[i] = 1;
          node_old.push_back(i);
        }
      }
    for (std::size_t i = 0; i < nn; ++i)
      if (!seen[i]) node_old.push_back(int32_t(i));
  } else {
    throw std::invalid_argument("order '" + order + "' is not mesh, hilbert or random");
  }
  std::vector<int32_t> node_new(nn);
  for (std::size_t q = 0; q < nn; ++q)
    node_new[node_old[q]] = int32_t(q);
  mesh::Mesh r = m;
  for (std::size_t q = 0; q < nn; ++q) {
    r.x[q] = m.x[node_old[q]];
    r.y[q] = m.y[node_old[q]];
  }
  for (std::size_t q = 0; q < ne; ++q) {
    const std::size_t e = std::size_t(eorder[q]);
    for (int k = 0; k < 3; ++k)
      r.tri[3 * q + k] = node_new[m.tri[3 * e + k]];
    r.body[q] = m.body[e];
    r.particle[q] = m.particle[e];
  }
  for (auto& [name, v] : r.node_sets)
    for (int32_t& i : v)
      i = node_new[i];
  for (auto& [sl, ma] : r.periodic_pairs) {
    sl = node_new[sl];
    ma = node_new[ma];
  }
  return r;
}

mesh::Mesh tile(const Solver& sv, int k, std::vector<double> state[4]) {
  const mesh::Mesh& m = sv.mesh();
  const State& S = sv.state();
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
      state[0].push_back(S.x[i] + r * L);
      state[1].push_back(S.y[i]);
      state[2].push_back(S.vx[i]);
      state[3].push_back(S.vy[i]);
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

void bench_table(const mesh::Mesh& m, std::size_t disks, const scene::Scene& s, long steps,
                 const std::vector<int>& scales, const std::vector<int>& threads, double max_cons,
                 const State* from, const std::string& order, bool phases) {
  Solver base(m, s);
  if (from) {
    base.restore_state(*from);
    std::printf("%ld timed shear steps from a checkpoint at t = %.4g s (step %ld, stage %d)\n",
                steps, base.t(), base.nstep(), base.state().stage);
  } else {
    std::printf("%ld timed shear steps after an untimed consolidation (criterion or t = %.3g s)\n",
                steps, max_cons);
  }
  if (base.state().stage == 0) consolidate(base, max_cons);
  std::printf("consolidated 1x cell to t = %.4g s (stage %d), dt = %.4g s; numbering: %s\n",
              base.t(), base.state().stage, base.dt(), order.c_str());
  if (base.ranks() > 1)
    std::printf("%d MPI ranks (threads per rank below); comm = the exchanges' share of the step "
                "and the bytes rank 0 sends per step; redundant = elements computed on "
                "rank 0 / owned\n",
                base.ranks());
  std::printf("%-6s %-8s %-7s %-7s %-12s %-12s %-9s %-9s %-34s %-6s %-11s %s\n", "scale",
              "elements", "disks", "threads", "elem-st/s", "grain-el/s", "pairs/st", "touch/st",
              "elements/detect/contact/update %", "B/elem", "instr/el-st", "x 1 thread");
  for (int k : scales) {
    std::vector<double> st[4];
    scene::Scene sk = s;
    mesh::Mesh tm;
    if (k == 1 && !m.periodic_x) { // a finite layer (paper.toml) is timed as it is
      tm = m;
      st[0] = base.state().x;
      st[1] = base.state().y;
      st[2] = base.state().vx;
      st[3] = base.state().vy;
    } else {
      tm = tile(base, k, st);
      sk.geometry.layer_length *= k;
    }
    if (order != "mesh") {
      // the same pack renumbered (elements and nodes), its state with it
      std::vector<int32_t> old;
      tm = reorder_mesh(tm, order, old);
      for (auto& v : st) {
        std::vector<double> w(v.size());
        for (std::size_t q = 0; q < old.size(); ++q)
          w[q] = v[std::size_t(old[q])];
        v.swap(w);
      }
    }
    // The tiled pack starts from the consolidated state: its contact list is
    // built at those positions (not at the reference ones), its energy book
    // restarts there, and it enters the shear stage as a run does.
    Solver sv(tm, sk);
    sv.set_positions(st[0], st[1]);
    sv.set_velocities(st[2], st[3]);
    sv.set_stage(1);
    double rate1 = 0; // this scale's 1-thread rate, for the ratio of the same run
    for (int t : threads) {
      const auto r = bench_shear(sv, steps, t, phases);
      if (t == 1) rate1 = r.elem_steps_per_s;
      const double tot = r.time.elements + r.time.detection + r.time.contact + r.time.update;
      char instr[32] = "-", ratio[32] = "-";
      if (r.instr_per_elem_step > 0)
        std::snprintf(instr, sizeof instr, "%.1f", r.instr_per_elem_step);
      if (t != 1 && rate1 > 0)
        std::snprintf(ratio, sizeof ratio, "%.2f", r.elem_steps_per_s / rate1);
      std::printf("%-6d %-8zu %-7zu %-7d %-12.3g %-12.3g %-9.0f %-9.0f %5.1f / %5.1f / %5.1f / "
                  "%5.1f        %-6.0f %-11s %s\n",
                  k, r.elements, disks * std::size_t(k), t, r.elem_steps_per_s,
                  r.grain_elem_steps_per_s, r.pairs_per_step, r.touching_per_step,
                  100 * r.time.elements / tot, 100 * r.time.detection / tot,
                  100 * r.time.contact / tot, 100 * r.time.update / tot, r.bytes_per_element, instr,
                  ratio);
      if (r.time.samples > 0)
        std::printf("         samples: %ld, %.0f us each, %.1f us/step (rank 0)\n", r.time.samples,
                    1e6 * r.time.sample / double(r.time.samples),
                    1e6 * r.time.sample / double(r.steps > 0 ? r.steps : 1));
      if (!r.busy[0].empty()) {
        // the balance of the threads' shares (balance.hpp): equal times per pass
        std::printf("         threads' busy time per step [us]:");
        const char* name[3] = {"pairs", "elements+law", "nodes"};
        for (int q = 0; q < 3; ++q) {
          std::printf(" %s", name[q]);
          for (std::size_t t = 0; t < r.busy[q].size(); ++t)
            std::printf("%s%.1f", t ? "/" : " ", 1e6 * r.busy[q][t]);
        }
        std::printf("\n");
      }
      if (sv.ranks() > 1) {
        const double per = 1e-3 / double(r.steps > 0 ? r.steps : 1);
        std::printf("         comm %.1f %% of the step, %.0f kB sent per step by rank 0 (touching "
                    "pairs %.0f, halo %.0f to %zu rank%s), %zu ghost nodes, redundant %.2f\n",
                    100 * r.time.comm / (r.wall_s > 0 ? r.wall_s : 1), r.time.comm_bytes * per,
                    r.time.pair_bytes * per, r.time.halo_bytes * per, r.halo_peers,
                    r.halo_peers == 1 ? "" : "s", r.ghost_nodes, r.redundancy);
        std::printf("         shares by measured time, at the end: rank r from");
        for (std::size_t q = 0; q + 1 < r.cut.size(); ++q)
          std::printf(" %.3f", r.cut[q]);
        std::printf(" of the blocks; redrawn %ld times, %.1f us/step in all (rank 0)\n",
                    r.time.reshares, 1e9 * r.time.reshare * per);
        if (r.law_share > 0)
          std::printf("         grain law per rank: rank 0 computes the contacts of %.0f %% of "
                      "the pairs; %ld steps gathered their released energy twice\n",
                      100 * r.law_share, r.time.rel_overflows);
        // Every rank's split of the step (rank 0 prints): the time outside the
        // exchanges shows which rank the others wait for.
        const Comm& c = Comm::world();
        constexpr int kV = 3 + Timings::kExchanges;
        double mine[kV] = {r.wall_s - r.time.comm, r.time.elements, r.time.comm};
        for (int q = 0; q < Timings::kExchanges; ++q)
          mine[3 + q] = r.time.comm_by[q];
        std::vector<double> all;
        c.allgatherv(mine, std::vector<int>(std::size_t(c.size()), kV), all);
        const double ms = 1e3 / double(r.steps > 0 ? r.steps : 1);
        for (int q = 0; q < c.size(); ++q) {
          const double* a = &all[kV * std::size_t(q)];
          std::printf("         rank %d: %.3f ms/step outside the exchanges (element pass "
                      "%.3f), %.3f in them (us: pairs %.1f, mid %.1f, halo %.1f, end %.1f, "
                      "synchronisations %.1f)\n",
                      q, a[0] * ms, a[1] * ms, a[2] * ms, 1e3 * a[3] * ms, 1e3 * a[4] * ms,
                      1e3 * a[5] * ms, 1e3 * a[6] * ms, 1e3 * a[7] * ms);
        }
      }
      if (phases) {
        // each rank's lead thread's step by phase (rank 0 prints them all)
        const Comm& c = Comm::world();
        std::vector<double> all;
        if (c.size() > 1)
          c.allgatherv(r.time.phase, std::vector<int>(std::size_t(c.size()), Timings::kPhases),
                       all);
        else
          all.assign(r.time.phase, r.time.phase + Timings::kPhases);
        const double us = 1e6 / double(r.steps > 0 ? r.steps : 1);
        for (int q = 0; q < c.size(); ++q) {
          std::printf("         phases, us/step%s:", c.size() > 1 ? "" : " (lead thread)");
          if (c.size() > 1) std::printf(" rank %d", q);
          double tot = 0;
          for (int p = 0; p < Timings::kPhases; ++p) {
            const double v = all[std::size_t(q) * Timings::kPhases + std::size_t(p)] * us;
            tot += v;
            std::printf("%s %s %.1f", p ? "," : "", kPhaseNames[p], v);
          }
          std::printf("; in all %.1f\n", tot);
        }
      }
      std::fflush(stdout);
    }
  }
  std::printf("peak RSS %.1f MB\n", double(peak_rss_bytes()) / 1048576.0);
}

} // namespace gouge::solver
