// Dense bidisperse disk packing in the gap between two rough faces (CGAL).
#pragma once

#include "gouge/geometry/disk.hpp"

#include <cstdint>
#include <vector>

namespace gouge::geometry {

struct PackingParams {
  double length = 0.02; ///< L [m]
  bool periodic = true; ///< wrap along x; otherwise walls at x = 0 and x = L
  /// The two faces as polylines, x ascending and covering [0, L] [m]. The disks
  /// are packed above `lower` and below `upper`.
  std::vector<double> lower_x, lower_y, upper_x, upper_y;
  double d_small = 1.2e-3, d_large = 1.6e-3; ///< diameters [m]
  double number_ratio = 1.0;                 ///< count of small disks per large disk
  uint64_t seed = 1;
  double gap = 1e-6;       ///< minimum clearance between disks and faces [m]
  int polygon_sides = 24;  ///< sides of each meshed disk, for the polygon fraction
  double nominal_area = 0; ///< L x H [m^2], the denominator of the reported fraction
  bool verbose = false;
};

struct PackingResult {
  std::vector<Disk> disks;
  double disk_fraction = 0;    ///< sum(pi r^2) / nominal_area
  double polygon_fraction = 0; ///< meshed polygon area / nominal_area
  double min_clearance = 0;    ///< smallest disk-disk or disk-face gap [m] (negative = overlap)
};

/// Packs disks deterministically for a given seed (method: packing.cpp). Every
/// returned disk clears the others, the faces and (wall mode) the walls by at
/// least `gap`; the fraction is reported, not guaranteed: the caller validates.
/// Throws std::invalid_argument on malformed parameters or faces, and
/// std::runtime_error when the gap is thinner than d_large + 2 gap.
PackingResult pack_disks(const PackingParams& p);

} // namespace gouge::geometry
