// Rough-surface profiles h(x) of the formation faces (see roughness.hpp).
//
// The self-affine profile is built by spectral synthesis with random phases:
// a Fourier series over the harmonics k_j = 2 pi j / L of the cell whose power
// spectrum follows P(k) ~ k^-(1+2H) (Persson et al. 2005, J. Phys.: Condens.
// Matter 17 R1, eq. 2 with the 1-D exponent; Candela et al. 2009, Pure Appl.
// Geophys. 166). Each mode's amplitude is sqrt(P(k_j) dk) ~ k_j^-(1/2+H).
// Using only harmonics of L makes the profile exactly periodic with zero mean,
// and the rms follows from Parseval: rms^2 = sum_j a_j^2 / 2.
#include "gouge/geometry/roughness.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace gouge::geometry {
namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

// splitmix64 (Steele, Lea & Flood 2014): tiny, fully specified, so a seed gives
// the same profile on every compiler and standard library.
uint64_t splitmix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Uniform in [0, 1) with 53 random bits.
double uniform01(uint64_t& state) {
  return double(splitmix64(state) >> 11) * 0x1.0p-53;
}

// Floor-based fractional part in [0, 1).
double frac(double u) {
  double f = u - std::floor(u);
  return f >= 1.0 ? 0.0 : f;
}

// Symmetric triangle wave of unit half peak-to-peak: -1 at u = 0, +1 at u = 1/2.
double triangle(double u) {
  return 1.0 - 4.0 * std::abs(frac(u) - 0.5);
}

// Antiderivative of triangle() over one period, G(u) = int_0^u triangle, for
// u in [0, 1); G(1) = 0 because the wave has zero mean.
double triangle_integral(double u) {
  double f = frac(u);
  // triangle(s) = 4 s - 1 on [0, 1/2], 3 - 4 s on [1/2, 1).
  if (f <= 0.5) return 2.0 * f * f - f;
  return 3.0 * f - 2.0 * f * f - 1.0;
}

} // namespace

Profile::Profile(const RoughnessParams& p, double length, bool periodic)
    : p_(p), length_(length), periodic_(periodic), wavelength_(p.wavelength) {
  const std::string& kind = p_.profile;
  if (!(length > 0.0)) throw std::invalid_argument("roughness: length must be > 0");
  if (kind != "flat" && kind != "sawtooth" && kind != "sinusoid" && kind != "self_affine")
    throw std::invalid_argument("roughness: unknown profile '" + kind +
                                "' (flat | sawtooth | sinusoid | self_affine)");
  if (!(p_.amplitude >= 0.0) || !std::isfinite(p_.amplitude))
    throw std::invalid_argument("roughness: amplitude must be >= 0");
  if (kind == "flat" || p_.amplitude == 0.0) {
    p_.profile = "flat";
    return;
  }
  if (!(p_.wavelength > 0.0) || !std::isfinite(p_.wavelength))
    throw std::invalid_argument("roughness: wavelength must be > 0");

  if (kind == "sawtooth" || kind == "sinusoid") {
    // A periodic cell needs a whole number of periods in L.
    if (periodic_) {
      double n = std::max(1.0, std::round(length_ / p_.wavelength));
      wavelength_ = length_ / n;
    }
  } else { // self_affine
    if (!(p_.hurst > 0.0 && p_.hurst <= 1.0))
      throw std::invalid_argument("roughness: hurst must be in (0, 1]");
    // Harmonics j = 1 .. jmax cover wavelengths L down to the shortest one.
    const int jmax = std::max(1, int(std::floor(length_ / p_.wavelength + 1e-9)));
    wavelength_ = length_ / jmax;
    uint64_t state = p_.seed;
    double sum2 = 0.0;
    amp_.resize(jmax);
    k_.resize(jmax);
    phase_.resize(jmax);
    for (int j = 1; j <= jmax; ++j) {
      double k = kTwoPi * j / length_;
      double a = std::pow(k, -(0.5 + p_.hurst));
      amp_[j - 1] = a;
      k_[j - 1] = k;
      phase_[j - 1] = kTwoPi * uniform01(state);
      sum2 += 0.5 * a * a;
    }
    const double scale = p_.amplitude / std::sqrt(sum2);
    for (double& a : amp_)
      a *= scale;
  }

  // Measure on a grid that resolves the shortest wavelength many times over.
  // For the trigonometric sums this is exact (discrete Parseval); for the
  // triangle wave the peak is exact to within the grid spacing's slope error.
  const double per_wave = amp_.empty() ? 64.0 : 16.0; // self-affine sums are costly
  const int n = std::max(4096, int(std::ceil(per_wave * length_ / wavelength_)));
  double s2 = 0.0, pk = 0.0;
  for (int i = 0; i < n; ++i) {
    double h = (*this)(length_ * i / n);
    s2 += h * h;
    pk = std::max(pk, std::abs(h));
  }
  if (!periodic_) pk = std::max(pk, std::abs((*this)(length_)));
  rms_ = std::sqrt(s2 / n);
  peak_ = pk;
}

double Profile::operator()(double x) const {
  if (p_.profile == "flat") return 0.0;
  // Reducing x modulo L makes h(L) == h(0) bitwise in a periodic cell.
  if (periodic_) {
    x = std::fmod(x, length_);
    if (x < 0.0) x += length_;
  }
  const double xs = x - p_.phase;
  const double A = p_.amplitude, lam = wavelength_;
  if (p_.profile == "sinusoid") {
    double h = A * std::sin(kTwoPi * xs / lam);
    if (!periodic_) {
      // Subtract the mean over [0, L] (it is not zero when lam does not divide L).
      double c0 = std::cos(kTwoPi * (0.0 - p_.phase) / lam);
      double c1 = std::cos(kTwoPi * (length_ - p_.phase) / lam);
      h -= A * lam / (kTwoPi * length_) * (c0 - c1);
    }
    return h;
  }
  if (p_.profile == "sawtooth") {
    double h = A * triangle(xs / lam);
    if (!periodic_) {
      double g0 = triangle_integral((0.0 - p_.phase) / lam);
      double g1 = triangle_integral((length_ - p_.phase) / lam);
      h -= A * lam * (g1 - g0) / length_;
    }
    return h;
  }
  // self_affine
  double h = 0.0;
  for (size_t j = 0; j < amp_.size(); ++j)
    h += amp_[j] * std::sin(k_[j] * xs + phase_[j]);
  return h;
}

double Profile::rms() const {
  return rms_;
}
double Profile::peak() const {
  return peak_;
}
double Profile::wavelength() const {
  return flat() ? 0.0 : wavelength_;
}

} // namespace gouge::geometry
