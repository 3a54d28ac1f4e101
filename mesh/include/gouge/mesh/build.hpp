// Scene to mesh: the whole `gouge mesh` stage in memory.
#pragma once

#include "gouge/geometry/disk.hpp"
#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"

#include <functional>
#include <string>
#include <vector>

namespace gouge::mesh {

/// Figures reported by `gouge mesh` and tested by the suite.
struct MeshReport {
  std::size_t disks = 0, nodes = 0, triangles = 0, grain_triangles = 0, block_triangles = 0;
  double packing_fraction = 0; ///< meshed polygon area / (L H)
  double disk_fraction = 0;    ///< circle area / (L H)
  double min_clearance = 0;    ///< [m]
  double min_angle_deg = 0;    ///< smallest triangle angle in the mesh
  double min_angle_blocks_deg = 0;
  std::vector<double> farfield_h;      ///< element size at each far-field point [m]
  std::vector<double> farfield_cutoff; ///< c_s / (10 h) there [Hz]
  double seconds = 0;                  ///< wall time of the build
};

struct Built {
  Mesh mesh;
  std::vector<geometry::Disk> disks; ///< packing, particle id = index (gouge scenes)
  MeshReport report;
};

/// Called with a one-line description as each stage of the build starts.
using Progress = std::function<void(const std::string&)>;

/// Builds the mesh of a resolved scene (either kind). `verbose` turns on gmsh's
/// and the packer's own output. Throws std::runtime_error with a message
/// saying what failed and what to change.
Built build_mesh(const scene::Scene& s, bool verbose = false, const Progress& progress = {});

} // namespace gouge::mesh
