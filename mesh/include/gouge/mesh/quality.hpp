// Mesh quality figures: orientation and angles.
#pragma once

#include "gouge/mesh/mesh.hpp"

#include <array>
#include <cstddef>

namespace gouge::mesh {

struct Quality {
  std::size_t inverted = 0; ///< triangles with signed area <= 0
  std::size_t first_inverted = 0;
  double min_area = 0;        ///< smallest signed area [m^2]
  double min_angle_deg = 180; ///< smallest interior angle over all triangles
  double max_angle_deg = 0;
  std::array<double, 4> min_angle_by_kind{180, 180, 180, 180}; ///< indexed by BodyKind
};

Quality quality(const Mesh& m);

} // namespace gouge::mesh
