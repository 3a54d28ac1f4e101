// A contact law added from outside the solver: everything it needs is in this
// folder. It is a tiny linear spring between the incircles of two triangles
// (centred on the centroid, radius the centroid's distance to the nearest
// edge, so the circle lies inside the triangle and the broad phase sees every
// contact): f = k delta along the line of centroids, delta = r_a + r_b - d,
// stored energy k delta^2 / 2, k = alpha min(E_a, E_b). Composed with the
// shipped damping and Coulomb pieces, registered by name and selected through
// scene key contact.law like any other.
#include "helpers.hpp"

#include "gouge/solver/contact_law.hpp"
#include "gouge/solver/laws/damping_critical.hpp"
#include "gouge/solver/laws/tangential_coulomb.hpp"
#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numeric>

using namespace gouge;
using namespace gouge::solver;

namespace {

struct LinearIncircleSpring {
  static constexpr const char* name = "linear_incircle";
  struct Params {
    double k; ///< [Pa] force per length per m of overlap
  };
  static Params params(const laws::PairProps& q) {
    return {q.settings->penalty_factor * std::min(q.E_a, q.E_b)};
  }
  static double stiffness(const Params& P) { return P.k; }
  static void circle(const double x[3], const double y[3], double& gx, double& gy, double& r) {
    gx = (x[0] + x[1] + x[2]) / 3;
    gy = (y[0] + y[1] + y[2]) / 3;
    r = 1e300;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      const double ex = x[j] - x[i], ey = y[j] - y[i];
      r = std::min(r, std::fabs(ex * (gy - y[i]) - ey * (gx - x[i])) / std::hypot(ex, ey));
    }
  }
  static double overlap(const double cx[3], const double cy[3], const double tx[3],
                        const double ty[3], double& nx, double& ny, double& gtx, double& gty,
                        double& rt) {
    double gcx, gcy, rc;
    circle(cx, cy, gcx, gcy, rc);
    circle(tx, ty, gtx, gty, rt);
    const double dx = gcx - gtx, dy = gcy - gty, d = std::hypot(dx, dy);
    if (!(d > 0)) return 0;
    nx = dx / d;
    ny = dy / d;
    return rc + rt - d;
  }
  static bool force(const double cx[3], const double cy[3], const double tx[3], const double ty[3],
                    const Params& P, double f[12], double& px, double& py) {
    double nx = 0, ny = 0, gtx = 0, gty = 0, rt = 0;
    const double delta = overlap(cx, cy, tx, ty, nx, ny, gtx, gty, rt);
    if (!(delta > 0)) return false;
    const double F = P.k * delta / 3; // a third on each node: the force acts at the centroid
    for (int q = 0; q < 3; ++q) {
      f[2 * q] = F * nx;
      f[2 * q + 1] = F * ny;
      f[6 + 2 * q] = -F * nx;
      f[6 + 2 * q + 1] = -F * ny;
    }
    px = gtx + nx * (rt - 0.5 * delta); // middle of the overlap, inside both circles
    py = gty + ny * (rt - 0.5 * delta);
    return true;
  }
  static double energy(const double cx[3], const double cy[3], const double tx[3],
                       const double ty[3], const Params& P) {
    double nx, ny, gtx, gty, rt;
    const double delta = overlap(cx, cy, tx, ty, nx, ny, gtx, gty, rt);
    return delta > 0 ? 0.5 * P.k * delta * delta : 0;
  }
};

using LinearLaw =
    ContactLaw<LinearIncircleSpring, laws::CriticalFractionDamping, laws::CoulombSpring>;

// Two equilateral triangles (side 1 mm) on the x axis, facing each other with
// parallel edges, `gap` apart, closing at 2 v.
struct TwoTriangles {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene();
  TwoTriangles(double gap, double v) {
    const double s = 1e-3, h = s * std::sqrt(3.0) / 2;
    auto add = [&](const std::string& name, double xe, double dir, double vx) {
      const int32_t b = int32_t(M.bodies.size()), n0 = int32_t(M.x.size());
      M.bodies.push_back({name, mesh::BodyKind::solid, "m"});
      // the edge x = xe faces the other triangle; the apex points away
      M.x.insert(M.x.end(), {xe, xe - dir * h, xe});
      M.y.insert(M.y.end(), {-s / 2, 0, s / 2});
      if (dir > 0)
        M.tri.insert(M.tri.end(), {n0, n0 + 2, n0 + 1}); // CCW
      else
        M.tri.insert(M.tri.end(), {n0, n0 + 1, n0 + 2});
      M.body.push_back(b);
      M.particle.push_back(b);
      M.node_sets[name + ".all"] = {n0, n0 + 1, n0 + 2};
      scene::BodySpec bs;
      bs.name = name;
      bs.shape = "rectangle";
      bs.material = "m";
      bs.velocity = {vx, 0};
      S.bodies.push_back(bs);
    };
    add("a", -gap / 2, 1, v);
    add("b", gap / 2, -1, -v);
    S.contact.penalty_factor = 0.1;
    S.run.duration = 1;
  }
};

} // namespace

TEST_CASE("a contact law registered from a test runs through the solver's generic machinery",
          "[contact][law][unit]") {
  register_contact_law("linear_incircle", &make_contact_kernel<LinearLaw>,
                       "test law: linear spring between triangle incircles");
  const auto names = contact_law_names();
  CHECK(std::find(names.begin(), names.end(), "grain") != names.end());
  CHECK(std::find(names.begin(), names.end(), "pair") != names.end());
  REQUIRE(std::find(names.begin(), names.end(), "linear_incircle") != names.end());

  // The incircles (radius h/3) touch the facing edges at their midpoints, so
  // the law engages when the edges meet: after gap / (2 v) = 10 us; the
  // contact lasts about pi sqrt(m_eff / k) = 7 us.
  const double v = 0.5;
  TwoTriangles T(0.01e-3, v);
  T.S.contact.law = "linear_incircle";
  Solver sv(T.M, T.S);
  Solver ref(T.M, [&] {
    scene::Scene s = T.S;
    s.contact.law = "grain";
    return s;
  }());
  const double E0 = sv.energies().kinetic;
  REQUIRE(E0 > 0);
  double fmax = 0, emax = 0, worst_p = 0;
  for (int i = 0; i < 100000 && sv.t() < 30e-6; ++i) {
    sv.step();
    ref.step();
    double px = 0;
    for (std::size_t n = 0; n < sv.model().nn; ++n)
      px += sv.model().mass[n] * sv.state().vx[n];
    worst_p = std::max(worst_p, std::fabs(px));
    const Energies E = sv.energies();
    emax = std::max(emax, E.contact);
    for (std::size_t k = 0; k < sv.state().contacts.size(); ++k)
      fmax = std::max(fmax, sv.state().contacts.fn[k]);
  }
  const Energies E1 = sv.energies();
  INFO("peak normal force " << fmax << " N/m, peak contact energy " << emax << " J/m, E0 " << E0
                            << " J/m, after: kinetic " << E1.kinetic << " J/m, residual "
                            << E1.residual() << " J/m");
  // The law acted: a force, and a stored energy of its own form that took up
  // most of the kinetic energy at the deepest point (equal masses, head on;
  // the leapfrog's half-step velocities keep the book's peak below E0).
  CHECK(fmax > 0);
  CHECK(emax > 0.5 * E0);
  CHECK(E1.contact == 0);
  // Linear momentum: equal and opposite pair forces, to round-off.
  const double m_tot = std::accumulate(sv.model().mass.begin(), sv.model().mass.end(), 0.0);
  CHECK(worst_p < 1e-12 * m_tot * v);
  // The generic energy book closes across the collision with the law's own
  // energy (k delta^2 / 2); mid-contact it is off by O(omega dt), the phase
  // of the leapfrog's staggered velocities, so it is judged after.
  CHECK(std::fabs(E1.residual()) < 5e-3 * E0);
  CHECK(E1.kinetic == Approx(E0).epsilon(5e-3)); // an elastic collision
  // The triangles bounced: each now moves away from the other.
  double va = 0, vb = 0;
  for (int q = 0; q < 3; ++q) {
    va += sv.state().vx[q] / 3;
    vb += sv.state().vx[3 + q] / 3;
  }
  CHECK(va < 0);
  CHECK(vb > 0);
  // And it is not the shipped law: the same scene under "grain" differs.
  CHECK(ref.state().vx[0] != sv.state().vx[0]);
}

TEST_CASE("contact.law names an unknown law: refused, listing the known ones",
          "[contact][law][unit]") {
  TwoTriangles T(0.2e-3, 0.1);
  T.S.contact.law = "hertz_mindlin";
  try {
    Solver sv(T.M, T.S);
    FAIL("an unknown contact law was accepted");
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    CHECK_THAT(m, Catch::Contains("hertz_mindlin"));
    CHECK_THAT(m, Catch::Contains("grain"));
  }
}
