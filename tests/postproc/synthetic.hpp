// Synthetic inputs with known answers for the postproc tests.
#pragma once

#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/io.hpp"

#include <string>
#include <vector>

namespace synth {

/// A layer of square "grains" (4-triangle fans, nodes not shared between
/// grains) on an nx x ny lattice of pitch d, with one block triangle under
/// each bottom grain (block -1) and over each top grain (block +1), and the
/// contacts between lattice neighbours and with the blocks. Element index of
/// grain (i, j), triangle q (0 bottom, 1 right, 2 top, 3 left):
/// 4 (j nx + i) + q. Every grain element carries s_comp = background.
struct Lattice {
  int nx, ny;
  double d;
  gouge::postproc::ChainInput in;
  int elem(int i, int j, int q) const { return 4 * (j * nx + i) + q; }
  void load_grain(int i, int j, double s) {
    for (int q = 0; q < 4; ++q)
      in.s_comp[std::size_t(elem(i, j, q))] = s;
  }
};
Lattice lattice(int nx, int ny, double d, double background);

/// The same lattice as a frames.h5 mesh + one frame (stress from s_comp:
/// sxx = syy = -s_comp, sxy = 0; sigma1 = sigma2 = -s_comp).
void lattice_frames(const Lattice& L, gouge::postproc::FrameMesh& m, gouge::postproc::Frame& f);

/// Replaces dataset `name` of an existing HDF5 file by rows x cols zeros
/// (cols 0: 1-D), as a killed or mismatched run would leave it.
void replace_dataset(const std::string& file, const std::string& name, std::size_t rows,
                     std::size_t cols);

} // namespace synth
