// VTU export of frames.h5 for ParaView and meshio: one VTK XML unstructured
// grid per frame (inline base64 binary, no compression, no string field data:
// Debian's meshio reads exactly that) and a .pvd time series.
#pragma once

#include "gouge/layout/network.hpp"
#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/io.hpp"

#include <string>
#include <utility>
#include <vector>

namespace gouge::postproc {

/// Point data: velocity, displacement (3 components, z = 0). Cell data:
/// stress (9-component tensor, Cauchy, tension positive) [Pa], sigma_1 and
/// sigma_2 (its principal values, sigma_1 >= sigma_2) [Pa], particle, body,
/// chain_id (-1 if none; empty vector = all -1). Written to PATH.tmp and
/// renamed. Throws std::runtime_error.
void write_frame_vtu(const FrameMesh& m, const Frame& f, const std::vector<int32_t>& chain_id,
                     const std::string& path);

/// The contact network of a frame (layout/network.hpp) as line cells: points
/// (x, y, 0) [m]; cell data normal_force, tangential_force [N/m], sliding
/// (0/1), contact (row of grain_contacts/), chain (network_chains; empty =
/// all -1). Written to PATH.tmp and renamed.
void write_contacts_vtu(const layout::Network& n, const std::vector<int32_t>& chain,
                        const std::string& path);

/// A ParaView collection: (time, file relative to the .pvd) per entry.
void write_pvd(const std::string& path, const std::vector<std::pair<double, std::string>>& entries);

struct ExportParams {
  std::size_t every = 1; ///< every K-th complete frame
  ChainParams chains;    ///< for chain_id (layer_thickness / period filled from the scene if 0)
};

struct ExportSummary {
  std::size_t frames = 0; ///< written
  std::vector<std::string> warnings;
};

/// DIR/frames.h5 -> DIR/vtu/frame_NNNNN.vtu (NNNNN = frame number in the file)
/// and DIR/fields.pvd, and the contact networks DIR/vtu/contacts_NNNNNN.vtu
/// and DIR/contacts.pvd. Throws InputError when there is no frame to export.
ExportSummary export_run(const std::string& dir, const ExportParams& p = {});

/// What VTK's own XML reader (the one ParaView uses) sees in a .vtu file.
struct VtuInfo {
  long points = 0, cells = 0;
  std::vector<std::string> point_arrays, cell_arrays;
};
VtuInfo read_vtu_info(const std::string& path);

} // namespace gouge::postproc
