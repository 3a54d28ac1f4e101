// Verification of the truncated-block (viscous-spring) edge, boundary.hpp:
//  1. plane P and S pulses at normal incidence: the reflection spectrum
//     against |R(omega)| = 1 / sqrt(1 + (2 omega H_r / c)^2);
//  2. plane P packets at 30 and 60 degrees: the reflected P and S energy
//     against the plane-wave coefficients of the same edge (Lysmer &
//     Kuhlemeyer 1969's dashpots, plus the springs);
//  3. quasi-static shear and normal loads on a truncated block against the
//     full block meshed: the uniform mode within 2 %, the sinusoidal modes
//     reported (the Winkler springs' limit);
//  4. a sheared gouge cell with truncated blocks: the energy book closes.
// Every case prints "[absorbing] what: measured M, reference R, error E %
// (tolerance T %)". Meshes are in memory (periodic strips), coarse enough
// for seconds per case.
#include "helpers.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/solver/boundary.hpp"
#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>

#include <complex>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

using namespace gouge;
using cplx = std::complex<double>;

namespace {

bool report(const std::string& what, double measured, double reference, double err, double tol) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "[absorbing] %s: measured %.6g, reference %.6g, error %.3g %% (tolerance %.3g %%)",
                what.c_str(), measured, reference, 100 * err, 100 * tol);
  std::cout << buf << std::endl;
  return err < tol;
}

void figure(const std::string& what, double measured, double reference) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "[absorbing] %s: measured %.6g, reference %.6g, error %.3g %% (a figure, no "
                "tolerance)",
                what.c_str(), measured, reference,
                100 * std::fabs(measured - reference) / std::fabs(reference));
  std::cout << buf << std::endl;
}

constexpr double kE = 1e9, kNu = 0.25, kRho = 2500;
const double kMu = kE / (2 * (1 + kNu)), kLam = kE * kNu / ((1 + kNu) * (1 - 2 * kNu));
const double kCs = std::sqrt(kMu / kRho), kCp = std::sqrt((kLam + 2 * kMu) / kRho);

/// A periodic strip of nx x ny square cells of size h (width nx h, x = 0 ..
/// nx h, y = y0 .. y0 + ny h) as body "b" of a bodies scene; node (i, j) is
/// j (nx + 1) + i, the column i = nx the periodic image of i = 0. `top`:
/// an absorbing top edge with removed thickness hr (0 = free); `fix_top`:
/// the top row held (a zero-velocity load).
struct Strip {
  mesh::Mesh M;
  scene::Scene S;
  int nx = 0, ny = 0;
  double h = 0, y0 = 0;
  int32_t id(int i, int j) const { return j * (nx + 1) + i; }
};

Strip make_strip(int nx, int ny, double h, double hr, bool fix_top = false, double y0 = 0) {
  Strip st;
  st.nx = nx;
  st.ny = ny;
  st.h = h;
  st.y0 = y0;
  st.S = test::bodies_scene(test::material(kE, kNu, kRho));
  st.S.run.threads = 1;
  // one body: no contact can occur, so a small penalty keeps the boundary
  // rows' contact frequency out of the time step (the elements' alone)
  st.S.contact.penalty_factor = 1e-2;
  // a quarter of the stable step: the leapfrog's energy error (O(dt^2)) and
  // its dispersion at 15 cells per wavelength stay below the tolerances
  st.S.run.dt_safety = 0.25;
  test::add_rect(st.M, st.S, "b", 0, y0, nx * h, ny * h, nx, ny);
  st.M.periodic_x = true;
  st.M.period = nx * h;
  for (int j = 0; j <= ny; ++j)
    st.M.periodic_pairs.push_back({st.id(nx, j), st.id(0, j)});
  auto& b = st.S.bodies.back();
  if (hr > 0) {
    b.absorbing_edge = "top";
    b.absorbing_thickness = hr;
  }
  if (fix_top) {
    scene::Load l;
    l.nodes = "b.top";
    l.type = "velocity";
    l.value = {0, 0};
    l.time_function = "constant";
    l.components = {true, true};
    st.S.loads.push_back(l);
  }
  return st;
}

/// Discrete Fourier transform of x(t) at frequency f (rectangle rule).
cplx dft(const std::vector<double>& t, const std::vector<double>& x, double f) {
  cplx s = 0;
  const double dt = t.size() > 1 ? t[1] - t[0] : 0;
  for (std::size_t n = 0; n < t.size(); ++n)
    s += x[n] * std::exp(cplx(0, -2 * M_PI * f * t[n])) * dt;
  return s;
}

// ---- 1. normal incidence ------------------------------------------------------

// A plane pulse travelling up (+y) towards the absorbing top edge. At a
// receiver row 5 cells below the edge the record is split into its up- and
// down-going parts, U = (v - c e) / 2 and D = (v + c e) / 2 (v the velocity
// and e the strain d u / d y of the polarised component; an up-going f(y - c t)
// has v = -c e), so that R(f) = D(f) / U(f) needs no separation in time. The
// strip is long enough that nothing returns from its free bottom before the
// reflection's tail (time constant 2 H_r / c) has decayed by e^-6.
void normal_incidence(bool p_wave) {
  const double h = 1e-3, c = p_wave ? kCp : kCs;
  const double hr = 48 * h;       // f_c = 1.6 c / H_r at 30 cells per wavelength
  const double fc = 1.6 * c / hr; // |R(f_c)| = 0.0497
  const double sig = std::sqrt(2.0) * c / (2 * M_PI * fc); // pulse spectrum peaks at f_c
  const int ny = 360, jr = ny - 5;
  Strip st = make_strip(2, ny, h, hr);
  solver::Solver sv(st.M, st.S);
  const double yr = jr * h, yc = yr - 4 * sig;
  // the pulse u = A exp(-((y - yc) / sig)^2) along x (S) or y (P), moving up;
  // velocities at t = -dt/2
  const double A = 1e-6, dt = sv.dt();
  std::vector<double> x = sv.state().x, y = sv.state().y, vx(x.size(), 0), vy(x.size(), 0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double s0 = (st.M.y[i] - yc) / sig, s1 = (st.M.y[i] + 0.5 * c * dt - yc) / sig;
    const double u = A * std::exp(-s0 * s0), v = c * A * 2 * s1 / sig * std::exp(-s1 * s1);
    (p_wave ? y : x)[i] += u;
    (p_wave ? vy : vx)[i] = v;
  }
  sv.set_positions(x, y);
  sv.set_velocities(vx, vy);
  // the book restarts at the set state: its initial energy holds the kinetic
  // and the strain energy of the set positions, its residual starts at 0
  const solver::Energies E0 = sv.energies();
  const double tau = 2 * hr / c;
  const double t_end = (4 * sig + 10 * h) / c + 6 * tau;
  REQUIRE(2 * (yr - 0) / c > t_end - 4 * sig / c); // nothing back from the bottom in the window
  const int32_t nr = st.id(0, jr), na = st.id(0, jr + 1), nb = st.id(0, jr - 1);
  auto comp = [&](const std::vector<double>& a, const std::vector<double>& b, int32_t n) {
    return p_wave ? b[n] : a[n];
  };
  std::vector<double> ts, U, D, vh; // vh: velocity at the half steps
  std::vector<double> ua, ub;
  vh.push_back(comp(sv.state().vx, sv.state().vy, nr));
  while (sv.t() < t_end) {
    const double e = (comp(sv.state().x, sv.state().y, na) - comp(st.M.x, st.M.y, na) -
                      (comp(sv.state().x, sv.state().y, nb) - comp(st.M.x, st.M.y, nb))) /
                     (2 * h);
    const double t = sv.t();
    sv.step();
    vh.push_back(comp(sv.state().vx, sv.state().vy, nr));
    const double v = 0.5 * (vh[vh.size() - 2] + vh.back()); // at t
    ts.push_back(t);
    U.push_back(0.5 * (v - c * e));
    D.push_back(0.5 * (v + c * e));
  }
  const char* wave = p_wave ? "P" : "S";
  for (double r : {0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 2.0}) {
    const double f = r * fc;
    const double Rm = std::abs(dft(ts, D, f) / dft(ts, U, f));
    const double Rr = solver::absorbing_reflection(2 * M_PI * f, hr, c);
    char what[160];
    std::snprintf(what, sizeof what, "%s normal incidence |R| at f = %.2f x 1.6 c/H_r", wave, r);
    CHECK(report(what, Rm, Rr, std::fabs(Rm - Rr) / Rr, 0.10));
    if (r > 1) // above 1.6 c / H_r the edge absorbs: |R| itself under 5 %
      CHECK(report(std::string(what) + ", |R| itself", Rm, Rr, Rm, 0.05));
  }
  // the energy book: the dashpots took what the pulse lost
  const solver::Energies E = sv.energies();
  const double e0 = E0.initial;
  std::printf("[absorbing] %s pulse: energy %.6g J/m, radiated %.6g J/m, left %.6g J/m\n", wave, e0,
              E.radiated, E.kinetic + E.elastic + E.edge_springs);
  CHECK(report(std::string(wave) + " normal incidence: change of the energy book's residual / "
                                   "pulse energy",
               E.residual() - E0.residual(), 0, std::fabs(E.residual() - E0.residual()) / e0,
               1e-3));
}

// ---- 2. oblique incidence -----------------------------------------------------

// Plane-wave reflection of an up-going P wave (horizontal wavenumber xi,
// vertical eta_p) at an edge whose traction is -(K + i omega C) u per
// component: amplitudes of the reflected P and S, then their share of the
// incident energy flux (flux ~ omega eta |a|^2 / k^2 per wave).
struct Refl {
  double pp, ps; ///< reflected P and S energy over the incident's
};
Refl plane_reflection(double xi, double omega, double kx, double ky, double cx, double cy) {
  const double kp = omega / kCp, ks = omega / kCs;
  const double ep = std::sqrt(kp * kp - xi * xi), es = std::sqrt(ks * ks - xi * xi);
  const cplx I(0, 1);
  const cplx Zx = kx + I * omega * cx, Zy = ky + I * omega * cy;
  // a wave u = a exp(-i (xi x + eta y)): sigma_xy = -i mu (eta a_x + xi a_y),
  // sigma_yy = -i (lambda xi a_x + (lambda + 2 mu) eta a_y); at the top edge
  // sigma_xy + Zx u_x = 0 and sigma_yy + Zy u_y = 0
  auto rows = [&](double ax, double ay, double eta, cplx& r1, cplx& r2) {
    r1 = -I * kMu * (eta * ax + xi * ay) + Zx * ax;
    r2 = -I * (kLam * xi * ax + (kLam + 2 * kMu) * eta * ay) + Zy * ay;
  };
  cplx i1, i2, p1, p2, s1, s2;
  rows(xi / kp, ep / kp, ep, i1, i2);   // incident P, unit amplitude
  rows(xi / kp, -ep / kp, -ep, p1, p2); // reflected P
  rows(es / ks, xi / ks, -es, s1, s2);  // reflected S (polarisation normal to (xi, -es))
  const cplx det = p1 * s2 - s1 * p2;
  const cplx Bp = (-i1 * s2 + s1 * i2) / det, Bs = (-p1 * i2 + i1 * p2) / det;
  const double fp = ep / (kp * kp), fs = es / (ks * ks);
  return {std::norm(Bp), std::norm(Bs) * fs / fp};
}

// A packet of up-going P plane waves with one horizontal wavenumber xi (the
// strip's period is one horizontal wavelength) and a Gaussian spread of
// vertical wavenumbers about eta_0 = k cos(theta): after it has met the edge,
// the P and S energies of the field below, from div u and curl u per element
// ((lambda + 2 mu) (div u)^2 and mu (curl u)^2: twice the strain energy of a
// travelling P or S wave), over the packet's energy, against the plane-wave
// coefficients weighted by each component's energy.
void oblique_incidence(double theta_deg, int nx) {
  const double h = 1e-3, th = theta_deg * M_PI / 180;
  const double W = nx * h, xi = 2 * M_PI / W, k0 = xi / std::sin(th), eta0 = k0 * std::cos(th);
  const double deta = eta0 / 3, s = 2 / deta; // envelope exp(-((y - yc) / s)^2)
  const double hr = 10 * (2 * M_PI / k0);     // springs matter little: f_c ~ f / 6
  const int ny = int(std::ceil((6.5 * s + 40 * h) / h));
  Strip st = make_strip(nx, ny, h, hr);
  solver::Solver sv(st.M, st.S);
  const double top = ny * h, yc = top - 2.6 * s;
  const double dt = sv.dt();
  const int nj = 41;
  std::vector<double> eta(nj), w(nj);
  for (int j = 0; j < nj; ++j) {
    eta[j] = eta0 + deta * 2.5 * (2.0 * j / (nj - 1) - 1);
    w[j] = std::exp(-std::pow((eta[j] - eta0) / deta, 2)) * (5 * deta / (nj - 1));
  }
  std::vector<double> x = sv.state().x, y = sv.state().y, vx(x.size(), 0), vy(x.size(), 0);
  double Eref = 0, Epp = 0, Eps = 0;
  const auto& edge = sv.model().absorbing.edges.at(0);
  const double L = edge.length;
  for (int j = 0; j < nj; ++j) {
    const double k = std::hypot(xi, eta[j]), om = kCp * k;
    const double px = xi / k, py = eta[j] / k;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double ph = xi * st.M.x[i] + eta[j] * (st.M.y[i] - yc);
      // u = Re a p exp(i (omega t - phase)), velocities at t = -dt/2
      const double a = 1e-9 * w[j];
      x[i] += a * px * std::cos(ph);
      y[i] += a * py * std::cos(ph);
      const double vv = -a * om * std::sin(-om * 0.5 * dt - ph);
      vx[i] += vv * px;
      vy[i] += vv * py;
    }
    // per unit length of edge: traction = -(k_i / L_i) u - (c_i / L_i) v
    const double en = om * om * w[j] * w[j];
    const Refl r = plane_reflection(xi, om, edge.kx[0] / edge.len[0], edge.ky[0] / edge.len[0],
                                    edge.cx[0] / edge.len[0], edge.cy[0] / edge.len[0]);
    Eref += en;
    Epp += en * r.pp;
    Eps += en * r.ps;
  }
  (void)L;
  Epp /= Eref;
  Eps /= Eref;
  sv.set_positions(x, y);
  sv.set_velocities(vx, vy);
  const solver::Energies Eb = sv.energies();
  const double E0 = Eb.initial; // kinetic + strain energy of the set packet
  // the packet's tail (2.6 s below the edge) has reached it and the packet's
  // reflected P front (2 x 2.6 s long) is still above the bottom
  const double t_end = (5.2 * s) / (kCp * std::cos(th)) + 20 * h / kCs;
  while (sv.t() < t_end)
    sv.step();
  double EP = 0, ES = 0;
  const auto& M = sv.model();
  const auto& S = sv.state();
  for (std::size_t e = 0; e < M.ne; ++e) {
    const int32_t* tn = &M.tri[3 * e];
    double X[3], Y[3], ux[3], uy[3];
    for (int q = 0; q < 3; ++q) {
      // periodic slaves follow their masters: use the reference image
      X[q] = st.M.x[tn[q]];
      Y[q] = st.M.y[tn[q]];
      ux[q] = S.x[tn[q]] - X[q];
      uy[q] = S.y[tn[q]] - Y[q];
    }
    const double A2 = (X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]);
    double dxx = 0, dxy = 0, dyx = 0, dyy = 0;
    for (int q = 0; q < 3; ++q) {
      const double b = Y[(q + 1) % 3] - Y[(q + 2) % 3], c = X[(q + 2) % 3] - X[(q + 1) % 3];
      dxx += ux[q] * b / A2;
      dxy += ux[q] * c / A2;
      dyx += uy[q] * b / A2;
      dyy += uy[q] * c / A2;
    }
    const double dv = dxx + dyy, cu = dyx - dxy;
    EP += (kLam + 2 * kMu) * dv * dv * 0.5 * A2;
    ES += kMu * cu * cu * 0.5 * A2;
  }
  const double rpp = EP / E0, rps = ES / E0;
  char what[160];
  // tolerance: 10 % of the reflected energy plus 0.1 % of the incident (the
  // mesh's own scattering, about that size, dominates at 30 degrees, where
  // the dashpots reflect almost nothing)
  std::snprintf(what, sizeof what, "P at %.0f deg: reflected P energy / incident", theta_deg);
  CHECK(report(what, rpp, Epp, std::fabs(rpp - Epp) / (Epp + 0.01), 0.10));
  std::snprintf(what, sizeof what, "P at %.0f deg: reflected S energy / incident", theta_deg);
  CHECK(report(what, rps, Eps, std::fabs(rps - Eps) / (Eps + 0.01), 0.10));
  const solver::Energies E = sv.energies();
  std::snprintf(what, sizeof what, "P at %.0f deg: radiated energy / incident", theta_deg);
  CHECK(report(what, E.radiated / E0, 1 - Epp - Eps,
               std::fabs(E.radiated / E0 - (1 - Epp - Eps)) / (1 - Epp - Eps), 0.02));
  std::snprintf(what, sizeof what, "P at %.0f deg: change of the book's residual / incident",
                theta_deg);
  CHECK(report(what, E.residual() - Eb.residual(), 0, std::fabs(E.residual() - Eb.residual()) / E0,
               1e-3));
}

// ---- 3. quasi-static loads ----------------------------------------------------

// Relaxes strip `st` under a traction on its bottom row: tx(x), ty(x) [Pa]
// applied as one force load per bottom node (tributary length h), ramped over
// t_ramp with mass damping at about critical for the full block's lowest mode;
// returns the bottom row's displacements.
void relax(Strip& st, const std::vector<double>& tx, const std::vector<double>& ty, double hfull,
           std::vector<double>& ux, std::vector<double>& uy) {
  const double om1 = M_PI * kCs / (2 * hfull);
  const double t_ramp = 4 * (2 * M_PI / om1);
  for (int i = 0; i < st.nx; ++i) {
    const std::string n = "b.bottom" + std::to_string(i);
    st.M.node_sets[n] = {st.id(i, 0)};
    scene::Load l;
    l.nodes = n;
    l.type = "force";
    l.value = {tx[i] * st.h, ty[i] * st.h};
    l.time_function = "ramp";
    l.t0 = 0;
    l.duration = t_ramp;
    l.components = {true, true};
    st.S.loads.push_back(l);
  }
  solver::SolverParams p(st.S);
  p.shear_damping = 2 * om1;
  solver::Solver sv(st.M, st.S, p);
  sv.set_stage(1); // the shear stage's mass damping
  const double t_end = t_ramp + 12 / om1;
  while (sv.t() < t_end)
    sv.step();
  ux.resize(st.nx);
  uy.resize(st.nx);
  for (int i = 0; i < st.nx; ++i) {
    ux[i] = sv.state().x[st.id(i, 0)] - st.M.x[st.id(i, 0)];
    uy[i] = sv.state().y[st.id(i, 0)] - st.M.y[st.id(i, 0)];
  }
}

/// Amplitude of mode m (cos(2 pi m x / W) for m > 0, the mean for m = 0).
double mode(const std::vector<double>& u, int m) {
  double s = 0;
  const int n = int(u.size());
  for (int i = 0; i < n; ++i)
    s += u[i] * (m ? 2 * std::cos(2 * M_PI * m * i / n) : 1.0);
  return s / n;
}

} // namespace

TEST_CASE("absorbing edge: plane S and P pulses at normal incidence", "[absorbing][verification]") {
  SECTION("S") {
    normal_incidence(false);
  }
  SECTION("P") {
    normal_incidence(true);
  }
}

TEST_CASE("absorbing edge: P at 30 and 60 degrees against the plane-wave coefficients",
          "[absorbing][verification]") {
  SECTION("30 deg") {
    oblique_incidence(30, 40);
  }
  SECTION("60 deg") {
    oblique_incidence(60, 24);
  }
}

TEST_CASE("absorbing edge: quasi-static loads on a truncated block against the full block",
          "[absorbing][verification]") {
  const double h = 1e-3;
  const int nx = 16;                // strip width W = 16 mm: modes W and W/2
  const int nfull = 64, ntrunc = 8; // H_full = 4 W, h_b = W / 2
  const double hfull = nfull * h, hb = ntrunc * h;
  const double tau = 1e4; // [Pa]
  auto run = [&](bool trunc, const std::vector<double>& tx, const std::vector<double>& ty,
                 std::vector<double>& ux, std::vector<double>& uy) {
    Strip st = trunc ? make_strip(nx, ntrunc, h, hfull - hb) : make_strip(nx, nfull, h, 0, true);
    relax(st, tx, ty, hfull, ux, uy);
  };
  std::vector<double> zero(nx, 0), uni(nx, tau), ux, uy, fx, fy;
  SECTION("uniform shear and normal") {
    // shear: u_x = tau H_full / G; normal (laterally constrained by the
    // period): u_y = sigma H_full / (lambda + 2 mu)
    for (int dir = 0; dir < 2; ++dir) {
      run(true, dir ? zero : uni, dir ? uni : zero, ux, uy);
      run(false, dir ? zero : uni, dir ? uni : zero, fx, fy);
      const double mt = mode(dir ? uy : ux, 0), mf = mode(dir ? fy : fx, 0);
      const double an = tau * hfull / (dir ? kLam + 2 * kMu : kMu);
      const char* what = dir ? "uniform normal load: interface displacement [m], truncated "
                               "(h_b = H_full / 8) vs full block"
                             : "uniform shear load: interface displacement [m], truncated "
                               "(h_b = H_full / 8) vs full block";
      CHECK(report(what, mt, mf, std::fabs(mt - mf) / std::fabs(mf), 0.02));
      figure(std::string(dir ? "uniform normal" : "uniform shear") +
                 " load: full block against tau H_full / modulus",
             mf, an);
    }
  }
  SECTION("sinusoidal shear, wavelengths W and W/2") {
    // The Winkler springs stand for the removed layer as G / H_r at every
    // wavelength; it is about G k coth(k H_r) stiff at wavenumber k, so the
    // truncated block is too soft for modes that reach its outer edge. The
    // error is reported for h_b / lambda = 1/4, 1/2 and 1 and must fall as
    // the block deepens, and stay under 5 % from h_b = lambda / 2 (the rule
    // in docs/verification.md).
    double last = 1;
    std::vector<double> tx[3], full[3];
    for (int m : {1, 2}) {
      tx[m].resize(nx);
      for (int i = 0; i < nx; ++i)
        tx[m][i] = tau * std::cos(2 * M_PI * m * i / nx);
      Strip fu = make_strip(nx, nfull, h, 0, true);
      relax(fu, tx[m], zero, hfull, full[m], fy);
    }
    for (auto [m, nt] : {std::pair{1, 4}, std::pair{1, 8}, std::pair{2, 4}, std::pair{2, 8}}) {
      Strip tr = make_strip(nx, nt, h, hfull - nt * h);
      relax(tr, tx[m], zero, hfull, ux, uy);
      const double mt = mode(ux, m), mf = mode(full[m], m), rel = nt * h * m / (nx * h);
      const double err = std::fabs(mt - mf) / std::fabs(mf);
      char what[200];
      std::snprintf(what, sizeof what,
                    "sinusoidal shear, wavelength W/%d, h_b = %.2g wavelengths: interface "
                    "displacement amplitude [m], truncated vs full",
                    m, rel);
      figure(what, mt, mf);
      if (rel >= 0.5) CHECK(err < 0.05);
      if (m == 1) {
        CHECK(err < last); // deeper block, smaller error
        last = err;
      }
    }
  }
}

TEST_CASE("absorbing edge: a sheared gouge cell with truncated blocks closes its energy book",
          "[absorbing][verification]") {
  scene::Scene s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  s.geometry.block_thickness_equivalent = 10 * s.geometry.block_thickness;
  s.drive.consolidation_time = 1e-3;
  s.drive.ramp_time = 0.3e-3;
  s.run.duration = 1e-3;
  s.run.threads = 1;
  mesh::Built b = mesh::build_mesh(s);
  solver::Solver sv(b.mesh, s);
  REQUIRE(sv.model().absorbing.edges.size() == 2);
  solver::RunOptions o;
  o.progress = false;
  const auto r = sv.run(o);
  REQUIRE(r.t_shear_start > 0);
  const solver::Energies& E = r.energy;
  const double W = E.boundary_work + E.initial;
  std::printf("[absorbing] gouge cell: %ld steps, shear from %.4g s to %.4g s\n", r.steps,
              r.t_shear_start, r.t_end);
  std::printf("[absorbing] gouge cell: work %.6g J/m = kinetic %.4g + elastic %.4g + contact %.4g "
              "+ edge springs %.4g + damping %.4g + friction %.4g + radiated %.4g J/m\n",
              W, E.kinetic, E.elastic, E.contact, E.edge_springs, E.damping, E.friction,
              E.radiated);
  CHECK(report("gouge cell with truncated blocks: stored + dissipated energy [J/m]",
               W - E.residual(), W, std::fabs(E.residual()) / W, 0.01));
  CHECK(E.edge_springs > 0);
  CHECK(E.radiated > 0);
  // the drive anchor moved with the drive: V0 (t - t_shear - ramp/2)
  const double ad = sv.state().absorbing.drive_x;
  const double ex = s.drive.velocity * (r.t_end - r.t_shear_start - 0.5 * s.drive.ramp_time);
  CHECK(report("drive anchor displacement [m]", ad, ex, std::fabs(ad - ex) / ex, 0.01));
}

TEST_CASE("absorbing edge: bad input is refused with the key named", "[absorbing][verification]") {
  auto msg = [](const std::string& toml) {
    try {
      (void)scene::parse(toml, "t.toml");
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string thin = msg("[geometry]\nblock_thickness = 0.02\n"
                               "block_thickness_equivalent = 0.01\n");
  CHECK(thin.find("geometry.block_thickness_equivalent") != std::string::npos);
  const std::string no_hr =
      msg("kind = \"bodies\"\n[materials.m]\n[[body]]\nname = \"b\"\nshape = \"rectangle\"\n"
          "material = \"m\"\nabsorbing_edge = \"top\"\n");
  CHECK(no_hr.find("absorbing_thickness") != std::string::npos);
  const std::string disk =
      msg("kind = \"bodies\"\n[materials.m]\n[[body]]\nname = \"b\"\nshape = \"disk\"\n"
          "material = \"m\"\nabsorbing_edge = \"top\"\n");
  CHECK(disk.find("does not apply to a disk") != std::string::npos);
  // equal thickness is off: rigid edges, nothing built
  scene::Scene s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  s.geometry.block_thickness_equivalent = s.geometry.block_thickness;
  mesh::Built b = mesh::build_mesh(s);
  solver::Solver sv(b.mesh, s);
  CHECK_FALSE(sv.model().absorbing.on());
}
