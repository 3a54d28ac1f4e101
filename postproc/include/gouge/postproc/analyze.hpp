// `gouge analyze DIR`: every analysis of the paper's quantities on a run directory, written
// as CSV tables (and dipole.h5 for the D field) under DIR/analysis/, the key
// numbers in DIR/analysis/summary.json, and the figures drawn from those
// tables by postproc/plot.py under DIR/figures/. File layouts: postproc/README.md.
#pragma once

#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/dipole.hpp"
#include "gouge/postproc/friction.hpp"
#include "gouge/postproc/measures.hpp"

#include <string>
#include <vector>

namespace gouge::postproc {

struct AnalyzeParams {
  StickSlipParams stick_slip; ///< the stick_slip_events count (1 % by default)
  PlateauParams plateau;      ///< end of the run-in; plateau quantities after it
  /// |D - background| >= this x V0 is part of an event [-]; 0 = from the
  /// noise: event_threshold_sigma x the robust sd of D over the stick rows
  double event_threshold_v0 = 0;
  double event_threshold_sigma =
      5; ///< [-] multiple of the noise of D (when event_threshold_v0 = 0)
  /// Shortest event, in grain shear-wave transit times t_s (and at least
  /// events.min_rows rows) [-]
  double event_min_duration_ts = 2;
  /// Event classes (paper: small events Delta mu/mu ~ 0.002, large ~ 0.2):
  /// large when the largest drop of mu inside the event's window reaches this [-]
  double large_drop = 0.02;
  /// A small event spans at least this many T sensors; 0 = one mean grain
  /// diameter in spacings, rounded up (an event narrower than a grain is no chain's footprint)
  std::size_t small_min_sensors = 0;
  /// Event domain for r_F: the event's x extent +- this many spacings; 0 =
  /// H / s rounded up (resolves |r_F| up to 1 beyond the event's half extent)
  int rF_margin = 0;
  double rF_widen = 1.5; ///< the check: r_F again with the domain widened by this factor [-]
  /// Displacements below this x their robust sd over the domain are noise,
  /// left out of the r_F estimator (TetherParams::noise_k) [-]
  double rF_noise_k = 3;
  TrackParams chain_tracks;          ///< isolated chains followed across frames
  std::size_t chance_shifts = 200;   ///< time-shifted copies for each chance level
  std::size_t b_min_events = 50;     ///< b-value only with this many events ...
  double b_min_span = 1;             ///< ... spanning at least this many decades of magnitude
  bool subtract_background = true;   ///< background = median of D over all points (0 if false)
  double bands_v0[3] = {1, 10, 100}; ///< |D| band edges in units of V0 [-]
  EventParams events;                ///< gaps, min_points, min_rows (threshold set as above)
  TetherParams tether;               ///< H and period from the scene when 0; margin from rF_margin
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
