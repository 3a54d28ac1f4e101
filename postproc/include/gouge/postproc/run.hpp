// A run directory as the analysis sees it: the scene numbers it needs (read
// from the resolved scene that the solver echoes into its HDF5 files), and
// the adapters from frames.h5 to the chain analysis.
#pragma once

#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/io.hpp"

#include <string>
#include <vector>

namespace gouge::postproc {

/// Scene numbers used by the analysis, SI. From the "scene" attribute when it
/// parses, else the defaults of gouge::scene (and a warning).
struct RunInfo {
  double V0 = 0; ///< drive velocity [m/s]
  double H = 0;  ///< nominal layer thickness [m]
  double L = 0;  ///< cell length [m]
  bool periodic = false;
  double period() const { return periodic ? L : 0.0; }
  double spacing = 0;       ///< sensor spacing s [m]
  int sensors = 0;          ///< sensor pairs declared
  double normal_stress = 0; ///< N [Pa]
  double ramp_time =
      0; ///< drive.ramp_time: the drive reaches V0 this long after the shear starts [s]
  /// The grain material: E [Pa], nu [-] and density [kg/m^3] before mass scaling.
  double grain_E = 0, grain_nu = 0, grain_rho = 0;
  double mass_scaling = 1; ///< run.mass_scaling: the run multiplies every density by it [-]
  double d_mean = 0;       ///< mean of the two grain diameters [m]
  /// Wave speeds of the upper block as the run sees them (scene::wave_speeds,
  /// mass scaling included) [m/s].
  double block_cs = 0, block_cp = 0;
  std::vector<double> ff_x, ff_y; ///< far-field sensor positions [m], scene order
  /// Grain shear-wave speed as the run sees it, scene::wave_speeds with
  /// mass_scaling: sqrt(G / (rho mass_scaling)) [m/s].
  double grain_cs() const;
  /// Grain shear-wave transit time d_mean / c_s [s], the unit of the dimensionless durations.
  double transit_time() const;
  std::vector<std::string> warnings;
};

RunInfo run_info(const std::string& scene_toml);

/// +1 for elements of the upper block, -1 for the lower block, 0 for grains
/// and anything else, from the role of each element's body (/mesh/body_role:
/// upper_block, lower_block; FramesFile has checked the indices).
std::vector<int8_t> block_side(const FrameMesh& m);

/// The chain analysis' input for one frame: s_comp = -sigma2 (the most
/// compressive principal Cauchy stress, compression counted positive).
ChainInput chain_input(const FrameMesh& m, const std::vector<int8_t>& block, const Frame& f);

} // namespace gouge::postproc
