// The far field as the representation theorem predicts it (docs/farfield.md).
//
// Inputs: what each block received from the gouge, recorded by the run on
// the sensor grid (sensors.h5 /face: the interval-mean contact force and the
// displacement of every face node, the drive's and the load's displacement),
// and the block's numerical Green's function (green.h5, `gouge green`: one
// impulse run per receiver component, free and clamped face).
//
// On the sample grid t_k (interval Delta_k = t_k - t_{k-1}), with kernels
// sampled at lags m Delta from a unit impulse spread over one interval:
//   exact (free face):   v(t_k) = sum_j sum_a J_a,j . G_a[k - j + 1]
//                        + anchor terms,  J_a,j = f_a,j Delta_j (impulse),
//   face motion (clamped face):
//                        v(t_k) = sum_j sum_a du_a,j . F_a[k - j + 1]
//                        + anchor terms,  du_a,j = u_a(t_j) - u_a(t_{j-1}),
//   anchor terms:        sum_j (abar_j Delta_j gk[k - j + 1] + da_j gc[k - j + 1]),
//                        a the recorded drive x (upper block) or load y
//                        (lower block) of a truncated edge, abar its interval
//                        mean (trapezoid).
// A block held kinematically at its outer edge adds the edge's rigid velocity
// da / Delta instead. The D-only prediction puts u on the face from the dipole
// field alone: the upper face's sensor nodes move by +D in x, the lower face's
// paired nodes by -D (the slip rate 2 D split evenly between the faces),
// every other face motion zero.
#pragma once

#include "gouge/postproc/dipole.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gouge::postproc {

inline constexpr const char* kGreenFile = "green.h5";

/// One face as the run recorded it (sensors.h5 /face/upper or /face/lower).
struct FaceRecord {
  std::vector<int32_t> node;          ///< mesh node id per face node
  std::vector<double> fx, fy, ux, uy; ///< nt x nface, row-major
};

/// What the far-field prediction reads from sensors.h5.
struct FarfieldInput {
  std::size_t nt = 0, nff = 0;
  std::vector<double> time;         ///< [s]
  std::vector<double> ff_vx, ff_vy; ///< nt x nff simulated receiver velocity
  FaceRecord face[2];               ///< upper, lower
  std::vector<double> drive_x, load_y;
  double shear_start_time = -1;
};

/// Reads the datasets above; throws InputError naming the file and the
/// dataset when one is missing (a run from before the face record: rerun).
FarfieldInput read_farfield_input(const std::string& sensors_path);

/// The kernels of one receiver (green.h5 group /receiver_<r>).
struct GreenReceiver {
  int32_t node = -1;    ///< mesh node id of the receiver
  int32_t block = 1;    ///< 1 upper, 2 lower
  int32_t anchored = 0; ///< 1: truncated edge with a moving anchor; 0: kinematic edge
  std::vector<int32_t> face_node;
  std::vector<double> face_x0; ///< reference x of each face node [m]
  /// Per receiver component c: nsamples x nface x 2.
  std::vector<double> free_face[2], clamped_face[2];
  std::vector<double> free_gk[2], free_gc[2], clamped_gk[2], clamped_gc[2];
};

struct GreenFile {
  double interval = 0, dt = 0;
  long steps_per_sample = 0;
  std::size_t nsamples = 0;
  std::vector<GreenReceiver> receivers; ///< scene order of the far-field points
};

/// Writes `g` to `path` (through a temporary name, renamed at the end).
void write_green(const std::string& path, const GreenFile& g);
/// Throws InputError naming the file and what is missing.
GreenFile read_green(const std::string& path);

/// Discrete causal convolution y[k] = sum_{j=1..k} x[j] g[k - j + 1]
/// (g[0] unused), added into y; by FFT (Eigen's kissfft).
void convolve_add(const std::vector<double>& x, const std::vector<double>& g,
                  std::vector<double>& y);

/// Which face motion a clamped-face prediction uses.
struct FaceMotion {
  /// nt x nface x 2 per block (upper, lower): du per interval [m]; rows of
  /// 0 before the first sample.
  std::vector<double> du[2];
};
/// The recorded motion, optionally only the x component (`tangential`) and
/// only on the nodes with mask[a] (empty = all).
FaceMotion recorded_motion(const FarfieldInput& in, bool tangential,
                           const std::vector<uint8_t>* mask_upper = nullptr,
                           const std::vector<uint8_t>* mask_lower = nullptr);

/// The dipole field as face motion: T sensor n (at the upper-face node it
/// sits on, matched by position at row 0) moves by +D in x, its paired B
/// sensor's node by -D; D over an interval is the trapezoid of the samples.
/// `sensor_node_upper[n]`, `sensor_node_lower[n]`: face indices of the T and
/// B sensors. Unpaired points (NaN) contribute nothing.
FaceMotion dipole_motion(const FarfieldInput& in, const DipoleField& D,
                         const std::vector<int32_t>& sensor_face_upper,
                         const std::vector<int32_t>& sensor_face_lower);

/// Face indices of the sensors: the face node whose x `face_x` (current, at
/// row 0) is nearest to each sensor's x at row 0, minimum image when
/// `period` > 0; -1 when none is within `tol` [m].
std::vector<int32_t> sensor_faces(const std::vector<double>& face_x,
                                  const std::vector<double>& sensor_x0, double period, double tol);

/// Predicted receiver velocities, nt x nff each.
struct Prediction {
  std::vector<double> vx, vy;
};
/// Exact (free-face) prediction from the recorded forces. `start`: the
/// block is taken at rest at that row under its loads then, and the inputs
/// are their changes from it (0: from the record's start, at rest and
/// unloaded).
Prediction predict_from_forces(const FarfieldInput& in, const GreenFile& g, std::size_t start = 0);
/// Clamped-face prediction from face motion (its rows after `start`);
/// `anchors`: add the anchor terms (the recorded-motion check) or not (a
/// partial source).
Prediction predict_from_motion(const FarfieldInput& in, const GreenFile& g, const FaceMotion& m,
                               bool anchors, std::size_t start = 0);

/// Agreement of a prediction p with the simulation s over rows [r0, r1):
/// both linearly detrended per receiver component, then summed over
/// receivers and components.
struct Agreement {
  double xcorr = 0;           ///< sum s p / sqrt(sum s^2 sum p^2) at zero lag
  double xcorr_max = 0;       ///< max over lags |l| <= max_lag of the same
  int lag = 0;                ///< its lag in rows (> 0: p late)
  double energy_error = 0;    ///< sum (p - s)^2 / sum s^2
  double energy_fraction = 0; ///< 1 - energy_error: the share of s's energy p explains
  double energy_ratio = 0;    ///< sum p^2 / sum s^2
  double sim_energy = 0;      ///< sum s^2 [m^2/s^2]
};
Agreement agreement(const FarfieldInput& in, const Prediction& p, std::size_t r0, std::size_t r1,
                    int max_lag = 0, bool detrend = true);

/// The far-field comparison of `gouge analyze` (docs/farfield.md).
struct FarfieldEventRow {
  std::size_t id = 0;
  double t_start = 0, t_end = 0; ///< comparison window [s]
  Agreement exact, motion, tangential, window, dipole;
};
struct FarfieldReport {
  Agreement exact, motion; ///< over the shear stage
  /// The partial sources over the whole shear stage (detrended as a whole).
  Agreement tangential_all, window_all, dipole_all;
  std::vector<FarfieldEventRow> events;
  double kernel_tail = 0; ///< largest share of a kernel's energy in its last 10 % of samples
  Prediction exact_p, dipole_p;
};
/// `D`: the dipole field on rows i0.. of `in` (nt - i0 rows), its steady
/// background already subtracted; `events`: rows relative to i0;
/// `top_x0`, `bot_x0`: the T and B sensors' x at row 0 of `in`.
FarfieldReport farfield_report(const FarfieldInput& in, const GreenFile& g, const DipoleField& D,
                               std::size_t i0, const std::vector<DipoleEvent>& events,
                               const std::vector<double>& top_x0, const std::vector<double>& bot_x0,
                               double period, double spacing, std::size_t pad_rows, int max_lag);

} // namespace gouge::postproc
