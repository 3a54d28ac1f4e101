// Planted answers for the measures that put the paper's numbers next to a
// reference: robust noise, the end of the run-in, chance levels, chains
// followed across frames.
#include "gouge/postproc/ae.hpp"
#include "gouge/postproc/measures.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace gouge::postproc;

TEST_CASE("measures: robust sigma of Gaussian noise ignores rare large values", "[postproc]") {
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0, 0.3);
  std::vector<double> v(20000);
  for (auto& x : v)
    x = 2.0 + N(rng);
  for (std::size_t i = 0; i < v.size(); i += 100)
    v[i] = 50; // 1 % spikes
  CHECK(robust_sigma(v) == Approx(0.3).epsilon(0.05));
  CHECK(robust_sigma({1.0}) == 0);
}

TEST_CASE("measures: a run-in followed by a plateau, and a record still rising",
          "[postproc][friction]") {
  // mu climbs linearly from 0.02 to 0.33 over 0.3 s, then holds 0.33 with
  // 0.003 noise and a stick-slip sawtooth of 1 % every 0.05 s.
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0, 0.003);
  std::vector<double> t, mu, rise;
  for (int i = 0; i < 4000; ++i) {
    const double ti = i * 2.5e-4;
    const double base = ti < 0.3 ? 0.02 + 0.31 * ti / 0.3 : 0.33;
    const double saw = 0.0033 * (std::fmod(ti, 0.05) / 0.05 - 0.5);
    t.push_back(ti);
    mu.push_back(base + saw + N(rng));
    rise.push_back(0.02 + 0.3 * ti + N(rng));
  }
  const Plateau p = find_plateau(t, mu);
  CHECK(p.reached);
  CHECK(p.t_start >= 0.25);
  CHECK(p.t_start <= 0.40);
  CHECK(p.level == Approx(0.33).margin(0.003));
  const Plateau q = find_plateau(t, rise);
  CHECK_FALSE(q.reached);
  CHECK(q.trend > 0.1);
}

TEST_CASE("measures: chance levels of a match rate and of a cross-correlation", "[postproc][ae]") {
  // 40 events at random times over 10 s, each followed 0.01 s later by an
  // arrival: the match rate is 1, shifting the events in time as a block
  // gives the chance level of 40 arrivals in 10 s with a 0.03 s window.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> U(0, 10);
  std::vector<double> te, ta;
  for (int i = 0; i < 40; ++i) {
    te.push_back(U(rng));
    ta.push_back(te.back() + 0.01);
  }
  const double travel = 0.02, tol = 0.005;
  CHECK(match_rate(te, ta, travel, tol) == 1.0);
  const ChanceLevel c = match_rate_chance(te, ta, travel, tol, 0, 10, 200);
  CHECK(c.n == 200);
  // Poisson chance of an arrival in a 0.03 s window: 1 - exp(-40 x 0.03 / 10) = 0.113.
  CHECK(c.mean == Approx(0.113).margin(0.04));
  CHECK(c.p95 < 0.35);
  // A signal and its lagged copy correlate far above the shifted baseline.
  std::normal_distribution<double> N(0, 1);
  std::vector<double> a(3000), b(3000);
  double q = 0;
  for (auto& v : a)
    v = q = 0.5 * q + N(rng);
  for (std::size_t i = 0; i < b.size(); ++i)
    b[i] = (i >= 5 ? a[i - 5] : 0) + 0.5 * N(rng);
  const XCorr x = cross_correlation(a, b, 20);
  const ChanceLevel cx = xcorr_chance(a, b, 20, 100);
  CHECK(cx.n == 100);
  CHECK(x.best > 0.8);
  CHECK(cx.p95 < 0.15);
  CHECK(cx.mean < cx.p95);
}

TEST_CASE("measures: chains that persist across frames are one chain each", "[postproc][chains]") {
  // Chain A: elements 100..119 in frames 0..5, creeping by one element per
  // frame. Chain B: 300..309 in frames 1, 2 and (after missing frame 3) 4.
  // Chain C: 500..509 in frame 2 only.
  std::vector<ChainObservation> obs;
  auto range = [](int a, int n) {
    std::vector<int32_t> v;
    for (int i = 0; i < n; ++i)
      v.push_back(a + i);
    return v;
  };
  for (std::size_t f = 0; f < 6; ++f) {
    obs.push_back({f, 0.001 * double(f), range(100 + int(f), 20), 0.2 + 0.01 * double(f)});
    if (f == 1 || f == 2 || f == 4) obs.push_back({f, 0.001 * double(f), range(300, 10), -0.3});
    if (f == 2) obs.push_back({f, 0.002, range(500, 10), 0.5});
  }
  const auto tr = track_chains(obs);
  REQUIRE(tr.size() == 3);
  CHECK(tr[0].obs.size() == 6);
  CHECK(tr[0].t_first == 0);
  CHECK(tr[0].t_last == Approx(0.005));
  CHECK(tr[0].r_G_mean == Approx(0.225));
  CHECK(tr[1].obs.size() == 3);
  CHECK(tr[1].r_G_mean == Approx(-0.3));
  CHECK(tr[2].obs.size() == 1);
  TrackParams strict;
  strict.max_gap = 0; // B's gap at frame 3 now splits it
  CHECK(track_chains(obs, strict).size() == 4);
  strict.min_overlap = 0.99; // A creeps by 1 of 20 elements a frame: 95 % overlap
  CHECK(track_chains(obs, strict).size() == 9);
}
