// The stability matrix (docs/verification.md, "Stability matrix"): pressed
// pairs with a tangential load at alpha = 10 ... 1e4, high-speed impacts and
// the pressed pair of two 24-fan disks at the defaults. Every case runs
// through Solver::run(), so the run guards (guards.hpp) are on, and asserts
// one outcome: its energy book closes within the stated tolerance, or it
// stops with a SolverError whose message names the cause, the time and the
// step. Where both are possible today (the time step bound is being
// tightened), the case accepts either and prints which happened:
//   [matrix CASE] closed: max |residual| / E_scale M (tolerance T), ...
//   [matrix CASE] stopped: MESSAGE
#include "stability.hpp"

#include <catch2/catch.hpp>

#include <string>

using namespace gouge;
using namespace gouge::solver;

namespace {

/// A step below the flat contacts' true limit (docs/verification.md,
/// "Stability suite": 0.47 dt_stable for fans, 0.41 for blocks).
constexpr double kSafe = 0.2;

struct Result {
  bool stopped = false;
  std::string msg;
  double resid = 0;     ///< max |residual| / (initial + sum |work|) over the samples
  double t_resid = 0;   ///< when
  double resid_end = 0; ///< |residual| / E_scale when the run ends
  double diss_min = 0;  ///< most negative friction or damping total seen at a sample [J/m]
  long steps = 0;
  double dt_ratio = 0; ///< dt / dt_stable
};

Result run_case(const mesh::Mesh& M, const scene::Scene& S, const SolverParams& p) {
  Result r;
  Solver sv(M, S, p);
  r.dt_ratio = sv.dt() / sv.model().dt_stable;
  RunOptions o;
  o.progress = false;
  o.on_sample = [&](const Solver& v) {
    const Energies E = v.energies();
    const double scale = Guards::energy_scale(v.state());
    // (before the first step the touching flags, hence the contact energy, are unset)
    if (v.nstep() > 0 && scale > 0 && std::fabs(E.residual()) / scale > r.resid) {
      r.resid = std::fabs(E.residual()) / scale;
      r.t_resid = v.t();
    }
    r.diss_min = std::min(r.diss_min, std::min(E.friction, E.damping));
  };
  const long n0 = sv.nstep();
  try {
    sv.run(o);
  } catch (const SolverError& e) {
    r.stopped = true;
    r.msg = e.what();
  }
  r.steps = sv.nstep() - n0;
  r.resid_end = std::fabs(sv.energies().residual()) / Guards::energy_scale(sv.state());
  return r;
}

Result run_case(const mesh::Mesh& M, const scene::Scene& S) {
  return run_case(M, S, SolverParams(S));
}

/// A stop whose message names a cause the guards or the blow-up checks know,
/// with the time and the step.
bool named_stop(const Result& r) {
  if (!r.stopped) return false;
  const char* causes[] = {"energy created by",
                          "energy book does not close",
                          "penetration too deep",
                          "not finite",
                          "non-finite",
                          "energy grew without work input",
                          "inverted"};
  bool cause = false;
  for (const char* c : causes)
    cause |= r.msg.find(c) != std::string::npos;
  return cause && r.msg.find("t = ") != std::string::npos &&
         r.msg.find("step ") != std::string::npos;
}

/// Prints the outcome; true when it is one of the two the matrix accepts:
/// the book closes at the end within `tol` of the energy scale, or the run
/// stops with a named cause.
bool closes_or_stops(const char* tag, const Result& r, double tol) {
  if (r.stopped) {
    std::printf("[matrix %s] stopped after %ld steps (dt = %.3g dt_stable): %s\n", tag, r.steps,
                r.dt_ratio, r.msg.c_str());
  } else {
    std::printf("[matrix %s] closed: |residual| / E_scale at the end %.3g (tolerance %g), at most "
                "%.3g (t = %.3g s); lowest dissipation total %.3g J/m; %ld steps (dt = %.3g "
                "dt_stable)\n",
                tag, r.resid_end, tol, r.resid, r.t_resid, r.diss_min, r.steps, r.dt_ratio);
  }
  std::fflush(stdout);
  return r.stopped ? named_stop(r) : r.resid_end < tol;
}

/// The single outcome "closes": no stop and the book within `tol` at the end.
bool closes(const char* tag, const Result& r, double tol) {
  closes_or_stops(tag, r, tol);
  return !r.stopped && r.resid_end < tol;
}

scene::Load force(const std::string& nodes, double fx, double fy) {
  scene::Load l;
  l.nodes = nodes;
  l.type = "force";
  l.value = {fx, fy};
  l.time_function = "constant";
  l.components = {true, true};
  return l;
}

/// Two 24-fan disks r = 1 mm (E = 1 GPa), flat rim edges facing and touching,
/// pressed by opposed centre forces (fn along the line of centres, ft across).
struct PressedFans {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene();
  PressedFans(double alpha, double fn, double ft, double mu) {
    const double r = 1e-3, rot = M_PI / 24;
    S.contact.penalty_factor = alpha;
    S.contact.friction_grain = S.contact.friction_block = mu;
    test::add_fan(M, S, "a", 0, 0, r, 24, rot);
    test::add_fan(M, S, "b", 2 * r * std::cos(rot), 0, r, 24, rot);
    S.loads = {force("a.center", fn, ft), force("b.center", -fn, -ft)};
    S.run.duration = 2e-4;
    S.run.threads = 1;
  }
};

/// A 4 x 2 mm block (4 x 2 cells) pressed onto a fixed one of the same mesh,
/// face on face, by forces on its top edge (fn down, ft along x).
struct PressedBlocks {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene();
  PressedBlocks(double alpha, double fn, double ft, double mu) {
    S.contact.penalty_factor = alpha;
    S.contact.friction_grain = S.contact.friction_block = mu;
    test::add_rect(M, S, "base", 0, 0, 4e-3, 2e-3, 4, 2, true);
    test::add_rect(M, S, "top", 0, 2e-3, 4e-3, 2e-3, 4, 2);
    S.loads = {force("top.top", ft, -fn)};
    S.run.duration = 2e-4;
    S.run.threads = 1;
  }
};

} // namespace

// ---- the pressed pair at the defaults ---------------------------------------------
// Two 24-fan disks, flat faces pressed by opposed centre forces of 200 N/m
// with a tangential component of 30 N/m, alpha = 100, friction 0.3, every
// other setting default. This pair used to finish with exit 0 and a book off
// by about 600 % of the work. Now it must close within 1 % or stop.
TEST_CASE("matrix: the pressed pair of two 24-fans at the defaults closes its book within 1 % "
          "or stops with a named cause",
          "[stability][matrix][pressed]") {
  PressedFans T(100, 200, 30, 0.3);
  T.S.contact.normal_damping = scene::defaults().contact.normal_damping;
  T.S.contact.tangential_ratio = scene::defaults().contact.tangential_ratio;
  CHECK(closes_or_stops("pressed pair, defaults", run_case(T.M, T.S), 0.01));
  // at dt_safety 0.2 it closes, and no guard fires
  {
    scene::Scene s = T.S;
    s.run.dt_safety = kSafe;
    CHECK(closes("pressed pair, dt_safety 0.2", run_case(T.M, s), 0.01));
  }
  // with the guards off the same run finishes, and its book shows why they
  // are needed (printed, not asserted: this is the failure being guarded)
  SolverParams off(T.S);
  off.guards = GuardParams{};
  off.energy_growth_factor = 1e30;
  const Result u = run_case(T.M, T.S, off);
  if (!u.stopped)
    std::printf("[matrix pressed pair, defaults] guards off: max |residual| / E_scale %.3g, lowest "
                "dissipation total %.3g J/m\n",
                u.resid, u.diss_min);
}

// ---- pressed pairs with a tangential load, alpha = 10 ... 1e4 ---------------------
TEST_CASE("matrix: pressed fan pairs with a tangential load, alpha = 10 ... 1e4",
          "[stability][matrix][fans]") {
  for (double alpha : {10.0, 100.0, 1000.0, 1e4}) {
    PressedFans T(alpha, 200, 30, 0.3);
    T.S.contact.normal_damping = 0.1;
    char tag[64];
    std::snprintf(tag, sizeof tag, "fans pressed alpha %g", alpha);
    CHECK(closes_or_stops(tag, run_case(T.M, T.S), 0.01));
    // a step below the flat contact's true limit (0.47 dt_stable for fans):
    // the same case closes, and no guard fires
    T.S.run.dt_safety = kSafe;
    std::snprintf(tag, sizeof tag, "fans pressed alpha %g dt_safety %g", alpha, kSafe);
    CHECK(closes(tag, run_case(T.M, T.S), 0.01));
  }
}

TEST_CASE("matrix: pressed block pairs with a tangential load, alpha = 10 ... 1e4",
          "[stability][matrix][blocks]") {
  for (double alpha : {10.0, 100.0, 1000.0, 1e4}) {
    PressedBlocks T(alpha, 200, 30, 0.3);
    T.S.contact.normal_damping = 0.1;
    char tag[64];
    std::snprintf(tag, sizeof tag, "blocks pressed alpha %g", alpha);
    CHECK(closes_or_stops(tag, run_case(T.M, T.S), 0.01));
    T.S.run.dt_safety = kSafe; // below the face contact's limit, 0.41 dt_stable
    std::snprintf(tag, sizeof tag, "blocks pressed alpha %g dt_safety %g", alpha, kSafe);
    CHECK(closes(tag, run_case(T.M, T.S), 0.01));
  }
}

// ---- high-speed impacts -----------------------------------------------------------
// A 24-fan (r = 1 mm) onto a free 10 x 2 mm block (20 x 4 cells), undamped,
// frictionless, at 50 and 200 m/s (7 % and 29 % of c_p), alpha = 100; and two
// fans flat edge on flat edge at 20 m/s, alpha = 1000.
TEST_CASE("matrix: high-speed impacts", "[stability][matrix][impact]") {
  for (double v : {50.0, 200.0}) {
    mesh::Mesh M;
    auto S = test::bodies_scene();
    S.run.threads = 1;
    S.contact.penalty_factor = 100;
    test::add_rect(M, S, "block", 0, 0, 10e-3, 2e-3, 20, 4);
    test::add_fan(M, S, "grain", 5e-3, 2e-3 + 1e-3 + 10e-6, 1e-3);
    S.bodies[1].velocity = {0, -v};
    S.run.duration = 0.4e-3 / v + 2e-5; // the approach, the impact and the rebound
    const Result r = run_case(M, S);
    char tag[64];
    std::snprintf(tag, sizeof tag, "impact fan on block %g m/s", v);
    CHECK(closes_or_stops(tag, r, 0.06));
  }
  {
    mesh::Mesh M;
    auto S = test::bodies_scene();
    S.run.threads = 1;
    S.contact.penalty_factor = 1000;
    const double r = 1e-3, rot = M_PI / 24;
    test::add_fan(M, S, "a", 0, 0, r, 24, rot);
    test::add_fan(M, S, "b", 2 * r * std::cos(rot) + 10e-6, 0, r, 24, rot);
    S.bodies[0].velocity = {10, 0};
    S.bodies[1].velocity = {-10, 0};
    S.run.duration = 2e-5;
    // At the default step (omega dt near 1.6 for this stiffest contact) the
    // flat impact is stable but its onset and release cost energy (about 12 %
    // here; docs/verification.md, case 4 and "Stability matrix"): a stated
    // tolerance of 15 %, and 1 % at the small step.
    const Result res = run_case(M, S);
    CHECK(closes_or_stops("impact fans edge on edge 20 m/s alpha 1000", res, 0.15));
    SolverParams p(S);
    Solver probe(M, S);
    p.dt_override = kSafe * probe.model().dt_stable;
    const Result fine = run_case(M, S, p);
    CHECK(closes("impact fans edge on edge 20 m/s alpha 1000, dt_safety 0.2", fine, 0.01));
  }
}
