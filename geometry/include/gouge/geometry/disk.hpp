// Disks and their triangulation into constant-strain triangles.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gouge::geometry {

/// A packed disk: centre and radius [m]. The radius is that of the circle the
/// meshed polygon is inscribed in.
struct Disk {
  double x = 0, y = 0, r = 0;
};

/// How a disk is cut into triangles.
///  fan:  N wedges around a centre node, N boundary nodes (the paper's 24).
///  ring: concentric rings of 6k nodes; N must be 6 k^2 (24, 54, 96, 150, ...).
enum class DiskPattern { fan, ring };

/// A disk cut into exactly n triangles.
struct DiskMesh {
  std::vector<double> x, y;      ///< node coordinates [m]
  std::vector<int32_t> tri;      ///< 3 local node ids per triangle, CCW
  std::vector<int32_t> boundary; ///< boundary nodes in CCW order
  int32_t center = -1;           ///< local id of the centre node (-1 if none)
};

/// Returns an empty string when (pattern, n) is meshable, otherwise a sentence
/// saying what is allowed.
std::string check_disk_pattern(DiskPattern pattern, int n);

/// Number of boundary nodes (polygon sides) of a disk with n triangles.
int disk_boundary_nodes(DiskPattern pattern, int n);

/// Area of the meshed polygon divided by the area of its circle.
double disk_polygon_area_ratio(DiskPattern pattern, int n);

/// Triangulates the disk (cx, cy, r) into exactly n CCW triangles.
/// `rotation` [rad] turns the pattern about the centre (deterministic per disk).
/// Throws std::invalid_argument if check_disk_pattern fails.
DiskMesh mesh_disk(double cx, double cy, double r, int n, DiskPattern pattern,
                   double rotation = 0.0);

} // namespace gouge::geometry
