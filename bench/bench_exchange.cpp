// What one meeting point of the ranks costs on this machine when their work
// is balanced: each round, every rank spins for the same wall time (the
// step's work), then the ranks exchange a buffer of n bytes each, as the
// solver's step does (Comm::allgatherv, the block sums; Comm::exchange, the
// halo). Prints the median time per exchange over the rounds, by size, so
// that the solver's per-exchange times (gouge bench under mpirun) can be
// read against the floor that no balance removes. Run it under mpirun:
//
//   mpirun -np 2 build/bench_exchange [rounds] [work_us]
//
// (OpenMPI: gouge sets the shared-memory eager limit to 64 kB unless the
// environment does, comm.cpp; OMPI_MCA_btl_vader_eager_limit=4096 times
// OpenMPI's default.) A program that prints figures, never a test.
#include "gouge/solver/comm.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// The same wall time on every rank (a spin, not a sleep: the rank stays on
// its core, as a step's work does).
void spin(double seconds) {
  const double t0 = now();
  volatile double s = 0;
  while (now() - t0 < seconds)
    s = s + 1;
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}
} // namespace

int main(int argc, char** argv) {
  using gouge::solver::Comm;
  gouge::solver::comm_init(&argc, &argv);
  const Comm& c = Comm::world();
  // [rounds] >= 10, [work_us] >= 0; anything else is refused
  char* end = nullptr;
  const long rounds = argc > 1 ? std::strtol(argv[1], &end, 10) : 2000;
  if (argc > 1 && (*end != '\0' || rounds < 10)) {
    if (c.rank() == 0)
      std::fprintf(stderr,
                   "bench_exchange: error: rounds '%s' is not an integer >= 10 "
                   "(usage: bench_exchange [rounds] [work_us])\n",
                   argv[1]);
    gouge::solver::comm_finalize();
    return 2;
  }
  const double work_us = argc > 2 ? std::strtod(argv[2], &end) : 50.0;
  if (argc > 2 && (*end != '\0' || !(work_us >= 0) || work_us > 1e6)) {
    if (c.rank() == 0)
      std::fprintf(stderr,
                   "bench_exchange: error: work_us '%s' is not a number in [0, 1e6] "
                   "(usage: bench_exchange [rounds] [work_us])\n",
                   argv[2]);
    gouge::solver::comm_finalize();
    return 2;
  }
  const double work = work_us * 1e-6;
  const int K = c.size();
  if (c.rank() == 0) {
    std::printf("%d rank%s; each round %.0f us of work, then one exchange; median of %ld rounds\n",
                K, K == 1 ? "" : "s", work * 1e6, rounds);
    if (K == 1) std::printf("(one rank exchanges nothing: run it under mpirun -np 2)\n");
    std::printf("%-10s %-22s %-22s\n", "bytes", "allgatherv [us]", "halo exchange [us]");
  }
  std::vector<int> peers;
  for (int r = 0; r < K; ++r)
    if (r != c.rank()) peers.push_back(r);
  for (const int bytes : {8, 1024, 4096, 8192, 16384, 32768, 65536, 131072}) {
    const int n = std::max(1, bytes / 8);
    std::vector<double> mine(std::size_t(n), 1.0), all;
    const std::vector<int> counts(std::size_t(K), n);
    std::vector<std::vector<double>> send(peers.size(), mine), recv(peers.size(), mine);
    std::vector<double> tg, th;
    for (long i = 0; i < rounds; ++i) {
      spin(work);
      double t = now();
      c.allgatherv(mine.data(), counts, all);
      tg.push_back(now() - t);
      spin(work);
      t = now();
      c.exchange(peers, send, recv);
      th.push_back(now() - t);
    }
    // every rank's median, rank 0 prints the largest (the one the step waits for)
    const double m[2] = {median(tg), median(th)};
    std::vector<double> ms;
    c.allgatherv(m, std::vector<int>(std::size_t(K), 2), ms);
    double g = 0, h = 0;
    for (int r = 0; r < K; ++r) {
      g = std::max(g, ms[2 * std::size_t(r)]);
      h = std::max(h, ms[2 * std::size_t(r) + 1]);
    }
    if (c.rank() == 0) std::printf("%-10d %-22.2f %-22.2f\n", bytes, 1e6 * g, 1e6 * h);
  }
  gouge::solver::comm_finalize();
  return 0;
}
