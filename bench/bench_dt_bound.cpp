// Sample runs:
//   build/bench_dt_bound            # the whole table (about a minute)
//   build/bench_dt_bound --quick    # alpha = 100 only
//   build/bench_dt_bound --scene data/scenes/demo.toml 6e-3 7e-8
//                                   # a gouge scene's state after consolidating
//                                   # to 6 ms at dt = 7e-8 s
// Description:
//   How tight and how safe the static time-step bound (timestep.hpp) is:
//   for small systems (two fans vertex on vertex and edge on edge, a fan on
//   a block, two blocks, a pressed 3 x 3 lattice of fans) at alpha = 10, 100,
//   1000, without and with the stick spring, at shallow, moderate and deep
//   penetration and at random perturbed states, it linearises the solver's
//   own forces by central finite differences (positions; velocities over dt
//   for the stick spring), takes the largest eigenvalue modulus of
//   M^-1/2 K M^-1/2 (dense), and prints the exact stable step 2/sqrt(lambda)
//   against the bound's. A larger pressed lattice (6 x 6, bidisperse) uses
//   power iteration with finite-difference Jacobian-vector products, checked
//   against the dense value on the 3 x 3 lattice. Prints figures; never fails.
#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/solver.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>
// The in-memory fan disks and rectangles of the solver tests.
#include "../tests/solver/helpers.hpp"

using namespace gouge;

namespace {

const double R = 0.7e-3, E = 1e9;

struct System {
  mesh::Mesh M;
  scene::Scene S;
};

// The solver of a pressed state: built with every body but the first moved
// far apart (the set-up refuses initial overlaps), then set to the state.
struct Pressed {
  mesh::Mesh far;
  solver::Solver s;
  static mesh::Mesh apart(const System& a) {
    mesh::Mesh m = a.M;
    std::vector<uint8_t> moved(m.x.size(), 0);
    for (std::size_t e = 0; e < m.body.size(); ++e)
      if (m.body[e] > 0)
        for (int k = 0; k < 3; ++k)
          moved[m.tri[3 * e + k]] = uint8_t(m.body[e]);
    for (std::size_t i = 0; i < m.x.size(); ++i)
      m.y[i] += 40 * R * moved[i];
    return m;
  }
  explicit Pressed(const System& a) : far(apart(a)), s(far, a.S) { s.set_positions(a.M.x, a.M.y); }
};

System base(double alpha, bool stick) {
  System s;
  s.S = test::bodies_scene(test::material(E, 0.25, 2500, 0));
  s.S.contact.penalty_factor = alpha;
  s.S.contact.normal_damping = 0;
  s.S.contact.friction_grain = s.S.contact.friction_block = stick ? 0.3 : 0;
  s.S.run.threads = 1;
  return s;
}

// Altitude of a 24-fan's wedge over its rim edge.
double fan_h(double r) {
  return r * std::cos(M_PI / 24);
}

System fan_fan(double alpha, bool stick, bool flat, double depth) {
  System s = base(alpha, stick);
  const double rot = flat ? M_PI / 24 : 0, face = flat ? fan_h(R) : R;
  test::add_fan(s.M, s.S, "a", 0, 0, R, 24, rot);
  test::add_fan(s.M, s.S, "b", 2 * face - depth * fan_h(R), 0, R, 24, rot);
  return s;
}

System fan_block(double alpha, bool stick, bool flat, double depth) {
  System s = base(alpha, stick);
  // cells of 0.25 R: about a fan's rim edge (0.26 R)
  test::add_rect(s.M, s.S, "block", -2 * R, -R, 4 * R, R, 16, 4);
  const double rot = flat ? -M_PI / 24 : 0, face = flat ? fan_h(R) : R;
  const double hb = 0.25 * R * 0.25 * R / std::hypot(0.25 * R, 0.25 * R); // block cell altitude
  test::add_fan(s.M, s.S, "a", 0.013 * R, face - depth * std::min(hb, fan_h(R)), R, 24, rot);
  return s;
}

System block_block(double alpha, bool stick, double depth) {
  System s = base(alpha, stick);
  const double c = 0.25 * R, h = c / std::sqrt(2.0);
  test::add_rect(s.M, s.S, "lower", -2 * R, -R, 4 * R, R, 16, 4);
  test::add_rect(s.M, s.S, "upper", -2 * R + 0.37 * c, -depth * h, 4 * R, R, 16, 4);
  return s;
}

// n x n checkerboard of fans of radius r1 / r2, every neighbour pair
// overlapping by depth x the wedge altitude of the smaller.
System lattice(double alpha, bool stick, int n, double r1, double r2, double depth) {
  System s = base(alpha, stick);
  const double step = fan_h(r1) + fan_h(r2) - depth * fan_h(std::min(r1, r2));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i)
      test::add_fan(s.M, s.S, "g" + std::to_string(j * n + i), i * step, j * step,
                    (i + j) % 2 ? r2 : r1, 24, M_PI / 24);
  return s;
}

// Random perturbation of every node by up to `amp` (a "random state").
void perturb(System& s, double amp, unsigned seed) {
  std::mt19937 g(seed);
  std::uniform_real_distribution<double> u(-amp, amp);
  for (std::size_t i = 0; i < s.M.x.size(); ++i) {
    s.M.x[i] += u(g);
    s.M.y[i] += u(g);
  }
}

// The linearised system: forces at positions x + e dx and velocities e dv.
struct Linear {
  const solver::Solver& base;
  std::vector<double> x, y, zero;
  explicit Linear(const solver::Solver& s)
      : base(s), x(s.state().x), y(s.state().y), zero(s.state().x.size(), 0) {}
  void force(const std::vector<double>& dx, const std::vector<double>& dv, double e,
             std::vector<double>& f) const {
    solver::Solver s(base);
    const std::size_t n = x.size();
    std::vector<double> px(n), py(n), vx(n), vy(n);
    const auto& M = base.model();
    for (std::size_t i = 0; i < n; ++i) {
      // a periodic slave moves with its master; prescribed components stay
      const std::size_t q = M.slave_of[i] >= 0 ? std::size_t(M.slave_of[i]) : i;
      const double mx = (M.fix[q] & 1) ? 0 : 1, my = (M.fix[q] & 2) ? 0 : 1;
      px[i] = x[i] + e * mx * dx[2 * q];
      py[i] = y[i] + e * my * dx[2 * q + 1];
      vx[i] = base.state().vx[i] + e * mx * dv[2 * q];
      vy[i] = base.state().vy[i] + e * my * dv[2 * q + 1];
    }
    s.set_positions(px, py);
    s.set_velocities(vx, vy);
    s.forces();
    f.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) { // slaves' forces are on their masters
      f[2 * i] = (M.fix[i] & 1) ? 0 : s.state().fx[i];
      f[2 * i + 1] = (M.fix[i] & 2) ? 0 : s.state().fy[i];
    }
  }
  // K w (stiffness = minus the force's derivative), positions and stick spring.
  std::vector<double> apply(const std::vector<double>& w, double h) const {
    const std::size_t m = w.size();
    std::vector<double> fp, fm, fv, f0, zero2(m, 0), out(m);
    force(w, zero2, h, fp);
    force(w, zero2, -h, fm);
    const double ev = 1e-6; // [m/s]
    force(zero2, w, ev, fv);
    force(zero2, w, -ev, f0);
    const double dt = base.dt();
    for (std::size_t k = 0; k < m; ++k)
      out[k] = -(fp[k] - fm[k]) / (2 * h) - (fv[k] - f0[k]) / (2 * ev * dt);
    return out;
  }
};

double dense_lambda(const solver::Solver& s, double h) {
  Linear L(s);
  const std::size_t n = s.model().nn, m = 2 * n;
  Eigen::MatrixXd A(m, m);
  std::vector<double> w(m, 0);
  for (std::size_t j = 0; j < m; ++j) {
    std::fill(w.begin(), w.end(), 0.0);
    w[j] = 1;
    const std::vector<double> col = L.apply(w, h);
    for (std::size_t i = 0; i < m; ++i)
      A(i, j) = col[i] / std::sqrt(s.model().mass[i / 2] * s.model().mass[j / 2]);
  }
  Eigen::EigenSolver<Eigen::MatrixXd> es(A, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

double power_lambda(const solver::Solver& s, double h, int iters) {
  Linear L(s);
  const std::size_t n = s.model().nn, m = 2 * n;
  std::vector<double> v(m), w(m);
  std::mt19937 g(7);
  std::normal_distribution<double> nd;
  for (double& q : v)
    q = nd(g);
  double lam = 0;
  for (int it = 0; it < iters; ++it) {
    double nv = 0;
    for (double q : v)
      nv += q * q;
    nv = std::sqrt(nv);
    for (std::size_t k = 0; k < m; ++k)
      w[k] = s.model().mass[k / 2] > 0 ? v[k] / nv / std::sqrt(s.model().mass[k / 2]) : 0;
    const std::vector<double> kw = L.apply(w, h);
    double nk = 0;
    for (std::size_t k = 0; k < m; ++k) {
      v[k] = s.model().mass[k / 2] > 0 ? kw[k] / std::sqrt(s.model().mass[k / 2]) : 0;
      nk += v[k] * v[k];
    }
    lam = std::sqrt(nk); // ||A v|| for a unit v
  }
  return lam;
}

void row(const char* name, double alpha, bool stick, double depth, const solver::Solver& s,
         double lam_exact, const char* how) {
  const auto& B = s.model().dt_bound;
  const double dt_ex = 2 / std::sqrt(lam_exact), dt_b = 2 / std::sqrt(B.lambda);
  std::printf("| %-28s | %6g | %-5s | %5.3f | %-6s | %10.4g | %10.4g | %6.3f | %s |\n", name, alpha,
              stick ? "yes" : "no", depth, how, dt_ex, dt_b, dt_ex / dt_b,
              dt_ex >= dt_b ? "safe" : "UNSAFE");
  std::fflush(stdout);
}

} // namespace

// A shipped gouge scene: consolidated to `until` at the step `dt` (a run's
// state, not a constructed one), then the power iteration at that state.
int scene_case(const char* path, double until, double dt) {
  scene::Scene sc = scene::load(path);
  sc.run.threads = 1;
  const mesh::Built built = mesh::build_mesh(sc);
  solver::SolverParams p;
  p.dt_override = dt;
  solver::Solver s(built.mesh, sc, p);
  solver::RunOptions o;
  o.until = until;
  o.progress = false;
  s.run(o);
  std::size_t touching = 0;
  for (std::size_t k = 0; k < s.state().contacts.size(); ++k)
    touching += s.state().contacts.fn[k] > 0;
  std::printf("%s at t = %.4g s (%ld steps of %.3g s), %zu touching pairs\n", path, s.t(),
              s.nstep(), dt, touching);
  std::printf("| case | alpha | stick | depth/h | method | exact dt [s] | bound dt [s] | "
              "exact / bound | |\n|---|---|---|---|---|---|---|---|---|\n");
  row(path, sc.contact.penalty_factor, sc.contact.friction_grain > 0, 0, s,
      power_lambda(s, 1e-10, 80), "power");
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 5 && !std::strcmp(argv[1], "--scene"))
    return scene_case(argv[2], std::atof(argv[3]), std::atof(argv[4]));
  if (argc > 1 && std::strcmp(argv[1], "--quick")) {
    std::fprintf(stderr, "usage: bench_dt_bound [--quick | --scene FILE UNTIL_S DT_S]\n");
    return 2;
  }
  const bool quick = argc > 1 && !std::strcmp(argv[1], "--quick");
  std::printf("| case | alpha | stick | depth/h | method | exact dt [s] | bound dt [s] | "
              "exact / bound | |\n|---|---|---|---|---|---|---|---|---|\n");
  const std::vector<double> alphas =
      quick ? std::vector<double>{100} : std::vector<double>{10, 100, 1000};
  const double fd = 1e-10; // [m] position step of the finite differences
  for (double alpha : alphas)
    for (bool stick : {false, true})
      for (double depth : {0.002, 0.05, 0.25}) {
        {
          System a = fan_fan(alpha, stick, false, depth);
          Pressed p_s(a);
          const solver::Solver& s = p_s.s;
          row("fan-fan vertex-vertex", alpha, stick, depth, s, dense_lambda(s, fd), "dense");
        }
        {
          System a = fan_fan(alpha, stick, true, depth);
          Pressed p_s(a);
          const solver::Solver& s = p_s.s;
          row("fan-fan edge-edge", alpha, stick, depth, s, dense_lambda(s, fd), "dense");
          System b = fan_fan(alpha, stick, true, depth);
          perturb(b, 0.02 * depth * fan_h(R), 11);
          Pressed p_sb(b);
          const solver::Solver& sb = p_sb.s;
          row("fan-fan edge-edge, random", alpha, stick, depth, sb, dense_lambda(sb, fd), "dense");
        }
        {
          System a = fan_block(alpha, stick, true, depth);
          Pressed p_s(a);
          const solver::Solver& s = p_s.s;
          row("fan-block edge", alpha, stick, depth, s, dense_lambda(s, fd), "dense");
          System b = fan_block(alpha, stick, false, depth);
          Pressed p_sb(b);
          const solver::Solver& sb = p_sb.s;
          row("fan-block vertex", alpha, stick, depth, sb, dense_lambda(sb, fd), "dense");
        }
        {
          System a = block_block(alpha, stick, depth);
          Pressed p_s(a);
          const solver::Solver& s = p_s.s;
          row("block-block", alpha, stick, depth, s, dense_lambda(s, fd), "dense");
        }
        if (depth == 0.05) {
          System a = lattice(alpha, stick, 3, R, R, depth);
          Pressed p_s(a);
          const solver::Solver& s = p_s.s;
          row("lattice 3x3", alpha, stick, depth, s, dense_lambda(s, fd), "dense");
          row("lattice 3x3", alpha, stick, depth, s, power_lambda(s, fd, 60), "power");
          if (!quick) {
            System b = lattice(alpha, stick, 6, 0.6e-3, 0.8e-3, depth);
            Pressed p_sb(b);
            const solver::Solver& sb = p_sb.s;
            row("lattice 6x6 bidisperse", alpha, stick, depth, sb, power_lambda(sb, fd, 60),
                "power");
          }
        }
      }
  return 0;
}
