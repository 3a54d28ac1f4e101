// Figures `gouge check` derives from a scene without meshing it.
#pragma once

#include "gouge/scene/scene.hpp"

#include <cstddef>

namespace gouge::mesh {

struct Estimate {
  double disks = 0; ///< expected disk count at a 0.82 disk area fraction
  double grain_triangles = 0, grain_nodes = 0;
  double block_triangles = 0, block_nodes = 0; ///< from the graded size field, both blocks
  double triangles = 0, nodes = 0;
  double interface_size = 0; ///< [m]
};

/// Back-of-envelope counts: disks = 0.82 L H / mean disk area; block
/// triangles = integral over both blocks of dA / (sqrt(3)/4 h(d)^2), with
/// h(d) = min(h_face + grading d, h_far) the size field gmsh is given.
Estimate estimate(const scene::Scene& s);

/// Refuses (scene::SceneError, bad input) a scene whose estimated mesh has more
/// nodes or triangles than the 32-bit indices of the mesh and the solver can
/// address (2^31 - 1): such a scene would need terabytes and could never run.
void check_size(const scene::Scene& s);

} // namespace gouge::mesh
