// `gouge analyze DIR`: every analysis of issue 5 on a run directory, written
// as CSV tables (and dipole.h5 for the D field) under DIR/analysis/, the key
// numbers in DIR/analysis/summary.json, and the figures drawn from those
// tables by postproc/plot.py under DIR/figures/. File layouts: postproc/README.md.
#pragma once

#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/dipole.hpp"
#include "gouge/postproc/friction.hpp"

#include <string>
#include <vector>

namespace gouge::postproc {

struct AnalyzeParams {
  StickSlipParams stick_slip;        ///< the stick_slip_events count (1 % by default)
  double event_threshold_v0 = 2;     ///< |D - background| >= this x V0 is part of an event [-]
  bool subtract_background = true;   ///< background = median of D over all points (0 if false)
  double bands_v0[3] = {1, 10, 100}; ///< |D| band edges in units of V0 [-]
  EventParams events;                ///< gaps, min_points (threshold set from event_threshold_v0)
  TetherParams tether;               ///< H and period are taken from the scene when 0
  ChainParams chains;            ///< threshold 0.4 MPa by default; H, L, N from the scene when 0
  std::size_t frame_every = 1;   ///< chain analysis on every K-th frame
  double ff_threshold_sigma = 5; ///< far-field burst: amplitude >= this x robust noise (1.4826 MAD)
  std::size_t spectrum_bins = 60;
  std::size_t pdf_bins = 24;
  bool renders = true;     ///< VTK images of the chain frame (fig1, fig6a, fig6b renders)
  bool plots = true;       ///< run plot.py (needs /usr/bin/python3 with matplotlib)
  std::string python;      ///< interpreter; empty = the one CMake found (GOUGE_PYTHON)
  std::string plot_script; ///< empty = postproc/plot.py of the source tree
};

struct AnalyzeResult {
  std::string summary_json; ///< the text written to summary.json
  std::vector<std::string> warnings;
  std::vector<std::string> figures; ///< paths written by plot.py
  bool plots_ok = false;
};

/// Throws InputError when DIR has no usable sensors.h5. A missing or empty
/// frames.h5 only drops the chain analysis (with a warning).
AnalyzeResult analyze_run(const std::string& dir, const AnalyzeParams& p = {});

} // namespace gouge::postproc
