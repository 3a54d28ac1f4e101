// Stable-step quantities of a lumped-mass CST.
#include "gouge/solver/cst.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cassert>

namespace gouge::solver {

double cst_omega_max(const double X[3], const double Y[3], double rho, double E, double nu,
                     const double* scale) {
  // K = A B^T C B (plane strain), M = rho A / 3 I; omega_max^2 = lambda_max(K) / m.
  const double a2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
  const double A = 0.5 * a2;
  Eigen::Matrix<double, 3, 6> B = Eigen::Matrix<double, 3, 6>::Zero();
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const double b = (Y[j] - Y[k]) / a2, c = (X[k] - X[j]) / a2;
    B(0, 2 * i) = b;
    B(1, 2 * i + 1) = c;
    B(2, 2 * i) = c;
    B(2, 2 * i + 1) = b;
  }
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  Eigen::Matrix3d C;
  C << lam + 2 * mu, lam, 0, lam, lam + 2 * mu, 0, 0, 0, mu;
  Eigen::Matrix<double, 6, 6> K = A * B.transpose() * C * B;
  if (scale) {
    // node masses s_i rho A / 3: the eigenvalues of S^-1/2 K S^-1/2 over rho A / 3
    Eigen::Matrix<double, 6, 1> d;
    for (int i = 0; i < 3; ++i)
      d(2 * i) = d(2 * i + 1) = 1.0 / std::sqrt(scale[i]);
    K = d.asDiagonal() * K * d.asDiagonal();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(K, Eigen::EigenvaluesOnly);
  const double m = rho * A / 3.0;
  return std::sqrt(std::max(0.0, es.eigenvalues().maxCoeff()) / m);
}

// cst_eval's elastic path written out as one loop that the compiler runs
// across elements (no branch in its body: ln_j is branch free; an element
// with J <= 0 gets a non-finite ln J here, and its forces are not used: the
// caller evaluates it again with cst_eval, which stops at J <= 0; a select
// such as ln_j(J > 0 ? J : 1) lets the compiler split the body and give up
// SIMD). target_clones: an AVX-512 body (8 lanes), an AVX2 one (4 lanes)
// and the baseline one (SSE2, 2 lanes); none uses FMA (the build has
// -ffp-contract=off and the code calls no fma), so all give cst_eval's bits.
__attribute__((target_clones("avx512f", "avx2", "default"))) void
cst_elastic_block(std::size_t e0, std::size_t e1, const int32_t* tri, const double* x,
                  const double* y, const double* dinv, const double* mu, const double* lam,
                  double* f, double* Jb) {
#pragma omp simd
  for (std::size_t e = e0; e < e1; ++e) {
    const int32_t i0 = tri[3 * e], i1 = tri[3 * e + 1], i2 = tri[3 * e + 2];
    const double x0 = x[i0], x1 = x[i1], x2 = x[i2];
    const double y0 = y[i0], y1 = y[i1], y2 = y[i2];
    const double a = x1 - x0, b = x2 - x0, c = y1 - y0, d = y2 - y0;
    const double* di = dinv + 4 * e;
    const double F00 = a * di[0] + b * di[2], F01 = a * di[1] + b * di[3];
    const double F10 = c * di[0] + d * di[2], F11 = c * di[1] + d * di[3];
    const double J = F00 * F11 - F01 * F10;
    Jb[e - e0] = J;
    const double Bxx = F00 * F00 + F01 * F01, Byy = F10 * F10 + F11 * F11,
                 Bxy = F00 * F10 + F01 * F11;
    // for J <= 0 lj is -inf or NaN, and the caller evaluates the element again
    const double iJ = 1.0 / J, lj = ln_j(J);
    const double mJ = mu[e] * iJ, vol = lam[e] * lj * iJ;
    const double sxx = mJ * (Bxx - 1.0) + vol;
    const double syy = mJ * (Byy - 1.0) + vol;
    const double sxy = mJ * Bxy;
    const double n0x = y2 - y1, n0y = -(x2 - x1);
    const double n1x = y0 - y2, n1y = -(x0 - x2);
    double* g = f + 6 * e;
    const double f0 = 0.5 * (sxx * n0x + sxy * n0y), f1 = 0.5 * (sxy * n0x + syy * n0y);
    const double f2 = 0.5 * (sxx * n1x + sxy * n1y), f3 = 0.5 * (sxy * n1x + syy * n1y);
    g[0] = f0;
    g[1] = f1;
    g[2] = f2;
    g[3] = f3;
    g[4] = -(f0 + f2);
    g[5] = -(f1 + f3);
  }
}

// cst_energy written out as one loop across elements, as cst_elastic_block
// (no FMA, ln_j branch free); an element with J <= 0 computes a non-finite
// value that the select at the end replaces by cst_energy's 0.
__attribute__((target_clones("avx512f", "avx2", "default"))) void
cst_energy_block(std::size_t e0, std::size_t e1, const int32_t* tri, const double* x,
                 const double* y, const double* dinv, const CstRef* ref, const double* mu,
                 const double* lam, double* w) {
#pragma omp simd
  for (std::size_t e = e0; e < e1; ++e) {
    const int32_t i0 = tri[3 * e], i1 = tri[3 * e + 1], i2 = tri[3 * e + 2];
    const double a = x[i1] - x[i0], b = x[i2] - x[i0], c = y[i1] - y[i0], d = y[i2] - y[i0];
    const double* di = dinv + 4 * e;
    const double F00 = a * di[0] + b * di[2], F01 = a * di[1] + b * di[3];
    const double F10 = c * di[0] + d * di[2], F11 = c * di[1] + d * di[3];
    const double J = F00 * F11 - F01 * F10;
    const double trB = F00 * F00 + F01 * F01 + F10 * F10 + F11 * F11;
    const double lnJ = ln_j(J);
    const double v =
        ref[e].area * (0.5 * mu[e] * (trB - 2.0 - 2.0 * lnJ) + 0.5 * lam[e] * lnJ * lnJ);
    w[e] = J > 0 ? v : 0.0;
  }
}

double tri_min_altitude(const double X[3], const double Y[3]) {
  const double a2 = std::fabs((X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]));
  double lmax = 0;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    lmax = std::max(lmax, std::hypot(X[j] - X[i], Y[j] - Y[i]));
  }
  return a2 / lmax;
}

} // namespace gouge::solver
