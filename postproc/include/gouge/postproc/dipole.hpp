// The velocity dipole field D(t, n) = (V_X^T - V_X^B) / 2 (paper Fig. 3), its
// events (space-time clusters of large |D|) and their tether separation
// r_F = s Delta n / H (paper Figs. 4, 5). Definitions, choices and
// signs: postproc/README.md.
//
// Flat arrays: a (time x sensor) field is row-major, index t * ns + n.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace gouge::postproc {

/// T and B sensor velocities and current positions, nt x ns each, row-major.
struct SensorGrid {
  std::size_t nt = 0, ns = 0;
  std::vector<double> time;           ///< [s], nt
  std::vector<double> top_vx, bot_vx; ///< [m/s]
  std::vector<double> top_x, bot_x;   ///< [m], current x (wrapped into [0, L) if periodic)
};

struct PairingParams {
  double period = 0;          ///< L [m] of a periodic cell; 0 = not periodic
  double spacing = 0;         ///< s [m]; 0 = median spacing of the T sensors at t = 0
  double max_distance = 0.75; ///< [s] a T sensor with no B sensor this close is unpaired
};

/// The dipole field on the grid of T sensors. pair[t * ns + n] is the B sensor
/// paired with T sensor n at time row t (nearest in current x, minimum image
/// when periodic), -1 if none within max_distance; D is NaN there.
struct DipoleField {
  std::size_t nt = 0, ns = 0;
  double spacing = 0;    ///< s [m] used
  std::vector<double> D; ///< [m/s]
  std::vector<int32_t> pair;
  std::size_t unpaired = 0; ///< (t, n) points without a partner
};

DipoleField dipole_field(const SensorGrid& g, const PairingParams& p = {});

/// Three magnitude bands of |D|: band 0 below edges[0], band k for
/// edges[k-1] <= |D| < edges[k], band 3 at or above edges[2] (NaN -> -1).
std::vector<int8_t> dipole_bands(const std::vector<double>& D, const double edges[3]);

/// Events: connected clusters of points with |D| >= threshold. Two points
/// connect when |dt| <= gap_t rows and |dn| <= gap_n sensors (1, 1 gives
/// 8-connectivity on the grid).
struct EventParams {
  double threshold = 0; ///< [m/s]; must be > 0
  int gap_t = 1, gap_n = 1;
  std::size_t min_points = 2; ///< smaller clusters are dropped as noise
  /// Clusters spanning fewer time rows (t1 - t0 + 1) are dropped: a blip of
  /// one or two samples is shorter than a grain can rearrange.
  std::size_t min_rows = 1;
};

struct DipoleEvent {
  std::size_t t0 = 0, t1 = 0; ///< first and last time rows (inclusive)
  int n0 = 0, n1 = 0;         ///< lowest and highest T sensor index
  std::size_t points = 0;     ///< grid points in the cluster
  std::size_t sensors = 0;    ///< distinct T sensors involved
  double peak = 0;            ///< max |D| [m/s]
  std::size_t t_peak = 0;     ///< row of the peak
  int n_peak = 0;             ///< T sensor of the peak
  double centre_n = 0;        ///< |D|-weighted mean T sensor index
};

/// Events sorted by start row. label (optional, nt x ns) gets the event index
/// of each point, -1 elsewhere.
std::vector<DipoleEvent> find_events(const DipoleField& f, const EventParams& p,
                                     std::vector<int32_t>* label = nullptr);

/// Tether separation of one event (postproc/README.md, "Tether separation").
struct TetherParams {
  double layer_thickness = 0;   ///< H [m]; must be > 0
  double period = 0;            ///< L [m]; 0 = not periodic
  std::size_t pad = 2;          ///< rows added before t0 and after t1
  std::size_t baseline = 5;     ///< rows before the window whose mean velocity is subtracted
  int margin = 3;               ///< sensors (spacings) added around the event's x extent
  double max_opposite = 0.2;    ///< largest share of sum|d| against the sign of sum d (per side)
  std::size_t max_sensors = 40; ///< "small, simple": at most this many T sensors ...
  double max_duration = 0;      ///< ... and at most this long [s] (0 = no limit)
  /// Shifts searched by the estimator-free check: -xc_max_shift .. +xc_max_shift
  /// spacings (0 = margin).
  int xc_max_shift = 0;
  /// > 0: on each side, entries with |d| below noise_k x the robust sd of d
  /// over the domain (1.4826 MAD; the quiet sensors' noise when the event
  /// covers a minority of the domain) are left out of the sums, the sign
  /// guard and the centroid. A domain wide enough not to bound Delta n holds
  /// many quiet sensors whose noise would otherwise trip the sign guard.
  double noise_k = 0;
};

struct Tether {
  bool valid = false;      ///< simple, single-signed on both sides, both sums non-zero
  const char* reason = ""; ///< why not valid
  double x_centre = 0;     ///< event centre x [m] (T sensor x at centre_n, at t_peak)
  double n_T = 0, n_B = 0; ///< centroids in sensor spacings from x_centre
  double dn = 0;           ///< Delta n = n_B - n_T
  double r_F = 0;          ///< s Delta n / H
  double dT = 0, dB = 0;   ///< sum of d_X^T and d_X^B over the sensors used [m]
  double opposite_T = 0, opposite_B = 0; ///< shares of |d| against the sign of the sum
  std::size_t used_T = 0, used_B = 0;    ///< sensors inside the domain on each side
  /// Estimator-free check: the shift k (in spacings, parabolic refinement of
  /// the best integer shift) that maximises C(k) = sum_n d^T(x_n) (-d^B)(x_n + k s)
  /// over the domain, -d^B linearly interpolated between B sensors; NaN when
  /// either side has no displacement. xc_curve holds C(k) / (|d^T| |d^B|) for
  /// k = -K .. K (K = xc_max_shift or margin), xc_peak its maximum.
  double xc_dn = std::numeric_limits<double>::quiet_NaN();
  double xc_peak = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> xc_curve;
};

Tether tether_separation(const SensorGrid& g, const DipoleField& f, const DipoleEvent& e,
                         const TetherParams& p);

} // namespace gouge::postproc
