// `gouge analyze DIR`, `gouge export DIR`, `gouge render DIR`: thin wrappers
// over gouge_postproc (postproc/README.md). Bad input (missing directory or
// files, no frames, mismatched sensors, bad options) throws InputError, which
// main.cpp maps to exit code 2.
#include "commands.hpp"

#include "gouge/layout/layout.hpp"
#include "gouge/postproc/analyze.hpp"
#include "gouge/postproc/export.hpp"
#include "gouge/postproc/render.hpp"
#include "gouge/postproc/run.hpp"
#include "gouge/postproc/xdmf.hpp"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <sstream>

namespace gouge::app {
namespace {
namespace fs = std::filesystem;
using postproc::InputError;

void need_dir(const std::string& dir) {
  if (!fs::is_directory(dir)) throw InputError("run directory '" + dir + "' does not exist");
}

// The headline numbers of summary.json, next to the paper's where it gives one
// (Gao et al. 2019: Fig. 3a for the D spectrum, Fig. 3b for the largest drop,
// Fig. 5 for the r_F and r_G distributions; the paper states no mean friction,
// event counts, chain density, match rate or b-value).
void print_headline(const std::string& summary_json) {
  const nlohmann::json J = nlohmann::json::parse(summary_json);
  auto fmt = [](const nlohmann::json& v, const char* f) {
    char b[64];
    if (!v.is_number()) return std::string("n/a");
    std::snprintf(b, sizeof b, f, v.get<double>());
    return std::string(b);
  };
  auto num = [&](const char* k, const char* f) {
    return J.contains(k) ? fmt(J[k], f) : std::string("n/a");
  };
  // A key of a nested object (e.g. r_F.index.r_F_mean); n/a when absent.
  auto sub = [&](const char* o, const char* k, const char* f, const char* k2 = nullptr) {
    if (!J.contains(o) || !J[o].is_object() || !J[o].contains(k)) return std::string("n/a");
    const nlohmann::json& v = J[o][k];
    if (k2) return v.is_object() && v.contains(k2) ? fmt(v[k2], f) : std::string("n/a");
    return fmt(v, f);
  };
  auto row = [](const char* what, const std::string& ours, const char* paper) {
    std::printf("  %-46s %-30s %s\n", what, ours.c_str(), paper);
  };
  std::printf(
      "headline numbers (summary.json)               this run                       paper\n");
  const bool reached = J.contains("plateau_reached") && J["plateau_reached"].is_boolean() &&
                       J["plateau_reached"].get<bool>();
  row("run-in ends at t [s] (plateau reached?)",
      num("run_in_end_s", "%.4g") + (reached ? " (yes)" : " (no: mu still rising)"), "-");
  row("mean friction mu: plateau, run-in",
      num("mean_mu", "%.3f") + ", " + num("mean_mu_run_in", "%.3f"), "-");
  row("mu noise per sample / mu (plateau)", num("mu_noise_rel", "%.2g"), "-");
  row("drops >= threshold: plateau, run-in",
      num("stick_slip_events", "%.0f") + ", " + num("stick_slip_events_run_in", "%.0f"),
      "many; largest ~0.2");
  row("largest Delta mu/mu (plateau)", num("max_drop_rel", "%.3f"), "~0.2 (Fig. 3b)");
  row("mean normal stress / N (shear stage)", num("normal_stress_over_N", "%.4f"), "1");
  row("Vbar_T / V0, Vbar_B / V0 (shear-stage mean)",
      num("vbar_top_over_V0", "%.3f") + ", " + num("vbar_bottom_over_V0", "%.3f"),
      "~0.5, ~0.5 background");
  row("Vbar_T / V0, Vbar_B / V0 in stick (samples)",
      num("vbar_top_stick_over_V0", "%.3f") + ", " + num("vbar_bottom_stick_over_V0", "%.3f") +
          " (" + num("stick_samples", "%.0f") + ")",
      "~0.5, ~0.5 (away from events)");
  row("layer shear rate / V0: stick, slip, run-in",
      num("layer_shear_rate_stick_over_V0", "%.2f") + ", " +
          num("layer_shear_rate_slip_over_V0", "%.2f") + ", " +
          num("layer_shear_rate_run_in_over_V0", "%.2f"),
      "~0 in stick (both faces ~V0/2)");
  row("grain contacts sliding: stick, slip, run-in",
      num("grain_contact_sliding_fraction_stick", "%.3f") + ", " +
          num("grain_contact_sliding_fraction_slip", "%.3f") + ", " +
          num("grain_contact_sliding_fraction_run_in", "%.3f"),
      "-");
  row("drops >= 5 % (shear stage)", num("stick_slip_events_5pct", "%.0f"),
      "repeated large events (~0.2)");
  row("sample interval / grain transit time t_s", num("sample_interval_over_ts", "%.3g"), "-");
  row("noise of D / V0; event threshold / V0",
      num("D_noise_over_V0", "%.3g") + "; " + num("event_threshold_over_V0", "%.3g"), "-");
  row("dipole events: all, small, large",
      num("dipole_events", "%.0f") + ", " + num("small_events", "%.0f") + ", " +
          num("large_events", "%.0f"),
      "-");
  row("small events: median duration / t_s", num("small_event_duration_median_over_ts", "%.3g"),
      "~3 ms, ~20 sensors");
  for (const char* m : {"drift_corrected", "index"}) {
    const std::string title = std::string("r_F ") + m + ": mean, sd (n)";
    row(title.c_str(),
        sub("r_F", m, "%.2f", "r_F_mean") + ", " + sub("r_F", m, "%.2f", "r_F_sd") + " (" +
            sub("r_F", m, "%.0f", "tether_events") + ")",
        "mean ~0.5, both signs (Fig. 5)");
    const std::string t2 = std::string("  xcorr check: mean, stack; widened; bound");
    const bool interior = J.contains("r_F") && J["r_F"].contains(m) &&
                          J["r_F"][m].value("xcorr_stack_interior", false);
    row(t2.c_str(),
        sub("r_F", m, "%.2f", "xcorr_r_F_mean") + ", " + sub("r_F", m, "%.2f", "xcorr_stack_r_F") +
            (interior ? "" : " (edge: no peak)") + "; " +
            sub("r_F", m, "%.2f", "r_F_mean_widened") + "; " +
            sub("r_F", m, "%.2f", "r_F_resolvable"),
        "-");
  }
  row("distinct isolated chains (frame observations)",
      num("isolated_chains", "%.0f") + " (" + num("isolated_chain_observations", "%.0f") + ")",
      "-");
  row("r_G over chains: mean, sd", num("r_G_mean", "%.2f") + ", " + num("r_G_sd", "%.2f"),
      "mostly > 0, like r_F (Fig. 5)");
  row("chain lifetime median [s]", num("chain_lifetime_median_s", "%.3g"), "-");
  row("chain threshold [Pa] (/ N)",
      num("chain_threshold_pa", "%.3g") + " (" + num("chain_threshold_over_N", "%.3g") + ")",
      "0.4 MPa (~14 N)");
  row("chains per metre (mid-layer strands)", num("chains_per_length", "%.1f"), "-");
  row("far-field arrivals, match rate (chance, p95)",
      num("farfield_arrivals", "%.0f") + ", " + num("farfield_match_rate", "%.2f") + " (" +
          sub("farfield_match_rate_chance", "mean", "%.2f") + ", " +
          sub("farfield_match_rate_chance", "p95", "%.2f") + ")",
      "-");
  row("xcorr max|D| vs far field (chance p95)",
      num("xcorr_D_farfield_best", "%.2f") + " (" + sub("xcorr_D_farfield_chance", "p95", "%.2f") +
          ")",
      "-");
  // The representation theorem (docs/farfield.md): exact from the face
  // forces, and from the dipole field alone (the paper's reading, Fig. S4).
  const bool ff_ok = J.contains("farfield_prediction_status") &&
                     J["farfield_prediction_status"].is_string() &&
                     J["farfield_prediction_status"].get<std::string>() == "ok";
  row("far field = G * face forces: xcorr, energy error",
      ff_ok ? num("farfield_prediction_xcorr", "%.3f") + ", " +
                  num("farfield_prediction_energy_error", "%.3g")
            : std::string("n/a (") +
                  (J.contains("farfield_prediction_status") &&
                           J["farfield_prediction_status"].is_string()
                       ? J["farfield_prediction_status"].get<std::string>()
                       : std::string("not computed")) +
                  ")",
      "-");
  row("far field from D alone: xcorr, energy explained",
      ff_ok ? num("farfield_dipole_xcorr", "%.2f") + ", " +
                  num("farfield_dipole_energy_fraction", "%.2f") + " (median of " +
                  num("farfield_prediction_events", "%.0f") + " events)"
            : std::string("n/a"),
      "the far field follows D (representation theorem)");
  row("xcorr chain failures vs D (chance p95)",
      num("xcorr_chains_D_best", "%.2f") + " (" + sub("xcorr_chains_D_chance", "p95", "%.2f") + ")",
      "-");
  auto bval = [&](const char* k, const char* ks, const char* kst) {
    if (J.contains(kst) && J[kst].is_string() && J[kst].get<std::string>() != "ok")
      return J[kst].get<std::string>();
    return num(k, "%.2f") + " +- " + num(ks, "%.2f");
  };
  row("b-value, far-field AE catalogue", bval("b_value", "b_value_sigma", "b_value_status"), "-");
  row("b-value, dipole events",
      bval("b_value_dipole", "b_value_dipole_sigma", "b_value_dipole_status"), "-");
}
} // namespace

void add_analyze(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "analyze", "analyse a run: DIR/analysis/*.csv, summary.json, DIR/figures/*.png");
  static std::string dir;
  static postproc::AnalyzeParams p;
  static bool no_plots = false, no_render = false, brief = false;
  cmd->add_option("dir", dir, "run directory (holds sensors.h5, frames.h5)")->required();
  cmd->add_option("--min-drop", p.stick_slip.min_drop, "stick-slip threshold on Delta mu / mu [-]")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1.0))
      ->check(finite_number());
  cmd->add_option("--event-threshold", p.event_threshold_v0,
                  "dipole event threshold, |D| in units of V0 [-] (default: from the noise of D)")
      ->check(positive_number());
  cmd->add_option("--event-sigma", p.event_threshold_sigma,
                  "dipole event threshold as a multiple of the robust noise of D [-]")
      ->capture_default_str()
      ->check(positive_number());
  cmd->add_option("--chain-threshold", p.chains.threshold, "stress-chain threshold [Pa]")
      ->capture_default_str()
      ->check(positive_number());
  cmd->add_option("--chain-threshold-n", p.chains.threshold_over_N,
                  "stress-chain threshold as a multiple of the normal stress N (overrides "
                  "--chain-threshold)")
      ->check(positive_number());
  cmd->add_option("--every", p.frame_every, "analyse chains on every K-th frame")
      ->capture_default_str()
      ->check(positive_number());
  cmd->add_flag("--no-plots", no_plots, "tables only, no matplotlib figures");
  cmd->add_flag("--no-render", no_render, "no VTK images");
  cmd->add_flag("--brief", brief,
                "print the headline numbers next to the paper's instead of the whole summary");
  cmd->callback([&action] {
    action = [] {
      need_dir(dir);
      p.plots = !no_plots;
      p.renders = !no_render;
      const postproc::AnalyzeResult r = postproc::analyze_run(dir, p);
      for (const auto& w : r.warnings)
        std::fprintf(stderr, "gouge analyze: warning: %s\n", w.c_str());
      if (brief)
        print_headline(r.summary_json);
      else
        std::printf("%s\n", r.summary_json.c_str());
      std::printf("tables in %s/analysis/\n", dir.c_str());
      for (const auto& f : r.figures)
        std::printf("figure  %s\n", f.c_str());
      return int(ok);
    };
  });
}

void add_export(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "export", "write DIR/vtu/frame_NNNNN.vtu, contacts_NNNNNN.vtu, fields.pvd and contacts.pvd "
                "for ParaView (--xdmf: DIR/frames.xmf and contacts.xmf instead)");
  static std::string dir;
  static postproc::ExportParams p;
  static bool xdmf = false;
  cmd->add_flag("--xdmf", xdmf,
                "write DIR/frames.xmf and DIR/contacts.xmf over frames.h5 instead of VTU files; "
                "what a run of an older gouge lacks goes into DIR/xdmf.h5");
  cmd->add_option("dir", dir, "run directory (holds frames.h5)")->required();
  cmd->add_option("--every", p.every, "export every K-th frame")
      ->capture_default_str()
      ->check(positive_number());
  cmd->add_option("--chain-threshold", p.chains.threshold,
                  "stress-chain threshold for chain_id [Pa]")
      ->capture_default_str()
      ->check(positive_number());
  cmd->callback([&action] {
    action = [] {
      need_dir(dir);
      if (xdmf) {
        postproc::XdmfParams xp;
        xp.copy_missing = true;
        const postproc::XdmfSummary x = postproc::write_xdmf(dir, xp);
        for (const auto& w : x.warnings)
          std::fprintf(stderr, "gouge export: warning: %s\n", w.c_str());
        std::printf("wrote %s/%s and %s/%s: %zu frames", dir.c_str(), layout::kFramesXdmf,
                    dir.c_str(), layout::kContactsXdmf, x.frames);
        if (x.chain_frames) std::printf(", stress chains of %zu", x.chain_frames);
        if (x.copied_frames)
          std::printf("; copied into %s/%s (frames.h5 lacks them): displacement, velocity as "
                      "3-vectors and the contact network of %zu frames, %.3g MB\n",
                      dir.c_str(), layout::kXdmfSideFile, x.copied_frames,
                      double(x.copied_bytes) / 1e6);
        else
          std::printf("; nothing copied (every dataset is referenced in frames.h5)\n");
        return int(ok);
      }
      const postproc::ExportSummary s = postproc::export_run(dir, p);
      for (const auto& w : s.warnings)
        std::fprintf(stderr, "gouge export: warning: %s\n", w.c_str());
      std::printf("wrote %zu frames to %s/vtu/, %s/fields.pvd and %s/contacts.pvd\n", s.frames,
                  dir.c_str(), dir.c_str(), dir.c_str());
      return int(ok);
    };
  });
}

void add_render(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "render", "draw a frame headless with VTK (starts its own Xvfb without DISPLAY)");
  static std::string dir, out, window;
  static long frame = -1;
  static postproc::RenderParams p;
  static std::size_t movie_every = 0;
  cmd->add_option("dir", dir, "run directory (holds frames.h5)")->required();
  cmd->add_option("--frame", frame, "frame number in frames.h5 (default: the last complete one)");
  cmd->add_option("--field", p.field,
                  "sigma1 | chains | particles | velocity | contacts (the contact network, line "
                  "width proportional to |F_n| / the frame's median |F_n|)")
      ->capture_default_str()
      ->check(CLI::IsMember({"sigma1", "chains", "particles", "velocity", "contacts"}));
  cmd->add_option("-o,--out", out,
                  "PNG file (default DIR/figures/FIELD_NNNNN.png); with --movie, a directory");
  cmd->add_option("--window", window, "zoom on x0,x1 [m]");
  cmd->add_option("--width", p.width, "image width [px]")
      ->capture_default_str()
      ->check(CLI::Range(16, 8000));
  cmd->add_option("--height", p.height, "image height [px] (default: from the view's aspect)")
      ->check(CLI::Range(16, 8000));
  cmd->add_option("--chain-threshold", p.chains.threshold, "stress-chain threshold [Pa]")
      ->capture_default_str()
      ->check(positive_number());
  cmd->add_option("--movie", movie_every,
                  "movie frames: render every K-th frame into DIR/figures/movie/ (or -o DIR)")
      ->check(positive_number());
  cmd->callback([&action] {
    action = [] {
      need_dir(dir);
      if (!window.empty()) {
        std::istringstream s(window);
        char comma = 0;
        if (!(s >> p.x0 >> comma >> p.x1) || comma != ',' || !(p.x1 > p.x0))
          throw InputError("--window wants x0,x1 in metres with x1 > x0, got '" + window + "'");
        p.window = true;
      }
      postproc::FramesFile ff(dir + "/" + layout::kFramesFile);
      for (const auto& w : ff.warnings())
        std::fprintf(stderr, "gouge render: warning: %s\n", w.c_str());
      if (ff.size() == 0)
        throw InputError("'" + dir + "/frames.h5' holds no complete frame to render");
      const postproc::RunInfo info = postproc::run_info(ff.scene_toml());
      p.period = info.period();
      p.layer_thickness = info.H;
      p.chains.layer_thickness = info.H;
      p.chains.period = info.period();
      p.chains.normal_stress = info.normal_stress;
      std::vector<std::size_t> which;
      if (movie_every > 0) {
        for (std::size_t i = 0; i < ff.size(); i += movie_every)
          which.push_back(i);
      } else {
        const long i = frame < 0 ? long(ff.size()) - 1 : ff.index_of_number(frame);
        if (i < 0)
          throw InputError("frame " + std::to_string(frame) + " is not in '" + dir +
                           "/frames.h5' (complete frames: 0.." +
                           std::to_string(ff.number(ff.size() - 1)) + ")");
        which.push_back(std::size_t(i));
      }
      postproc::XServer xs;
      for (std::size_t i : which) {
        const postproc::Frame f = ff.read(i);
        char name[64];
        std::snprintf(name, sizeof name, "%s_%05ld.png", p.field.c_str(), ff.number(i));
        std::string png;
        if (movie_every > 0) {
          const fs::path d = out.empty() ? fs::path(dir) / "figures" / "movie" : fs::path(out);
          fs::create_directories(d);
          png = (d / name).string();
        } else if (out.empty()) {
          fs::create_directories(fs::path(dir) / "figures");
          png = (fs::path(dir) / "figures" / name).string();
        } else {
          png = out;
        }
        char title[96];
        std::snprintf(title, sizeof title, "%s, frame %ld, t = %.6g s", p.field.c_str(),
                      ff.number(i), f.time);
        p.title = title;
        postproc::render_frame(ff.mesh(), f, p, png);
        std::printf("wrote %s\n", png.c_str());
      }
      return int(ok);
    };
  });
}

} // namespace gouge::app
