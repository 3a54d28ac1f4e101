// Stress chains (paper Figs. 5, 6): elements whose maximum compressive
// principal stress exceeds a threshold, connected within a grain through
// shared nodes and across grains through contacts; which of them span from
// the T block to the B block, which are isolated, and their tilt
// r_G = DeltaX / H. Choices: postproc/README.md, "Stress chains".
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gouge::postproc {

/// One frame's worth of what the chain analysis needs, on flat arrays.
struct ChainInput {
  std::vector<int32_t> tri;      ///< 3 nodes per element
  std::vector<int32_t> particle; ///< per element; >= 0 for gouge grains
  std::vector<int8_t> block;     ///< per element: +1 upper block, -1 lower block, 0 otherwise
  std::vector<double> x, y;      ///< current node positions [m]
  std::vector<double>
      s_comp; ///< per element: max compressive principal stress [Pa], compression > 0
  std::vector<int32_t> contact_a, contact_b; ///< element pairs in contact
  std::vector<double> contact_fn; ///< their normal forces [N/m] (pairs with fn <= 0 are ignored)
};

struct ChainParams {
  double threshold = 0.4e6;    ///< [Pa] (paper: 0.4 MPa)
  double threshold_over_N = 0; ///< > 0: threshold = this x normal_stress instead
  double normal_stress = 0;    ///< N [Pa], for threshold_over_N
  double layer_thickness = 0;  ///< H [m]; must be > 0
  double period = 0;           ///< L [m]; 0 = not periodic
  int levels = 4;              ///< horizontal cuts for the isolation test
  double strand_gap =
      0;            ///< [m] gap that separates two strands on a cut; 0 = 0.25 x median element size
  double y_mid = 0; ///< mid-plane y [m] for the strand count
};

struct Chain {
  std::size_t elements = 0;
  bool touches_top = false, touches_bottom = false;
  bool spanning = false, isolated = false;
  int max_strands = 0;            ///< most strands on any cut (1 for a single strand)
  double x_top = 0, x_bottom = 0; ///< mean x of the elements touching each block [m]
  double r_G = 0;                 ///< min_image(x_bottom - x_top) / H (spanning chains only)
  double x_min = 0, x_max = 0;    ///< extent (unwrapped about x_top or the first element) [m]
};

struct ChainAnalysis {
  double threshold = 0;          ///< [Pa] used
  std::vector<int32_t> chain_of; ///< per element: chain id, -1 below threshold or not gouge
  std::vector<Chain> chains;     ///< sorted by size, largest first
  std::size_t spanning = 0, isolated = 0;
  std::size_t strands_mid = 0;  ///< strands of above-threshold elements crossing y_mid
  std::vector<double> strand_x; ///< their centres [m]
  double mean_spacing = 0;      ///< mean gap between consecutive strand centres [m] (NaN < 2)
};

ChainAnalysis find_chains(const ChainInput& in, const ChainParams& p);

} // namespace gouge::postproc
