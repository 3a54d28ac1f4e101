// Unit tests of the potential contact, friction, periodic wrap, the blow-up
// detector and bitwise reproducibility.
#include "helpers.hpp"

#include "gouge/solver/contact.hpp"
#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>

using namespace gouge;
using namespace gouge::solver;

namespace {
struct TwoDisks {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene();
  TwoDisks(double gap, double v, double xi = 0, double rot = 0.1) {
    const double r = 0.7e-3;
    test::add_fan(M, S, "a", 0, 0, r, 24, 0.0);
    test::add_fan(M, S, "b", 2 * r + gap, 0.2 * r, r, 24, rot);
    S.bodies[0].velocity = {v, 0};
    S.bodies[1].velocity = {-v, 0.1 * v};
    S.bodies[1].angular_velocity = 30;
    S.contact.normal_damping = xi;
    S.run.duration = 1;
  }
};

void momentum(const Solver& s, double& px, double& py, double& L) {
  px = py = L = 0;
  for (std::size_t i = 0; i < s.model().nn; ++i) {
    px += s.model().mass[i] * s.state().vx[i];
    py += s.model().mass[i] * s.state().vy[i];
    L += s.model().mass[i] * (s.state().x[i] * s.state().vy[i] - s.state().y[i] * s.state().vx[i]);
  }
}
} // namespace

TEST_CASE("potential contact forces: equal and opposite, no net moment, minus the energy gradient",
          "[contact][unit]") {
  const double cx[3] = {0, 1e-3, 0.2e-3}, cy[3] = {0, 0, 0.8e-3};
  for (double d : {0.15e-3, 0.2e-3, 0.3e-3}) {
    const double tx[3] = {0.5e-3, 1.3e-3, 0.9e-3}, ty[3] = {0.6e-3 - d, 0.3e-3 - d, 1.2e-3 - d};
    double f[12], px, py;
    REQUIRE(potential_force(cx, cy, tx, ty, 1e11, f, &px, &py));
    double sx = 0, sy = 0, mz = 0, fm = 0;
    const double* X[2] = {cx, tx};
    const double* Y[2] = {cy, ty};
    for (int k = 0; k < 6; ++k) {
      sx += f[2 * k];
      sy += f[2 * k + 1];
      mz += X[k / 3][k % 3] * f[2 * k + 1] - Y[k / 3][k % 3] * f[2 * k];
      fm = std::max(fm, std::hypot(f[2 * k], f[2 * k + 1]));
    }
    INFO("depth " << d);
    CHECK(std::fabs(sx) < 1e-13 * fm);
    CHECK(std::fabs(sy) < 1e-13 * fm);
    CHECK(std::fabs(mz) < 1e-12 * fm * 1e-3);
    // repulsive: the force on c points away from t
    const double fcx = f[0] + f[2] + f[4], fcy = f[1] + f[3] + f[5];
    const double dx = (cx[0] + cx[1] + cx[2] - tx[0] - tx[1] - tx[2]) / 3,
                 dy = (cy[0] + cy[1] + cy[2] - ty[0] - ty[1] - ty[2]) / 3;
    CHECK(fcx * dx + fcy * dy > 0);
    // The sums above vanish by construction (each segment's force goes to both
    // triangles with weights that sum to one); the potential energy is an
    // independent computation (clipped polygons), and the force on c must be
    // minus its gradient under translations and a rotation of c.
    const double tol_fd = 1e-6;        // relative; the measured agreement is 1e-8 to 1e-10
    const double h = 1e-9, hth = 1e-6; // [m], [rad] (1e-9 m at the vertices)
    const double gx = (cx[0] + cx[1] + cx[2]) / 3, gy = (cy[0] + cy[1] + cy[2]) / 3;
    auto moved = [&](double ux, double uy, double th) {
      double mx[3], my[3];
      for (int k = 0; k < 3; ++k) {
        const double rx = cx[k] - gx, ry = cy[k] - gy;
        mx[k] = gx + std::cos(th) * rx - std::sin(th) * ry + ux;
        my[k] = gy + std::sin(th) * rx + std::cos(th) * ry + uy;
      }
      return potential_energy(mx, my, tx, ty, 1e11);
    };
    double mc = 0; // moment of the forces on c about its centroid
    for (int k = 0; k < 3; ++k)
      mc += (cx[k] - gx) * f[2 * k + 1] - (cy[k] - gy) * f[2 * k];
    CHECK(-(moved(h, 0, 0) - moved(-h, 0, 0)) / (2 * h) == Approx(fcx).epsilon(tol_fd));
    CHECK(-(moved(0, h, 0) - moved(0, -h, 0)) / (2 * h) == Approx(fcy).epsilon(tol_fd));
    CHECK(-(moved(0, 0, hth) - moved(0, 0, -hth)) / (2 * hth) == Approx(mc).epsilon(tol_fd));
  }
  // separated triangles: no force
  const double tx[3] = {2e-3, 3e-3, 2.5e-3}, ty[3] = {0, 0, 1e-3};
  double f[12];
  CHECK_FALSE(potential_force(cx, cy, tx, ty, 1e11, f));
}

TEST_CASE("two-disk collision conserves momentum to round-off and energy without damping",
          "[contact][unit]") {
  TwoDisks T(1e-6, 0.5);
  Solver s(T.M, T.S);
  double px0, py0, L0;
  momentum(s, px0, py0, L0);
  const auto E0 = s.energies();
  const double e0 = E0.kinetic;
  long touching_steps = 0;
  double fn_max = 0;
  for (int i = 0; i < 6000; ++i) {
    s.step();
    bool any = false;
    for (std::size_t k = 0; k < s.state().contacts.a.size(); ++k) {
      any |= bool(s.state().contacts.touch[k]);
      fn_max = std::max(fn_max, s.state().contacts.fn[k]);
    }
    touching_steps += any;
  }
  double px, py, L;
  momentum(s, px, py, L);
  const double pscale = 0.5 * 2 * (s.model().mass.size() ? 1 : 0);
  (void)pscale;
  double msum = 0;
  for (double m : s.model().mass)
    msum += m;
  const double P = msum * 0.5;
  INFO("touching steps " << touching_steps << ", fn_max " << fn_max);
  REQUIRE(touching_steps > 50);
  CHECK(std::fabs(px - px0) < 1e-12 * P);
  CHECK(std::fabs(py - py0) < 1e-12 * P);
  CHECK(std::fabs(L - L0) < 1e-12 * P * 1e-3);
  const auto E = s.energies();
  const double tot = E.kinetic + E.elastic + E.contact;
  INFO("energy before " << e0 << " after " << tot << " (KE " << E.kinetic << ")");
  CHECK(tot == Approx(e0).epsilon(0.01));
  // bodies separate afterwards: b moves in +x relative to a
  double va = 0, vb = 0, ma = 0, mb = 0;
  for (int32_t i : T.M.node_sets.at("a.all")) {
    va += s.model().mass[i] * s.state().vx[i];
    ma += s.model().mass[i];
  }
  for (int32_t i : T.M.node_sets.at("b.all")) {
    vb += s.model().mass[i] * s.state().vx[i];
    mb += s.model().mass[i];
  }
  CHECK(vb / mb - va / ma > 0.5);
}

TEST_CASE("normal contact damping dissipates and the energy book closes", "[contact][unit]") {
  TwoDisks T(1e-6, 0.5, 0.3);
  Solver s(T.M, T.S);
  for (int i = 0; i < 6000; ++i)
    s.step();
  const auto E = s.energies();
  INFO("KE " << E.kinetic << " elastic " << E.elastic << " damping " << E.damping << " initial "
             << E.initial);
  CHECK(E.damping > 0.02 * E.initial);
  CHECK(std::fabs(E.residual()) < 0.01 * E.initial);
}

TEST_CASE("pair friction: the spring sticks below mu fn and slides at mu fn",
          "[contact][friction][unit]") {
  const double cx[3] = {0, 1e-3, 0.5e-3}, cy[3] = {-0.05e-3, -0.05e-3, 0.8e-3};
  // counter-clockwise, like every mesh triangle (a clockwise one gives meaningless forces)
  const double tx[3] = {0, 0.5e-3, 1e-3}, ty[3] = {0, -0.8e-3, 0};
  const double z[3] = {0, 0, 0};
  PairLaw law{1e11, 5e10, 0, 0.4};
  const double dt = 1e-8;
  PairOut o;
  pair_eval(cx, cy, z, z, tx, ty, z, z, law, 0, dt, o);
  REQUIRE(o.touching);
  const double fn = o.fn;
  // a slip rate that loads the spring to `share` of the Coulomb cap in one step
  const double share = 0.3, u = share * law.mu * fn / (law.kt * dt);
  const double v_small[3] = {u, u, u};
  // velocity along x; tangent is (-ny, nx) with n ~ (0, 1), so ft ~ -kt v dt
  pair_eval(cx, cy, v_small, z, tx, ty, z, z, law, 0, dt, o);
  CHECK_FALSE(o.sliding);
  CHECK(std::fabs(o.ft) == Approx(share * law.mu * fn).epsilon(0.05));
  const double v_big[3] = {5 * u, 5 * u, 5 * u};
  pair_eval(cx, cy, v_big, z, tx, ty, z, z, law, 0, dt, o);
  CHECK(o.sliding);
  CHECK(std::fabs(o.ft) == Approx(law.mu * o.fn).epsilon(1e-12));
  CHECK(std::fabs(o.ft) < share * law.mu * fn * 5 * 1.01);
}

namespace {
// A slider block pressed on a fixed base by force N and pulled by T.
double slider_velocity(double T_over_muN, double& a_expected, double& mass) {
  mesh::Mesh M;
  auto S = test::bodies_scene(test::material(1e8, 0.25, 2500, 0.0));
  const double w = 2e-3, h = 1e-3;
  test::add_rect(M, S, "base", -2e-3, -1e-3, 8e-3, 1e-3, 16, 2, true);
  test::add_rect(M, S, "slider", 0, 0.0, w, h, 4, 2);
  S.contact.friction_grain = 0.4; // every pair of a bodies scene
  S.contact.normal_damping = 0.5;
  S.contact.penalty_factor = 30;
  S.materials["m"].damping = 0.2;
  const double N = 200, mu = 0.4; // [N/m]
  scene::Load push;
  push.nodes = "slider.top";
  push.type = "force";
  push.value = {T_over_muN * mu * N, -N};
  push.time_function = "ramp";
  push.duration = 2e-4;
  push.components = {true, true};
  S.loads.push_back(push);
  Solver s(M, S);
  // slider's nodes rest exactly on the base top: lift it by its expected penetration
  mass = 0;
  for (int32_t i : M.node_sets.at("slider.all"))
    mass += s.model().mass[i];
  a_expected = std::max(0.0, (T_over_muN - 1) * mu * N / mass);
  double t_end = 6e-4, v0 = 0, t0 = 0;
  while (s.t() < t_end) {
    s.step();
    if (v0 == 0 && s.t() >= 4e-4) {
      for (int32_t i : M.node_sets.at("slider.all"))
        v0 += s.model().mass[i] * s.state().vx[i];
      v0 /= mass;
      t0 = s.t();
    }
  }
  double v1 = 0;
  for (int32_t i : M.node_sets.at("slider.all"))
    v1 += s.model().mass[i] * s.state().vx[i];
  v1 /= mass;
  return (v1 - v0) / (s.t() - t0); // mean acceleration after the ramp
}
} // namespace

TEST_CASE("block on a base: sticks below mu N, slides with a = (T - mu N)/m above",
          "[contact][friction][unit]") {
  double a_exp, m;
  const double a_stick = slider_velocity(0.5, a_exp, m);
  const double a_slide = slider_velocity(1.5, a_exp, m);
  INFO("stick accel " << a_stick << ", slide accel " << a_slide << " expected " << a_exp);
  CHECK(std::fabs(a_stick) < 0.03 * a_exp);
  CHECK(a_slide == Approx(a_exp).epsilon(0.1));
}

TEST_CASE("contacts wrap across the periodic boundary like an interior contact",
          "[contact][periodic][unit]") {
  const double L = 10e-3, r = 0.7e-3;
  auto make = [&](double xa, double xb, bool per) {
    auto T = std::make_unique<TwoDisks>(0, 0);
    T->M = mesh::Mesh();
    T->S = test::bodies_scene();
    test::add_fan(T->M, T->S, "a", xa, 0, r);
    test::add_fan(T->M, T->S, "b", xb, 0.1e-3, r, 24, 0.05);
    T->M.periodic_x = per;
    T->M.period = per ? L : 0;
    return T;
  };
  // a just inside x = L, b just past x = 0: they overlap through the seam
  auto P = make(L - 0.69e-3, 0.69e-3, true);
  auto Q = make(L / 2 - 0.69e-3, L / 2 + 0.69e-3, false);
  // the overlap is deliberate (a force check, not a run): allow it
  SolverParams po(P->S);
  po.max_initial_overlap = 1;
  Solver sp(P->M, P->S, po), sq(Q->M, Q->S, po);
  sp.forces();
  sq.forces();
  std::size_t touching = 0;
  for (auto t : sp.state().contacts.touch)
    touching += t;
  REQUIRE(touching > 0);
  double fm = 0;
  for (std::size_t i = 0; i < sq.model().nn; ++i)
    fm = std::max(fm, std::hypot(sq.state().fx[i], sq.state().fy[i]));
  REQUIRE(fm > 0);
  for (std::size_t i = 0; i < sp.model().nn; ++i) {
    CHECK(sp.state().fx[i] == Approx(sq.state().fx[i]).margin(1e-9 * fm));
    CHECK(sp.state().fy[i] == Approx(sq.state().fy[i]).margin(1e-9 * fm));
  }
  // a is pushed towards -x (away from the seam), b towards +x
  double fa = 0;
  for (int32_t i : P->M.node_sets.at("a.all"))
    fa += sp.state().fx[i];
  CHECK(fa < 0);
}

TEST_CASE("blow-up detector names the element, the time and the time step", "[robustness][unit]") {
  TwoDisks T(1e-6, 0.5);
  Solver probe(T.M, T.S);
  SolverParams p;
  p.dt_override = 1.5 * probe.model().dt_element;
  Solver s(T.M, T.S, p);
  std::string msg;
  try {
    for (int i = 0; i < 20000; ++i)
      s.step();
    RunOptions o;
    o.progress = false;
    o.max_steps = 1;
    s.run(o);
  } catch (const SolverError& e) {
    msg = e.what();
  }
  INFO(msg);
  REQUIRE_FALSE(msg.empty());
  CHECK_THAT(msg, Catch::Contains("t = "));
  CHECK_THAT(msg, Catch::Contains("time step"));
  CHECK((msg.find("element ") != std::string::npos || msg.find("node ") != std::string::npos ||
         msg.find("energy") != std::string::npos));
}

TEST_CASE("runs are bitwise identical on rerun and across thread counts", "[determinism][unit]") {
  auto run = [](int threads) {
    TwoDisks T(1e-6, 0.5, 0.1);
    T.S.contact.friction_grain = 0.3;
    T.S.materials["m"].damping = 0.05;
    SolverParams prm;
    prm.parallel_min = 0; // parallel even for this small scene
    Solver s(T.M, T.S, prm);
    omp_set_num_threads(threads);
    for (int i = 0; i < 1500; ++i)
      s.step();
    omp_set_num_threads(omp_get_num_procs());
    std::vector<double> st = s.state().x;
    st.insert(st.end(), s.state().y.begin(), s.state().y.end());
    st.insert(st.end(), s.state().vx.begin(), s.state().vx.end());
    st.insert(st.end(), s.state().vy.begin(), s.state().vy.end());
    const auto E = s.energies();
    st.push_back(E.damping);
    st.push_back(E.friction);
    return st;
  };
  const auto a = run(1), b = run(1), c = run(2);
  REQUIRE(a.size() == b.size());
  CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)) == 0);
}

TEST_CASE("broad phase stays small when one pair lies far from the other", "[contact][unit]") {
  // Two touching pairs 1 km apart in x and y, boxes of about 1 mm: a grid of
  // box-wide cells would need some 1e12 of them.
  const double x[] = {0,   1e-3,       0,   0.5e-3,       1.5e-3,       0.5e-3,
                      1e3, 1e3 + 1e-3, 1e3, 1e3 + 0.5e-3, 1e3 + 1.5e-3, 1e3 + 0.5e-3};
  const double y[] = {0, 0, 1e-3, 0, 0, 1e-3, 1e3, 1e3, 1e3 + 1e-3, 1e3, 1e3, 1e3 + 1e-3};
  const int32_t tri[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11};
  const std::vector<int32_t> elems = {0, 1, 2, 3}, group = {0, 1, 2, 3};
  BroadPhase bp;
  std::vector<int32_t> pa, pb;
  std::vector<double> shift;
  bp.find(elems, group, tri, x, y, 1e-4, 0, pa, pb, shift);
  CHECK(pa == std::vector<int32_t>{0, 2});
  CHECK(pb == std::vector<int32_t>{1, 3});
  CHECK(bp.cell_start.size() <= 4 * elems.size() + 64 + 1);
}

TEST_CASE("broad phase by width classes finds the pairs of the all-pairs box test",
          "[contact][unit]") {
  // Many small triangles (grains) along a band and a few up to 60 times wider
  // (a coarse far field) around it, some overlapping the band: the width
  // classes must give exactly the list of the all-pairs test (minimum image
  // of the boxes' centres, grown boxes overlapping), and that of one grid as
  // wide as the widest box.
  for (const double period : {0.0, 0.05}) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    std::vector<double> x, y;
    std::vector<int32_t> tri, group;
    auto add = [&](double cx, double cy, double size, int32_t g) {
      const int32_t n = int32_t(x.size());
      for (int k = 0; k < 3; ++k) {
        x.push_back(cx + size * (u(rng) - 0.5));
        y.push_back(cy + size * (u(rng) - 0.5));
      }
      tri.insert(tri.end(), {n, n + 1, n + 2});
      group.push_back(g);
    };
    for (int i = 0; i < 1500; ++i) // x beyond the period too: unwrapped positions
      add(0.06 * u(rng) - 0.005, 0.004 * u(rng), 1e-3, int32_t(i / 5));
    for (int i = 0; i < 60; ++i)
      add(0.06 * u(rng), (i % 2 ? 1 : -1) * (0.002 + 0.02 * u(rng)),
          (i % 3 == 0 ? 60 : 8) * 1e-3 * u(rng), 1000 + i % 2);
    std::vector<int32_t> elems(group.size());
    for (std::size_t e = 0; e < elems.size(); ++e)
      elems[e] = int32_t(e);
    const double skin = 2e-4;
    BroadPhase bp, one;
    one.max_levels = 1;
    std::vector<int32_t> pa, pb, qa, qb;
    std::vector<double> ps, qs;
    bp.find(elems, group, tri.data(), x.data(), y.data(), skin, period, pa, pb, ps);
    one.find(elems, group, tri.data(), x.data(), y.data(), skin, period, qa, qb, qs);
    BroadPhase par; // the same search on 3 threads
    par.parallel = true;
    std::vector<int32_t> ta, tb;
    std::vector<double> ts;
    omp_set_num_threads(3);
    par.find(elems, group, tri.data(), x.data(), y.data(), skin, period, ta, tb, ts);
    omp_set_num_threads(omp_get_num_procs());
    // all pairs
    std::vector<int32_t> ra, rb;
    std::vector<double> rs;
    const std::size_t n = elems.size();
    std::vector<double> b0(n), b1(n), c0(n), c1(n);
    for (std::size_t e = 0; e < n; ++e) {
      const int32_t* t = &tri[3 * e];
      b0[e] = std::min({x[t[0]], x[t[1]], x[t[2]]}) - skin / 2;
      b1[e] = std::max({x[t[0]], x[t[1]], x[t[2]]}) + skin / 2;
      c0[e] = std::min({y[t[0]], y[t[1]], y[t[2]]}) - skin / 2;
      c1[e] = std::max({y[t[0]], y[t[1]], y[t[2]]}) + skin / 2;
    }
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) {
        if (group[a] == group[b]) continue;
        double s = 0;
        if (period > 0)
          s = -period * std::round((0.5 * (b0[b] + b1[b]) - 0.5 * (b0[a] + b1[a])) / period);
        if (b0[b] + s > b1[a] || b1[b] + s < b0[a] || c0[b] > c1[a] || c1[b] < c0[a]) continue;
        ra.push_back(int32_t(a));
        rb.push_back(int32_t(b));
        rs.push_back(s);
      }
    INFO("period " << period << ", levels " << bp.levels);
    CHECK(bp.levels >= 2); // the wide triangles were taken out of the grains' grid
    CHECK(ra.size() > 1000);
    CHECK(pa == ra);
    CHECK(pb == rb);
    CHECK(ps == rs);
    CHECK(qa == ra);
    CHECK(qb == rb);
    CHECK(qs == rs);
    CHECK(ta == ra);
    CHECK(tb == rb);
    CHECK(ts == rs);
  }
}

TEST_CASE("hypot_positive is std::hypot(x, y) > 0 on special and ordinary values", "[contact]") {
  const double inf = HUGE_VAL, nan = std::nan(""), tiny = 4.9e-324, big = 1.7e308;
  const double v[] = {0.0, -0.0, tiny, -tiny, 1e-300, 1.0, -2.5, big, -big, inf, -inf, nan, -nan};
  int n = 0;
  for (double x : v)
    for (double y : v) {
      INFO("x = " << x << ", y = " << y);
      CHECK(hypot_positive(x, y) == (std::hypot(x, y) > 0));
      ++n;
    }
  CHECK(n == 169);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1e3, 1e3);
  for (int i = 0; i < 10000; ++i) {
    const double x = u(rng) * (i % 3 == 0 ? 0.0 : 1.0), y = u(rng);
    REQUIRE(hypot_positive(x, y) == (std::hypot(x, y) > 0));
  }
}
