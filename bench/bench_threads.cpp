// What two threads of one process can get from this machine's memory
// system, with none of the solver around them (docs/performance.md,
// "Single-node speed, round 6"):
//   - a streaming read-modify-write over four arrays (the node pass's
//     pattern: v += h f / m, x += h v), the arrays split between T threads,
//     on 1 and on 2 threads;
//   - a read of an array that thread 0 has just written, by thread 0 itself
//     ("own") and by thread 1 ("other's"): the cost of data crossing cores.
// Each figure is the median of `reps` timed repetitions.
//
//   build/bench_threads [reps]        (default 200)
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Seconds for one pass of the node-like update over n items on T threads.
double stream_pass(std::vector<double>& x, std::vector<double>& v, const std::vector<double>& f,
                   const std::vector<double>& m, int T) {
  const std::size_t n = x.size();
  const double t0 = omp_get_wtime();
#pragma omp parallel num_threads(T)
  {
    const int me = omp_get_thread_num(), nt = omp_get_num_threads();
    const std::size_t lo = n * std::size_t(me) / std::size_t(nt),
                      hi = n * std::size_t(me + 1) / std::size_t(nt);
    for (std::size_t i = lo; i < hi; ++i) {
      v[i] += 1e-9 * f[i] / m[i];
      x[i] += 1e-9 * v[i];
    }
  }
  return omp_get_wtime() - t0;
}

// Seconds for `reader` to read n doubles that thread 0 has just written.
double read_after_write(std::vector<double>& a, int reader, double& sink) {
  const std::size_t n = a.size();
  double t = 0;
#pragma omp parallel num_threads(2)
  {
    if (omp_get_thread_num() == 0)
      for (std::size_t i = 0; i < n; ++i)
        a[i] = a[i] * 1.000001 + 1e-9;
#pragma omp barrier
    if (omp_get_thread_num() == reader) {
      const double t0 = omp_get_wtime();
      double s[8] = {0, 0, 0, 0, 0, 0, 0, 0}; // eight chains: bandwidth, not add latency
      std::size_t i = 0;
      for (; i + 8 <= n; i += 8)
        for (int k = 0; k < 8; ++k)
          s[k] += a[i + std::size_t(k)];
      for (; i < n; ++i)
        s[0] += a[i];
      t = omp_get_wtime() - t0;
      sink += s[0] + s[1] + s[2] + s[3] + s[4] + s[5] + s[6] + s[7];
    }
  }
  return t;
}

} // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::atoi(argv[1]) : 200;
  if (reps < 1) {
    std::fprintf(stderr, "bench_threads: reps must be a positive integer (got '%s')\n", argv[1]);
    return 2;
  }
  std::printf("cores available: %d\n", omp_get_num_procs());
  std::printf("streaming read-modify-write (4 arrays), median of %d passes:\n", reps);
  std::printf("  %-10s %12s %12s %8s\n", "working set", "1 thread", "2 threads", "2 / 1");
  for (const std::size_t kb : {1024u, 3072u, 12288u, 49152u}) {
    const std::size_t n = kb * 1024 / (4 * sizeof(double));
    std::vector<double> x(n, 1.0), v(n, 1.0), f(n, 1e-3), m(n, 1.0);
    double gbs[2];
    for (int T = 1; T <= 2; ++T) {
      std::vector<double> ts;
      for (int r = 0; r < reps; ++r)
        ts.push_back(stream_pass(x, v, f, m, T));
      // bytes moved: x and v read and written, f and m read
      gbs[T - 1] = 6.0 * double(n) * sizeof(double) / median(ts) / 1e9;
    }
    std::printf("  %7zu kB %9.1f GB/s %9.1f GB/s %8.2f\n", kb, gbs[0], gbs[1], gbs[1] / gbs[0]);
  }
  std::printf("reading what thread 0 just wrote, median of %d:\n", reps);
  std::printf("  %-10s %14s %16s\n", "array", "by thread 0", "by thread 1");
  double sink = 0;
  for (const std::size_t kb : {64u, 256u, 1024u, 4096u}) {
    std::vector<double> a(kb * 1024 / sizeof(double), 1.0);
    std::vector<double> own, other;
    for (int r = 0; r < reps; ++r) {
      own.push_back(read_after_write(a, 0, sink));
      other.push_back(read_after_write(a, 1, sink));
    }
    const double bytes = double(a.size() * sizeof(double));
    std::printf("  %7zu kB %9.1f GB/s %11.1f GB/s\n", kb, bytes / median(own) / 1e9,
                bytes / median(other) / 1e9);
  }
  std::printf("(checksum %g)\n", sink);
  return 0;
}
