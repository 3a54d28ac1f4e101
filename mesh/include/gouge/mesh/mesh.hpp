// The in-memory mesh that every stage after `gouge mesh` works on.
//
// It is the exact image of DIR/mesh.msh (docs/mesh-format.md): the MSH 4.1
// writer and reader in this library translate between the two without loss.
// Storage is flat (struct of arrays) so that the solver's hot loops can walk it
// directly; names and groups live beside the arrays, never inside them.
//
// Units: metres. Triangles are counter-clockwise (positive signed area).
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace gouge::mesh {

/// What a body is, which decides how the solver treats it.
enum class BodyKind : int32_t {
  formation = 0, ///< one elastic formation block (upper or lower)
  gouge = 1,     ///< the granular layer; one particle per disk
  solid = 2,     ///< a generic meshed body of a verification scene (rectangle)
  disk = 3,      ///< a single generic disk of a verification scene
};

struct Body {
  std::string name; ///< "formation_upper", "formation_lower", "gouge", or a scene body name
  BodyKind kind;
  std::string material; ///< material name from the scene

  bool operator==(const Body& o) const {
    return name == o.name && kind == o.kind && material == o.material;
  }
};

/// Where a mesh came from: which mesher built it from which scene values
/// (docs/mesh-format.md, section $GougeMesh). All empty / 0 = unknown, as for
/// a file written before gouge recorded it, or by another program.
struct Provenance {
  int mesher_version = 0; ///< the builder's version (mesh::mesher_version); 0 = unknown
  /// The canonical text of the scene values that shape the mesh, one
  /// "key = value" line each (mesh::shape_key); empty = unknown.
  std::string shape_key;
  /// FNV-1a 64 of shape_key as 16 lowercase hex digits (mesh::hash_hex); empty = unknown.
  std::string shape_hash;

  bool known() const { return mesher_version > 0 && !shape_hash.empty(); }
  bool operator==(const Provenance& o) const {
    return mesher_version == o.mesher_version && shape_key == o.shape_key &&
           shape_hash == o.shape_hash;
  }
};

struct Mesh {
  // --- nodes -------------------------------------------------------------
  std::vector<double> x, y; ///< reference coordinates [m], one entry per node

  // --- triangles (3-node CST) -------------------------------------------
  std::vector<int32_t> tri;      ///< 3 node indices per triangle, CCW, size 3*ntri
  std::vector<int32_t> body;     ///< per triangle: index into `bodies`
  std::vector<int32_t> particle; ///< per triangle: particle id (disk index), -1 if not a particle

  std::vector<Body> bodies;

  // --- named node sets, each in a defined order ---------------------------
  // Gouge scenes: "drive_edge", "load_edge" (ordered by x), "sensors_top",
  // "sensors_bottom" (sensor index order), "farfield" (scene order).
  // Verification scenes: "<body>.left", "<body>.right", "<body>.top",
  // "<body>.bottom", "<body>.all", and for disks "<body>.top" / "<body>.bottom"
  // (the single extreme node), "<body>.center" where one exists.
  std::map<std::string, std::vector<int32_t>> node_sets;

  // --- periodicity along x -------------------------------------------------
  bool periodic_x = false;
  double period = 0.0; ///< cell length L [m] when periodic_x
  /// (node on x = L, matching node on x = 0), one pair per matched node.
  std::vector<std::pair<int32_t, int32_t>> periodic_pairs;

  // --- where it came from ---------------------------------------------------
  Provenance provenance;

  std::size_t num_nodes() const { return x.size(); }
  std::size_t num_triangles() const { return tri.size() / 3; }
};

} // namespace gouge::mesh
