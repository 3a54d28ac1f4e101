// Plane-strain constant-strain triangle (CST) kernels on flat arrays.
//
// Deformation gradient F = Ds Dm^-1 (Munjiza 2004, sec. 4.2), compressible
// neo-Hookean Cauchy stress sigma = mu/J (B - I) + lambda ln(J)/J I with
// B = F F^T, plus the viscous stress k_s D, D = sym(Vs Ds^-1), k_s = 2 h xi
// sqrt(E rho) (Munjiza 2004, sec. 4.3). Nodal forces f_i = 1/2 sigma n_jk with
// n_jk the outward, unnormalised normal of the edge opposite node i in the
// current configuration; f_2 = -(f_0 + f_1) so that they sum to exactly zero.
// Units: SI, per unit thickness (N/m, Pa, J/m).
#pragma once

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

namespace gouge::solver {

/// ln J for the element law, the one logarithm of every path (cst_eval,
/// cst_energy, cst_elastic_block), so that they agree bit for bit. It is the
/// classical reduction (as in Cody and Waite, "Software manual for the
/// elementary functions", 1980, and fdlibm's e_log.c): J = 2^k m with
/// sqrt(1/2) <= m < sqrt(2), f = m - 1 (exact), s = f / (2 + f), and
/// ln(1 + f) = 2 atanh(s) = 2 s + s R(s^2), R(z) = sum_n 2 z^n / (2 n + 1)
/// taken to n = 9 (|s| <= 0.1716: the first term left out is 2e-17 of the
/// result), assembled as f - (f^2/2 - s (f^2/2 + R)) so that the rounding of
/// s does not reach the leading f; k ln 2 is split in a part with trailing
/// zeros (exact for any k) and the rest. Branch free and from IEEE
/// operations only, so that loops of it run in SIMD lanes with the scalar
/// bits; with -ffp-contract=off (the build's) no FMA changes them. Error
/// within 1 ulp of the exact logarithm over the positive normal doubles
/// (test_cst_unit.cpp measures it against long double); a subnormal J is
/// taken as 2^-1022 (below). ln 0 = -inf, ln of a negative J or a NaN is
/// NaN, ln inf = inf.
inline double ln_j(double J) {
  constexpr double ln2_hi = 6.93147180369123816490e-01; // ln 2 to 32 bits (trailing zeros)
  constexpr double ln2_lo = 1.90821492927058770002e-10; // ln 2 - ln2_hi
  // J = 2^k m with sqrt(1/2) <= m < sqrt(2) from the bits alone, in integer
  // operations without a select (a select of doubles makes the compiler
  // split the loop body and give up SIMD): the exponent field of
  // u - bits(sqrt(1/2)) is k + 1022, so subtracting k from u's exponent
  // leaves m. A subnormal J (below 2^-1022) is taken as 2^-1022 (ln =
  // -708.4, not down to -744.4); an element that small has long overflowed
  // its 1/J.
  constexpr uint64_t c_bits = 0x3fe6a09e667f3bcdull;   // sqrt(1/2), the nearest double
  constexpr uint64_t min_bits = 0x0010000000000000ull; // 2^-1022
  constexpr uint64_t k_bias = 1024ull << 52;
  uint64_t u;
  std::memcpy(&u, &J, sizeof u);
  u = std::max(u, min_bits); // unsigned: a negative J or a NaN stays large
  const uint64_t kfield = (u - c_bits + k_bias) & (0xfffull << 52); // (k + 1024) << 52
  const uint64_t mbits = u - kfield + k_bias;                       // u / 2^k
  // k as a double without an int -> double conversion (which AVX2 lacks):
  // 2^52 + j has the integer j < 2^52 as its low bits
  const uint64_t kb = (kfield >> 52) | 0x4330000000000000ull;
  double kd, m;
  std::memcpy(&kd, &kb, sizeof kd);
  std::memcpy(&m, &mbits, sizeof m);
  const double k = kd - (0x1p52 + 1024.0);
  const double f = m - 1.0; // exact (Sterbenz)
  const double s = f / (2.0 + f), z = s * s;
  // R(z) = z (2/3 + z (2/5 + ... + z 2/19)), Horner
  double q = 2.0 / 19;
  q = 2.0 / 17 + z * q;
  q = 2.0 / 15 + z * q;
  q = 2.0 / 13 + z * q;
  q = 2.0 / 11 + z * q;
  q = 2.0 / 9 + z * q;
  q = 2.0 / 7 + z * q;
  q = 2.0 / 5 + z * q;
  q = 2.0 / 3 + z * q;
  const double R = z * q, hfsq = 0.5 * f * f;
  const double r = k * ln2_hi - ((hfsq - (s * (hfsq + R) + k * ln2_lo)) - f);
  // the special values by adding 0 or the answer itself: a select of r
  // against a constant would let the compiler branch around r's computation
  constexpr double inf = std::numeric_limits<double>::infinity();
  const bool regular = (J > 0) & (J < inf);
  const double special = J == 0 ? -inf : (J < 0 ? std::numeric_limits<double>::quiet_NaN() : J);
  return r + (regular ? 0.0 : special); // r + 0 = r: r is never -0 (ln 1 = +0)
}

/// Reference data of one element, computed once.
struct CstRef {
  double dinv[4] = {0, 0, 0, 0}; ///< Dm^-1, row major (a b; c d)
  double area = 0;               ///< reference area A0 [m^2]
};

/// Builds CstRef from reference coordinates (CCW). Returns false for a
/// degenerate or clockwise triangle.
inline bool cst_reference(const double X[3], const double Y[3], CstRef& r) {
  const double a = X[1] - X[0], b = X[2] - X[0], c = Y[1] - Y[0], d = Y[2] - Y[0];
  const double det = a * d - b * c;
  if (!(det > 0)) return false;
  r.dinv[0] = d / det;
  r.dinv[1] = -b / det;
  r.dinv[2] = -c / det;
  r.dinv[3] = a / det;
  r.area = 0.5 * det;
  return true;
}

/// Result of one element evaluation.
struct CstOut {
  double f[6];       ///< nodal forces (fx0, fy0, fx1, fy1, fx2, fy2) [N/m]
  double s[3];       ///< total Cauchy stress (xx, yy, xy) [Pa], elastic + viscous
  double sv[3];      ///< its viscous part k_s D [Pa] (0 when k_s = 0)
  double J;          ///< det F
  double visc_power; ///< sigma_v : D * A [W/m], >= 0
};

/// Evaluates one element. x, y, vx, vy: current node coordinates and
/// velocities; mu, lam: Lame constants [Pa]; ks: viscosity [Pa s].
inline void cst_eval(const double x[3], const double y[3], const double vx[3], const double vy[3],
                     const CstRef& r, double mu, double lam, double ks, CstOut& o) {
  assert(r.area > 0 && "the reference comes from cst_reference, which refuses det <= 0");
  const double a = x[1] - x[0], b = x[2] - x[0], c = y[1] - y[0], d = y[2] - y[0];
  // F = Ds Dm^-1
  const double F00 = a * r.dinv[0] + b * r.dinv[2], F01 = a * r.dinv[1] + b * r.dinv[3];
  const double F10 = c * r.dinv[0] + d * r.dinv[2], F11 = c * r.dinv[1] + d * r.dinv[3];
  const double J = F00 * F11 - F01 * F10;
  o.J = J;
  double sxx, syy, sxy;
  const double detDs = a * d - b * c;
  if (!(J > 0)) { // inverted: caller stops the run; keep outputs finite
    o.f[0] = o.f[1] = o.f[2] = o.f[3] = o.f[4] = o.f[5] = 0;
    o.s[0] = o.s[1] = o.s[2] = 0;
    o.sv[0] = o.sv[1] = o.sv[2] = 0;
    o.visc_power = 0;
    return;
  }
  const double Bxx = F00 * F00 + F01 * F01, Byy = F10 * F10 + F11 * F11,
               Bxy = F00 * F10 + F01 * F11;
  const double iJ = 1.0 / J, lnJ = ln_j(J);
  const double mJ = mu * iJ, vol = lam * lnJ * iJ;
  sxx = mJ * (Bxx - 1.0) + vol;
  syy = mJ * (Byy - 1.0) + vol;
  sxy = mJ * Bxy;
  o.visc_power = 0;
  o.sv[0] = o.sv[1] = o.sv[2] = 0;
  if (ks != 0) {
    // L = Vs Ds^-1
    const double ua = vx[1] - vx[0], ub = vx[2] - vx[0], va = vy[1] - vy[0], vb = vy[2] - vy[0];
    const double id = 1.0 / detDs;
    const double i00 = d * id, i01 = -b * id, i10 = -c * id, i11 = a * id;
    const double L00 = ua * i00 + ub * i10, L01 = ua * i01 + ub * i11;
    const double L10 = va * i00 + vb * i10, L11 = va * i01 + vb * i11;
    const double Dxx = L00, Dyy = L11, Dxy = 0.5 * (L01 + L10);
    // The viscous part is kept on its own (the solver needs its work over the
    // step): taking it as total - elastic would cancel digits when k_s D << sigma.
    o.sv[0] = ks * Dxx;
    o.sv[1] = ks * Dyy;
    o.sv[2] = ks * Dxy;
    sxx += o.sv[0];
    syy += o.sv[1];
    sxy += o.sv[2];
    o.visc_power = ks * (Dxx * Dxx + Dyy * Dyy + 2 * Dxy * Dxy) * 0.5 * detDs;
  }
  o.s[0] = sxx;
  o.s[1] = syy;
  o.s[2] = sxy;
  // outward normals (CCW): edge a->b has n = (yb - ya, -(xb - xa))
  const double n0x = y[2] - y[1], n0y = -(x[2] - x[1]); // opposite node 0
  const double n1x = y[0] - y[2], n1y = -(x[0] - x[2]); // opposite node 1
  o.f[0] = 0.5 * (sxx * n0x + sxy * n0y);
  o.f[1] = 0.5 * (sxy * n0x + syy * n0y);
  o.f[2] = 0.5 * (sxx * n1x + sxy * n1y);
  o.f[3] = 0.5 * (sxy * n1x + syy * n1y);
  o.f[4] = -(o.f[0] + o.f[2]);
  o.f[5] = -(o.f[1] + o.f[3]);
}

/// cst_eval's nodal forces for the elements [e0, e1) with k_s = 0, written to
/// f[6 e .. 6 e + 5] and J to Jb[e - e0]: the same operations in the same
/// order, evaluated for several elements at once (SIMD; AVX-512 and AVX2
/// clones where the CPU has them, chosen at load time), ln J by ln_j in the
/// lanes. Without FMA and with IEEE operations lane by lane, each element
/// with J > 0 gets cst_eval's bits; the caller re-evaluates the others (and
/// those with k_s != 0) with cst_eval. tri: 3 nodes per element; dinv:
/// CstRef::dinv, 4 per element (a flat array: the 5-double CstRef stride
/// defeats the vectoriser); mu, lam per element.
void cst_elastic_block(std::size_t e0, std::size_t e1, const int32_t* tri, const double* x,
                       const double* y, const double* dinv, const double* mu, const double* lam,
                       double* f, double* Jb);

/// cst_energy of elements [e0, e1) into w[e] (the sample's strain energy),
/// one SIMD loop as cst_elastic_block: the same operations in the same
/// order, so cst_energy's bits, and 0 where J <= 0 as there.
void cst_energy_block(std::size_t e0, std::size_t e1, const int32_t* tri, const double* x,
                      const double* y, const double* dinv, const CstRef* ref, const double* mu,
                      const double* lam, double* w);

/// Strain energy of the element [J/m]: A0 (mu/2 (tr B - 2 - 2 ln J) + lam/2 ln^2 J).
inline double cst_energy(const double x[3], const double y[3], const CstRef& r, double mu,
                         double lam) {
  assert(r.area > 0);
  const double a = x[1] - x[0], b = x[2] - x[0], c = y[1] - y[0], d = y[2] - y[0];
  const double F00 = a * r.dinv[0] + b * r.dinv[2], F01 = a * r.dinv[1] + b * r.dinv[3];
  const double F10 = c * r.dinv[0] + d * r.dinv[2], F11 = c * r.dinv[1] + d * r.dinv[3];
  const double J = F00 * F11 - F01 * F10;
  if (!(J > 0)) return 0;
  const double trB = F00 * F00 + F01 * F01 + F10 * F10 + F11 * F11;
  const double lnJ = ln_j(J);
  return r.area * (0.5 * mu * (trB - 2.0 - 2.0 * lnJ) + 0.5 * lam * lnJ * lnJ);
}

/// Principal stresses of (sxx, syy, sxy): s1 >= s2 (tension positive).
inline void principal(const double s[3], double& s1, double& s2) {
  const double m = 0.5 * (s[0] + s[1]),
               r = std::sqrt(0.25 * (s[0] - s[1]) * (s[0] - s[1]) + s[2] * s[2]);
  s1 = m + r;
  s2 = m - r;
}

/// Highest angular frequency [rad/s] of a lumped-mass linear-elastic CST
/// (closed-form eigenvalues of the 3 deformation modes of M^-1 K; the 3 rigid
/// modes have zero frequency). rho [kg/m^3], E [Pa], nu [-] plane strain.
/// scale (3 values, optional): node masses s_i rho A / 3 instead of rho A / 3
/// (a lumping other than the standard one).
double cst_omega_max(const double X[3], const double Y[3], double rho, double E, double nu,
                     const double* scale = nullptr);

/// Smallest altitude of a triangle [m].
double tri_min_altitude(const double X[3], const double Y[3]);

} // namespace gouge::solver
