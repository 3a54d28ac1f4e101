// The two formation blocks, meshed by gmsh with a graded size field.
//
// Coordinates: x in [0, L] along the layer, y = 0 on the gouge mid-plane. The
// lower block spans y in [-H/2 - T, -H/2 + h_lower(x)], the upper block
// [+H/2 - h_upper(x), +H/2 + T], with T the block thickness.
#pragma once

#include "gouge/geometry/roughness.hpp"

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace gouge::geometry {

struct BlockParams {
  double length = 0.02;          ///< L [m]
  double layer_thickness = 0.01; ///< H, nominal gap between the two faces [m]
  double block_thickness = 0.05; ///< T, each block [m]
  bool periodic = true;          ///< nodes at x=0 and x=L match one to one
  RoughnessParams rough_lower, rough_upper;
  double interface_size = 0.24e-3; ///< element size along the rough faces [m]
  double farfield_size = 5e-3;     ///< element size at the outer edges [m]
  double grading = 0.3;            ///< size growth per unit distance, dh/dd (dimensionless)
  int sensor_count = 80;           ///< sensor pairs
  double sensor_spacing = 0.24e-3; ///< [m]
  double sensor_center = 0.01;     ///< x of the sensor window centre [m]
  std::vector<std::array<double, 2>> farfield_points; ///< (x, y) [m], inside a block
  bool verbose = false;                               ///< gmsh terminal output
};

struct BlockMesh {
  std::vector<double> x, y;                         ///< node coordinates [m]
  std::vector<int32_t> tri;                         ///< CCW triangles, 3 node ids each
  std::vector<int8_t> tri_block;                    ///< per triangle: 0 = lower, 1 = upper
  std::vector<int32_t> drive_edge, load_edge;       ///< outer edges, nodes ordered by x
  std::vector<int32_t> lower_face, upper_face;      ///< rough faces, nodes ordered by x
  std::vector<int32_t> sensors_bottom, sensors_top; ///< sensor index order
  std::vector<int32_t> farfield;                    ///< farfield_points order
  std::vector<double> farfield_h; ///< local element size at each farfield point [m]
  std::vector<std::pair<int32_t, int32_t>> periodic; ///< (node at x=L, node at x=0)
};

/// Meshes both blocks. Throws std::runtime_error with a clear message when the
/// geometry cannot be built (e.g. a profile that closes the gap).
BlockMesh build_blocks(const BlockParams& p);

} // namespace gouge::geometry
