// The analysis pipeline of `gouge analyze` (analyze.hpp; layouts in README).
#include "gouge/postproc/analyze.hpp"
#include "gouge/layout/layout.hpp"
#include "gouge/postproc/ae.hpp"
#include "gouge/postproc/common.hpp"
#include "gouge/postproc/farfield.hpp"
#include "gouge/postproc/io.hpp"
#include "gouge/postproc/render.hpp"
#include "gouge/postproc/run.hpp"
#include "gouge/postproc/xdmf.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

namespace gouge::postproc {
namespace {
namespace fs = std::filesystem;
const double nan = std::numeric_limits<double>::quiet_NaN();

// Tables whose write failed (path: reason). A destructor cannot throw, so a
// Csv records its failure here and analyze_run refuses to publish the tables.
std::vector<std::string> g_write_failures;

// A CSV table: header once, then rows of numbers (%.10g; NaN as "nan") or text.
class Csv {
public:
  Csv(const std::string& path, const std::string& header) : path_(path), o_(path) {
    if (!o_) throw std::runtime_error("cannot write '" + path + "': " + std::strerror(errno));
    o_ << header << "\n";
  }
  Csv& operator<<(double v) {
    sep();
    if (std::isfinite(v)) {
      char b[32];
      std::snprintf(b, sizeof b, "%.10g", v);
      o_ << b;
    } else {
      o_ << "nan";
    }
    return *this;
  }
  Csv& operator<<(const std::string& s) {
    sep();
    o_ << s;
    return *this;
  }
  void end() {
    o_ << "\n";
    first_ = true;
  }
  ~Csv() {
    o_.flush();
    if (!o_) g_write_failures.push_back("'" + path_ + "': " + std::strerror(errno));
  }

private:
  void sep() {
    if (!first_) o_ << ",";
    first_ = false;
  }
  std::string path_;
  std::ofstream o_;
  bool first_ = true;
};

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return nan;
  std::nth_element(v.begin(), v.begin() + long(v.size() / 2), v.end());
  return v[v.size() / 2];
}

void write_hist(const std::string& path, const Histogram& h) {
  Csv c(path, "lo,hi,count,density");
  for (std::size_t k = 0; k + 1 < h.edges.size(); ++k) {
    c << h.edges[k] << h.edges[k + 1] << h.counts[k] << h.density[k];
    c.end();
  }
}

Histogram symmetric_pdf(const std::vector<double>& v, std::size_t bins) {
  double m = 0;
  for (double x : v)
    if (std::isfinite(x)) m = std::max(m, std::fabs(x));
  if (!(m > 0)) m = 1;
  return histogram_linear(v, bins, -1.05 * m, 1.05 * m);
}

void write_gr(const std::string& path, const std::vector<double>& M, const BValue& b) {
  std::vector<double> s(M);
  std::sort(s.begin(), s.end(), std::greater<double>());
  Csv c(path, "magnitude,count_at_or_above,fit");
  for (std::size_t i = 0; i < s.size(); ++i) {
    c << s[i] << double(i + 1) << (std::isfinite(b.b) ? std::pow(10.0, b.a - b.b * s[i]) : nan);
    c.end();
  }
}
} // namespace

AnalyzeResult analyze_run(const std::string& dir, const AnalyzeParams& p) {
  AnalyzeResult res;
  auto warn = [&](const std::string& w) { res.warnings.push_back(w); };
  if (!fs::is_directory(dir)) throw InputError("'" + dir + "' is not a directory");
  // Scene first (for the declared sensor count), then the sensors themselves.
  SensorData S;
  {
    SensorData probe = read_sensors(dir + "/" + layout::kSensorsFile);
    const RunInfo pi = run_info(probe.scene_toml);
    if (pi.sensors > 0 && !probe.scene_toml.empty() && std::size_t(pi.sensors) != probe.ns)
      throw InputError("sensor count mismatch: '" + dir + "/sensors.h5' has " +
                       std::to_string(probe.ns) + " sensor pairs but its scene declares " +
                       std::to_string(pi.sensors));
    S = std::move(probe);
  }
  for (auto& w : S.warnings)
    warn("sensors.h5: " + w);
  const RunInfo info = run_info(S.scene_toml);
  for (auto& w : info.warnings)
    warn(w);
  const double V0 = info.V0 > 0 ? info.V0 : 1.0, H = info.H, L = info.period();
  const double Lx = info.L > 0 ? info.L : 1.0, ts = info.transit_time();
  // The tables are written into analysis.partial/ and renamed to analysis/
  // only when every one of them was written: a failure (a full disk, an
  // error in a step) never leaves a half-written analysis/ that looks whole,
  // and keeps the previous one.
  const fs::path A_final = fs::path(dir) / "analysis";
  const fs::path A = fs::path(dir) / "analysis.partial";
  fs::remove_all(A);
  fs::create_directories(A);
  struct Staging {
    fs::path p;
    bool published = false;
    ~Staging() {
      std::error_code ec;
      if (!published) fs::remove_all(p, ec);
    }
  } staging{A};
  g_write_failures.clear();
  nlohmann::ordered_json J;
  J["run_dir"] = dir;
  // sensors.h5's `complete` attribute: false for a run that was stopped (the
  // numbers below describe the part it holds), null for files without it.
  if (S.complete >= 0)
    J["run_complete"] = S.complete == 1;
  else
    J["run_complete"] = nullptr;
  J["samples"] = S.nt;
  J["sensor_pairs"] = S.ns;

  // ---- 0. shear-stage rows ---------------------------------------------------
  std::size_t i0 = 0;
  bool any_shear = false;
  for (std::size_t i = 0; i < S.stage.size(); ++i)
    if (S.stage[i] >= 1) {
      i0 = i;
      any_shear = true;
      break;
    }
  if (!S.stage.empty() && !any_shear)
    warn("no shear-stage sample (stage 1): analysing the consolidation samples");
  const std::size_t nt = S.nt - i0, ns = S.ns;
  if (nt < 2)
    throw InputError("'" + dir +
                     "/sensors.h5' holds fewer than 2 shear samples: nothing to analyse");
  std::vector<double> t(S.time.begin() + long(i0), S.time.begin() + long(S.nt));
  std::vector<double> mu(S.friction.begin() + long(i0), S.friction.begin() + long(S.nt));
  const double dt = (t.back() - t.front()) / double(nt - 1);
  {
    double m = 0;
    for (double v : mu)
      m += v;
    m /= double(nt);
    if (m < 0)
      warn("friction is negative on average (" + std::to_string(m) + "): solver sign convention?");
    if (std::fabs(m) < 0.05)
      warn("mean friction " + std::to_string(m) +
           " is near zero: relative drops Delta mu / mu are not meaningful");
  }

  // ---- 1. friction and mean sensor velocities --------------------------------
  std::vector<double> vT(nt, 0), vB(nt, 0), u(nt, 0);
  for (std::size_t k = 0; k < nt; ++k) {
    for (std::size_t n = 0; n < ns; ++n) {
      vT[k] += S.top_vx[(i0 + k) * ns + n];
      vB[k] += S.bot_vx[(i0 + k) * ns + n];
    }
    vT[k] /= double(ns);
    vB[k] /= double(ns);
    if (k) u[k] = u[k - 1] + 0.5 * (t[k] - t[k - 1]) * ((vT[k] - vB[k]) + (vT[k - 1] - vB[k - 1]));
  }
  {
    Csv c((A / "friction.csv").string(),
          "t,mu,vbar_top,vbar_bottom,vbar_top_over_V0,vbar_bottom_over_V0,slip");
    for (std::size_t k = 0; k < nt; ++k) {
      c << t[k] << mu[k] << vT[k] << vB[k] << vT[k] / V0 << vB[k] / V0 << u[k];
      c.end();
    }
  }
  // The whole shear stage gives the catalogue of every drop (the run-in's
  // included, for the event classes and the stick rows); mean mu, the
  // plateau catalogue and the loading slopes come from the plateau alone,
  // after the run-in, where mu no longer climbs.
  const FrictionAnalysis Fall = analyze_friction(t, mu, u, p.stick_slip);
  const Plateau PL = find_plateau(t, mu, p.plateau);
  const std::size_t ipl = PL.i_start;
  auto tail_of = [&](const std::vector<double>& v) {
    return std::vector<double>(v.begin() + long(ipl), v.end());
  };
  const FrictionAnalysis F = analyze_friction(tail_of(t), tail_of(mu), tail_of(u), p.stick_slip);
  std::size_t run_in_drops = 0;
  for (const auto& e : Fall.events)
    if (e.i_start < ipl) ++run_in_drops;
  {
    Csv c((A / "stick_slip.csv").string(), "id,t_start,t_end,duration,duration_over_ts,mu_before,"
                                           "mu_after,drop_rel,slip,phase");
    std::size_t id = 0;
    for (const auto& e : Fall.events) // the run-in's drops, then the plateau's
      if (e.i_start < ipl) {
        c << double(id++) << e.t_start << e.t_end << e.duration << (ts > 0 ? e.duration / ts : nan)
          << e.mu_before << e.mu_after << e.drop_rel << e.slip << std::string("run_in");
        c.end();
      }
    for (const auto& e : F.events) {
      c << double(id++) << e.t_start << e.t_end << e.duration << (ts > 0 ? e.duration / ts : nan)
        << e.mu_before << e.mu_after << e.drop_rel << e.slip << std::string("plateau");
      c.end();
    }
    Csv l((A / "loading.csv").string(), "t_start,t_end,slope_per_s,slope_per_strain");
    for (const auto& s : F.loading) {
      l << s.t_start << s.t_end << s.slope << s.slope * H / V0;
      l.end();
    }
  }
  // Sample-to-sample noise of mu on the plateau: robust sd of the increments / sqrt 2.
  double mu_noise = nan;
  {
    std::vector<double> dm;
    for (std::size_t k = ipl + 1; k < nt; ++k)
      dm.push_back(mu[k] - mu[k - 1]);
    if (dm.size() >= 2) mu_noise = robust_sigma(dm) / std::sqrt(2.0);
  }
  double vT_mean, vT_sd, vB_mean, vB_sd;
  mean_sd(vT, vT_mean, vT_sd);
  mean_sd(vB, vB_mean, vB_sd);
  double mu_run_in = nan;
  if (ipl > 0) {
    mu_run_in = 0;
    for (std::size_t k = 0; k < ipl; ++k)
      mu_run_in += mu[k];
    mu_run_in /= double(ipl);
  }
  J["mean_mu"] = F.mean_mu;
  J["mean_mu_method"] = "mean over the plateau (after the run-in)";
  J["plateau_reached"] = PL.reached;
  J["run_in_end_s"] = PL.t_start;
  J["run_in_end_strain"] = (PL.t_start - t.front()) * V0 / (H > 0 ? H : 1.0);
  J["plateau_level"] = PL.level;
  J["plateau_noise"] = PL.noise;
  J["plateau_trend"] = PL.trend;
  J["mean_mu_run_in"] = mu_run_in;
  J["mean_mu_all"] = Fall.mean_mu;
  J["mu_noise"] = mu_noise;
  J["mu_noise_rel"] = mu_noise / F.mean_mu;
  J["stick_slip_threshold"] = p.stick_slip.min_drop;
  J["stick_slip_events"] = F.events.size();
  J["stick_slip_events_run_in"] = run_in_drops;
  J["max_drop_rel"] = F.max_drop_rel;
  J["max_drop_rel_all"] = Fall.max_drop_rel;
  J["loading_slope_per_s"] = F.mean_loading_slope;
  J["loading_slope_per_strain"] = F.mean_loading_slope * H / V0;
  J["vbar_top_over_V0"] = vT_mean / V0;
  J["vbar_bottom_over_V0"] = vB_mean / V0;
  // Stick phases (README "Stick phases"): the plateau's samples after the
  // drive's ramp and outside every drop of the whole-stage catalogue. The
  // paper's faces read ~V0/2 there, i.e. the layer does not shear: the mean
  // shear rate (V_T - V_B) / V0 per phase says whether it sticks or creeps.
  const double t_ramp_end =
      (S.shear_start_time >= 0 ? S.shear_start_time : t.front()) + std::max(0.0, info.ramp_time);
  const std::vector<Phase> phase = phase_labels(t, t_ramp_end, ipl, Fall.events);
  {
    const PhaseMeans st = phase_means(phase, Phase::stick, vT, vB);
    const PhaseMeans sl = phase_means(phase, Phase::slip, vT, vB);
    const PhaseMeans ri = phase_means(phase, Phase::run_in, vT, vB);
    J["vbar_top_stick_over_V0"] = st.v_top / V0;
    J["vbar_bottom_stick_over_V0"] = st.v_bottom / V0;
    J["stick_samples"] = st.samples;
    J["stick_fraction_of_plateau"] =
        st.samples + sl.samples ? double(st.samples) / double(st.samples + sl.samples) : nan;
    J["layer_shear_rate_stick_over_V0"] = st.shear_rate / V0;
    J["layer_shear_rate_slip_over_V0"] = sl.shear_rate / V0;
    J["layer_shear_rate_run_in_over_V0"] = ri.shear_rate / V0;
    J["stick_phase_method"] = "plateau samples after the drive ramp, outside every drop >= "
                              "stick_slip_threshold (peak to trough)";
  }
  J["stick_slip_events_5pct"] = count_drops(t, mu, 0.05, p.stick_slip);
  // The load edge's control: the mean normal force over the shear stage
  // against the target N L (the load control's aim: within 2 %).
  if (S.normal_force.size() >= i0 + nt && info.normal_stress > 0 && info.L > 0) {
    double sn = 0;
    for (std::size_t k = 0; k < nt; ++k)
      sn += S.normal_force[i0 + k];
    J["normal_stress_over_N"] = sn / double(nt) / (info.normal_stress * info.L);
  } else {
    J["normal_stress_over_N"] = nullptr;
  }

  // ---- 2. dipole field --------------------------------------------------------
  SensorGrid g;
  g.nt = nt;
  g.ns = ns;
  g.time = t;
  g.top_vx.assign(S.top_vx.begin() + long(i0 * ns), S.top_vx.end());
  g.bot_vx.assign(S.bot_vx.begin() + long(i0 * ns), S.bot_vx.end());
  g.top_x.assign(S.top_x.begin() + long(i0 * ns), S.top_x.end());
  g.bot_x.assign(S.bot_x.begin() + long(i0 * ns), S.bot_x.end());
  PairingParams pp;
  pp.period = L;
  pp.spacing = info.spacing;
  const DipoleField D = dipole_field(g, pp);
  // The paper's eq. 2 pairs T and B sensors by index n (each a material
  // point of its block). Giving both sides of sensor n the same fixed x (the
  // T sensor's first recorded x) makes the nearest-x pairing pair by index.
  SensorGrid gI = g;
  for (std::size_t k = 0; k < nt; ++k)
    for (std::size_t n = 0; n < ns; ++n)
      gI.top_x[k * ns + n] = gI.bot_x[k * ns + n] = S.top_x[n];
  const DipoleField DI = dipole_field(gI, pp);
  if (D.unpaired)
    warn(std::to_string(D.unpaired) + " of " + std::to_string(nt * ns) +
         " (t, n) points have no B sensor within 0.75 sensor spacings of their T sensor (drift "
         "past the window): "
         "left out");
  std::vector<double> absD(D.D.size());
  for (std::size_t i = 0; i < D.D.size(); ++i)
    absD[i] = std::fabs(D.D[i]);
  // Log bins over 9 decades below the largest |D| (round-off zeros and 1e-19 m/s noise are left
  // out).
  double absmax = 0;
  for (double v : absD)
    if (std::isfinite(v)) absmax = std::max(absmax, v);
  write_hist((A / "dipole_spectrum.csv").string(),
             absmax > 0 ? histogram_log(absD, p.spectrum_bins, 1e-9 * absmax, absmax)
                        : histogram_log(absD, p.spectrum_bins));
  const double edges[3] = {p.bands_v0[0] * V0, p.bands_v0[1] * V0, p.bands_v0[2] * V0};
  const std::vector<int8_t> band8 = dipole_bands(D.D, edges);
  std::vector<int32_t> band(band8.begin(), band8.end()), pair(D.pair);
  std::vector<double> edges_v(edges, edges + 3), xT(g.top_x);
  write_arrays_h5((A / "dipole.h5").string(), {{"/time", &t, nullptr, 0},
                                               {"/D", &D.D, nullptr, ns},
                                               {"/D_index", &DI.D, nullptr, ns},
                                               {"/v_top", &g.top_vx, nullptr, ns},
                                               {"/v_bottom", &g.bot_vx, nullptr, ns},
                                               {"/band", nullptr, &band, ns},
                                               {"/pair", nullptr, &pair, ns},
                                               {"/x_top", &xT, nullptr, ns},
                                               {"/band_edges", &edges_v, nullptr, 0}});
  std::vector<double> Dmax(nt, 0);
  for (std::size_t k = 0; k < nt; ++k)
    for (std::size_t n = 0; n < ns; ++n)
      if (std::isfinite(absD[k * ns + n])) Dmax[k] = std::max(Dmax[k], absD[k * ns + n]);
  double Dpeak = 0;
  for (double v : Dmax)
    Dpeak = std::max(Dpeak, v);
  J["D_max_over_V0"] = Dpeak / V0;
  J["D_median_over_V0"] = median(absD) / V0;
  J["band_edges_over_V0"] = {p.bands_v0[0], p.bands_v0[1], p.bands_v0[2]};

  // ---- 3. events and tether separation, under both pairings ---------------------
  // Stick rows (outside every drop of mu) give the noise of D.
  std::vector<uint8_t> stick_row(nt, 1);
  for (const auto& e : Fall.events)
    for (std::size_t k = e.i_start; k <= e.i_end && k < nt; ++k)
      stick_row[k] = 0;
  TetherParams tp = p.tether;
  if (!(tp.layer_thickness > 0)) tp.layer_thickness = H > 0 ? H : 1.0;
  if (!(tp.period > 0)) tp.period = L;
  const double s_sp = D.spacing > 0 ? D.spacing : 1.0;
  tp.margin = p.rF_margin > 0 ? p.rF_margin : int(std::ceil(tp.layer_thickness / s_sp - 1e-9));
  tp.noise_k = p.rF_noise_k;
  TetherParams tpw = tp;
  tpw.margin = int(std::ceil(p.rF_widen * tp.margin));
  tpw.xc_max_shift = tp.margin; // the same shifts, for comparable curves
  tp.xc_max_shift = tp.margin;
  const std::size_t min_sens =
      p.small_min_sensors > 0 ? p.small_min_sensors
                              : std::size_t(std::max(1.0, std::ceil(info.d_mean / s_sp - 1e-9)));
  EventParams ep = p.events;
  ep.min_rows = std::max<std::size_t>(
      ep.min_rows, ts > 0 && dt > 0
                       ? std::size_t(std::ceil(p.event_min_duration_ts * ts / dt - 1e-9))
                       : std::size_t(1));
  const int K = tp.margin;
  struct Method {
    const char* name = "";
    const char* file = "";
    std::vector<double> rF, rF_wide, rF_xc, dur, sens, dmu, offset, stack;
    std::vector<double> t_start, M; // every event: start time, log10(peak / V0)
    std::vector<DipoleEvent> ev;
    std::size_t small = 0, large = 0, other = 0;
    double noise = 0, threshold = 0, background = 0;
  };
  Method methods[2];
  methods[0].name = "drift_corrected";
  methods[0].file = "events.csv";
  methods[1].name = "index";
  methods[1].file = "events_index.csv";
  for (int mth = 0; mth < 2; ++mth) {
    Method& M = methods[mth];
    const SensorGrid& G = mth == 0 ? g : gI;
    const DipoleField& DF = mth == 0 ? D : DI;
    // Events are departures from the steady background: with blocks too stiff
    // to sit at V0/2 during stick, D rests near V0/2 instead of 0.
    M.background = p.subtract_background ? median(DF.D) : 0.0;
    if (!std::isfinite(M.background)) M.background = 0;
    DipoleField Dev = DF;
    for (double& v : Dev.D)
      v -= M.background;
    std::vector<double> quiet;
    for (std::size_t k = 0; k < nt; ++k)
      if (stick_row[k])
        for (std::size_t n = 0; n < ns; ++n)
          quiet.push_back(Dev.D[k * ns + n]);
    M.noise = robust_sigma(quiet);
    if (p.event_threshold_v0 > 0) {
      M.threshold = p.event_threshold_v0 * V0;
    } else if (M.noise > 0) {
      M.threshold = p.event_threshold_sigma * M.noise;
    } else {
      M.threshold = 1e-6 * V0;
      if (mth == 0)
        warn("D has no measurable noise (robust sd 0 over the stick rows): events are picked at "
             "1e-6 V0");
    }
    ep.threshold = M.threshold;
    M.ev = find_events(Dev, ep);
    M.stack.assign(std::size_t(2 * K + 1), 0.0);
    Csv c((A / M.file).string(),
          "id,t_start,t_end,duration,duration_over_ts,sensors,n_min,n_max,points,peak_D,peak_D_"
          "over_V0,t_peak,dmu_rel,class,tether_valid,n_T,n_B,delta_n,r_F,d_T,d_B,reason,r_F_"
          "widened,xc_delta_n,xc_r_F,xc_peak,used_T,used_B,index_offset");
    for (std::size_t k = 0; k < M.ev.size(); ++k) {
      const auto& e = M.ev[k];
      const Tether th = tether_separation(G, DF, e, tp);
      const Tether tw = tether_separation(G, DF, e, tpw);
      const double dur = t[e.t1] - t[e.t0] + dt;
      const std::size_t w0 = e.t0 > tp.pad ? e.t0 - tp.pad : 0;
      const double dmu = drop_in_window(mu, w0, std::min(nt - 1, e.t1 + tp.pad));
      // Large: a drop of mu of the large class inside the window, or the
      // window inside a catalogued stick-slip drop of that size (an event
      // during the slow part of a large drop is part of it, not a small one).
      const std::size_t w1 = std::min(nt - 1, e.t1 + tp.pad);
      bool in_large = dmu >= p.large_drop;
      for (const auto& d : Fall.events)
        if (d.drop_rel >= p.large_drop && d.i_start <= w1 && d.i_end >= w0) in_large = true;
      const char* cls = in_large                                               ? "large"
                        : e.sensors >= min_sens && e.sensors <= tp.max_sensors ? "small"
                                                                               : "other";
      // How far the B block has moved past the T block at the peak, in
      // spacings (mean over the sensors of x_T - x_B of the same index): the
      // offset that index pairing adds to Delta n.
      double off = 0;
      for (std::size_t n = 0; n < ns; ++n)
        off += min_image(g.top_x[e.t_peak * ns + n] - g.bot_x[e.t_peak * ns + n], L);
      off /= double(ns) * s_sp;
      const bool small = std::string(cls) == "small";
      M.small += small;
      M.large += std::string(cls) == "large";
      M.other += std::string(cls) == "other";
      const double xc_r = th.xc_dn * s_sp / tp.layer_thickness;
      c << double(k) << t[e.t0] << t[e.t1] << dur << (ts > 0 ? dur / ts : nan) << double(e.sensors)
        << double(e.n0) << double(e.n1) << double(e.points) << e.peak << e.peak / V0 << t[e.t_peak]
        << dmu << std::string(cls) << double(th.valid) << th.n_T << th.n_B << th.dn
        << (th.valid ? th.r_F : nan) << th.dT << th.dB << std::string(th.reason)
        << (tw.valid ? tw.r_F : nan) << th.xc_dn << xc_r << th.xc_peak << double(th.used_T)
        << double(th.used_B) << off;
      c.end();
      M.t_start.push_back(t[e.t0]);
      M.M.push_back(std::log10(e.peak / V0));
      if (small && std::isfinite(th.xc_dn)) {
        M.rF_xc.push_back(xc_r);
        for (std::size_t q = 0; q < M.stack.size() && q < th.xc_curve.size(); ++q)
          M.stack[q] += th.xc_curve[q];
      }
      if (small && th.valid) {
        M.rF.push_back(th.r_F);
        M.dur.push_back(dur);
        M.sens.push_back(double(e.sensors));
        M.dmu.push_back(dmu);
        M.offset.push_back(off);
        if (tw.valid) M.rF_wide.push_back(tw.r_F);
      }
    }
  }
  // The stacked cross-correlation of the small events, both pairings.
  {
    Csv c((A / "rF_xcorr.csv").string(), "shift_spacings,r,c_drift_corrected,c_index");
    for (int k = -K; k <= K; ++k) {
      const auto q = std::size_t(k + K);
      const double n0 = double(std::max<std::size_t>(1, methods[0].rF_xc.size()));
      const double n1 = double(std::max<std::size_t>(1, methods[1].rF_xc.size()));
      c << double(k) << k * s_sp / tp.layer_thickness << methods[0].stack[q] / n0
        << methods[1].stack[q] / n1;
      c.end();
    }
  }
  write_hist((A / "rF_pdf.csv").string(), symmetric_pdf(methods[0].rF, p.pdf_bins));
  write_hist((A / "rF_index_pdf.csv").string(), symmetric_pdf(methods[1].rF, p.pdf_bins));
  auto share_pos = [](const std::vector<double>& v) {
    return v.empty() ? nan
                     : double(std::count_if(v.begin(), v.end(), [](double r) { return r > 0; })) /
                           double(v.size());
  };
  nlohmann::ordered_json RF;
  for (const Method& M : methods) {
    double m, sd, mw, sdw, mx, sdx;
    mean_sd(M.rF, m, sd);
    mean_sd(M.rF_wide, mw, sdw);
    mean_sd(M.rF_xc, mx, sdx);
    std::size_t best = 0;
    for (std::size_t q = 0; q < M.stack.size(); ++q)
      if (M.stack[q] > M.stack[best]) best = q;
    nlohmann::ordered_json o;
    o["pairing"] = M.name;
    o["method"] = std::string(M.name) == "index"
                      ? "T and B sensors paired by index n (eq. 2 as written)"
                      : "T sensor paired with the B sensor nearest in current x";
    o["noise_D_over_V0"] = M.noise / V0;
    o["event_threshold_over_V0"] = M.threshold / V0;
    o["event_threshold_over_noise"] = M.noise > 0 ? M.threshold / M.noise : nan;
    o["background_D_over_V0"] = M.background / V0;
    o["events"] = M.ev.size();
    o["small"] = M.small;
    o["large"] = M.large;
    o["other"] = M.other;
    o["tether_events"] = M.rF.size();
    o["r_F_mean"] = m;
    o["r_F_sd"] = sd;
    o["r_F_median"] = median(M.rF);
    o["r_F_positive_share"] = share_pos(M.rF);
    o["domain_margin_spacings"] = tp.margin;
    o["r_F_resolvable"] = tp.margin * s_sp / tp.layer_thickness;
    o["r_F_mean_widened"] = mw;
    o["widened_margin_spacings"] = tpw.margin;
    o["widened_tether_events"] = M.rF_wide.size();
    o["xcorr_events"] = M.rF_xc.size();
    o["xcorr_r_F_mean"] = mx;
    o["xcorr_r_F_sd"] = sdx;
    o["xcorr_r_F_positive_share"] = share_pos(M.rF_xc);
    o["xcorr_stack_r_F"] = M.rF_xc.empty() ? nan : (double(best) - K) * s_sp / tp.layer_thickness;
    o["xcorr_stack_peak"] = M.rF_xc.empty() ? nan : M.stack[best] / double(M.rF_xc.size());
    // A best shift on the edge of the search is no peak: the curve still
    // rises there (or is flat), and the shift says only where the search stopped.
    o["xcorr_stack_interior"] = !M.rF_xc.empty() && best > 0 && best + 1 < M.stack.size();
    o["index_offset_mean_r"] = M.offset.empty()
                                   ? nan
                                   : std::accumulate(M.offset.begin(), M.offset.end(), 0.0) /
                                         double(M.offset.size()) * s_sp / tp.layer_thickness;
    o["small_duration_median_over_ts"] = ts > 0 ? median(M.dur) / ts : nan;
    o["small_sensors_median"] = median(M.sens);
    o["small_dmu_rel_median"] = median(M.dmu);
    RF[M.name] = o;
  }
  const Method& M0 = methods[0];
  J["event_threshold_over_V0"] = M0.threshold / V0;
  J["event_threshold_method"] =
      p.event_threshold_v0 > 0
          ? "given (--event-threshold, units of V0)"
          : "event_threshold_sigma x robust sd of D - background over the stick rows";
  J["event_threshold_sigma"] = p.event_threshold_v0 > 0 ? nan : p.event_threshold_sigma;
  J["event_min_rows"] = ep.min_rows;
  J["event_min_duration_s"] = double(ep.min_rows) * dt;
  J["event_large_drop"] = p.large_drop;
  J["event_small_min_sensors"] = min_sens;
  J["event_small_max_sensors"] = tp.max_sensors;
  J["D_background_over_V0"] = M0.background / V0;
  J["D_noise_over_V0"] = M0.noise / V0;
  J["dipole_events"] = M0.ev.size();
  J["small_events"] = M0.small;
  J["large_events"] = M0.large;
  J["tether_events"] = M0.rF.size();
  {
    double m, sd, absr = 0;
    mean_sd(M0.rF, m, sd);
    for (double r : M0.rF)
      absr += std::fabs(r);
    J["r_F_mean"] = m;
    J["r_F_sd"] = sd;
    J["r_F_mean_abs"] = M0.rF.empty() ? nan : absr / double(M0.rF.size());
    J["r_F_positive_share"] = share_pos(M0.rF);
  }
  J["r_F"] = RF;
  J["transit_time_s"] = ts;
  J["sample_interval_s"] = dt;
  J["sample_interval_over_ts"] = ts > 0 ? dt / ts : nan;
  J["small_event_duration_median_over_ts"] = ts > 0 ? median(M0.dur) / ts : nan;
  const std::vector<DipoleEvent>& ev = M0.ev;
  const std::vector<double>& ev_t = M0.t_start;
  const std::vector<double>& Mdip = M0.M;

  // ---- 4. stress chains ---------------------------------------------------------
  std::vector<double> rG, iso_per_frame, per_length, spacing, frame_t, spanning_per_frame, gc_count,
      gc_sliding;
  std::vector<ChainObservation> obs;       // isolated chains, frame by frame
  std::vector<double> gc_sliding_phase[4]; // per Phase: the frames' sliding fractions
  std::vector<ChainTrack> tracks;
  double chain_threshold = nan;
  const std::string fpath = dir + "/" + layout::kFramesFile;
  if (!fs::exists(fpath)) {
    warn("no frames.h5: stress chains skipped");
  } else {
    FramesFile ff(fpath);
    for (auto& w : ff.warnings())
      warn("frames.h5: " + w);
    if (ff.size() == 0) warn("frames.h5 holds no complete frame: stress chains skipped");
    const auto side = block_side(ff.mesh());
    ChainParams cp = p.chains;
    if (!(cp.layer_thickness > 0)) cp.layer_thickness = H > 0 ? H : 1.0;
    if (!(cp.period > 0)) cp.period = L;
    if (cp.normal_stress == 0) cp.normal_stress = info.normal_stress;
    {
      // Strands are counted on the layer's mid-plane: the mean reference y of the grain elements.
      const auto& m = ff.mesh();
      double sy = 0;
      std::size_t n = 0;
      for (std::size_t e = 0; e < m.ne; ++e)
        if (m.particle[e] >= 0 && m.y0.size() >= m.nn) {
          sy += (m.y0[m.tri[3 * e]] + m.y0[m.tri[3 * e + 1]] + m.y0[m.tri[3 * e + 2]]) / 3;
          ++n;
        }
      cp.y_mid = n ? sy / double(n) : 0.0;
    }
    Csv cf((A / "chains_frames.csv").string(),
           "frame,t,chains,spanning,isolated,strands_mid,strands_per_length,mean_spacing,mean_"
           "spacing_over_H,threshold");
    // chains.csv rows wait for the tracking, which gives each isolated chain its track.
    std::vector<std::pair<std::vector<double>, long>> chain_rows;
    // grain contacts (frames.h5 grain_contacts/): count and sliding fraction per frame
    std::vector<double> s_all;
    std::size_t best = 0, best_iso = 0;
    bool have_best = false;
    const std::size_t every = std::max<std::size_t>(1, p.frame_every);
    // The chains of each analysed frame, per triangle and per line of the
    // contact network, for frames.xmf / contacts.xmf (layout::chains_h5).
    H5Out ch5((A / fs::path(layout::chains_h5::kFile).filename()).string());
    for (std::size_t i = 0; i < ff.size(); i += every) {
      if (S.shear_start_time >= 0 && ff.time(i) < S.shear_start_time) continue;
      const Frame fr = ff.read(i);
      const ChainAnalysis ca = find_chains(chain_input(ff.mesh(), side, fr), cp);
      {
        namespace LC = layout::chains_h5;
        const long k = ff.number(i);
        std::vector<uint8_t> iso(ca.chain_of.size(), 0);
        for (std::size_t e = 0; e < iso.size(); ++e)
          iso[e] = ca.chain_of[e] >= 0 && ca.chains[std::size_t(ca.chain_of[e])].isolated;
        const layout::Network net = frame_network(ff.mesh(), fr, cp.period);
        ch5.i32(layout::in_frame(k, LC::chain), LC::chain, ca.chain_of);
        ch5.u8(layout::in_frame(k, LC::isolated), LC::isolated, iso);
        ch5.i32(layout::in_frame(k, LC::network_chain), LC::network_chain,
                network_chains(ff.mesh(), net, fr, ca));
      }
      for (std::size_t e = 0; e < ff.mesh().ne; ++e)
        if (ff.mesh().particle[e] >= 0) s_all.push_back(-fr.sigma2[e]);
      cf << double(ff.number(i)) << fr.time << double(ca.chains.size()) << double(ca.spanning)
         << double(ca.isolated) << double(ca.strands_mid) << double(ca.strands_mid) / Lx
         << ca.mean_spacing << ca.mean_spacing / cp.layer_thickness << ca.threshold;
      cf.end();
      chain_threshold = ca.threshold;
      std::vector<std::vector<int32_t>> members;
      for (std::size_t k = 0; k < ca.chains.size(); ++k) {
        const auto& ch = ca.chains[k];
        if (ch.elements < 2 && !ch.spanning) continue;
        long o = -1;
        if (ch.isolated) {
          rG.push_back(ch.r_G);
          if (members.empty()) {
            members.resize(ca.chains.size());
            for (std::size_t e = 0; e < ca.chain_of.size(); ++e)
              if (ca.chain_of[e] >= 0) members[std::size_t(ca.chain_of[e])].push_back(int32_t(e));
          }
          o = long(obs.size());
          obs.push_back({frame_t.size(), fr.time, members[k], ch.r_G});
        }
        chain_rows.push_back(
            {{double(ff.number(i)), fr.time, double(k), double(ch.elements), double(ch.touches_top),
              double(ch.touches_bottom), double(ch.spanning), double(ch.isolated),
              double(ch.max_strands), ch.touches_top ? ch.x_top : nan,
              ch.touches_bottom ? ch.x_bottom : nan, ch.spanning ? ch.r_G : nan},
             o});
      }
      frame_t.push_back(fr.time);
      iso_per_frame.push_back(double(ca.isolated));
      if (!fr.grain_fn.empty()) {
        double sl = 0;
        for (uint8_t q : fr.grain_sliding)
          sl += q;
        gc_count.push_back(double(fr.grain_fn.size()));
        gc_sliding.push_back(sl / double(fr.grain_fn.size()));
        // The frame's phase: that of the sensor sample nearest in time.
        const auto it = std::lower_bound(t.begin(), t.end(), fr.time);
        std::size_t k = std::size_t(it - t.begin());
        if (k == nt || (k > 0 && fr.time - t[k - 1] < t[k] - fr.time)) k = k ? k - 1 : 0;
        gc_sliding_phase[std::size_t(phase[k])].push_back(gc_sliding.back());
      }
      spanning_per_frame.push_back(double(ca.spanning));
      per_length.push_back(double(ca.strands_mid) / Lx);
      spacing.push_back(ca.mean_spacing);
      if (!have_best || ca.isolated >= best_iso) {
        best = i;
        best_iso = ca.isolated;
        have_best = true;
      }
    }
    ch5.close();
    tracks = track_chains(obs, p.chain_tracks);
    {
      std::vector<long> track_of(obs.size(), -1);
      for (std::size_t k = 0; k < tracks.size(); ++k)
        for (std::size_t q : tracks[k].obs)
          track_of[q] = long(k);
      Csv cc((A / "chains.csv").string(), "frame,t,chain,elements,touches_top,touches_bottom,"
                                          "spanning,isolated,max_strands,x_top,x_bottom,r_G,track");
      for (const auto& [vals, o] : chain_rows) {
        for (double v : vals)
          cc << v;
        cc << double(o >= 0 ? track_of[std::size_t(o)] : -1);
        cc.end();
      }
      Csv ct((A / "chain_tracks.csv").string(),
             "track,frames_seen,t_first,t_last,lifetime,r_G_mean,r_G_sd,elements_mean");
      for (std::size_t k = 0; k < tracks.size(); ++k) {
        const auto& tr = tracks[k];
        double el = 0;
        for (std::size_t q : tr.obs)
          el += double(obs[q].elements.size());
        ct << double(k) << double(tr.obs.size()) << tr.t_first << tr.t_last
           << tr.t_last - tr.t_first << tr.r_G_mean << tr.r_G_sd << el / double(tr.obs.size());
        ct.end();
      }
    }
    write_hist((A / "sigma_spectrum.csv").string(), histogram_log(s_all, p.spectrum_bins));
    if (have_best) {
      // The element-centroid picture of Fig. 6b, for the frame with the most isolated chains.
      const Frame fr = ff.read(best);
      const ChainAnalysis ca = find_chains(chain_input(ff.mesh(), side, fr), cp);
      Csv ce((A / "chain_elements.csv").string(), "x,y,s_comp,chain,isolated,above");
      const auto& m = ff.mesh();
      for (std::size_t e = 0; e < m.ne; ++e) {
        if (m.particle[e] < 0) continue;
        const int32_t* tn = &m.tri[3 * e];
        const double x0 = fr.x[tn[0]];
        const double cx =
            x0 + (min_image(fr.x[tn[1]] - x0, L) + min_image(fr.x[tn[2]] - x0, L)) / 3;
        const double cy = (fr.y[tn[0]] + fr.y[tn[1]] + fr.y[tn[2]]) / 3;
        const int32_t c = ca.chain_of[e];
        ce << wrap(cx, L) << cy << -fr.sigma2[e] << double(c)
           << double(c >= 0 && ca.chains[std::size_t(c)].isolated) << double(c >= 0);
        ce.end();
      }
      // Fig. 1 (grains by id) and the rendered fabric and stress of the same frame.
      if (p.renders) {
        try {
          fs::create_directories(fs::path(dir) / "figures");
          XServer xs;
          RenderParams rp;
          rp.period = L;
          rp.layer_thickness = cp.layer_thickness;
          rp.chains = cp;
          const std::pair<const char*, const char*> figs[] = {{"particles", "fig1_particles.png"},
                                                              {"chains", "fig6b_chains_render.png"},
                                                              {"sigma1", "fig6a_sigma1.png"}};
          for (auto [field, name] : figs) {
            rp.field = field;
            rp.title = std::string(field) + ", t = " + std::to_string(fr.time) + " s";
            render_frame(ff.mesh(), fr, rp, (fs::path(dir) / "figures" / name).string());
          }
        } catch (const std::exception& e) {
          warn(std::string("rendering skipped: ") + e.what());
        }
      }
      J["chain_frame"] = ff.number(best);
      J["chain_frame_time"] = ff.time(best);
      J["chain_threshold_pa"] = ca.threshold;
    }
  }
  // r_G and its PDF over distinct chains (each track's mean r_G), not over
  // the frames that happened to catch the same chain again.
  std::vector<double> rG_track, life, seen;
  for (const auto& tr : tracks) {
    rG_track.push_back(tr.r_G_mean);
    life.push_back(tr.t_last - tr.t_first);
    seen.push_back(double(tr.obs.size()));
  }
  write_hist((A / "rG_pdf.csv").string(), symmetric_pdf(rG_track, p.pdf_bins));
  double rG_mean, rG_sd, rGf_mean, rGf_sd, iso_mean, iso_sd, pl_mean, pl_sd, sp_mean, sp_sd;
  mean_sd(rG_track, rG_mean, rG_sd);
  mean_sd(rG, rGf_mean, rGf_sd);
  mean_sd(iso_per_frame, iso_mean, iso_sd);
  mean_sd(per_length, pl_mean, pl_sd);
  mean_sd(spacing, sp_mean, sp_sd);
  J["chain_frames"] = frame_t.size();
  J["isolated_chains"] = tracks.size();
  J["isolated_chains_method"] =
      "distinct chains: isolated chains followed across frames by element-set overlap";
  J["isolated_chain_observations"] = rG.size();
  J["isolated_chains_per_frame"] = iso_mean;
  {
    double gm, gs, fm, fs_;
    mean_sd(gc_count, gm, gs);
    mean_sd(gc_sliding, fm, fs_);
    J["grain_contacts_per_frame"] = gc_count.empty() ? nan : gm;
    J["grain_contact_sliding_fraction"] = gc_sliding.empty() ? nan : fm;
    J["grain_contact_sliding_method"] =
        "share of the contacts of each shear-stage frame at the Coulomb limit (grain_contacts/: "
        "grain contacts for contact.law grain, triangle pairs for pair), mean over the frames";
    // The same per phase (a frame takes the phase of its nearest sample): a
    // layer that sticks between drops has few contacts at the limit there.
    const char* names[4] = {"ramp", "run_in", "stick", "slip"};
    for (int q = 1; q < 4; ++q) {
      double m, sd;
      mean_sd(gc_sliding_phase[q], m, sd);
      const std::string k = std::string("grain_contact_sliding_fraction_") + names[q];
      J[k] = gc_sliding_phase[q].empty() ? nan : m;
      J[k + "_frames"] = gc_sliding_phase[q].size();
    }
  }
  J["r_G_mean"] = rG_mean;
  J["r_G_sd"] = rG_sd;
  J["r_G_frames_mean"] = rGf_mean;
  J["r_G_frames_sd"] = rGf_sd;
  J["chain_frames_seen_median"] = median(seen);
  J["chain_lifetime_median_s"] = median(life);
  J["chain_lifetime_max_s"] = life.empty() ? nan : *std::max_element(life.begin(), life.end());
  J["chain_track_min_overlap"] = p.chain_tracks.min_overlap;
  J["chain_track_max_gap_frames"] = p.chain_tracks.max_gap;
  J["chain_threshold_over_N"] = info.normal_stress > 0 ? chain_threshold / info.normal_stress : nan;
  J["chains_per_length"] = pl_mean;
  J["chain_spacing"] = sp_mean;
  J["chain_spacing_over_H"] = H > 0 ? sp_mean / H : nan;

  // ---- 5. acoustic-emission link ----------------------------------------------
  std::vector<double> a(nt, 0);
  const std::size_t nff = S.nff;
  for (std::size_t q = 0; q < nff; ++q) {
    std::vector<double> cx(nt), cy(nt);
    for (std::size_t k = 0; k < nt; ++k) {
      cx[k] = S.ff_vx[(i0 + k) * nff + q];
      cy[k] = S.ff_vy[(i0 + k) * nff + q];
    }
    const double mx = median(cx), my = median(cy);
    for (std::size_t k = 0; k < nt; ++k)
      a[k] = std::max(a[k], std::hypot(cx[k] - mx, cy[k] - my));
  }
  double travel = 0;
  for (std::size_t q = 0; q < info.ff_y.size(); ++q)
    if (info.block_cp > 0)
      travel = std::max(travel, (std::fabs(info.ff_y[q]) - 0.5 * H) / info.block_cp);
  const double tol = std::max(3 * dt, 0.25 * travel);
  std::vector<double> Mae, arr_t;
  std::string ae_source = "none";
  {
    Csv c((A / "ae_catalogue.csv").string(), "id,t_start,t_peak,duration,peak,magnitude,source");
    if (nff > 0) {
      std::vector<double> dev(a);
      const double med = median(a);
      for (double& v : dev)
        v = std::fabs(v - med);
      const double noise = 1.4826 * median(dev);
      const double thr = med + p.ff_threshold_sigma * (noise > 0 ? noise : 1e-30);
      for (const auto& b : find_bursts(a, thr, 2)) {
        const double M = std::log10(b.peak / V0);
        c << double(Mae.size()) << t[b.i0] << t[b.i_peak] << (t[b.i1] - t[b.i0] + dt) << b.peak << M
          << std::string("farfield");
        c.end();
        Mae.push_back(M);
        arr_t.push_back(t[b.i0]);
      }
      ae_source = "farfield";
      J["farfield_threshold"] = thr;
    } else {
      warn("no far-field sensors: the AE catalogue uses the dipole events' peak |D|");
      for (std::size_t k = 0; k < ev.size(); ++k) {
        c << double(k) << t[ev[k].t0] << t[ev[k].t_peak] << (t[ev[k].t1] - t[ev[k].t0] + dt)
          << ev[k].peak << Mdip[k] << std::string("dipole");
        c.end();
      }
      Mae = Mdip;
      ae_source = "dipole";
    }
  }
  const BValue bv = b_value(Mae, {});
  const BValue bd = b_value(Mdip, {});
  write_gr((A / "gr.csv").string(), Mae, bv);
  J["farfield_sensors"] = nff;
  J["farfield_travel_time_s"] = travel;
  J["farfield_arrivals"] = arr_t.size();
  J["farfield_match_rate"] = nff > 0 ? match_rate(ev_t, arr_t, travel, tol) : nan;
  J["farfield_match_window_s"] = {-tol, travel + tol};
  // Chance level: the same events shifted in time as a block (spacing kept).
  auto chance_json = [](const ChanceLevel& c, const char* how) {
    nlohmann::ordered_json o;
    o["mean"] = c.mean;
    o["p95"] = c.p95;
    o["shifts"] = c.n;
    o["method"] = how;
    return o;
  };
  if (nff > 0)
    J["farfield_match_rate_chance"] = chance_json(
        match_rate_chance(ev_t, arr_t, travel, tol, t.front(), t.back() + dt, p.chance_shifts),
        "dipole event times shifted together by offsets spread over the record");
  if (nff > 0 && nt > 8) {
    const int max_lag = int(std::max(20.0, 3 * travel / dt));
    const XCorr x = cross_correlation(Dmax, a, max_lag);
    Csv c((A / "xcorr_D_farfield.csv").string(), "lag_samples,lag_s,c");
    for (std::size_t k = 0; k < x.lag.size(); ++k) {
      c << double(x.lag[k]) << x.lag[k] * dt << x.c[k];
      c.end();
    }
    J["xcorr_D_farfield_best_lag_s"] = x.best_lag * dt;
    J["xcorr_D_farfield_best"] = x.best;
    // Each shifted copy costs nt (2 max_lag + 1) products: at most ~1e9 in all.
    const double per = double(nt) * double(2 * max_lag + 1);
    const std::size_t nsh = std::min<std::size_t>(
        p.chance_shifts, std::max<std::size_t>(10, std::size_t(1e9 / std::max(1.0, per))));
    J["xcorr_D_farfield_chance"] =
        chance_json(xcorr_chance(Dmax, a, max_lag, nsh),
                    "best correlation with the far field circularly shifted beyond the lags");
  }
  if (frame_t.size() >= 4) {
    // Chain failures (drops in the spanning-chain count between frames) against
    // the largest |D| and the largest far-field amplitude in each frame
    // interval; lag in frames, positive when the signal follows the failures.
    std::vector<double> fail(frame_t.size(), 0), dm(frame_t.size(), 0), am(frame_t.size(), 0);
    for (std::size_t k = 1; k < frame_t.size(); ++k) {
      fail[k] = std::max(0.0, spanning_per_frame[k - 1] - spanning_per_frame[k]);
      for (std::size_t r = 0; r < nt; ++r)
        if (t[r] > frame_t[k - 1] && t[r] <= frame_t[k]) {
          dm[k] = std::max(dm[k], Dmax[r]);
          am[k] = std::max(am[k], a[r]);
        }
    }
    const XCorr x = cross_correlation(fail, dm, 3), y = cross_correlation(fail, am, 3);
    Csv c((A / "xcorr_chains.csv").string(), "lag_frames,c_D,c_farfield");
    for (std::size_t k = 0; k < x.lag.size(); ++k) {
      c << double(x.lag[k]) << x.c[k] << (nff > 0 ? y.c[k] : nan);
      c.end();
    }
    J["xcorr_chains_D_best_lag_frames"] = x.best_lag;
    J["xcorr_chains_D_best"] = x.best;
    J["xcorr_chains_farfield_best_lag_frames"] = nff > 0 ? double(y.best_lag) : nan;
    J["xcorr_chains_farfield_best"] = nff > 0 ? y.best : nan;
    const char* how = "best correlation with the signal circularly shifted beyond the lags";
    J["xcorr_chains_D_chance"] = chance_json(xcorr_chance(fail, dm, 3, p.chance_shifts), how);
    if (nff > 0)
      J["xcorr_chains_farfield_chance"] =
          chance_json(xcorr_chance(fail, am, 3, p.chance_shifts), how);
  }
  J["ae_source"] = ae_source;
  J["ae_events"] = Mae.size();
  // A b-value means something only over enough events spanning enough
  // magnitudes; otherwise the numbers say why there is none.
  auto bjson = [&](const char* key, const std::vector<double>& Ms, const BValue& b) {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (double m : Ms)
      if (std::isfinite(m)) {
        lo = std::min(lo, m);
        hi = std::max(hi, m);
      }
    const double span = hi >= lo ? hi - lo : 0.0;
    const bool ok = b.n >= p.b_min_events && span >= p.b_min_span && std::isfinite(b.b);
    const std::string k(key);
    J[k] = ok ? nlohmann::ordered_json(b.b) : nlohmann::ordered_json(nullptr);
    J[k + "_sigma"] = ok ? nlohmann::ordered_json(b.sigma) : nlohmann::ordered_json(nullptr);
    J[k + "_n"] = b.n;
    J[k + "_span_decades"] = span;
    J[k + "_reliable"] = ok;
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "not enough events: %zu events spanning %.2f decades of magnitude (needs >= %zu "
                  "spanning >= %.2g)",
                  b.n, span, p.b_min_events, p.b_min_span);
    J[k + "_status"] = ok ? std::string("ok") : std::string(msg);
  };
  bjson("b_value", Mae, bv);
  J["b_value_mc"] = bv.m_c;
  bjson("b_value_dipole", Mdip, bd);

  // ---- 5b. far-field prediction (farfield.hpp, docs/farfield.md) -------------
  // The representation theorem through the blocks' own Green's function
  // (DIR/green.h5 from `gouge green`): exact from the recorded face forces,
  // from the recorded face motion, and from the dipole field D alone.
  {
    const char* keys[] = {"farfield_prediction_xcorr",
                          "farfield_prediction_energy_error",
                          "farfield_face_motion_xcorr",
                          "farfield_face_motion_energy_error",
                          "farfield_dipole_xcorr",
                          "farfield_dipole_energy_fraction",
                          "farfield_dipole_energy_ratio",
                          "farfield_tangential_energy_fraction",
                          "farfield_window_energy_fraction",
                          "farfield_prediction_events",
                          "farfield_dipole_shear_xcorr",
                          "farfield_dipole_shear_energy_fraction",
                          "farfield_tangential_shear_energy_fraction",
                          "farfield_window_shear_energy_fraction",
                          "farfield_kernel_tail"};
    auto none = [&](const std::string& why) {
      for (const char* k : keys)
        J[k] = nullptr;
      J["farfield_prediction_status"] = why;
    };
    const std::string gpath = dir + "/" + kGreenFile;
    if (nff == 0) {
      none("no far-field points");
    } else if (!fs::exists(gpath)) {
      none("no green.h5: run `gouge green DIR` before `gouge analyze DIR`");
    } else {
      try {
        const FarfieldInput fin = read_farfield_input(dir + "/" + layout::kSensorsFile);
        const GreenFile gf = read_green(gpath);
        // D as it is (the slip rate 2D, its steady part included): taking
        // the events' background off would start the face with a jump at
        // the shear start, when D is still 0; a steady part radiates only
        // a slow trend, which the comparison's detrending removes.
        const DipoleField& Dd = D;
        const std::vector<double> tx0(S.top_x.begin(), S.top_x.begin() + long(ns)),
            bx0(S.bot_x.begin(), S.bot_x.begin() + long(ns));
        const std::size_t pad = std::max<std::size_t>(5, std::size_t(std::ceil(travel / dt)));
        const FarfieldReport fr =
            farfield_report(fin, gf, Dd, i0, ev, tx0, bx0, L, s_sp, pad, int(pad));
        {
          Csv c((A / "farfield_prediction.csv").string(), [&] {
            std::string h = "t";
            for (std::size_t r = 0; r < fin.nff; ++r)
              for (const char* w : {"sim", "exact", "dipole"})
                for (const char* q : {"vx", "vy"})
                  h += std::string(",") + w + "_" + q + "_" + std::to_string(r);
            return h;
          }());
          for (std::size_t k = i0; k < fin.nt; ++k) {
            c << fin.time[k];
            for (std::size_t r = 0; r < fin.nff; ++r) {
              const std::size_t i = k * fin.nff + r;
              c << fin.ff_vx[i] << fin.ff_vy[i] << fr.exact_p.vx[i] << fr.exact_p.vy[i]
                << fr.dipole_p.vx[i] << fr.dipole_p.vy[i];
            }
            c.end();
          }
        }
        std::vector<double> dx, df, dr, tf, wf;
        {
          Csv c((A / "farfield_events.csv").string(),
                "id,t_start,t_end,exact_xcorr,exact_energy_fraction,motion_energy_fraction,"
                "tangential_energy_fraction,window_energy_fraction,dipole_xcorr,dipole_xcorr_max,"
                "dipole_lag_s,dipole_energy_fraction,dipole_energy_ratio,sim_energy");
          for (const FarfieldEventRow& e : fr.events) {
            c << double(e.id) << e.t_start << e.t_end << e.exact.xcorr << e.exact.energy_fraction
              << e.motion.energy_fraction << e.tangential.energy_fraction
              << e.window.energy_fraction << e.dipole.xcorr << e.dipole.xcorr_max
              << e.dipole.lag * dt << e.dipole.energy_fraction << e.dipole.energy_ratio
              << e.dipole.sim_energy;
            c.end();
            dx.push_back(e.dipole.xcorr);
            df.push_back(e.dipole.energy_fraction);
            dr.push_back(e.dipole.energy_ratio);
            tf.push_back(e.tangential.energy_fraction);
            wf.push_back(e.window.energy_fraction);
          }
        }
        J["farfield_prediction_xcorr"] = fr.exact.xcorr;
        J["farfield_prediction_energy_error"] = fr.exact.energy_error;
        J["farfield_face_motion_xcorr"] = fr.motion.xcorr;
        J["farfield_face_motion_energy_error"] = fr.motion.energy_error;
        J["farfield_dipole_xcorr"] = median(dx);
        J["farfield_dipole_energy_fraction"] = median(df);
        J["farfield_dipole_energy_ratio"] = median(dr);
        J["farfield_tangential_energy_fraction"] = median(tf);
        J["farfield_window_energy_fraction"] = median(wf);
        J["farfield_prediction_events"] = fr.events.size();
        J["farfield_dipole_shear_xcorr"] = fr.dipole_all.xcorr;
        J["farfield_dipole_shear_energy_fraction"] = fr.dipole_all.energy_fraction;
        J["farfield_tangential_shear_energy_fraction"] = fr.tangential_all.energy_fraction;
        J["farfield_window_shear_energy_fraction"] = fr.window_all.energy_fraction;
        J["farfield_kernel_tail"] = fr.kernel_tail;
        J["farfield_prediction_status"] = "ok";
        if (fr.kernel_tail > 0.05)
          warn("the far-field kernels keep " + std::to_string(fr.kernel_tail) +
               " of their energy in their last 10 %: rerun gouge green with a longer --length");
      } catch (const std::exception& e) { // bad or unreadable green.h5: the rest stands
        none(e.what());
        warn(std::string("far-field prediction skipped: ") + e.what());
      }
    }
  }

  // ---- 6. dimensionless ----------------------------------------------------------
  J["V0"] = info.V0;
  J["H"] = H;
  J["L"] = info.L;
  J["grain_shear_wave_speed"] = info.grain_cs();
  J["warnings"] = res.warnings;
  res.summary_json = J.dump(2);
  {
    std::ofstream o(A / "summary.json");
    o << res.summary_json << "\n";
    o.flush();
    if (!o)
      g_write_failures.push_back("'" + (A / "summary.json").string() +
                                 "': " + std::strerror(errno));
  }
  if (!g_write_failures.empty())
    throw std::runtime_error("cannot write " + g_write_failures.front() +
                             "; the analysis was not kept (" + A_final.string() +
                             " is left as it was)");
  fs::remove_all(A_final);
  fs::rename(A, A_final);
  staging.published = true;
  // frames.xmf / contacts.xmf, where the run wrote them, now name the chains
  // of analysis/chains.h5 for the frames analysed.
  if (fs::exists(fs::path(dir) / layout::kFramesXdmf)) {
    try {
      write_xdmf(dir);
    } catch (const std::exception& e) {
      warn(std::string("frames.xmf not updated with the chains: ") + e.what());
    }
  }

  // ---- figures ---------------------------------------------------------------
  if (p.plots) {
    const std::string py = p.python.empty() ? GOUGE_PYTHON : p.python;
    const std::string script = p.plot_script.empty() ? GOUGE_PLOT_SCRIPT : p.plot_script;
    const std::string log = (A_final / "plot.log").string();
    const std::string cmd = "'" + py + "' '" + script + "' '" + dir + "' > '" + log + "' 2>&1";
    res.plots_ok = std::system(cmd.c_str()) == 0;
    if (!res.plots_ok) warn("plot.py failed (see " + log + "); the tables are complete");
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(dir) / "figures", ec))
      if (e.path().extension() == ".png") res.figures.push_back(e.path().string());
    std::sort(res.figures.begin(), res.figures.end());
  }
  return res;
}

} // namespace gouge::postproc
