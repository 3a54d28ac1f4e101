// Verification case 4: head-on collision of two fan disks
// (data/verification/collision.toml, collision_damped.toml).
// Undamped: momentum exact, total energy (kinetic + strain + contact)
// conserved; translational restitution is a measured figure. Damped: the
// restitution of the no-pull linear spring-dashpot (Schwager and Poeschel 2007).
#include "verif.hpp"

#include <catch2/catch.hpp>

using namespace gouge;

namespace {

struct Collision {
  double e_trans = 0;        ///< relative CM speed after / before
  double dp = 0;             ///< max |p - p0| / (M v) over the run
  double de_end = 0;         ///< |E_end - E0| / E0 after separation
  double de_max = 0;         ///< max |E - E0| / E0 over the run
  double de_max_c = 0;       ///< the same with the kinetic energy centred on the potentials' time
  double ke_trans_share = 0; ///< translational KE after / E0
  double internal_share = 0; ///< (total after - translational KE after) / E0: internal vibration
  long steps = 0, touching = 0;
};

/// rotation >= 0 turns both fans by that angle and sets the centres
/// 2 r cos(rotation) + 10 um apart (flat edges facing for pi/24).
Collision collide(const std::string& name, double alpha, double xi, double rotation = -1,
                  double dt_safety = -1) {
  scene::Scene s = verif::load_scene(name);
  if (dt_safety > 0) s.run.dt_safety = dt_safety;
  s.contact.penalty_factor = alpha;
  s.contact.normal_damping = xi;
  if (rotation >= 0) {
    const double r = s.bodies[0].radius;
    s.bodies[0].rotation = s.bodies[1].rotation = rotation;
    s.bodies[1].center[0] = s.bodies[0].center[0] + 2 * r * std::cos(rotation) + 10e-6;
  }
  verif::Case C(s);
  auto& sv = *C.sv;
  const auto &A = C.set("a.all"), &B = C.set("b.all");
  const double ma = verif::set_mass(sv, A), mb = verif::set_mass(sv, B);
  auto rel = [&] {
    double vax, vay, vbx, vby;
    verif::mean_velocity(sv, A, vax, vay);
    verif::mean_velocity(sv, B, vbx, vby);
    return vbx - vax;
  };
  auto momentum = [&](double& px, double& py) {
    px = py = 0;
    for (std::size_t i = 0; i < sv.model().nn; ++i) {
      px += sv.model().mass[i] * sv.state().vx[i];
      py += sv.model().mass[i] * sv.state().vy[i];
    }
  };
  const double u0 = rel();
  const double pscale = 0.5 * (ma + mb) * std::fabs(u0);
  double px0, py0;
  momentum(px0, py0);
  const double E0 = sv.energies().initial;
  Collision out;
  double k_prev = -1, u_prev = 0; // kinetic at t - dt/2 and potentials at t, one step back
  while (sv.t() < s.run.duration) {
    sv.step();
    bool touch = false;
    for (std::size_t k = 0; k < sv.state().contacts.touch.size(); ++k)
      touch |= bool(sv.state().contacts.touch[k]);
    out.touching += touch;
    double px, py;
    momentum(px, py);
    out.dp = std::max(out.dp, std::hypot(px - px0, py - py0) / pscale);
    const auto E = sv.energies();
    const double tot = E.kinetic + E.elastic + E.contact;
    out.de_max = std::max(out.de_max, std::fabs(tot - E0) / E0);
    // After a step the kinetic energy belongs to t - dt/2 and the potentials to
    // t; the mean of two successive kinetic energies is centred on the earlier t.
    if (k_prev >= 0)
      out.de_max_c =
          std::max(out.de_max_c, std::fabs(0.5 * (k_prev + E.kinetic) + u_prev - E0) / E0);
    k_prev = E.kinetic;
    u_prev = E.elastic + E.contact;
  }
  out.steps = sv.nstep();
  bool touch = false;
  for (std::size_t k = 0; k < sv.state().contacts.touch.size(); ++k)
    touch |= bool(sv.state().contacts.touch[k]);
  CHECK_FALSE(touch);        // separated at the end
  REQUIRE(out.touching > 2); // the disks met
  const auto E = sv.energies();
  out.de_end = std::fabs(E.kinetic + E.elastic + E.contact - E0) / E0;
  out.e_trans = -rel() / u0;
  double vax, vay, vbx, vby;
  verif::mean_velocity(sv, A, vax, vay);
  verif::mean_velocity(sv, B, vbx, vby);
  out.ke_trans_share = 0.5 * (ma * (vax * vax + vay * vay) + mb * (vbx * vbx + vby * vby)) / E0;
  out.internal_share = (E.kinetic + E.elastic + E.contact) / E0 - out.ke_trans_share;
  return out;
}

// Vertex on vertex (a soft contact) the energy is within 0.5 % at the default
// step, during contact and after. Edge on edge is the stiffest contact:
// omega dt is near 1 at the default step, and the energy error at the onset
// and release of a flat contact (a stiffness switched on or off within one
// step) does not vary smoothly with dt: after separation 0.3-7 % over
// dt_safety 0.5-0.9, 0.1-0.7 % over 0.2-0.45, below 0.1 % at 0.1
// (docs/verification.md, case 4). So the default step is checked for
// stability (energy within 10 %; an unstable contact multiplies it) and the
// 0.5 % accuracy at dt_safety 0.1.
void undamped(double rotation, const char* label, bool flat) {
  const double tol_e = 0.005, tol_p = 1e-12, tol_stable = 0.1, fine = 0.1;
  for (double alpha : {10.0, 100.0, 1000.0}) {
    const Collision c = collide("collision", alpha, 0.0, rotation);
    char tag[96];
    std::snprintf(tag, sizeof tag, "collision %s alpha %g", label, alpha);
    std::cout << "[" << tag << "] " << c.steps << " steps, " << c.touching << " in contact"
              << std::endl;
    CHECK(verif::report(tag, "max |p - p0| / (M v)", c.dp, 0, c.dp, tol_p));
    verif::figure(
        tag,
        "max |E - E0| / E0 during the run (kinetic and potential energies are half a step apart)",
        c.de_max);
    if (!flat) {
      CHECK(verif::report(tag, "total energy after separation / E0 - 1", c.de_end, 0, c.de_end,
                          tol_e));
      CHECK(verif::report(tag, "max |E - E0| / E0 during the run, kinetic energy time-centred",
                          c.de_max_c, 0, c.de_max_c, tol_e));
    } else {
      CHECK(verif::report(tag, "total energy after separation / E0 - 1 (stability)", c.de_end, 0,
                          c.de_end, tol_stable));
      verif::figure(tag, "max |E - E0| / E0 during the run, time-centred", c.de_max_c);
      const Collision q = collide("collision", alpha, 0.0, rotation, fine);
      CHECK(verif::report(tag, "total energy after separation / E0 - 1, dt_safety 0.1", q.de_end, 0,
                          q.de_end, tol_e));
      CHECK(verif::report(tag, "max |E - E0| / E0 during the run, time-centred, dt_safety 0.1",
                          q.de_max_c, 0, q.de_max_c, tol_e));
    }
    verif::figure(tag, "translational restitution e", c.e_trans, 1);
    verif::figure(tag, "translational KE after / E0", c.ke_trans_share, 1);
    verif::figure(tag, "share of E0 left as internal vibration", c.internal_share);
  }
}

} // namespace

TEST_CASE("undamped collision, vertex on vertex: momentum to round-off, total energy within 0.5 %",
          "[verification][collision]") {
  undamped(-1, "vertex-vertex", false);
}

// Edge on edge: the stiffest contact. Stable at the default step since the
// static time-step bound (timestep.hpp) includes flat contact and the stick
// spring; before it, the estimate assumed a contact 2-3x softer and the
// energy grew several-fold at alpha = 100 and 1000.
TEST_CASE("undamped collision, flat edge on flat edge: momentum to round-off, stable at the "
          "default step, energy within 0.5 % at dt_safety 0.1",
          "[verification][collision]") {
  undamped(M_PI / 24, "edge-edge", true);
}

namespace {

std::string tag_of(double xi) {
  char tag[64];
  std::snprintf(tag, sizeof tag, "collision_damped xi %g", xi);
  return tag;
}

} // namespace

// contact.normal_damping is a fraction of critical of each grain contact,
// c_n = 2 xi sqrt(k_n m*), with k_n the contact's normal stiffness and m* the
// two disks' reduced mass. The dashpot never pulls, so the contact ends when
// the total force vanishes, before the overlap does; for the linear
// spring-dashpot the restitution is then (Schwager and Poeschel, Granular
// Matter 9 (2007) 465, eq. 13, beta = xi w0 < w0 / sqrt 2, w = sqrt(w0^2 - beta^2))
//   e = exp(-(beta / w) (pi - atan(2 beta w / (w^2 - beta^2)))),
// not exp(-pi xi / sqrt(1 - xi^2)), which assumes the dashpot may pull; the
// two agree to 0.5 % at xi = 0.05 and differ by 43 % at xi = 0.4.
TEST_CASE("damped soft collision: restitution of the no-pull linear spring-dashpot",
          "[verification][collision]") {
  const double tol = 0.05;
  const double alpha = verif::load_scene("collision_damped").contact.penalty_factor;
  {
    // Undamped at the same soft penalty: e near 1 shows that the contact, not
    // the grains' elasticity, sets the compliance.
    const Collision c = collide("collision_damped", alpha, 0.0, M_PI / 24);
    verif::figure("collision_damped xi 0", "restitution e (undamped, soft penalty)", c.e_trans, 1);
  }
  for (double xi : {0.05, 0.2, 0.4}) {
    const Collision c = collide("collision_damped", alpha, xi, M_PI / 24);
    const double le = -std::log(c.e_trans);
    const double xi_eff = le / std::sqrt(M_PI * M_PI + le * le);
    const double w = std::sqrt(1 - xi * xi); // in units of w0
    const double e_ref = std::exp(-(xi / w) * (M_PI - std::atan(2 * xi * w / (w * w - xi * xi))));
    verif::figure(tag_of(xi), "exp(-pi xi / sqrt(1 - xi^2)), the pulling dashpot's e",
                  std::exp(-M_PI * xi / w));
    const std::string tag = tag_of(xi);
    const bool ok = verif::report(tag, "restitution e", c.e_trans, e_ref,
                                  std::fabs(c.e_trans - e_ref) / e_ref, tol);
    verif::figure(tag, "effective damping ratio from e", xi_eff, xi);
    CHECK(ok);
  }
}
