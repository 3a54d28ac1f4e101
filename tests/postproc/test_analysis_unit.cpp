// Unit tests of the analysis steps on synthetic inputs with known answers:
// friction drops, planted dipole events, planted stress chains, a known lag,
// a known b-value.
#include "synthetic.hpp"

#include "gouge/postproc/ae.hpp"
#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/common.hpp"
#include "gouge/postproc/dipole.hpp"
#include "gouge/postproc/friction.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace gouge::postproc;

TEST_CASE("friction: three planted drops are found with their size, a sub-threshold one is not",
          "[postproc][friction]") {
  // Loading at 0.05 /s from mu = 0.5, drops at t = 1, 2, 3 s of 4 %, 8 %, 2 %
  // (each over 5 samples), a 0.3 % dip at t = 2.5 s, and 1e-5 ripple.
  const double dt = 1e-3, slope = 0.05;
  const double drops[3] = {0.04, 0.08, 0.02};
  std::vector<double> t, mu, u;
  double m = 0.5;
  int k = 0;
  for (int i = 0; i < 4000; ++i) {
    const double ti = i * dt;
    if (k < 3 && ti >= 1.0 + k) {
      const double target = m * (1 - drops[k]);
      for (int q = 1; q <= 5; ++q) {
        t.push_back(i * dt);
        mu.push_back(m + (target - m) * q / 5.0);
        u.push_back(ti * 1e-3 + 1e-5 * (k + 1) * q / 5.0);
        ++i;
      }
      m = target;
      ++k;
    }
    m += slope * dt;
    const double dip = std::fabs(ti - 2.5) < 0.002 ? -0.003 * m : 0.0;
    t.push_back(i * dt);
    mu.push_back(m + dip + 1e-5 * std::sin(900.0 * ti));
    u.push_back(ti * 1e-3);
  }
  FrictionAnalysis r = analyze_friction(t, mu, {}, {});
  REQUIRE(r.events.size() == 3);
  for (int q = 0; q < 3; ++q) {
    CHECK(r.events[q].drop_rel == Approx(drops[q]).margin(0.002));
    CHECK(r.events[q].t_start == Approx(1.0 + q).margin(0.01));
    CHECK(r.events[q].duration == Approx(0.005).margin(0.002));
    CHECK(r.events[q].mu_before > r.events[q].mu_after);
    CHECK(std::isnan(r.events[q].slip));
  }
  CHECK(r.max_drop_rel == Approx(0.08).margin(0.002));
  REQUIRE(r.loading.size() == 4);
  CHECK(r.mean_loading_slope == Approx(slope).epsilon(0.02));
  // A lower threshold does not split the big drops and still misses the ripple.
  StickSlipParams fine;
  fine.min_drop = 0.002;
  fine.rebound = 0.001;
  CHECK(analyze_friction(t, mu, {}, fine).events.size() == 4);
  CHECK(drop_in_window(mu, 990, 1020) == Approx(0.04).margin(0.002));
}

namespace {
// 80 T sensors at x = x0 + n s; B sensors shifted by `shift` spacings (B
// sensor j sits at x0 + (j - shift) s), optionally on a periodic cell of 80 s.
// Background V0/2 on both sides. Each planted event puts a Gaussian (sigma 2
// s) half-sine pulse of +A on the T sensors around xT and of -A on the B
// sensors around xT + dn s (sign flipped for the B pulse when mixed).
struct Planted {
  int row0, rows;
  double xT, dn;
  bool mixed;
};
SensorGrid plant(const std::vector<Planted>& ev, int shift, double L, double s, double V0) {
  SensorGrid g;
  g.nt = 400;
  g.ns = 80;
  const double x0 = 1e-3, A = 50 * V0, dt = 1e-5;
  for (std::size_t t = 0; t < g.nt; ++t)
    g.time.push_back(t * dt);
  g.top_vx.assign(g.nt * g.ns, V0 / 2);
  g.bot_vx = g.top_vx;
  g.top_x.resize(g.nt * g.ns);
  g.bot_x.resize(g.nt * g.ns);
  for (std::size_t t = 0; t < g.nt; ++t)
    for (std::size_t n = 0; n < g.ns; ++n) {
      g.top_x[t * g.ns + n] = wrap(x0 + double(n) * s, L);
      g.bot_x[t * g.ns + n] = wrap(x0 + (double(n) - shift) * s, L);
    }
  for (const Planted& e : ev)
    for (int r = 0; r < e.rows; ++r) {
      const double a = A * std::sin(M_PI * (r + 0.5) / e.rows);
      const auto t = std::size_t(e.row0) + std::size_t(r);
      for (std::size_t n = 0; n < g.ns; ++n) {
        const double xt = min_image(g.top_x[t * g.ns + n] - e.xT, L) / s;
        const double xb = min_image(g.bot_x[t * g.ns + n] - (e.xT + e.dn * s), L) / s;
        g.top_vx[t * g.ns + n] += a * std::exp(-xt * xt / 8);
        const double sg = e.mixed && xb > 0 ? -1.0 : 1.0;
        g.bot_vx[t * g.ns + n] -= sg * a * std::exp(-xb * xb / 8);
      }
    }
  return g;
}
} // namespace

TEST_CASE("friction: relative drops during the run-in (mu far below its mean) are not counted",
          "[postproc][friction]") {
  // mu rises from 0.01 to 0.3 over 1 s with a 50 % dip at mu = 0.02 (noise in
  // the run-in), then holds 0.3 with one planted 5 % drop at t = 1.5 s.
  std::vector<double> t, mu;
  for (int i = 0; i < 2000; ++i) {
    const double ti = i * 1e-3;
    double m = ti < 1 ? 0.01 + 0.29 * ti : 0.3;
    if (std::fabs(ti - 0.035) < 0.003) m *= 0.5;
    if (ti >= 1.5 && ti < 1.505) m = 0.3 * (1 - 0.05 * (ti - 1.5) / 0.005);
    if (ti >= 1.505) m = 0.285 + 0.02 * (ti - 1.505);
    t.push_back(ti);
    mu.push_back(m);
  }
  const FrictionAnalysis r = analyze_friction(t, mu, {}, {});
  REQUIRE(r.events.size() == 1);
  CHECK(r.events[0].t_start == Approx(1.5).margin(0.002));
  CHECK(r.events[0].drop_rel == Approx(0.05).margin(0.003));
  StickSlipParams all;
  all.min_mu_share = 0; // the old behaviour: the run-in dip is a "50 % drop"
  const FrictionAnalysis a = analyze_friction(t, mu, {}, all);
  CHECK(a.events.size() == 2);
  CHECK(a.max_drop_rel > 0.4);
}

TEST_CASE("dipole: two planted events of known tether separation, sensors paired by current x",
          "[postproc][dipole]") {
  const double s = 0.24e-3, H = 10 * s, V0 = 5e-4;
  const double x0 = 1e-3;
  for (double L : {0.0, 80 * s}) {
    DYNAMIC_SECTION("period " << L) {
      // Events around T sensors 30 and 60; B centroids +4 and -6 spacings away.
      SensorGrid g = plant(
          {{100, 30, x0 + 30 * s, 4.0, false}, {250, 30, x0 + 60 * s, -6.0, false}}, 5, L, s, V0);
      PairingParams pp;
      pp.period = L;
      DipoleField f = dipole_field(g, pp);
      CHECK(f.spacing == Approx(s).epsilon(1e-9));
      // B sensor n + 5 sits under T sensor n; without a period the last 5 T sensors have no
      // partner.
      CHECK(f.pair[10 * 80 + 20] == 25);
      if (L > 0) {
        CHECK(f.pair[10 * 80 + 77] == 2);
        CHECK(f.unpaired == 0);
      } else {
        CHECK(f.pair[10 * 80 + 77] == -1);
        CHECK(f.unpaired == 5 * 400);
      }
      CHECK(f.D[50 * 80 + 10] == Approx(0.0).margin(1e-15));
      EventParams ep;
      ep.threshold = 5 * V0;
      std::vector<int32_t> label;
      auto ev = find_events(f, ep, &label);
      REQUIRE(ev.size() == 2);
      CHECK(ev[0].t0 >= 100);
      CHECK(ev[0].t1 < 130);
      CHECK(ev[1].t0 >= 250);
      // Peak midway between the T and B pulses (4 s apart): A exp(-(2^2)/8) x sin peak of the
      // half-sine.
      CHECK(ev[0].peak ==
            Approx(50 * V0 * std::exp(-0.5) * std::sin(M_PI * 14.5 / 30)).epsilon(1e-3));
      CHECK(label[115 * 80 + 30] == 0);
      CHECK(label[265 * 80 + 60] == 1);
      CHECK(label[50 * 80 + 30] == -1);
      TetherParams tp;
      tp.layer_thickness = H;
      tp.period = L;
      Tether a = tether_separation(g, f, ev[0], tp), b = tether_separation(g, f, ev[1], tp);
      REQUIRE(a.valid);
      REQUIRE(b.valid);
      CHECK(a.dn == Approx(4.0).margin(0.05));
      CHECK(b.dn == Approx(-6.0).margin(0.05));
      CHECK(a.r_F == Approx(0.4).margin(0.005));
      CHECK(b.r_F == Approx(-0.6).margin(0.005));
      CHECK(a.dT > 0);
      CHECK(a.dB < 0);
      // Index pairing would have put the B centroid 5 spacings off: the check above would fail.
    }
  }
}

TEST_CASE("dipole: an event whose B displacement changes sign is rejected", "[postproc][dipole]") {
  const double s = 0.24e-3, V0 = 5e-4;
  SensorGrid g = plant({{100, 30, 1e-3 + 30 * s, 3.0, true}}, 0, 0.0, s, V0);
  DipoleField f = dipole_field(g, {});
  EventParams ep;
  ep.threshold = 5 * V0;
  auto ev = find_events(f, ep);
  REQUIRE(ev.size() == 1);
  TetherParams tp;
  tp.layer_thickness = 10 * s;
  Tether t = tether_separation(g, f, ev[0], tp);
  CHECK_FALSE(t.valid);
  CHECK(t.opposite_B > 0.3);
  CHECK(std::string(t.reason).find("sign") != std::string::npos);
  tp.max_sensors = 5;
  CHECK(std::string(tether_separation(g, f, ev[0], tp).reason).find("small") != std::string::npos);
}

TEST_CASE("dipole: magnitude bands and the log spectrum", "[postproc][dipole]") {
  const double edges[3] = {1e-4, 1e-3, 1e-2};
  auto b = dipole_bands({5e-5, -2e-4, 3e-3, -0.5, std::nan("")}, edges);
  CHECK(std::vector<int>(b.begin(), b.end()) == std::vector<int>{0, 1, 2, 3, -1});
  std::vector<double> v;
  for (int k = 0; k < 6; ++k)
    for (int i = 0; i < 10; ++i)
      v.push_back(std::pow(10.0, -8 + k + 0.05));
  Histogram h = histogram_log(v, 6, 1e-8, 1e-2);
  REQUIRE(h.counts.size() == 6);
  for (double c : h.counts)
    CHECK(c == 10);
  double sum = 0;
  for (std::size_t k = 0; k < 6; ++k)
    sum += h.density[k] * (h.edges[k + 1] - h.edges[k]);
  CHECK(sum == Approx(1.0));
}

TEST_CASE("chains: a planted spanning chain, a non-spanning one and a branched network",
          "[postproc][chains]") {
  const double d = 1e-3;
  synth::Lattice L = synth::lattice(20, 5, d, 0.1e6);
  // Chain A: a staircase from grain (3,0) to (5,4): spans, a single strand.
  for (auto [i, j] : {std::pair{3, 0}, {3, 1}, {4, 1}, {4, 2}, {4, 3}, {5, 3}, {5, 4}})
    L.load_grain(i, j, 1e6);
  // Chain B: (12,1)-(12,3), touching neither block.
  for (int j = 1; j <= 3; ++j)
    L.load_grain(12, j, 1e6);
  // Network C: columns 15 and 18, bridged at row 2: spans, two strands.
  for (int j = 0; j < 5; ++j) {
    L.load_grain(15, j, 2e6);
    L.load_grain(18, j, 2e6);
  }
  L.load_grain(16, 2, 2e6);
  L.load_grain(17, 2, 2e6);
  ChainParams p;
  p.layer_thickness = 5 * d;
  p.y_mid = 2.5 * d;
  ChainAnalysis r = find_chains(L.in, p);
  CHECK(r.threshold == 0.4e6);
  REQUIRE(r.chains.size() == 3);
  const Chain& C = r.chains[0]; // 12 grains
  const Chain& A = r.chains[1]; // 7 grains
  const Chain& B = r.chains[2]; // 3 grains
  CHECK(C.elements == 48);
  CHECK(A.elements == 28);
  CHECK(B.elements == 12);
  CHECK(A.spanning);
  CHECK(A.isolated);
  CHECK(A.max_strands == 1);
  CHECK(A.x_bottom == Approx(3.5 * d));
  CHECK(A.x_top == Approx(5.5 * d));
  CHECK(A.r_G == Approx(-0.4)); // (x_B - x_T) / H = (3.5 - 5.5) / 5
  CHECK_FALSE(B.spanning);
  CHECK_FALSE(B.isolated);
  CHECK(C.spanning);
  CHECK_FALSE(C.isolated);
  CHECK(C.max_strands == 2);
  CHECK(r.spanning == 2);
  CHECK(r.isolated == 1);
  CHECK(r.chain_of[std::size_t(L.elem(4, 2, 1))] == 1);
  CHECK(r.chain_of[std::size_t(L.elem(0, 0, 0))] == -1);
  CHECK(r.chain_of[100 * 4] == -1); // a block element
  CHECK(r.strands_mid == 3);        // A at row 2, B, and the bridge of C
  CHECK(r.mean_spacing == Approx(((12.5 - 4.5) + (17 - 12.5)) / 2 * d).epsilon(0.02));
  // A threshold as a multiple of N: 1.5 MPa keeps only network C.
  p.threshold_over_N = 50;
  p.normal_stress = 0.03e6;
  ChainAnalysis r2 = find_chains(L.in, p);
  CHECK(r2.threshold == Approx(1.5e6));
  CHECK(r2.chains.size() == 1);
}

TEST_CASE("chains: periodic wrap joins a chain across x = L and signs r_G by minimum image",
          "[postproc][chains]") {
  const double d = 1e-3;
  synth::Lattice L = synth::lattice(10, 3, d, 0);
  // Grains (9,0) -> (0,1) -> (0,2) across the periodic seam: contact (9,0)-(0,0)
  // is not in the lattice list, so add the seam contacts by hand.
  for (int j = 0; j < 3; ++j) {
    L.in.contact_a.push_back(L.elem(9, j, 1));
    L.in.contact_b.push_back(L.elem(0, j, 3));
    L.in.contact_fn.push_back(1.0);
  }
  for (auto [i, j] : {std::pair{9, 0}, {0, 0}, {0, 1}, {0, 2}})
    L.load_grain(i, j, 1e6);
  ChainParams p;
  p.layer_thickness = 3 * d;
  p.period = 10 * d;
  ChainAnalysis r = find_chains(L.in, p);
  REQUIRE(r.chains.size() == 1);
  CHECK(r.chains[0].spanning);
  // B end: mean of grains (9,0) and (0,0) = x 0 (or L); T end at 0.5 d: r_G = -0.5 d / 3 d.
  CHECK(r.chains[0].r_G == Approx(-0.5 / 3).margin(1e-9));
}

TEST_CASE("ae: cross-correlation finds a known lag of either sign", "[postproc][ae]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> N(0, 1);
  std::vector<double> a(2000);
  double q = 0;
  for (auto& v : a)
    v = q = 0.7 * q + N(rng);
  for (int lag : {7, -12}) {
    std::vector<double> b(a.size());
    for (std::size_t i = 0; i < b.size(); ++i) {
      const long j = long(i) - lag;
      b[i] = (j >= 0 && j < long(a.size()) ? 2.0 * a[std::size_t(j)] : 0.0) + 0.3 * N(rng);
    }
    XCorr x = cross_correlation(a, b, 40);
    CHECK(x.best_lag == lag);
    CHECK(x.best > 0.8);
    CHECK(x.lag.size() == 81);
  }
}

TEST_CASE("ae: bursts, match rate and the Gutenberg-Richter b-value", "[postproc][ae]") {
  std::vector<double> s(100, 0.0);
  s[10] = s[11] = 2;
  s[13] = 3; // merged with the first across a gap of 1
  s[50] = 5;
  auto b = find_bursts(s, 1.0, 2);
  REQUIRE(b.size() == 2);
  CHECK(b[0].i0 == 10);
  CHECK(b[0].i1 == 13);
  CHECK(b[0].i_peak == 13);
  CHECK(b[1].peak == 5);
  CHECK(match_rate({1.0, 2.0, 3.0, 4.0}, {1.05, 2.5, 4.01}, 0.1, 0.0) == Approx(0.5));
  CHECK(std::isnan(match_rate({}, {1.0}, 0.1, 0)));
  // Magnitudes M = m_c + Exp(b ln 10): the ML estimate recovers b = 1.2.
  std::mt19937 rng(3);
  std::exponential_distribution<double> E(1.2 * std::log(10.0));
  std::vector<double> M(4000);
  for (auto& m : M)
    m = 1.0 + E(rng);
  BValue bv = b_value(M, {});
  CHECK(bv.b == Approx(1.2).margin(3 * bv.sigma));
  CHECK(bv.sigma == Approx(bv.b / std::sqrt(4000.0)));
  CHECK(bv.reliable);
  CHECK(bv.m_c == Approx(1.0).margin(0.01));
  std::vector<double> few(M.begin(), M.begin() + 10);
  CHECK_FALSE(b_value(few, {}).reliable);
}

TEST_CASE("common: circular mean and minimum image", "[postproc]") {
  CHECK(min_image(0.9, 1.0) == Approx(-0.1));
  CHECK(min_image(-0.6, 1.0) == Approx(0.4));
  CHECK(wrap(-0.25, 1.0) == Approx(0.75));
  CHECK(circular_mean({0.95, 0.05}, {1, 1}, 1.0, 0.0) == Approx(0.0).margin(1e-12));
  CHECK(circular_mean({0.95, 0.05}, {1, 1}, 1.0, 0.9) == Approx(1.0));
  CHECK(circular_mean({0.2, 0.4}, {1, 3}, 0.0, 0.0) == Approx(0.35));
}

namespace {
// The same grid with every sensor at its first recorded x on both sides:
// nearest-x pairing then pairs by index (the paper's eq. 2).
SensorGrid by_index(SensorGrid g) {
  for (std::size_t t = 0; t < g.nt; ++t)
    for (std::size_t n = 0; n < g.ns; ++n)
      g.top_x[t * g.ns + n] = g.bot_x[t * g.ns + n] = g.top_x[n];
  return g;
}
} // namespace

TEST_CASE("dipole: a known tether separation under both pairings, and the cross-correlation check",
          "[postproc][dipole]") {
  // The lower block has moved 5 spacings against the upper one (B sensor j
  // under T sensor j - 5): index pairing adds those 5 spacings to Delta n.
  const double s = 0.24e-3, H = 10 * s, V0 = 5e-4, x0 = 1e-3;
  SensorGrid g = plant({{100, 30, x0 + 30 * s, 4.0, false}}, 5, 0.0, s, V0);
  SensorGrid gi = by_index(g);
  DipoleField fx = dipole_field(g, {}), fi = dipole_field(gi, {});
  CHECK(fi.unpaired == 0);
  CHECK(fi.pair[10 * 80 + 20] == 20); // index pairing: sensor n with sensor n
  EventParams ep;
  ep.threshold = 5 * V0;
  auto ex = find_events(fx, ep), ei = find_events(fi, ep);
  REQUIRE(ex.size() == 1);
  // By index the T and B spikes are 9 sensors apart: two clusters of D. The
  // domain around the T one (sensor 30) reaches the B one.
  REQUIRE(ei.size() == 2);
  const DipoleEvent& et = ei[0].n0 <= 30 && ei[0].n1 >= 30 ? ei[0] : ei[1];
  REQUIRE(et.n0 <= 30);
  REQUIRE(et.n1 >= 30);
  TetherParams tp;
  tp.layer_thickness = H;
  tp.margin = 12;
  const Tether a = tether_separation(g, fx, ex[0], tp), b = tether_separation(gi, fi, et, tp);
  REQUIRE(a.valid);
  REQUIRE(b.valid);
  CHECK(a.dn == Approx(4.0).margin(0.05));
  CHECK(b.dn == Approx(9.0).margin(0.05));
  // Estimator-free: the best shift of -d^B onto d^T gives the same separations.
  CHECK(a.xc_dn == Approx(4.0).margin(0.1));
  CHECK(b.xc_dn == Approx(9.0).margin(0.1));
  CHECK(a.xc_peak > 0.95);
  REQUIRE(a.xc_curve.size() == 25);
  CHECK(a.xc_curve[12 + 4] == Approx(a.xc_peak).margin(0.02));
}

TEST_CASE("dipole: a paper-sized separation (21 spacings) needs a domain wider than the event",
          "[postproc][dipole]") {
  // T pulse around sensor 25, B pulse 21 spacings further on: the clusters
  // of D are two one-sided events. The T-side event with the old +-3
  // spacings sees only the tail of B; a domain of H / s = 42 spacings
  // recovers 21, and widening it further changes nothing.
  const double s = 0.24e-3, H = 42 * s, V0 = 5e-4, x0 = 1e-3;
  SensorGrid g = plant({{100, 30, x0 + 25 * s, 21.0, false}}, 0, 0.0, s, V0);
  DipoleField f = dipole_field(g, {});
  EventParams ep;
  ep.threshold = 5 * V0;
  auto ev = find_events(f, ep);
  REQUIRE(ev.size() == 2); // the T spike and the B spike
  const DipoleEvent& e = ev[0].n0 < ev[1].n0 ? ev[0] : ev[1];
  TetherParams narrow, wide, wider;
  narrow.layer_thickness = wide.layer_thickness = wider.layer_thickness = H;
  narrow.margin = 3;
  wide.margin = 42;
  wider.margin = 63;
  const Tether tn = tether_separation(g, f, e, narrow), tw = tether_separation(g, f, e, wide),
               tww = tether_separation(g, f, e, wider);
  REQUIRE(tw.valid);
  REQUIRE(tww.valid);
  CHECK(tw.dn == Approx(21.0).margin(0.1));
  CHECK(tww.dn == Approx(tw.dn).margin(1e-6));
  CHECK(tw.r_F == Approx(0.5).margin(0.005));
  CHECK(tw.xc_dn == Approx(21.0).margin(0.2));
  CHECK(!(tn.valid && std::fabs(tn.dn - 21.0) < 3)); // the old domain cannot see it
}

TEST_CASE("dipole: events shorter than min_rows are dropped", "[postproc][dipole]") {
  const double s = 0.24e-3, V0 = 5e-4, x0 = 1e-3;
  SensorGrid g =
      plant({{100, 2, x0 + 30 * s, 3.0, false}, {200, 20, x0 + 50 * s, 3.0, false}}, 0, 0.0, s, V0);
  DipoleField f = dipole_field(g, {});
  EventParams ep;
  ep.threshold = 5 * V0;
  CHECK(find_events(f, ep).size() == 2);
  ep.min_rows = 4;
  auto ev = find_events(f, ep);
  REQUIRE(ev.size() == 1);
  CHECK(ev[0].t0 >= 200);
}
