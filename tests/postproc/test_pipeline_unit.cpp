// `analyze_run` end to end on a synthetic run directory whose answers are
// planted: three stress drops, three dipole events of known tether
// separation, far-field bursts one travel time later, and frames with one
// isolated spanning chain of known tilt.
#include "synthetic.hpp"

#include "gouge/layout/layout.hpp"
#include "gouge/postproc/analyze.hpp"
#include "gouge/postproc/io.hpp"

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace gouge::postproc;
namespace fs = std::filesystem;

namespace {
const char* kScene = R"(kind = "gouge"
name = "synthetic"
[geometry]
layer_length = 24.0e-3
layer_thickness = 2.4e-3
block_thickness = 10.0e-3
periodic = false
[drive]
velocity = 0.5e-3
normal_stress = 28.0e3
[sensors]
count = 80
spacing = 0.24e-3
farfield = [[12.0e-3, 6.0e-3]]
)";

struct Planted {
  std::size_t row;
  double xT, dn;
};

std::string make_run(const std::string& name, std::size_t ns = 80) {
  const fs::path d = fs::path(GOUGE_BINARY_DIR) / "test-out" / "postproc" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  const double V0 = 0.5e-3, s = 0.24e-3, dt = 1e-5, A = 50 * V0;
  const std::size_t nt = 3000, warm = 100;
  SensorData S;
  S.nt = nt;
  S.ns = ns;
  S.nff = 1;
  S.scene_toml = kScene;
  const Planted ev[3] = {{800, 6e-3, 4.0}, {1600, 12e-3, 6.0}, {2400, 18e-3, -2.0}};
  // Stress drops of 3 % between the dipole events, so that the events are
  // small ones (no drop of mu inside their windows).
  const std::size_t drop_rows[3] = {600, 1400, 2200};
  // Sensor noise of 1e-3 V0 (uniform, deterministic) gives D a measurable noise.
  uint32_t lcg = 12345;
  auto noise = [&] {
    lcg = lcg * 1664525u + 1013904223u;
    return 2e-3 * V0 * (double(lcg >> 8) / double(1u << 24) - 0.5);
  };
  double mu = 0.4;
  for (std::size_t t = 0; t < nt; ++t) {
    S.time.push_back(double(t) * dt);
    S.stage.push_back(t < warm ? 0 : 1);
    mu += 1e-5;
    for (std::size_t r : drop_rows)
      if (t >= r && t < r + 10) mu -= 0.03 * 0.4 / 10;
    S.friction.push_back(mu);
    double ff = 1e-7 * std::sin(0.3 * double(t));
    for (const auto& e : ev)
      if (t >= e.row + 2 && t < e.row + 8)
        ff += 50 * V0; // within one P travel time (7.2 us) + tolerance
    S.ff_vx.push_back(ff);
    S.ff_vy.push_back(0);
    for (std::size_t n = 0; n < ns; ++n) {
      const double x = 0.5e-3 + double(n) * s;
      double vt = V0 / 2, vb = V0 / 2;
      for (const auto& e : ev)
        if (t >= e.row && t < e.row + 20) {
          const double a = A * std::sin(M_PI * (double(t - e.row) + 0.5) / 20);
          const double xt = (x - e.xT) / s, xb = (x - e.xT - e.dn * s) / s;
          vt += a * std::exp(-xt * xt / 8);
          vb -= a * std::exp(-xb * xb / 8);
        }
      S.top_vx.push_back(vt + noise());
      S.bot_vx.push_back(vb + noise());
      S.top_vy.push_back(0);
      S.bot_vy.push_back(0);
      S.top_x.push_back(x);
      S.bot_x.push_back(x);
    }
  }
  write_sensors_h5((d / "sensors.h5").string(), S);
  // Frames: 40 x 4 grains of 0.6 mm (H = 2.4 mm, L = 24 mm), a staircase
  // chain from (10, 0) up to (12, 3): r_G = (10.5 - 12.5) 0.6 / 2.4 = -0.5.
  synth::Lattice L = synth::lattice(40, 4, 0.6e-3, 0.05e6);
  for (auto [i, j] : {std::pair{10, 0}, {10, 1}, {11, 1}, {11, 2}, {12, 2}, {12, 3}})
    L.load_grain(i, j, 1e6);
  for (int j = 1; j <= 2; ++j)
    L.load_grain(30, j, 1e6);
  FrameMesh m;
  Frame f;
  synth::lattice_frames(L, m, f);
  std::vector<Frame> frames(3, f);
  for (int k = 0; k < 3; ++k)
    frames[std::size_t(k)].time = 0.005 + 0.01 * k;
  write_frames_h5((d / "frames.h5").string(), m, frames, kScene);
  return d.string();
}
} // namespace

TEST_CASE("analyze: planted answers come out in summary.json and the tables",
          "[postproc][pipeline]") {
  const std::string d = make_run("pipeline");
  AnalyzeParams p;
  p.plots = false;
  p.renders = false;
  AnalyzeResult r = analyze_run(d, p);
  const auto J = nlohmann::json::parse(r.summary_json);
  INFO(r.summary_json);
  CHECK(J["warnings"].size() ==
        5); // friction_upper/lower, shear, normal force, layer thickness absent; nothing else
  CHECK(J["stick_slip_events"] == 3);
  CHECK(J["max_drop_rel"].get<double>() == Approx(0.03).margin(0.002));
  CHECK(J["dipole_events"] == 3);
  CHECK(J["small_events"] == 3);
  CHECK(J["tether_events"] == 3);
  // The noise of D: (uniform 1e-3 V0 on each side) / 2 ... a robust sd near 4e-4 V0.
  CHECK(J["D_noise_over_V0"].get<double>() == Approx(0.41e-3).epsilon(0.2));
  CHECK(J["event_threshold_over_V0"].get<double>() ==
        Approx(5 * J["D_noise_over_V0"].get<double>()));
  // r_F = s dn / H = 0.1 dn: 0.4, 0.6, -0.2, under both pairings (the
  // sensors do not drift here), by the estimator and by the cross-correlation.
  CHECK(J["r_F_mean"].get<double>() == Approx((0.4 + 0.6 - 0.2) / 3).margin(0.01));
  CHECK(J["r_F_positive_share"].get<double>() == Approx(2.0 / 3));
  for (const char* m : {"drift_corrected", "index"}) {
    INFO(m);
    const auto& o = J["r_F"][m];
    CHECK(o["tether_events"] == 3);
    CHECK(o["r_F_mean"].get<double>() == Approx((0.4 + 0.6 - 0.2) / 3).margin(0.01));
    CHECK(o["r_F_mean_widened"].get<double>() == Approx(o["r_F_mean"].get<double>()).margin(0.01));
    CHECK(o["xcorr_r_F_mean"].get<double>() == Approx((0.4 + 0.6 - 0.2) / 3).margin(0.02));
    CHECK(o["domain_margin_spacings"] == 10); // H / s
  }
  // One chain seen in 3 frames is one distinct chain.
  CHECK(J["isolated_chains"] == 1);
  CHECK(J["isolated_chain_observations"] == 3);
  CHECK(J["chain_frames_seen_median"].get<double>() == 3);
  CHECK(J["chain_lifetime_median_s"].get<double>() == Approx(0.02));
  CHECK(J["r_G_mean"].get<double>() == Approx(-0.5).margin(1e-9));
  CHECK(J["b_value"].is_null());
  CHECK(J["b_value_status"].get<std::string>().rfind("not enough events: 3 events", 0) == 0);
  CHECK(J["farfield_match_rate_chance"]["p95"].get<double>() < 0.5);
  CHECK(J["run_in_end_s"].get<double>() ==
        Approx(1e-3).margin(1e-9)); // no run-in: mu starts at its level
  CHECK(J["chains_per_length"].get<double>() ==
        Approx(2 / 24e-3)); // 2 strands at mid-height in 24 mm
  CHECK(J["farfield_match_rate"].get<double>() == Approx(1.0));
  CHECK(J["farfield_arrivals"] == 3);
  CHECK(J["ae_events"] == 3);
  CHECK_FALSE(J["b_value_reliable"].get<bool>());
  CHECK(J["vbar_top_over_V0"].get<double>() == Approx(0.5).margin(0.2));
  // Stick phases: V0/2 on both faces plus the three dipole events (each
  // +-A sin over 20 rows, Gaussian across the sensors), which lie outside the
  // 3 % drops; the drops (11 rows each, peak to trough) are left out.
  {
    const double s = 0.24e-3, A = 50.0; // in V0
    const double xT[3] = {6e-3, 12e-3, 18e-3};
    double sum = 0; // sum over the events' rows and sensors of the T pulse / V0
    for (double xc : xT)
      for (int k = 0; k < 20; ++k)
        for (int n = 0; n < 80; ++n) {
          const double xt = (0.5e-3 + n * s - xc) / s;
          sum += A * std::sin(M_PI * (k + 0.5) / 20) * std::exp(-xt * xt / 8);
        }
    const double excess = sum / 80 / (2900 - 3 * 11);
    CHECK(J["vbar_top_stick_over_V0"].get<double>() == Approx(0.5 + excess).margin(1e-3));
    CHECK(J["vbar_bottom_stick_over_V0"].get<double>() == Approx(0.5 - excess).margin(1e-3));
    CHECK(J["layer_shear_rate_stick_over_V0"].get<double>() == Approx(2 * excess).margin(2e-3));
  }
  CHECK(J["stick_samples"] == 2900 - 3 * 11);
  CHECK(J["stick_slip_events_5pct"] == 0);
  for (const char* f : {"friction.csv",
                        "stick_slip.csv",
                        "loading.csv",
                        "dipole_spectrum.csv",
                        "dipole.h5",
                        "events.csv",
                        "rF_pdf.csv",
                        "chains.csv",
                        "chains_frames.csv",
                        "chain_elements.csv",
                        "sigma_spectrum.csv",
                        "rG_pdf.csv",
                        "ae_catalogue.csv",
                        "gr.csv",
                        "xcorr_D_farfield.csv",
                        "summary.json",
                        "events_index.csv",
                        "rF_index_pdf.csv",
                        "rF_xcorr.csv",
                        "chain_tracks.csv"})
    CHECK(fs::exists(fs::path(d) / "analysis" / f));
  std::ifstream ev(fs::path(d) / "analysis" / "events.csv");
  std::string header;
  std::getline(ev, header);
  CHECK(header.rfind("id,t_start,t_end,duration", 0) == 0);
}

TEST_CASE("analyze: plots from the tables through Debian's python", "[postproc][pipeline]") {
  const std::string d = make_run("pipeline_plots");
  AnalyzeParams p;
  p.renders = true;
  AnalyzeResult r = analyze_run(d, p);
  INFO(r.summary_json);
  CHECK(r.plots_ok);
  for (const char* f : {"fig1_particles.png", "fig2_friction.png", "fig3_dipole.png",
                        "fig4_event.png", "fig5_pdfs.png", "fig6b_chains.png",
                        "fig6b_chains_render.png", "fig6a_sigma1.png", "ae_gutenberg_richter.png"})
    CHECK(fs::exists(fs::path(d) / "figures" / f));
}

TEST_CASE("analyze: bad run directories give clear errors", "[postproc][pipeline]") {
  const fs::path d = fs::path(GOUGE_BINARY_DIR) / "test-out" / "postproc" / "bad_run";
  fs::remove_all(d);
  fs::create_directories(d);
  CHECK_THROWS_WITH(analyze_run(d.string()),
                    Catch::Contains("sensors.h5") && Catch::Contains("does not exist"));
  CHECK_THROWS_AS(analyze_run((d / "nope").string()), InputError);
  // The scene says 80 pairs, the file holds 40.
  const std::string m = make_run("bad_count", 40);
  CHECK_THROWS_WITH(analyze_run(m),
                    Catch::Contains("sensor count mismatch") && Catch::Contains("declares 80"));
  // A run killed mid-way: /friction is 900 samples short of the sensor rows,
  // and the last frame was cut short. The analysis uses what is complete.
  const std::string killed = make_run("killed");
  // Keep the real friction series but shorten it: read, cut, rewrite.
  {
    SensorData S = read_sensors(killed + "/sensors.h5");
    S.friction.resize(2100);
    write_sensors_h5(killed + "/sensors.h5", S);
    synth::replace_dataset(killed + "/frames.h5",
                           gouge::layout::in_frame(2, gouge::layout::frames::velocity), 3, 0);
    AnalyzeParams q;
    q.plots = false;
    q.renders = false;
    const auto K = nlohmann::json::parse(analyze_run(killed, q).summary_json);
    CHECK(K["samples"] == 2100);
    CHECK(K["stick_slip_events"] == 2); // the third drop (row 2200) is past the cut
    CHECK(K["dipole_events"] == 2);
    CHECK(K["chain_frames"] == 2);
    CHECK(K["warnings"].dump().find("interrupted") != std::string::npos);
    CHECK(K["warnings"].dump().find("000002") != std::string::npos);
  }
  // Without frames.h5 the sensor analyses still run; the chains are reported missing.
  const std::string nf = make_run("no_frames");
  fs::remove(fs::path(nf) / "frames.h5");
  AnalyzeParams p;
  p.plots = false;
  const auto J = nlohmann::json::parse(analyze_run(nf, p).summary_json);
  CHECK(J["stick_slip_events"] == 3);
  CHECK(J["chain_frames"] == 0);
  CHECK(J["warnings"].dump().find("no frames.h5") != std::string::npos);
}
