// Stable-step quantities of a lumped-mass CST.
#include "gouge/solver/cst.hpp"

#include <Eigen/Dense>
#include <algorithm>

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
