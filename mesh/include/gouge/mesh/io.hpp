// Reading and writing mesh.msh (docs/mesh-format.md), and the atomic file
// writer every stage uses. Part of the light mesh library (gouge_mesh_core):
// no gmsh, CGAL or VTK behind it.
#pragma once

#include "gouge/mesh/mesh.hpp"

#include <iosfwd>
#include <stdexcept>
#include <string>

namespace gouge::mesh {

/// Writes MSH 4.1 (ASCII) with physical groups, one entity per particle, a
/// $Periodic section and the $GougeMesh section (bodies and provenance).
/// Written to PATH.tmp and renamed, so a crash never leaves a truncated file
/// under the final name. Throws std::runtime_error.
void write_msh(const Mesh& m, const std::string& path);

/// A mesh file that is missing, truncated or malformed: bad input (the `gouge`
/// front end exits with 2), unlike a failure to write one.
struct MeshFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads a file written by write_msh (or any MSH 4.1 ASCII file with the same
/// physical-group names; without $GougeMesh the body kinds and materials are
/// inferred from the names and the provenance is unknown). Throws
/// MeshFileError naming file and line. Counts
/// are checked against the file's size before anything is allocated, so a
/// corrupted count is an error, not an allocation of terabytes.
Mesh read_msh(const std::string& path);
/// Same, from a stream; `name` stands for the file in messages.
Mesh read_msh(std::istream& in, const std::string& name);

/// Writes `bytes` to PATH.tmp, flushes and renames it to PATH, so that a crash
/// or a full disk never leaves a truncated file under the final name (a failed
/// write removes PATH.tmp). Throws std::runtime_error naming the file and why.
void write_file_atomic(const std::string& path, const std::string& bytes);

} // namespace gouge::mesh
