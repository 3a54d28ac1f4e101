// Contact law "grain" (grain_contact.hpp): one contact per connected set of
// touching triangle pairs of two bodies, with one normal, one dashpot and one
// Coulomb spring; forces spread back to the pairs so that linear and angular
// momentum are conserved.
#include "helpers.hpp"

#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

using namespace gouge;
using namespace gouge::solver;

namespace {

// Two 24-fans of radius r turned by pi/24 so that flat edges face each other
// along x, touching, pressed together by opposed forces f on their centres.
struct Pressed {
  mesh::Mesh M;
  scene::Scene S;
  Pressed(const std::string& law, double f) {
    S = test::bodies_scene(test::material(1e9, 0.25, 2500, 0.2));
    const double r = 1e-3, d = 2 * r * std::cos(M_PI / 24);
    test::add_fan(M, S, "a", 0, 0, r, 24, M_PI / 24);
    test::add_fan(M, S, "b", d, 0, r, 24, M_PI / 24);
    S.contact.law = law;
    S.contact.friction_grain = 0.3;
    S.contact.normal_damping = 0.5;
    for (const char* b : {"a", "b"}) {
      scene::Load l;
      l.nodes = std::string(b) + ".center";
      l.type = "force";
      l.value = {b[0] == 'a' ? f : -f, 0};
      l.time_function = "ramp";
      l.duration = 5e-6;
      l.components = {true, true};
      S.loads.push_back(l);
    }
    // mass-proportional damping settles the pressed pair (a bodies scene
    // stays in stage 0, whose rate this is)
    S.solver.consolidation_damping = 2e5;
    S.run.duration = 60e-6;
  }
};

std::size_t sliding_pairs(const Solver& sv, std::size_t& touching) {
  std::size_t n = 0;
  touching = 0;
  const ContactList& C = sv.state().contacts;
  for (std::size_t k = 0; k < C.size(); ++k) {
    touching += C.touch[k];
    n += C.touch[k] && C.slide[k];
  }
  return n;
}

double angular_momentum(const Solver& sv) {
  const Model& m = sv.model();
  const State& s = sv.state();
  double L = 0;
  for (std::size_t i = 0; i < m.nn; ++i)
    L += m.mass[i] * (s.x[i] * s.vy[i] - s.y[i] * s.vx[i]);
  return L;
}

} // namespace

TEST_CASE("a pressed grain contact with no tangential load does not slide", "[contact][grain]") {
  Pressed P("grain", 200);
  Solver sv(P.M, P.S);
  long sliding_steps = 0, steps = 0;
  std::size_t max_contacts = 0;
  while (sv.t() < P.S.run.duration) {
    sv.step();
    ++steps;
    const GrainContacts& G = sv.state().grains;
    max_contacts = std::max(max_contacts, G.size());
    if (sv.t() > 10e-6) // after the 5 us ramp of the load
      for (std::size_t c = 0; c < G.size(); ++c)
        sliding_steps += G.slide[c];
  }
  const GrainContacts& G = sv.state().grains;
  REQUIRE(G.size() == 1); // one contact between the two flat faces
  CHECK(max_contacts == 1);
  CHECK(G.start[1] - G.start[0] >= 1);
  CHECK(G.fn[0] == Approx(200).epsilon(0.02)); // static: the applied force
  CHECK(std::fabs(G.nx[0] + 1) < 1e-6);        // from b (at +x) towards a
  CHECK(sliding_steps == 0);
  std::size_t touching = 0;
  CHECK(sliding_pairs(sv, touching) == 0);
  std::printf("[grain] pressed fans: 1 contact of %zu triangle pairs, %ld steps, none sliding\n",
              touching, steps);

  // The per-pair law on the same scene: its pairs' springs fight each other.
  Pressed Q("pair", 200);
  Solver sq(Q.M, Q.S);
  long in_contact = 0, with_sliding = 0;
  std::size_t worst = 0, worst_of = 0;
  while (sq.t() < Q.S.run.duration) {
    sq.step();
    if (sq.t() <= 10e-6) continue;
    std::size_t tt = 0;
    const std::size_t ss = sliding_pairs(sq, tt);
    in_contact += tt > 0;
    with_sliding += ss > 0;
    if (ss > worst) {
      worst = ss;
      worst_of = tt;
    }
  }
  std::printf(
      "[grain] the same under law \"pair\": %ld of %ld steps in contact have triangle pairs "
      "at the Coulomb cap, up to %zu of %zu (a figure)\n",
      with_sliding, in_contact, worst, worst_of);
}

TEST_CASE("grain contacts conserve linear and angular momentum in an oblique frictional impact",
          "[contact][grain]") {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene(test::material(1e9, 0.25, 2500, 0.0));
  const double r = 1e-3;
  test::add_fan(M, S, "a", 0, 0, r, 24, 0.1);
  test::add_fan(M, S, "b", 2.0 * r, 0.6 * r, r, 24, 0.3);
  S.bodies[0].velocity = {2, 0};
  S.bodies[0].angular_velocity = 300;
  S.contact.friction_grain = 0.5;
  S.contact.normal_damping = 0.2;
  S.run.duration = 120e-6;
  Solver sv(M, S);
  const Model& m = sv.model();
  auto momentum = [&](double& px, double& py) {
    px = py = 0;
    for (std::size_t i = 0; i < m.nn; ++i) {
      px += m.mass[i] * sv.state().vx[i];
      py += m.mass[i] * sv.state().vy[i];
    }
  };
  double px0, py0;
  momentum(px0, py0);
  const double L0 = angular_momentum(sv);
  const double p_scale = std::hypot(px0, py0), L_scale = p_scale * 3 * r + std::fabs(L0);
  double worst_p = 0, worst_L = 0;
  long touching = 0, sliding = 0;
  while (sv.t() < S.run.duration) {
    sv.step();
    double px, py;
    momentum(px, py);
    worst_p = std::max(worst_p, std::hypot(px - px0, py - py0));
    worst_L = std::max(worst_L, std::fabs(angular_momentum(sv) - L0));
    touching += sv.state().grains.size() > 0;
    for (uint8_t q : sv.state().grains.slide)
      sliding += q;
  }
  REQUIRE(touching > 10); // they met
  CHECK(sliding > 0);     // and slid: friction acted
  CHECK(worst_p < 1e-12 * p_scale);
  CHECK(worst_L < 1e-11 * L_scale);
  const Energies E = sv.energies();
  CHECK(std::fabs(E.residual()) < 5e-3 * E.initial);
  std::printf("[grain] oblique impact: %ld steps in contact, %ld contact-steps sliding; "
              "|dp| / p %.2g, |dL| / scale %.2g, energy residual %.2g of E0\n",
              touching, sliding, worst_p / p_scale, worst_L / L_scale,
              std::fabs(E.residual()) / E.initial);
}

// A disk resting in a V of one body touches it in two places: two contacts,
// with normals along the two faces' normals.
TEST_CASE("a disk in a V-shaped valley of one body makes two grain contacts", "[contact][grain]") {
  mesh::Mesh M;
  scene::Scene S = test::bodies_scene(test::material(1e9, 0.25, 2500, 0.2));
  const double r = 1e-3, y0 = 0.5e-3, W = 2.5e-3;
  // body "v": three triangles below the faces y = |x| - y0 (|x| <= W)
  M.bodies.push_back({"v", mesh::BodyKind::solid, "m"});
  M.x = {-W, -W, 0, W, W};
  M.y = {W - y0, -W - y0 - 1e-3, -y0, -W - y0 - 1e-3, W - y0};
  M.tri = {0, 1, 2, 1, 3, 2, 3, 4, 2};
  M.body = {0, 0, 0};
  M.particle = {-1, -1, -1};
  M.node_sets["v.all"] = {0, 1, 2, 3, 4};
  scene::BodySpec vb;
  vb.name = "v";
  vb.shape = "rectangle";
  vb.material = "m";
  vb.fixed = true;
  S.bodies.push_back(vb);
  // the fan's rim touches both faces when its centre is at sqrt(2) r - y0
  test::add_fan(M, S, "d", 0, std::sqrt(2.0) * r - y0 - 2e-8, r, 24, 0.0);
  S.gravity = {0, -9.81};
  S.contact.friction_grain = 0.3;
  S.contact.normal_damping = 0.5;
  S.run.duration = 100e-6;
  Solver sv(M, S);
  while (sv.t() < S.run.duration)
    sv.step();
  const GrainContacts& G = sv.state().grains;
  REQUIRE(G.size() == 2);
  for (std::size_t c = 0; c < 2; ++c) {
    // a is the lower element index: body "v" (elements 0-2), so n points
    // from the disk towards the V: along -(-+1, 1)/sqrt 2
    INFO("contact " << c << " normal " << G.nx[c] << ", " << G.ny[c]);
    CHECK(std::fabs(std::fabs(G.nx[c]) - M_SQRT1_2) < 0.05);
    CHECK(std::fabs(G.ny[c] + M_SQRT1_2) < 0.05);
    CHECK(G.part_a[c] == 0);
    CHECK(G.part_b[c] == 1);
  }
  CHECK(G.nx[0] * G.nx[1] < 0); // one on each face
}
