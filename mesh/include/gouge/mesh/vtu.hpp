// VTK XML (.vtu) writers, in the builder library (gouge_mesh, which links VTK).
#pragma once

#include "gouge/mesh/mesh.hpp"

#include <string>

class vtkUnstructuredGrid;

namespace gouge::mesh {

/// Writes a VTK XML unstructured grid with cell data body, material, particle.
void write_vtu(const Mesh& m, const std::string& path);

/// Writes grid `g` as VTK XML (inline base64, uncompressed: what meshio reads)
/// through write_file_atomic. VTK renders into memory and this code writes
/// the file, because VTK 9.1's writer crashes (an invalid free in
/// DeletePositionArrays) when its file stream fails midway, as on a full disk,
/// and reports success when it does not.
void write_vtu_grid(vtkUnstructuredGrid* g, const std::string& path);

} // namespace gouge::mesh
