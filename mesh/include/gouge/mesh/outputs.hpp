// The files of the mesh stage, written into a run directory:
//   mesh.msh     MSH 4.1, the contract with the solver (docs/mesh-format.md)
//   mesh.vtu     for ParaView: cell data body, material, particle
//   sensors.csv  side,index,node,x,y: the sensor order (physical groups are unordered)
//   packing.csv  id,x,y,radius: one row per disk
#pragma once

#include "gouge/mesh/build.hpp"

#include <string>

namespace gouge::mesh {

/// Writes all four files into DIR (created if missing). Each file is written
/// to a temporary name and renamed; an old mesh.msh is removed first and the
/// new one goes last, so a mesh.msh always belongs to a complete set. Throws
/// std::runtime_error.
void write_outputs(const Built& b, const std::string& dir);

} // namespace gouge::mesh
