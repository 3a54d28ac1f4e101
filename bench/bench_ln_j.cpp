// Sample run:
//   build/bench_ln_j            # 4e6 samples per range (a few seconds)
//   build/bench_ln_j 1000000    # fewer
// Description:
//   Accuracy of ln_j (cst.hpp), the element law's logarithm: the largest
//   error in units of the last place of the exact value (logl, long double,
//   as the reference) and the share of samples where it gives the same bits
//   as the libm's std::log, over J near 1 (where the elements are), over
//   [0.5, 2] (the reduction's seam at sqrt(2)), and log-uniform over the
//   normal doubles; then ns per call in a SIMD loop against std::log in the
//   same loop. Fixed seed: the same figures every run on one machine.
//   Prints figures; never fails.
#include "gouge/solver/cst.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <vector>

using gouge::solver::ln_j;

namespace {
double ulp_error(double x) {
  const long double t = logl(static_cast<long double>(x));
  const double td = static_cast<double>(t);
  const double ulp = std::nextafter(std::fabs(td), HUGE_VAL) - std::fabs(td);
  return static_cast<double>(fabsl(static_cast<long double>(ln_j(x)) - t)) / ulp;
}
// the loop the element kernel runs ln_j in: clones as in cst_elastic_block
__attribute__((target_clones("avx512f", "avx2", "default"))) void
ln_j_loop(const double* a, double* b, std::size_t n) {
#pragma omp simd
  for (std::size_t i = 0; i < n; ++i)
    b[i] = ln_j(a[i]);
}
void log_loop(const double* a, double* b, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    b[i] = std::log(a[i]);
}
double seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
} // namespace

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 4000000;
  if (n <= 0) {
    std::fprintf(stderr, "bench_ln_j: the sample count must be a positive integer, got %s\n",
                 argv[1]);
    return 2;
  }
  struct Range {
    const char* name;
    double lo, hi;
    bool log_uniform;
  };
  const Range ranges[] = {{"|J - 1| < 1e-4", 1 - 1e-4, 1 + 1e-4, false},
                          {"|J - 1| < 1e-3", 1 - 1e-3, 1 + 1e-3, false},
                          {"|J - 1| < 1e-2", 1 - 1e-2, 1 + 1e-2, false},
                          {"|J - 1| < 0.3", 0.7, 1.3, false},
                          {"[0.5, 2]", 0.5, 2.0, false},
                          {"normals, log-uniform", -708, 709, true}};
  std::printf("%-22s %10s %14s %18s\n", "range", "samples", "max err [ulp]", "glibc bits [%]");
  for (const Range& r : ranges) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(r.lo, r.hi);
    double worst = 0;
    long same = 0;
    for (long i = 0; i < n; ++i) {
      const double x = r.log_uniform ? std::exp(u(rng)) : u(rng);
      worst = std::max(worst, ulp_error(x));
      same += ln_j(x) == std::log(x);
    }
    std::printf("%-22s %10ld %14.4f %18.4f\n", r.name, n, worst, 100.0 * double(same) / double(n));
  }
  // cost: one loop over 4096 values near 1, repeated; median of 9
  std::vector<double> a(4096), b(4096);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.99, 1.01);
  for (double& v : a)
    v = u(rng);
  auto time = [&](bool own) {
    std::vector<double> t;
    for (int rep = 0; rep < 9; ++rep) {
      const double t0 = seconds();
      for (int k = 0; k < 200; ++k) {
        if (own)
          ln_j_loop(a.data(), b.data(), a.size());
        else
          log_loop(a.data(), b.data(), a.size());
        a[k % a.size()] += b[(k * 7) % b.size()] * 1e-300; // keep the loops live
      }
      t.push_back((seconds() - t0) / (200.0 * double(a.size())) * 1e9);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
  };
  const double tl = time(false), tj = time(true);
  std::printf("ns per value (median of 9; ln_j in its SIMD clone for this CPU): std::log %.2f, "
              "ln_j %.2f (%.2fx as fast)\n",
              tl, tj, tl / tj);
  return 0;
}
