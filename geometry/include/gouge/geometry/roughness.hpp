// Rough-surface profiles of the formation faces toward the gouge.
//
// A profile is a height h(x) [m] measured *into the gouge* from the nominal
// surface, with zero mean over [0, L]. The lower block's face is at
// y = -H/2 + h_lower(x), the upper block's at y = +H/2 - h_upper(x).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace gouge::geometry {

struct RoughnessParams {
  std::string profile =
      "flat";               ///< flat | sawtooth (symmetric triangle wave) | sinusoid | self_affine
  double amplitude = 0.0;   ///< sawtooth/sinusoid: half peak-to-peak [m]; self_affine: rms [m]
  double wavelength = 1e-3; ///< sawtooth/sinusoid period; self_affine: shortest wavelength [m]
  double hurst = 0.8;       ///< self_affine Hurst exponent, 0 < H <= 1
  uint64_t seed = 1;        ///< self_affine random seed
  double phase = 0.0;       ///< shift of the pattern along x [m]
};

/// A deterministic, analytic (not sampled) profile h(x). For a periodic cell of length L,
/// the profile is exactly periodic in L (wavelengths are rounded to divide L).
class Profile {
public:
  Profile(const RoughnessParams& p, double length, bool periodic);
  double operator()(double x) const;
  double rms() const;  ///< measured rms over [0, L] [m]
  double peak() const; ///< max |h| over [0, L] [m]
  /// Effective wavelength [m]: the (rounded) period for sawtooth/sinusoid, the
  /// shortest synthesized wavelength L/jmax for self_affine; 0 when flat.
  double wavelength() const;
  bool flat() const { return p_.profile == "flat"; }

private:
  RoughnessParams p_;
  double length_;
  bool periodic_;
  double wavelength_;                   // effective (possibly rounded) wavelength
  std::vector<double> amp_, k_, phase_; // self-affine Fourier modes
  double rms_ = 0, peak_ = 0;
};

} // namespace gouge::geometry
