// Mesh provenance as text: the hash, the quoting of values and the comparison
// of two provenances (docs/mesh-format.md, "Provenance"). Part of the light
// mesh library (gouge_mesh_core): it works on the text a mesh file carries and
// knows nothing of scenes; what goes into that text is mesh::shape_key
// (shape.hpp, in the builder library).
#pragma once

#include "gouge/mesh/mesh.hpp"

#include <cstdint>
#include <string>

namespace gouge::mesh {

/// FNV-1a, 64 bit (Fowler, Noll and Vo): offset basis 14695981039346656037,
/// prime 1099511628211, over the bytes of `text`. Defined on bytes, so the
/// same text gives the same hash on every machine.
uint64_t fnv1a64(const std::string& text);

/// `h` as 16 lowercase hexadecimal digits.
std::string hash_hex(uint64_t h);

/// `s` in double quotes, with backslash, double quote and every control
/// character escaped (\\, \", \n, \r, \t, \xHH), so that the result is one line.
std::string quote(const std::string& s);

/// Why a mesh of provenance `have` (read from a file) is not the one the
/// scene would build (`want`, from mesh::provenance): empty when they match.
/// Otherwise a phrase for a message, e.g. "grains.seed changed: 3 -> 4",
/// "it was built by mesher version 1, this gouge builds version 2", or "it
/// records no provenance (a file written before gouge recorded one, or by
/// another program)".
/// The first key whose value differs is named when both record their key text.
std::string mismatch(const Provenance& have, const Provenance& want);

} // namespace gouge::mesh
