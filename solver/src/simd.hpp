// Short vectors for the solver's hot loops (internal to solver/src): GCC's
// vector extensions, which each target_clones body compiles to its own
// instructions (AVX2: one register for four doubles; the baseline: two SSE2
// halves). Every operation is IEEE lane by lane, without FMA (the build has
// -ffp-contract=off), so a vector loop gives the scalar loop's bits.
// Helpers that take or return a v4d are inlined into the clones: no vector
// crosses a call (hence -Wno-psabi for the files that use them,
// solver/CMakeLists.txt).
#pragma once

#include <cstdint>
#include <cstring>

namespace gouge::solver::simd {

using v2d = double __attribute__((vector_size(16)));
using v4d = double __attribute__((vector_size(32)));
using v2m = long long __attribute__((vector_size(16))); // a v2d comparison's lanes
using v4m = long long __attribute__((vector_size(32))); // a v4d comparison's lanes

inline v4d load4(const double* p) {
  v4d v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
inline void store4(double* p, v4d v) {
  std::memcpy(p, &v, sizeof v);
}
// std::fabs, lane by lane: the sign bit cleared
inline v4d abs4(v4d v) {
  v4m b;
  std::memcpy(&b, &v, sizeof b);
  b &= INT64_MAX;
  std::memcpy(&v, &b, sizeof v);
  return v;
}
// whether every lane of a comparison holds
inline bool all4(v4m m) {
  return (m[0] & m[1] & m[2] & m[3]) != 0;
}

} // namespace gouge::solver::simd
