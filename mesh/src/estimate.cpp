#include "gouge/mesh/estimate.hpp"

#include "gouge/geometry/disk.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>

namespace gouge::mesh {

Estimate estimate(const scene::Scene& s) {
  Estimate e;
  if (s.kind != "gouge") {
    for (auto& b : s.bodies) {
      if (b.shape == "disk") {
        e.disks += 1;
        e.grain_triangles += b.triangles;
        e.grain_nodes += b.pattern == "fan" ? b.triangles + 1 : b.triangles / 2.0 + 1;
      } else {
        e.block_triangles += 2.0 * b.cells[0] * b.cells[1];
        e.block_nodes += (b.cells[0] + 1.0) * (b.cells[1] + 1.0);
      }
    }
  } else {
    const auto& g = s.geometry;
    const auto& gr = s.grains;
    double r = gr.number_ratio;
    double mean_area = M_PI / 4 * (r * gr.d_small * gr.d_small + gr.d_large * gr.d_large) / (r + 1);
    e.disks = std::floor(0.82 * g.layer_length * g.layer_thickness / mean_area);
    e.grain_triangles = e.disks * gr.triangles;
    // fan: N boundary + 1 centre; ring with K rings: 1 + 3K(K+1) nodes, N = 6K^2.
    double per_disk = gr.pattern == "fan" ? gr.triangles + 1.0
                                          : 1 + 3 * std::sqrt(gr.triangles / 6.0) *
                                                    (std::sqrt(gr.triangles / 6.0) + 1);
    e.grain_nodes = e.disks * per_disk;
    e.interface_size = g.interface_size > 0 ? g.interface_size : s.sensors.spacing;
    const int n = 2000;
    double sum = 0, dd = g.block_thickness / n;
    for (int i = 0; i < n; ++i) {
      double d = (i + 0.5) * dd;
      double h = std::min(e.interface_size + g.grading * d, g.farfield_size);
      sum += dd / (std::sqrt(3.0) / 4 * h * h);
    }
    e.block_triangles = 2 * g.layer_length * sum;
    e.block_nodes = e.block_triangles / 2;
  }
  e.triangles = e.grain_triangles + e.block_triangles;
  e.nodes = e.grain_nodes + e.block_nodes;
  return e;
}

void check_size(const scene::Scene& s) {
  const Estimate e = estimate(s);
  const double limit = double(std::numeric_limits<int32_t>::max());
  if (e.nodes <= limit && e.triangles <= limit) return;
  char msg[512];
  std::snprintf(msg, sizeof msg,
                "the scene's mesh would have about %.3g triangles and %.3g nodes (%.3g disks of "
                "grains.triangles = %ld); gouge indexes both with 32-bit integers, at most %.0f: "
                "shorten geometry.layer_length or geometry.layer_thickness, or enlarge "
                "grains.diameter_small and grains.diameter_large",
                e.triangles, e.nodes, e.disks, long(s.grains.triangles), limit);
  throw scene::SceneError(msg);
}

} // namespace gouge::mesh
