// XDMF 3 descriptions of a run directory for ParaView and meshio
// (docs/output-format.md, "XDMF"): DIR/frames.xmf (the mesh and its fields
// per frame) and DIR/contacts.xmf (the contact network per frame), both
// pointing at HDF5 datasets by path, copying nothing from a run of this
// gouge. A layout-2 run from before the XDMF datasets existed gets them
// written into DIR/xdmf.h5 (copy mode, `gouge export --xdmf`). The stress
// chains of `gouge analyze` (DIR/analysis/chains.h5) are referenced for the
// frames it analysed.
#pragma once

#include "gouge/layout/network.hpp"
#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/io.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gouge::postproc {

struct XdmfParams {
  /// Frames whose XDMF datasets are neither in frames.h5 nor in xdmf.h5:
  /// false leaves them out (with a warning), true computes them into a new
  /// DIR/xdmf.h5 (every such frame; the previous xdmf.h5 is replaced).
  bool copy_missing = false;
};

struct XdmfSummary {
  std::size_t frames = 0;        ///< steps in frames.xmf and contacts.xmf
  std::size_t copied_frames = 0; ///< frames whose XDMF datasets went into xdmf.h5
  std::size_t left_out = 0;      ///< frames left out (no XDMF datasets, no copy)
  std::size_t chain_frames = 0;  ///< frames with chains from analysis/chains.h5
  std::size_t copied_bytes = 0;  ///< values written into xdmf.h5 x their size
  int complete = -1;             ///< frames.h5's `complete` (copied into the XDMF files)
  std::vector<std::string> warnings;
};

/// Writes DIR/frames.xmf and DIR/contacts.xmf (temporary name, then rename:
/// never half written) from DIR/frames.h5 as it is now: the frames the
/// reader lists as complete. Throws InputError for a missing or unreadable
/// frames.h5 or a run with no complete frame.
XdmfSummary write_xdmf(const std::string& dir, const XdmfParams& p = {});

/// The contact network of a frame (layout::build_network on a frame read
/// back; grain_contacts/ point and tangential force may be absent: no block
/// ends then, zero tangential force).
layout::Network frame_network(const FrameMesh& m, const Frame& f, double period);

/// Per line of `n`: the chain of ca it belongs to (layout::chains_h5::network_chain).
std::vector<int32_t> network_chains(const FrameMesh& m, const layout::Network& n, const Frame& f,
                                    const ChainAnalysis& ca);

} // namespace gouge::postproc
