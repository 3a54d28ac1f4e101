// Reading and writing the mesh stage's files (docs/mesh-format.md).
#pragma once

#include "gouge/mesh/mesh.hpp"

#include <iosfwd>
#include <stdexcept>
#include <string>

class vtkUnstructuredGrid;

namespace gouge::mesh {

/// Writes MSH 4.1 (ASCII) with physical groups, one entity per particle and
/// a $Periodic section. Written to PATH.tmp and renamed, so a crash never
/// leaves a truncated file under the final name. Throws std::runtime_error.
void write_msh(const Mesh& m, const std::string& path);

/// A mesh file that is missing, truncated or malformed: bad input (the `gouge`
/// front end exits with 2), unlike a failure to write one.
struct MeshFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Reads a file written by write_msh (or any MSH 4.1 ASCII file with the same
/// physical-group names). Throws MeshFileError naming file and line. Counts
/// are checked against the file's size before anything is allocated, so a
/// corrupted count is an error, not an allocation of terabytes.
Mesh read_msh(const std::string& path);
/// Same, from a stream; `name` stands for the file in messages.
Mesh read_msh(std::istream& in, const std::string& name);

/// Writes a VTK XML unstructured grid with cell data body, material, particle.
void write_vtu(const Mesh& m, const std::string& path);

/// Writes `bytes` to PATH.tmp, flushes and renames it to PATH, so that a crash
/// or a full disk never leaves a truncated file under the final name (a failed
/// write removes PATH.tmp). Throws std::runtime_error naming the file and why.
void write_file_atomic(const std::string& path, const std::string& bytes);

/// Writes grid `g` as VTK XML (inline base64, uncompressed: what meshio reads)
/// through write_file_atomic. VTK renders into memory and this code writes
/// the file, because VTK 9.1's writer crashes (an invalid free in
/// DeletePositionArrays) when its file stream fails midway, as on a full disk,
/// and reports success when it does not.
void write_vtu_grid(vtkUnstructuredGrid* g, const std::string& path);

} // namespace gouge::mesh
