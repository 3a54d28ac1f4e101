// Structural invariants of a Mesh, for assert() in Debug builds.
//
// Every stage indexes the flat arrays without bounds checks, so a mesh that
// breaks one of these would read out of bounds far from where it was built.
// The reader and the builders guarantee them; the asserts that call this say
// so at the point where the guarantee is made or relied on. O(size of mesh).
#pragma once

#include "gouge/mesh/mesh.hpp"

#include <cstddef>

namespace gouge::mesh {

/// True when: x and y have one entry per node; tri holds 3 node indices per
/// triangle, each in [0, nodes); body and particle have one entry per triangle,
/// body in [0, bodies), particle >= -1; every node-set member and periodic pair
/// is a node index.
inline bool indices_valid(const Mesh& m) {
  const std::size_t nn = m.x.size(), nt = m.tri.size() / 3;
  if (m.y.size() != nn || m.tri.size() % 3 != 0) return false;
  if (m.body.size() != nt || m.particle.size() != nt) return false;
  auto node = [nn](int32_t v) { return v >= 0 && std::size_t(v) < nn; };
  for (int32_t v : m.tri)
    if (!node(v)) return false;
  for (std::size_t t = 0; t < nt; ++t)
    if (m.body[t] < 0 || std::size_t(m.body[t]) >= m.bodies.size() || m.particle[t] < -1)
      return false;
  for (const auto& [name, nodes] : m.node_sets)
    for (int32_t v : nodes)
      if (!node(v)) return false;
  for (const auto& [s, ma] : m.periodic_pairs)
    if (!node(s) || !node(ma)) return false;
  return true;
}

} // namespace gouge::mesh
