// Stick phases and the count of large drops on synthetic friction series with
// planted answers: the stick-phase face velocities must leave out the
// samples of every drop, the ramp and the run-in, and a large drop with a
// brief rebound inside it must count once.
#include "gouge/postproc/friction.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

using namespace gouge::postproc;

namespace {
// mu(t) through the knots (t_k, mu_k), linear in between, sampled every dt.
void sample(const std::vector<std::pair<double, double>>& knots, double dt, std::vector<double>& t,
            std::vector<double>& mu) {
  t.clear();
  mu.clear();
  const double t_end = knots.back().first;
  std::size_t k = 0;
  for (int i = 0; i * dt <= t_end + 1e-12; ++i) {
    const double ti = i * dt;
    while (k + 2 < knots.size() && ti > knots[k + 1].first)
      ++k;
    const auto [t0, m0] = knots[k];
    const auto [t1, m1] = knots[k + 1];
    t.push_back(ti);
    mu.push_back(m0 + (m1 - m0) * (ti - t0) / (t1 - t0));
  }
}
} // namespace

TEST_CASE("stick phases: face velocities over the stick leave out the drops, ramp and run-in",
          "[postproc][friction][stick]") {
  // Ramp to 0.1 s, run-in to 0.3 s (mu rises from 0 to 0.3), then loading at
  // 0.1 /s with three 10 % drops, each over 5 samples (5 ms). The faces read
  // 0.5 V0 in stick; in every falling sample of a drop the top jumps to
  // 4 V0 and the bottom to -3 V0; in the ramp both read 0.1 V0 and in the
  // run-in 0.9 V0 and 0.05 V0 (a creeping layer).
  const double V0 = 1e-2, dt = 1e-3;
  std::vector<std::pair<double, double>> knots = {{0.0, 0.0}, {0.3, 0.3}};
  for (double td : {0.5, 0.7, 0.9}) {
    const double m_peak = knots.back().second + 0.1 * (td - knots.back().first);
    knots.push_back({td, m_peak});
    knots.push_back({td + 0.005, 0.9 * m_peak});
  }
  knots.push_back({1.1, knots.back().second + 0.1 * (1.1 - knots.back().first)});
  std::vector<double> t, mu;
  sample(knots, dt, t, mu);
  const std::size_t n = t.size();
  std::vector<double> vT(n, 0.5 * V0), vB(n, 0.5 * V0);
  std::size_t falling = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (t[i] < 0.1 - 1e-9) {
      vT[i] = vB[i] = 0.1 * V0;
    } else if (i < 300) {
      vT[i] = 0.9 * V0;
      vB[i] = 0.05 * V0;
    } else if (i > 0 && mu[i] < mu[i - 1]) {
      vT[i] = 4 * V0;
      vB[i] = -3 * V0;
      ++falling;
    }
  }
  REQUIRE(falling == 15);
  const FrictionAnalysis F = analyze_friction(t, mu);
  REQUIRE(F.events.size() == 3);
  const std::vector<Phase> ph = phase_labels(t, 0.1 - 1e-9, 300, F.events);
  const PhaseMeans st = phase_means(ph, Phase::stick, vT, vB);
  const PhaseMeans sl = phase_means(ph, Phase::slip, vT, vB);
  const PhaseMeans ri = phase_means(ph, Phase::run_in, vT, vB);
  const PhaseMeans ra = phase_means(ph, Phase::ramp, vT, vB);
  // Each drop spans its peak and 5 falling samples: 6 slip samples.
  CHECK(sl.samples == 18);
  CHECK(st.samples == n - 300 - 18);
  CHECK(ri.samples == 200);
  CHECK(ra.samples == 100);
  CHECK(st.v_top / V0 == Approx(0.5).epsilon(1e-12));
  CHECK(st.v_bottom / V0 == Approx(0.5).epsilon(1e-12));
  CHECK(std::fabs(st.shear_rate) < 1e-12 * V0);
  // 15 of the 18 slip samples at 4 / -3 V0, the 3 peaks at 0.5 V0.
  CHECK(sl.v_top / V0 == Approx((15 * 4 + 3 * 0.5) / 18).epsilon(1e-12));
  CHECK(sl.shear_rate / V0 == Approx(15 * 7.0 / 18).epsilon(1e-12));
  CHECK(ri.shear_rate / V0 == Approx(0.85).epsilon(1e-12));
  // A phase with no samples has no mean.
  const std::vector<Phase> none = phase_labels(t, 2.0, 0, F.events);
  CHECK(std::isnan(phase_means(none, Phase::stick, vT, vB).v_top));
}

TEST_CASE("count_drops: drops >= 5 % counted at that threshold; a rebound does not split one",
          "[postproc][friction][stick]") {
  // From mu = 0.3, loading at 0.1 /s between drops of 2 %, 6 %, 12 %, 4 %,
  // and one 7 % drop that pauses after 3.5 % and rebounds by 0.8 % of the
  // peak before it falls on (a 1 % catalogue, whose drops end at a 0.5 %
  // rebound, splits it into two drops below 5 %).
  std::vector<std::pair<double, double>> knots = {{0.0, 0.3}};
  auto load = [&](double dur) {
    knots.push_back({knots.back().first + dur, knots.back().second + 0.1 * dur});
  };
  auto drop = [&](double rel) {
    knots.push_back({knots.back().first + 0.005, knots.back().second * (1 - rel)});
  };
  load(0.1);
  drop(0.02);
  load(0.1);
  drop(0.06);
  load(0.1);
  drop(0.12);
  load(0.1);
  drop(0.04);
  load(0.1);
  const double peak = knots.back().second;
  knots.push_back({knots.back().first + 0.005, peak * (1 - 0.035)});
  knots.push_back({knots.back().first + 0.005, peak * (1 - 0.035 + 0.008)});
  knots.push_back({knots.back().first + 0.005, peak * (1 - 0.07)});
  load(0.1);
  std::vector<double> t, mu;
  sample(knots, 1e-3, t, mu);
  CHECK(count_drops(t, mu, 0.05) == 3);
  CHECK(count_drops(t, mu, 0.10) == 1);
  CHECK(count_drops(t, mu, 0.015) == 6); // the split drop: 3.5 % and 4.4 %
  std::size_t fine_ge5 = 0;
  for (const auto& e : analyze_friction(t, mu).events)
    if (e.drop_rel >= 0.05) ++fine_ge5;
  CHECK(fine_ge5 == 2);
}
