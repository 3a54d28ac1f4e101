// Which scene values shape the mesh, as one canonical text, and its hash: the
// provenance that `gouge mesh` writes into mesh.msh and `gouge run` checks
// before it reuses one (docs/mesh-format.md, "Provenance"). In the builder
// library, beside build.cpp, because it must list exactly what the builder
// reads.
#pragma once

#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"

#include <cstdint>
#include <string>

namespace gouge::mesh {

/// The version of the mesh builder (build.cpp, geometry/, the layout write_msh
/// gives a mesh). Bump it whenever the same scene values would give a
/// different mesh: any change that moves a node, adds or drops a triangle, or
/// changes a node set, a body or the packing (a new packer step, another
/// random stream, a changed constant such as the packing gap). A change of
/// which values shape_key lists needs no bump: it changes the hash itself.
inline constexpr int mesher_version = 1;

/// The resolved scene values the builder reads, one "key = value" line each,
/// keys as in the scene file (body[i].KEY for the i-th [[body]]), in a fixed
/// order: reals in their shortest round-trip decimal form (std::to_chars),
/// integers in decimal, booleans as true / false, strings quoted
/// (mesh::quote), pairs as [a, b]. Values the builder does not read
/// (materials' properties, loads, drive, contact, run, output) are left out,
/// so changing them reuses the mesh.
std::string shape_key(const scene::Scene& s);

/// FNV-1a 64 of shape_key(s) (mesh::fnv1a64): the same on every machine.
uint64_t shape_hash(const scene::Scene& s);

/// mesher_version, shape_key(s) and hash_hex(shape_hash(s)): what build_mesh
/// stores in Mesh::provenance.
Provenance provenance(const scene::Scene& s);

} // namespace gouge::mesh
