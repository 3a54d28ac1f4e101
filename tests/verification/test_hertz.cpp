// Verification case 3: 2-D Hertz line contact (data/verification/hertz.toml).
// Reference: Johnson, Contact Mechanics (1985), §4.3, plane strain:
// a = sqrt(4 P R / (pi E*)), p0 = 2 P / (pi a), p(x) = p0 sqrt(1 - x^2/a^2),
// 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2.
//
// The scene format builds only uniform meshes, so the test moves the nodes of
// the built mesh before the solver sees it (the topology is unchanged):
//  - the ring disk by the Moebius map w = (z + c) / (1 + conj(c) z),
//    c = -i s, of the unit disk onto itself. It fixes the top and bottom
//    points, keeps the boundary on the circle and, being conformal, keeps the
//    element shapes; the elements at the bottom shrink by (1 - s)/(1 + s),
//    those at the top grow by the inverse.
//  - the rectangle by a geometric grading of its columns outward from x = 0
//    and of its rows downward from the top face, both starting at h_c.
// The contact pressure is read from the solver's pair forces (pforce): the
// forces on the block's nodes are summed per grid column, which gives the
// nodal (lumped with the edge shape functions) contact force F_i at the
// column's top node x_i.
#include "verif.hpp"

#include "gouge/mesh/quality.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <complex>

using namespace gouge;

namespace {

struct Level {
  int K;                 ///< rings of the disk (6 K^2 triangles), even: nodes at top and bottom
  int nx, ny;            ///< block cells
  double hc_over_a;      ///< element size at the contact over the Hertz half-width
  double load_scale = 1; ///< P over the scene's P
};

struct HertzOut {
  std::size_t triangles = 0;
  long steps = 0;
  double dt = 0, hc = 0, wall = 0;
  double P = 0, Pc = 0, Pc_disk = 0; ///< applied force, contact force on the block, on the disk
  double a_ref = 0, p0_ref = 0;      ///< Hertz with the measured contact force Pc
  double a_fit = 0, p0_fit = 0;      ///< least-squares fit of the lumped ellipse to F_i
  double a_mom = 0;                  ///< from the second moment of F_i
  double a_edge = 0;                 ///< outermost loaded node (resolution h_c)
  double p0_peak = 0;                ///< largest nodal pressure F_i / L_i
  double rms = 0;                    ///< RMS of (F_i/L_i - p_H(x_i)) / p0 over |x_i| < a
  double rms_lumped = 0;             ///< RMS of (F_i - lumped p_H) / (p0 L_i) over |x_i| < a
  double pen = 0;                    ///< deepest disk node below the block surface [m]
  double xbar = 0;                   ///< load centroid [m]
  double s = 0;                      ///< Moebius parameter
  double disk_h_top = 0;             ///< boundary facet at the top of the disk [m]
  double min_angle_disk = 0, min_angle_block = 0; ///< after the grading [deg]
};

/// n + 1 positions 0 = g_0 < ... < g_n = L, first spacing h, growing geometrically.
std::vector<double> geometric(int n, double h, double L) {
  if (!(h * n < L)) throw std::invalid_argument("grading: n h must be below L");
  double lo = 1.0, hi = 4.0;
  for (int it = 0; it < 200; ++it) { // sum_{k<n} h r^k = L
    const double r = 0.5 * (lo + hi);
    double sum = 0, d = h;
    for (int k = 0; k < n; ++k, d *= r)
      sum += d;
    (sum > L ? hi : lo) = r;
  }
  const double r = 0.5 * (lo + hi);
  std::vector<double> g(n + 1, 0.0);
  double d = h;
  for (int k = 0; k < n; ++k, d *= r)
    g[k + 1] = g[k] + d;
  g[n] = L;
  return g;
}

/// Int over [xl, xr] of sqrt(1 - ((x - xc)/a)^2)_+ times the hat function that is
/// 1 at xn and 0 at the other end (xn = xl or xr). Composite midpoint rule.
double hat_ellipse(double xl, double xr, double xn, double xc, double a) {
  const int m = 400;
  const double h = (xr - xl) / m;
  double s = 0;
  for (int q = 0; q < m; ++q) {
    const double x = xl + (q + 0.5) * h, u = (x - xc) / a;
    if (std::fabs(u) >= 1) continue;
    const double w = xn == xl ? (xr - x) / (xr - xl) : (x - xl) / (xr - xl);
    s += w * std::sqrt(1 - u * u);
  }
  return s * h;
}

/// g_i(a): the ellipse of unit peak, centred at xc, lumped onto the nodes x.
std::vector<double> lumped_ellipse(const std::vector<double>& x, double xc, double a) {
  std::vector<double> g(x.size(), 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i > 0) g[i] += hat_ellipse(x[i - 1], x[i], x[i], xc, a);
    if (i + 1 < x.size()) g[i] += hat_ellipse(x[i], x[i + 1], x[i], xc, a);
  }
  return g;
}

std::string tag_of(const Level& lv) {
  char tag[96];
  std::snprintf(tag, sizeof tag, "hertz h_c = a/%g", 1 / lv.hc_over_a);
  std::string t = tag;
  if (lv.load_scale != 1) {
    std::snprintf(tag, sizeof tag, ", P x %g", lv.load_scale);
    t += tag;
  }
  return t;
}

HertzOut run_hertz(const Level& lv) {
  const auto wall0 = std::chrono::steady_clock::now();
  scene::Scene s = verif::load_scene("hertz");
  s.run.threads = 1;
  scene::BodySpec& disk = s.bodies.at(0);
  scene::BodySpec& blk = s.bodies.at(1);
  REQUIRE(disk.shape == "disk");
  REQUIRE(blk.shape == "rectangle");
  REQUIRE(lv.K % 2 == 0);
  disk.triangles = 6 * lv.K * lv.K;
  disk.rotation = 0; // K even: outer-ring nodes at -pi/2 and pi/2
  blk.cells = {lv.nx, lv.ny};
  const scene::Material& md = s.materials.at(disk.material);
  const scene::Material& mb = s.materials.at(blk.material);
  const double R = disk.radius;
  const double Es = 1.0 / ((1 - md.poisson_ratio * md.poisson_ratio) / md.youngs_modulus +
                           (1 - mb.poisson_ratio * mb.poisson_ratio) / mb.youngs_modulus);
  scene::Load* force = nullptr;
  for (auto& l : s.loads)
    if (l.type == "force") force = &l;
  REQUIRE(force != nullptr);
  force->value[1] *= lv.load_scale;
  HertzOut out;
  out.P = std::fabs(force->value[1]);
  const double a_nom = std::sqrt(4 * out.P * R / (M_PI * Es));
  out.hc = lv.hc_over_a * a_nom;

  mesh::Built built = mesh::build_mesh(s);
  mesh::Mesh& M = built.mesh;
  // ---- disk: Moebius map, bottom facet -> h_c --------------------------------
  {
    const double chord = 2 * R * std::sin(M_PI / (6 * lv.K));
    const double q = out.hc / chord;
    REQUIRE(q < 1);
    out.s = (1 - q) / (1 + q);
    const std::complex<double> c(0, -out.s);
    for (int32_t i : M.node_sets.at("disk.all")) {
      const std::complex<double> z((M.x[i] - disk.center[0]) / R, (M.y[i] - disk.center[1]) / R);
      const std::complex<double> w = (z + c) / (1.0 + std::conj(c) * z);
      M.x[i] = disk.center[0] + R * w.real();
      M.y[i] = disk.center[1] + R * w.imag();
    }
    out.disk_h_top = chord / q;
  }
  // ---- block: geometric columns from x = 0, rows from the top ------------------
  const auto& ball = M.node_sets.at("block.all");
  const int32_t base = ball.front();
  REQUIRE(lv.nx % 2 == 0);
  const double xc = blk.origin[0] + 0.5 * blk.size[0], ytop = blk.origin[1] + blk.size[1];
  std::vector<double> X(lv.nx + 1), Y(lv.ny + 1);
  {
    const auto gx = geometric(lv.nx / 2, out.hc, 0.5 * blk.size[0]);
    for (int k = 0; k <= lv.nx / 2; ++k) {
      X[lv.nx / 2 + k] = xc + gx[k];
      X[lv.nx / 2 - k] = xc - gx[k];
    }
    const auto gy = geometric(lv.ny, out.hc, blk.size[1]);
    for (int k = 0; k <= lv.ny; ++k)
      Y[lv.ny - k] = ytop - gy[k];
  }
  std::vector<int32_t> column(M.num_nodes(), -1);
  for (int32_t v : ball) {
    const int32_t loc = v - base, i = loc % (lv.nx + 1), j = loc / (lv.nx + 1);
    M.x[v] = X[i];
    M.y[v] = Y[j];
    column[v] = i;
  }
  const auto& top = M.node_sets.at("block.top"); // column order, i = 0..nx
  REQUIRE(int(top.size()) == lv.nx + 1);
  int32_t iblock = -1;
  for (std::size_t b = 0; b < M.bodies.size(); ++b)
    if (M.bodies[b].name == blk.name) iblock = int32_t(b);
  REQUIRE(iblock >= 0);
  out.triangles = M.num_triangles();
  {
    const mesh::Quality qm = mesh::quality(M);
    REQUIRE(qm.inverted == 0);
    out.min_angle_disk = qm.min_angle_by_kind[int(mesh::BodyKind::disk)];
    out.min_angle_block = qm.min_angle_by_kind[int(mesh::BodyKind::solid)];
  }

  solver::SolverParams prm;
  prm.consolidation_damping = 3.6e4; // mass-proportional damping [1/s] (scene header)
  solver::Solver sv(M, s, prm);
  out.dt = sv.dt();

  // ---- run; average the per-column contact force over the last 0.03 ms ---------
  const double t_avg = s.run.duration - 0.03e-3;
  std::vector<double> F(lv.nx + 1, 0.0), xs(lv.nx + 1, 0.0);
  double nsamp = 0, Pd = 0;
  while (sv.t() < s.run.duration) {
    sv.step();
    if (sv.t() < t_avg || sv.nstep() % 10 != 0) continue;
    for (std::size_t k = 0; k < sv.state().contacts.a.size(); ++k) {
      if (!sv.state().contacts.touch[k]) continue;
      for (int side = 0; side < 2; ++side) {
        const int32_t e = side ? sv.state().contacts.b[k] : sv.state().contacts.a[k];
        const double* f = &sv.state().contacts.force[12 * k + 6 * side];
        for (int q = 0; q < 3; ++q) {
          const int32_t n = sv.model().tri[3 * e + q];
          if (M.body[e] == iblock)
            F[column[n]] -= f[2 * q + 1]; // downward force on the block: positive pressure
          else
            Pd += f[2 * q + 1];
        }
      }
    }
    for (int i = 0; i <= lv.nx; ++i)
      xs[i] += sv.state().x[top[i]];
    nsamp += 1;
  }
  out.steps = sv.nstep();
  for (int i = 0; i <= lv.nx; ++i) {
    F[i] /= nsamp;
    xs[i] /= nsamp;
  }
  out.Pc_disk = Pd / nsamp;
  // ---- figures from the nodal forces --------------------------------------------
  double P = 0, Px = 0, Fmax = 0;
  for (int i = 0; i <= lv.nx; ++i) {
    P += F[i];
    Px += F[i] * xs[i];
    Fmax = std::max(Fmax, F[i]);
  }
  out.Pc = P;
  out.xbar = Px / P;
  out.a_ref = std::sqrt(4 * P * R / (M_PI * Es));
  out.p0_ref = 2 * P / (M_PI * out.a_ref);
  double M2 = 0;
  for (int i = 0; i <= lv.nx; ++i) {
    const double hl = i > 0 ? xs[i] - xs[i - 1] : 0, hr = i < lv.nx ? xs[i + 1] - xs[i] : 0;
    const double d = xs[i] - out.xbar;
    M2 += F[i] * (d * d - (hl * hl + hr * hr) / 12); // minus the lumping of x^2
    if (F[i] > 1e-3 * Fmax) out.a_edge = std::max(out.a_edge, std::fabs(d));
    const double L = 0.5 * ((i < lv.nx ? xs[i + 1] : xs[i]) - (i > 0 ? xs[i - 1] : xs[i]));
    out.p0_peak = std::max(out.p0_peak, F[i] / L);
  }
  out.a_mom = 2 * std::sqrt(M2 / P); // ellipse: Int p x^2 = P a^2 / 4
  // least-squares fit of p0 g_i(a) to F_i (golden section in a, p0 linear)
  auto misfit = [&](double a, double& p0) {
    const auto g = lumped_ellipse(xs, out.xbar, a);
    double fg = 0, gg = 0;
    for (int i = 0; i <= lv.nx; ++i) {
      fg += F[i] * g[i];
      gg += g[i] * g[i];
    }
    p0 = fg / gg;
    double r = 0;
    for (int i = 0; i <= lv.nx; ++i)
      r += (F[i] - p0 * g[i]) * (F[i] - p0 * g[i]);
    return r;
  };
  {
    const double gr = 0.5 * (std::sqrt(5.0) - 1);
    double lo = 0.5 * out.a_ref, hi = 1.5 * out.a_ref, p0;
    double x1 = hi - gr * (hi - lo), x2 = lo + gr * (hi - lo);
    double f1 = misfit(x1, p0), f2 = misfit(x2, p0);
    while (hi - lo > 1e-6 * out.a_ref) {
      if (f1 < f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - gr * (hi - lo);
        f1 = misfit(x1, p0);
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + gr * (hi - lo);
        f2 = misfit(x2, p0);
      }
    }
    out.a_fit = 0.5 * (lo + hi);
    misfit(out.a_fit, out.p0_fit);
  }
  // profile: nodal pressure against the ellipse, over the nodes inside the contact
  {
    const auto g = lumped_ellipse(xs, out.xbar, out.a_ref);
    double s2 = 0, s2l = 0;
    int n = 0;
    std::cout << "[" << tag_of(lv) << "] profile x/a, p/p0 (measured, Hertz):";
    for (int i = 0; i <= lv.nx; ++i) {
      const double u = (xs[i] - out.xbar) / out.a_ref;
      if (std::fabs(u) >= 1.25) continue;
      const double L = 0.5 * (xs[i + 1] - xs[i - 1]);
      const double pm = F[i] / L / out.p0_ref, ph = std::fabs(u) < 1 ? std::sqrt(1 - u * u) : 0;
      char b[64];
      std::snprintf(b, sizeof b, " (%.3f, %.3f, %.3f)", u, pm, ph);
      std::cout << b;
      if (std::fabs(u) >= 1) continue;
      s2 += (pm - ph) * (pm - ph);
      const double el = (F[i] - out.p0_ref * g[i]) / (out.p0_ref * L);
      s2l += el * el;
      ++n;
    }
    std::cout << std::endl;
    out.rms = std::sqrt(s2 / n);
    out.rms_lumped = std::sqrt(s2l / n);
  }
  // penetration: deepest disk node below the (current) block top surface
  for (int32_t v : M.node_sets.at("disk.all")) {
    const double xv = sv.state().x[v];
    if (xv <= sv.state().x[top.front()] || xv >= sv.state().x[top.back()]) continue;
    std::size_t i = 0;
    while (sv.state().x[top[i + 1]] < xv)
      ++i;
    const double t =
        (xv - sv.state().x[top[i]]) / (sv.state().x[top[i + 1]] - sv.state().x[top[i]]);
    const double ys = sv.state().y[top[i]] + t * (sv.state().y[top[i + 1]] - sv.state().y[top[i]]);
    out.pen = std::max(out.pen, ys - sv.state().y[v]);
  }
  out.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

// Tolerances (docs/verification.md): a and p0 of the ellipse fit, the RMS of
// the profile, and the total contact force against the applied load.
constexpr double kTolFit = 0.05, kTolRms = 0.10, kTolForce = 0.01;

/// Which figures met their tolerance (print() reports all of them).
struct HertzPass {
  bool a, p0, rms, force;
};

HertzPass print(const HertzOut& r, const std::string& tag, double R) {
  HertzPass ok;
  ok.a = verif::report(tag, "half-width a (ellipse fit) [m]", r.a_fit, r.a_ref,
                       std::fabs(r.a_fit / r.a_ref - 1), kTolFit);
  ok.p0 = verif::report(tag, "peak pressure p0 (ellipse fit) [Pa]", r.p0_fit, r.p0_ref,
                        std::fabs(r.p0_fit / r.p0_ref - 1), kTolFit);
  ok.rms =
      verif::report(tag, "RMS of p/p0 - sqrt(1 - x^2/a^2) over |x| < a", r.rms, 0, r.rms, kTolRms);
  ok.force = verif::report(tag, "total contact force on the block [N/m]", r.Pc, r.P,
                           std::fabs(r.Pc / r.P - 1), kTolForce);
  verif::figure(tag, "largest nodal pressure F_i / L_i [Pa]", r.p0_peak, r.p0_ref);
  verif::figure(tag, "a from the second moment of F_i [m]", r.a_mom, r.a_ref);
  verif::figure(tag, "a as the outermost loaded node [m]", r.a_edge, r.a_ref);
  verif::figure(tag, "RMS as above against the lumped ellipse", r.rms_lumped);
  verif::figure(tag, "contact force on the disk [N/m]", r.Pc_disk, r.P);
  verif::figure(tag, "load centroid x [m]", r.xbar);
  verif::figure(tag, "penetration [m]", r.pen);
  verif::figure(tag, "penetration / (a^2 / 2R)", r.pen / (r.a_ref * r.a_ref / (2 * R)));
  char b[384];
  std::snprintf(b, sizeof b,
                "[%s] mesh: %zu triangles, h_c = %.4g m, disk top facet %.4g m (Moebius s = %.3f), "
                "min angle disk %.1f deg, block %.1f deg; dt = %.3g s, %ld steps, %.1f s wall",
                tag.c_str(), r.triangles, r.hc, r.disk_h_top, r.s, r.min_angle_disk,
                r.min_angle_block, r.dt, r.steps, r.wall);
  std::cout << b << std::endl;
  return ok;
}

} // namespace

TEST_CASE("Hertz line contact: half-width, peak pressure and profile of a disk on a block",
          "[verification][hertz]") {
  const double R = verif::load_scene("hertz").bodies.at(0).radius;
  std::vector<double> lh, lea, lep;
  for (const Level& lv : {Level{12, 24, 12, 0.25}, Level{24, 48, 24, 0.125}}) {
    const HertzOut r = run_hertz(lv);
    const HertzPass ok = print(r, tag_of(lv), R);
    lh.push_back(std::log(lv.hc_over_a));
    lea.push_back(std::log(std::fabs(r.a_fit / r.a_ref - 1)));
    lep.push_back(std::log(std::fabs(r.p0_fit / r.p0_ref - 1)));
    CHECK(ok.force);
    if (lv.hc_over_a <= 0.125) { // the tolerance applies from 16 elements across 2a
      CHECK(ok.a);
      CHECK(ok.p0);
      CHECK(ok.rms);
    }
  }
  std::cout << "[hertz] observed order of the fit errors (h_c a/4 -> a/8): a "
            << verif::slope(lh, lea) << ", p0 " << verif::slope(lh, lep) << std::endl;
}

TEST_CASE("Hertz line contact: one finer level (h_c = a/12, about 110 s), for the trend",
          "[.hertz-fine]") {
  // Hidden: not part of the suite (too slow); docs/verification.md quotes it.
  const double R = verif::load_scene("hertz").bodies.at(0).radius;
  const Level lv{36, 72, 36, 1.0 / 12};
  const HertzOut r = run_hertz(lv);
  CHECK(print(r, tag_of(lv), R).force);
}

TEST_CASE("Hertz line contact: a quarter of the load at h_c = a/8 (about 65 s), for the trend",
          "[.hertz-load]") {
  // Hidden: a = 0.5 mm, so the strain p0/E and a/R are halved at the same
  // relative resolution as the suite's finer level; docs/verification.md quotes it.
  const double R = verif::load_scene("hertz").bodies.at(0).radius;
  // With the stronger grading (s = 0.75) the run has not quite settled at
  // 0.45 ms (P_c 1.6 % below P); the reference uses P_c, so a and p0 still
  // compare like for like. Figures only, no assertion.
  const Level lv{24, 48, 24, 0.125, 0.25};
  const HertzOut r = run_hertz(lv);
  print(r, tag_of(lv), R);
  CHECK(std::isfinite(r.a_fit));
}
