// Shared by the fuzz targets: the invariant check that turns a silently
// accepted bad input into a crash libFuzzer (and the replay test) can see.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <string>

namespace gouge::fuzz {

/// Aborts with a message when `ok` is false: the reader accepted an input
/// that breaks what its callers rely on.
inline void require(bool ok, const std::string& what) {
  if (ok) return;
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what.c_str());
  std::abort();
}

} // namespace gouge::fuzz
