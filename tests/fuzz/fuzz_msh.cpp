// Fuzz target: the MSH 4.1 reader. Any text must give a Mesh or a
// std::runtime_error naming file and line. An accepted mesh must be
// consistent, because the solver indexes its flat arrays without checks:
// every node index in range, one body and particle per triangle, every body
// index valid, finite coordinates. mesh::quality() then walks every triangle.
#include "fuzz_common.hpp"

#include "gouge/mesh/io.hpp"
#include "gouge/mesh/quality.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using gouge::fuzz::require;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  gouge::mesh::Mesh m;
  try {
    m = gouge::mesh::read_msh(in, "fuzz.msh");
  } catch (const std::runtime_error&) {
    return 0; // bad input, reported as such
  }
  const std::size_t nn = m.num_nodes(), nt = m.num_triangles();
  require(m.y.size() == nn, "x and y differ in length");
  require(m.tri.size() == 3 * nt, "triangle array is not 3 per triangle");
  require(m.body.size() == nt && m.particle.size() == nt, "body/particle not one per triangle");
  for (std::size_t i = 0; i < nn; ++i)
    require(std::isfinite(m.x[i]) && std::isfinite(m.y[i]), "non-finite coordinate accepted");
  for (int32_t v : m.tri)
    require(v >= 0 && std::size_t(v) < nn, "triangle node index out of range");
  for (int32_t b : m.body)
    require(b >= 0 && std::size_t(b) < m.bodies.size(), "triangle body index out of range");
  for (const auto& [name, nodes] : m.node_sets)
    for (int32_t v : nodes)
      require(v >= 0 && std::size_t(v) < nn, "node set '" + name + "' index out of range");
  for (const auto& [a, b] : m.periodic_pairs)
    require(a >= 0 && b >= 0 && std::size_t(a) < nn && std::size_t(b) < nn,
            "periodic pair index out of range");
  (void)gouge::mesh::quality(m);
  return 0;
}
