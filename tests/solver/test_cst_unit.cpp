// Unit tests of the CST kernel and the time-step estimate.
#include "helpers.hpp"

#include "gouge/solver/cst.hpp"
#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

using namespace gouge;
using namespace gouge::solver;

namespace {
// Analytic neo-Hookean Cauchy stress for a homogeneous F.
void nh_stress(const double F[4], double mu, double lam, double s[3]) {
  const double J = F[0] * F[3] - F[1] * F[2];
  const double Bxx = F[0] * F[0] + F[1] * F[1], Byy = F[2] * F[2] + F[3] * F[3],
               Bxy = F[0] * F[2] + F[1] * F[3];
  s[0] = mu / J * (Bxx - 1) + lam * std::log(J) / J;
  s[1] = mu / J * (Byy - 1) + lam * std::log(J) / J;
  s[2] = mu / J * Bxy;
}
} // namespace

TEST_CASE("CST patch test: affine field gives exact uniform stress and balanced interior nodes",
          "[cst][unit]") {
  // 3 x 3 rectangle patch with its interior nodes moved off the grid.
  mesh::Mesh M;
  auto S = test::bodies_scene();
  test::add_rect(M, S, "patch", 0, 0, 1e-2, 1e-2, 3, 3);
  // nodes on the patch's outer edge (the others are moved off the grid and balanced)
  auto on_edge = [&](std::size_t i) {
    return M.x[i] == 0 || M.y[i] == 0 || std::fabs(M.x[i] - 1e-2) < 1e-12 ||
           std::fabs(M.y[i] - 1e-2) < 1e-12;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-0.25e-2 / 3, 0.25e-2 / 3);
  for (std::size_t i = 0; i < M.x.size(); ++i) {
    if (!on_edge(i)) {
      M.x[i] += U(rng);
      M.y[i] += U(rng);
    }
  }
  Solver sv(M, S);
  const double F[4] = {1.003, 0.002, -0.001, 0.996}; // small finite strain with rotation
  std::vector<double> xs(sv.model().nn), ys(sv.model().nn);
  for (std::size_t i = 0; i < sv.model().nn; ++i) {
    xs[i] = F[0] * M.x[i] + F[1] * M.y[i];
    ys[i] = F[2] * M.x[i] + F[3] * M.y[i];
  }
  sv.set_positions(xs, ys);
  double s_exact[3];
  nh_stress(F, sv.model().emu[0], sv.model().elam[0], s_exact);
  const double tol = 1e-9 * std::fabs(s_exact[0]) + 1e-6;
  for (std::size_t e = 0; e < sv.model().ne; ++e) {
    const int32_t* t = &sv.model().tri[3 * e];
    const double X[3] = {sv.state().x[t[0]], sv.state().x[t[1]], sv.state().x[t[2]]},
                 Y[3] = {sv.state().y[t[0]], sv.state().y[t[1]], sv.state().y[t[2]]};
    const double Z[3] = {0, 0, 0};
    CstOut o;
    cst_eval(X, Y, Z, Z, sv.model().ref[e], sv.model().emu[e], sv.model().elam[e],
             sv.model().eks[e], o);
    for (int k = 0; k < 3; ++k)
      REQUIRE(o.s[k] == Approx(s_exact[k]).margin(tol));
  }
  sv.forces();
  const double tol_f = 1e-10 * std::fabs(s_exact[0]) * 1e-2; // of sigma times the patch size
  for (std::size_t i = 0; i < sv.model().nn; ++i) {
    if (on_edge(i)) continue;
    CHECK(std::fabs(sv.state().fx[i]) < tol_f);
    CHECK(std::fabs(sv.state().fy[i]) < tol_f);
  }
}

TEST_CASE("CST carries no stress under large rigid rotations, also while spinning", "[cst][unit]") {
  const double X[3] = {0, 1e-3, 0.3e-3}, Y[3] = {0, 0.1e-3, 0.8e-3};
  CstRef r;
  REQUIRE(cst_reference(X, Y, r));
  const double mu = 4e8, lam = 4e8, ks = 50;
  for (double th : {0.3, M_PI / 2, 2.0, M_PI, 4.5}) {
    const double c = std::cos(th), s = std::sin(th), w = 120.0; // also spinning at w rad/s
    double x[3], y[3], vx[3], vy[3];
    for (int k = 0; k < 3; ++k) {
      x[k] = 0.7 + c * X[k] - s * Y[k];
      y[k] = -0.2 + s * X[k] + c * Y[k];
      vx[k] = 3.0 - w * (y[k] + 0.2);
      vy[k] = -1.0 + w * (x[k] - 0.7);
    }
    CstOut o;
    cst_eval(x, y, vx, vy, r, mu, lam, ks, o);
    INFO("theta = " << th);
    for (int k = 0; k < 3; ++k)
      CHECK(std::fabs(o.s[k]) < 1e-9 * mu);
    CHECK(o.visc_power < 1e-12);
    CHECK(std::fabs(cst_energy(x, y, r, mu, lam)) < 1e-15 * mu * r.area);
  }
}

// The forces are checked against computations they are not built from: the
// elastic part against minus the gradient of cst_energy (central differences),
// f2 against 1/2 sigma n of its own opposite edge (the kernel writes
// f2 = -(f0 + f1), so a zero-sum check would hold by construction), the
// viscous part against the dissipated power, and the moment about the origin.
TEST_CASE("CST nodal forces: minus the energy gradient, f2 from its own edge, viscous power, no "
          "moment",
          "[cst][unit]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  const double X[3] = {0, 1e-3, 0.2e-3}, Y[3] = {0, 0, 0.9e-3};
  const double mu = 4e8, lam = 6e8, ks = 30;
  const double h = 1e-9;          // [m] finite-difference step, 1e-6 of the element size
  const double tol_grad = 1e-6;   // of the largest force: O(h^2) truncation and round-off
  const double tol_exact = 1e-12; // of the largest force: round-off only
  CstRef r;
  REQUIRE(cst_reference(X, Y, r));
  for (int trial = 0; trial < 100; ++trial) {
    double x[3], y[3], vx[3], vy[3];
    for (int k = 0; k < 3; ++k) {
      x[k] = X[k] + 1e-4 * U(rng);
      y[k] = Y[k] + 1e-4 * U(rng);
      vx[k] = U(rng);
      vy[k] = U(rng);
    }
    CstOut o, oe;
    cst_eval(x, y, vx, vy, r, mu, lam, ks, o);
    cst_eval(x, y, vx, vy, r, mu, lam, 0, oe);
    REQUIRE(o.J > 0);
    double fmax = 0, fvmax = 0;
    for (int k = 0; k < 3; ++k) {
      fmax = std::max(fmax, std::hypot(oe.f[2 * k], oe.f[2 * k + 1]));
      fvmax =
          std::max(fvmax, std::hypot(o.f[2 * k] - oe.f[2 * k], o.f[2 * k + 1] - oe.f[2 * k + 1]));
    }
    INFO("trial " << trial);
    // elastic forces = -dW/dx
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 2; ++c) {
        double xp[3], yp[3], xm[3], ym[3];
        std::copy(x, x + 3, xp);
        std::copy(y, y + 3, yp);
        std::copy(x, x + 3, xm);
        std::copy(y, y + 3, ym);
        (c ? yp : xp)[k] += h;
        (c ? ym : xm)[k] -= h;
        const double g =
            (cst_energy(xp, yp, r, mu, lam) - cst_energy(xm, ym, r, mu, lam)) / (2 * h);
        CHECK(std::fabs(oe.f[2 * k + c] + g) <= tol_grad * fmax);
      }
    // f2 = 1/2 sigma n2, n2 the outward normal of edge 0 -> 1
    const double n2x = y[1] - y[0], n2y = -(x[1] - x[0]);
    CHECK(std::fabs(o.f[4] - 0.5 * (o.s[0] * n2x + o.s[2] * n2y)) <= tol_exact * (fmax + fvmax));
    CHECK(std::fabs(o.f[5] - 0.5 * (o.s[2] * n2x + o.s[1] * n2y)) <= tol_exact * (fmax + fvmax));
    // viscous forces dissipate exactly the reported power: -sum f_v . v = visc_power
    double pw = 0, vmax = 0;
    for (int k = 0; k < 3; ++k) {
      pw -= (o.f[2 * k] - oe.f[2 * k]) * vx[k] + (o.f[2 * k + 1] - oe.f[2 * k + 1]) * vy[k];
      vmax = std::max(vmax, std::hypot(vx[k], vy[k]));
    }
    CHECK(o.visc_power > 0);
    CHECK(std::fabs(pw - o.visc_power) <= tol_exact * (fmax + fvmax) * vmax);
    // no moment about the origin
    double mz = 0;
    for (int k = 0; k < 3; ++k)
      mz += x[k] * o.f[2 * k + 1] - y[k] * o.f[2 * k];
    CHECK(std::fabs(mz) <= tol_exact * (fmax + fvmax) * 1e-3);
  }
}

TEST_CASE("lumped-mass CST frequency: 0.82 h_min / c_p for an equilateral element and a fan wedge",
          "[cst][unit]") {
  const double E = 1e9, nu = 0.25, rho = 2500;
  const double lam = E * nu / ((1 + nu) * (1 - 2 * nu)), mu = E / (2 * (1 + nu));
  const double cp = std::sqrt((lam + 2 * mu) / rho);
  const double Xe[3] = {0, 1, 0.5}, Ye[3] = {0, 0, std::sqrt(3.0) / 2};
  const double ratio_e = 2.0 / cst_omega_max(Xe, Ye, rho, E, nu) / (tri_min_altitude(Xe, Ye) / cp);
  const double a = 2 * M_PI / 24;
  const double Xf[3] = {0, 1, std::cos(a)}, Yf[3] = {0, 0, std::sin(a)};
  const double ratio_f = 2.0 / cst_omega_max(Xf, Yf, rho, E, nu) / (tri_min_altitude(Xf, Yf) / cp);
  INFO("equilateral " << ratio_e << ", 24-fan wedge " << ratio_f);
  CHECK(ratio_e == Approx(0.82).margin(0.03));
  CHECK(ratio_f == Approx(0.82).margin(0.06));
}

namespace {
// Runs a single free element from a random velocity field; returns the final
// energy over the initial one (or 1e30 when the solver stops on a blow-up).
double single_element_growth(double dt_factor, double& dt_el) {
  mesh::Mesh M;
  auto S = test::bodies_scene();
  test::add_single_element(M, S);
  Solver probe(M, S);
  dt_el = probe.model().dt_element;
  SolverParams p;
  p.dt_override = dt_factor * probe.model().dt_element;
  Solver sv(M, S, p);
  const double v[6] = {1e-3, -0.5e-3, -0.7e-3, 0.9e-3, 0.2e-3, -0.3e-3};
  std::vector<double> vxs(3), vys(3);
  for (int k = 0; k < 3; ++k) {
    vxs[k] = v[2 * k];
    vys[k] = v[2 * k + 1];
  }
  sv.set_velocities(vxs, vys);
  const double e0 = sv.energies().kinetic;
  try {
    for (int i = 0; i < 400; ++i)
      sv.step();
  } catch (const SolverError&) {
    return 1e30;
  }
  const auto E = sv.energies();
  return (E.kinetic + E.elastic) / e0;
}
} // namespace

TEST_CASE("dt estimate matches the observed single-element stability limit", "[cst][dt][unit]") {
  double dt_el = 0;
  const double below = single_element_growth(0.98, dt_el);
  const double above = single_element_growth(1.03, dt_el);
  INFO("dt_element = " << dt_el << " s; energy ratio at 0.98: " << below << ", at 1.03: " << above);
  CHECK(below < 2.0);
  CHECK(above > 1e3);
}

TEST_CASE("a non-finite velocity stops the step that produces it", "[robustness][unit]") {
  // std::max drops a NaN, so the step's velocity bound alone would miss one.
  mesh::Mesh M;
  auto S = test::bodies_scene();
  test::add_single_element(M, S);
  Solver sv(M, S);
  std::vector<double> vxs = sv.state().vx;
  vxs[1] = std::nan("");
  sv.set_velocities(vxs, sv.state().vy);
  std::string msg;
  try {
    sv.step();
  } catch (const SolverError& e) {
    msg = e.what();
  }
  INFO(msg);
  CHECK_THAT(msg, Catch::Contains("node 1") && Catch::Contains("non-finite velocity"));
  CHECK(sv.nstep() == 1);
}

TEST_CASE("a free mesh node that is no triangle's vertex is refused", "[robustness][unit]") {
  mesh::Mesh M;
  auto S = test::bodies_scene();
  test::add_single_element(M, S);
  M.x.push_back(2e-3); // node 3: in the body's node set, in no triangle, so massless
  M.y.push_back(0);
  M.node_sets["t.all"].push_back(3);
  std::string msg;
  try {
    Solver sv(M, S);
  } catch (const std::runtime_error& e) {
    msg = e.what();
  }
  INFO(msg);
  CHECK_THAT(msg, Catch::Contains("node 3") && Catch::Contains("vertex of no triangle"));
}

namespace {
// Random elements around a reference fan wedge, each on its own three
// nodes: most near J = 1, every tenth stretched far from it, every tenth
// but one far enough to invert some.
struct RandomElements {
  std::vector<double> x, y, dinv, mu, lam;
  std::vector<int32_t> tri;
  std::vector<CstRef> ref;
};
RandomElements random_elements(std::size_t ne, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  RandomElements r;
  r.mu.resize(ne);
  r.lam.resize(ne);
  r.ref.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    const double X[3] = {0, 1e-3, 0.3e-3}, Y[3] = {0, 0.1e-3, 0.9e-3};
    REQUIRE(cst_reference(X, Y, r.ref[e]));
    const double amp = e % 10 == 0 ? 0.3e-3 : e % 10 == 1 ? 1e-3 : 2e-6;
    for (int k = 0; k < 3; ++k) {
      r.tri.push_back(int32_t(r.x.size()));
      r.x.push_back(X[k] + amp * u(rng) + 5e-3);
      r.y.push_back(Y[k] + amp * u(rng) - 2e-3);
    }
    for (int q = 0; q < 4; ++q)
      r.dinv.push_back(r.ref[e].dinv[q]);
    r.mu[e] = 4e8 * (1 + 0.1 * u(rng));
    r.lam[e] = 4e8 * (1 + 0.1 * u(rng));
  }
  return r;
}
} // namespace

TEST_CASE("cst_elastic_block gives cst_eval's forces and J bit for bit", "[cst][unit]") {
  // (the inverted ones are the caller's fall-back case, where only J must agree)
  const std::size_t ne = 1000;
  const RandomElements R = random_elements(ne, 11);
  std::vector<double> f(6 * ne), Jb(ne);
  cst_elastic_block(0, ne, R.tri.data(), R.x.data(), R.y.data(), R.dinv.data(), R.mu.data(),
                    R.lam.data(), f.data(), Jb.data());
  int near = 0, far = 0; // J > 0 / inverted
  for (std::size_t e = 0; e < ne; ++e) {
    const double X[3] = {R.x[3 * e], R.x[3 * e + 1], R.x[3 * e + 2]},
                 Y[3] = {R.y[3 * e], R.y[3 * e + 1], R.y[3 * e + 2]}, V[3] = {0, 0, 0};
    CstOut o;
    cst_eval(X, Y, V, V, R.ref[e], R.mu[e], R.lam[e], 0.0, o);
    INFO("element " << e << ", J = " << o.J);
    REQUIRE(std::memcmp(&Jb[e], &o.J, sizeof(double)) == 0);
    if (!(o.J > 0)) {
      ++far;
      continue;
    }
    ++near;
    REQUIRE(std::memcmp(&f[6 * e], o.f, sizeof o.f) == 0);
  }
  CHECK(near > 800);
  CHECK(far > 5); // the fall-back case was exercised
}

TEST_CASE("cst_energy_block gives cst_energy's bits, and 0 where J <= 0", "[cst][unit]") {
  const std::size_t ne = 1000;
  const RandomElements R = random_elements(ne, 13);
  // (an odd range: the SIMD loop's remainder lanes too)
  std::vector<double> w(ne, -1.0);
  cst_energy_block(3, ne, R.tri.data(), R.x.data(), R.y.data(), R.dinv.data(), R.ref.data(),
                   R.mu.data(), R.lam.data(), w.data());
  CHECK(w[0] == -1.0); // outside the range: untouched
  int inverted = 0;
  for (std::size_t e = 3; e < ne; ++e) {
    const double X[3] = {R.x[3 * e], R.x[3 * e + 1], R.x[3 * e + 2]},
                 Y[3] = {R.y[3 * e], R.y[3 * e + 1], R.y[3 * e + 2]};
    const double v = cst_energy(X, Y, R.ref[e], R.mu[e], R.lam[e]);
    INFO("element " << e << ", energy " << v << " against " << w[e]);
    REQUIRE(std::memcmp(&w[e], &v, sizeof(double)) == 0);
    inverted += v == 0;
  }
  CHECK(inverted > 5); // the J <= 0 case was exercised
}

TEST_CASE("ln_j is within 1 ulp of the exact logarithm, and exact at its special values",
          "[cst][unit]") {
  // Reference: logl in long double (64-bit mantissa on x86-64: 11 bits more
  // than the result needs). Error in units of the last place of the exact
  // value, over J near 1 (where the elements are), over [0.5, 2] (the
  // reduction's seam at sqrt(2)) and log-uniform over the normal doubles.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> near(-1e-3, 1e-3), mid(0.5, 2.0), wide(-708, 709);
  double worst = 0, at = 1;
  for (int i = 0; i < 300000; ++i) {
    const double xs[3] = {1 + near(rng), mid(rng), std::exp(wide(rng))};
    for (double x : xs) {
      const long double t = logl(static_cast<long double>(x));
      const double td = static_cast<double>(t);
      const double ulp = std::nextafter(std::fabs(td), HUGE_VAL) - std::fabs(td);
      const double e = static_cast<double>(fabsl(static_cast<long double>(ln_j(x)) - t)) / ulp;
      if (e > worst) {
        worst = e;
        at = x;
      }
    }
  }
  INFO("worst error " << worst << " ulp at J = " << at);
  CHECK(worst <= 1.0);
  CHECK(ln_j(1.0) == 0.0);
  CHECK(!std::signbit(ln_j(1.0)));
  CHECK(ln_j(2.0) == std::log(2.0));
  CHECK(ln_j(0.0) == -HUGE_VAL);
  CHECK(ln_j(HUGE_VAL) == HUGE_VAL);
  CHECK(std::isnan(ln_j(-1.0)));
  CHECK(std::isnan(ln_j(std::nan(""))));
  // subnormals are taken as the smallest normal (documented in cst.hpp)
  CHECK(ln_j(0x1p-1030) == ln_j(0x1p-1022));
}
