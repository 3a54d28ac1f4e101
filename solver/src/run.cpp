// The run driver: stages, sampling on a simulated-time grid, HDF5 output,
// progress, signals and the blow-up checks (layouts in solver/README.md).
#include "gouge/solver/output.hpp"
#include "gouge/solver/solver.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

namespace gouge::solver {
namespace {
double wall() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double wrap(double v, double L) {
  return L > 0 ? v - L * std::floor(v / L) : v;
}
} // namespace

RunSummary Solver::run(const RunOptions& o) {
  RunSummary sum;
  const double w0 = wall();
  // The parts under the names the driver uses (read-only but for the schedule).
  const Model& M = model_;
  State& S = st_;
  const std::size_t nn = M.nn, ne = M.ne;
  const double& t = S.t;
  const int& stage = S.stage;
  const long& nstep = S.nstep;
  const double period = M.period;
  const bool gouge_kind = M.gouge_kind;
  const std::vector<double>&x = S.x, &y = S.y, &vx = S.vx, &vy = S.vy, &mass = M.mass;
  const std::vector<int32_t>& tri = M.tri;
  const ContactList& C = S.contacts;
  const mesh::Mesh& mesh = *mesh_;
  std::unique_ptr<H5File> sens, frames;
  // A file HDF5 could not finish (a full disk while writing its metadata) may
  // not open at all: it is removed rather than left unreadable under the final
  // name. One that opens says complete = 0.
  const std::string sens_path = o.out_dir + "/sensors.h5", frames_path = o.out_dir + "/frames.h5";
  // After a failure: close each file on its own (a failure on one still
  // closes the other; `complete` stays 0), then remove any that no longer opens.
  auto abandon_files = [&]() {
    for (H5File* f : {sens.get(), frames.get()})
      if (f) try {
          f->close();
        } catch (...) {
        }
    for (const std::string& p : {sens_path, frames_path})
      if (access(p.c_str(), F_OK) == 0 && !h5_readable(p)) {
        std::remove(p.c_str());
        std::fprintf(stderr,
                     "gouge run: removed '%s': it could not be reopened after the failure\n",
                     p.c_str());
      }
  };
  if (!o.out_dir.empty()) {
    // The previous run's files go first: if creating one of the new ones
    // fails, no file of the old run is left beside a file of the new one.
    std::remove(sens_path.c_str());
    std::remove(frames_path.c_str());
    try {
      sens = std::make_unique<H5File>(sens_path);
      // Marked incomplete before anything else: a run killed or stopped by
      // an error leaves files that say so (set to 1 in close_all).
      sens->attr_i32("complete", 0);
      frames = std::make_unique<H5File>(frames_path);
      frames->attr_i32("complete", 0);
      for (H5File* f : {sens.get(), frames.get()}) {
        f->attr("scene", M.scene_toml);
        f->attr("dt", M.dt);
        f->attr("dt_stable", M.dt_stable);
        f->attr("solver",
                std::string("gouge FDEM: neo-Hookean CST, Munjiza potential contact, leapfrog"));
      }
      std::vector<int32_t> body(mesh.body), part(mesh.particle);
      frames->write_i32("/mesh/tri", tri.data(), ne, 3);
      frames->write_i32("/mesh/body", body.data(), ne);
      frames->write_i32("/mesh/particle", part.data(), ne);
      frames->write_f64("/mesh/x0", mesh.x.data(), nn);
      frames->write_f64("/mesh/y0", mesh.y.data(), nn);
      sens->flush();
      frames->flush();
    } catch (...) {
      abandon_files();
      throw;
    }
  }
  const double L = period > 0 ? period : M.layer_length;
  const double H = M.layer_thickness;
  Schedule& sch = S.schedule;
  if (!sch.started) { // a fresh run samples and frames from its first step
    sch.next_sample = t;
    sch.next_frame = t;
    sch.started = true;
  }
  double& next_sample = sch.next_sample;
  double& next_frame = sch.next_frame;
  long& frame_no = sch.frame_no;
  long& nsamples = sch.nsamples;
  double last_flush = wall();
  const bool tty = isatty(2);
  double last_prog = wall();
  double& t_shear = sch.t_shear;
  int last_pct = -1;
  // Consolidation has settled when the residual motion is small against the
  // motion the drive is about to impose, KE < consolidation_ke * (M V0^2 / 2),
  // and the layer carries the applied load, |F_n / (N L) - 1| < 2 %.
  double moving_mass = 0;
  for (double m : mass)
    moving_mass += m;
  const double v_ref = M.drive_velocity > 0 ? M.drive_velocity : 1e-3;
  const double ke_scale = gouge_kind ? 0.5 * moving_mass * v_ref * v_ref : 1;
  const double fn_target = gouge_kind ? M.normal_stress * L : 0;
  // Forces the gouge exerts on each block (index 1 upper, 2 lower), summed
  // over the touching pairs between a grain (side 0) and a block.
  auto interface_forces = [&](double Fx[3], double Fy[3]) {
    for (int i = 0; i < 3; ++i)
      Fx[i] = Fy[i] = 0;
    for (std::size_t k = 0; k < C.size(); ++k) {
      if (!C.touch[k]) continue;
      const int sa = int(M.role[C.a[k]]), sb = int(M.role[C.b[k]]);
      const double* f = &C.force[12 * k];
      if (sa == int(Role::grain) && (sb == 1 || sb == 2)) {
        Fx[sb] += f[6] + f[8] + f[10];
        Fy[sb] += f[7] + f[9] + f[11];
      } else if (sb == int(Role::grain) && (sa == 1 || sa == 2)) {
        Fx[sa] += f[0] + f[2] + f[4];
        Fy[sa] += f[1] + f[3] + f[5];
      }
    }
  };
  double& last_fn = sch.last_fn;
  auto end_time = [&]() {
    double e =
        gouge_kind ? (t_shear >= 0 ? t_shear : M.consolidation_time) + M.duration : M.duration;
    if (o.until > 0) e = std::min(e, o.until);
    return e;
  };
  double pairs_acc = 0, touch_acc = 0;
  long steps0 = nstep;

  auto sample = [&]() {
    const double ti = wall();
    const Energies E = energies();
    const double mech = E.kinetic + E.elastic + E.contact;
    if (mech >
        M.prm.energy_growth_factor * (S.book.initial + S.book.boundary_abs) + 1e-12 * M.e_scale)
      throw SolverError("energy grew without work input: stored energy " + std::to_string(mech) +
                        " J/m exceeds " + std::to_string(M.prm.energy_growth_factor) +
                        " x (initial energy + work done) at t = " + std::to_string(t) + " s; " +
                        cause());
    // Forces on the blocks: the consolidation test needs the normal force even
    // without files; summed once per sample and written below.
    double Fx[3] = {0, 0, 0}, Fy[3] = {0, 0, 0};
    if (gouge_kind) {
      interface_forces(Fx, Fy);
      last_fn = 0.5 * (Fy[1] - Fy[2]);
    }
    if (!sens) return E;
    sens->append("/time", t);
    sens->append("/stage", double(stage));
    sens->append("/energy/kinetic", E.kinetic);
    sens->append("/energy/elastic", E.elastic);
    sens->append("/energy/contact", E.contact);
    sens->append("/energy/boundary_work", E.boundary_work + E.initial);
    sens->append("/energy/damping_dissipated", E.damping);
    sens->append("/energy/friction_dissipated", E.friction);
    if (gouge_kind) {
      const double mu_u = Fy[1] != 0 ? -Fx[1] / Fy[1] : 0, mu_l = Fy[2] != 0 ? -Fx[2] / Fy[2] : 0;
      sens->append("/friction", 0.5 * (mu_u + mu_l));
      sens->append("/friction_upper", mu_u);
      sens->append("/friction_lower", mu_l);
      sens->append("/shear_force", 0.5 * (Fx[2] - Fx[1]));
      sens->append("/normal_force", 0.5 * (Fy[1] - Fy[2]));
      auto rows = [&](const std::vector<int32_t>& s, const std::string& g, bool with_x) {
        if (s.empty()) return;
        // Rows stay 2-D (samples x sensors) even for a single sensor.
        std::vector<double> a(s.size()), b(s.size()), c(s.size());
        for (std::size_t i = 0; i < s.size(); ++i) {
          a[i] = vx[s[i]];
          b[i] = vy[s[i]];
          c[i] = wrap(x[s[i]], period);
        }
        sens->append(g + "/vx", a.data(), a.size(), true);
        sens->append(g + "/vy", b.data(), b.size(), true);
        if (with_x) sens->append(g + "/x", c.data(), c.size(), true);
      };
      rows(M.sens_top, "/sensors/top", true);
      rows(M.sens_bot, "/sensors/bottom", true);
      rows(M.farfield, "/farfield", false);
      double yt = 0, yb = 0;
      for (int32_t i : M.sens_top)
        yt += y[i];
      for (int32_t i : M.sens_bot)
        yb += y[i];
      double thick = H;
      if (!M.sens_top.empty() && !M.sens_bot.empty())
        thick = yt / M.sens_top.size() - yb / M.sens_bot.size();
      sens->append("/layer_thickness", thick);
      double ly = 0;
      for (int32_t i : M.load_nodes)
        ly += y[i] - M.y0[i];
      sens->append("/load_edge/displacement", ly / double(M.load_nodes.size()));
      sens->append("/load_edge/velocity", S.load_v);
    } else {
      const std::size_t nbod = mesh.bodies.size();
      std::vector<double> m(nbod, 0), cx(nbod, 0), cy(nbod, 0), cvx(nbod, 0), cvy(nbod, 0);
      std::vector<uint8_t> seen(nn, 0);
      for (std::size_t e = 0; e < ne; ++e)
        for (int q = 0; q < 3; ++q) {
          const int32_t i = tri[3 * e + q];
          if (seen[i] || mass[i] == 0) continue;
          seen[i] = 1;
          const int32_t b = M.body[e];
          m[b] += mass[i];
          cx[b] += mass[i] * x[i];
          cy[b] += mass[i] * y[i];
          cvx[b] += mass[i] * vx[i];
          cvy[b] += mass[i] * vy[i];
        }
      for (std::size_t b = 0; b < nbod; ++b)
        if (m[b] > 0) {
          cx[b] /= m[b];
          cy[b] /= m[b];
          cvx[b] /= m[b];
          cvy[b] /= m[b];
        }
      sens->append("/bodies/x", cx.data(), nbod, true);
      sens->append("/bodies/y", cy.data(), nbod, true);
      sens->append("/bodies/vx", cvx.data(), nbod, true);
      sens->append("/bodies/vy", cvy.data(), nbod, true);
    }
    timing_.io += wall() - ti;
    return E;
  };

  auto frame = [&]() {
    if (!frames) return;
    const double ti = wall();
    char g[64];
    std::snprintf(g, sizeof g, "/frames/%06ld", frame_no++);
    const std::string G = g;
    frames->append("/frame_time", t);
    frames->write_f64(G + "/x", x.data(), nn);
    frames->write_f64(G + "/y", y.data(), nn);
    frames->write_f64(G + "/vx", vx.data(), nn);
    frames->write_f64(G + "/vy", vy.data(), nn);
    std::vector<double> sxx(ne), syy(ne), sxy(ne), s1(ne), s2(ne);
    for (std::size_t e = 0; e < ne; ++e) {
      const int32_t* tn = &tri[3 * e];
      const double X[3] = {x[tn[0]], x[tn[1]], x[tn[2]]}, Y[3] = {y[tn[0]], y[tn[1]], y[tn[2]]};
      const double VX[3] = {vx[tn[0]], vx[tn[1]], vx[tn[2]]},
                   VY[3] = {vy[tn[0]], vy[tn[1]], vy[tn[2]]};
      CstOut c;
      cst_eval(X, Y, VX, VY, M.ref[e], M.emu[e], M.elam[e], M.eks[e], c);
      sxx[e] = c.s[0];
      syy[e] = c.s[1];
      sxy[e] = c.s[2];
      principal(c.s, s1[e], s2[e]);
    }
    frames->write_f64(G + "/stress_xx", sxx.data(), ne);
    frames->write_f64(G + "/stress_yy", syy.data(), ne);
    frames->write_f64(G + "/stress_xy", sxy.data(), ne);
    frames->write_f64(G + "/sigma1", s1.data(), ne);
    frames->write_f64(G + "/sigma2", s2.data(), ne);
    std::vector<int32_t> pr;
    std::vector<double> fn, ft, nxv, nyv;
    std::vector<uint8_t> sl;
    for (std::size_t k = 0; k < C.size(); ++k) {
      if (!C.touch[k]) continue;
      pr.push_back(C.a[k]);
      pr.push_back(C.b[k]);
      fn.push_back(C.fn[k]);
      ft.push_back(C.ft[k]);
      nxv.push_back(C.nx[k]);
      nyv.push_back(C.ny[k]);
      sl.push_back(C.slide[k]);
    }
    frames->write_i32(G + "/contacts/pair", pr.data(), fn.size(), 2);
    frames->write_f64(G + "/contacts/normal_force", fn.data(), fn.size());
    frames->write_f64(G + "/contacts/tangential_force", ft.data(), ft.size());
    frames->write_f64(G + "/contacts/nx", nxv.data(), fn.size());
    frames->write_f64(G + "/contacts/ny", nyv.data(), fn.size());
    frames->write_u8(G + "/contacts/sliding", sl.data(), sl.size());
    timing_.io += wall() - ti;
  };

  // `complete` = 1 is written only after every sample is on disk (flush
  // first), so a failure at the end never leaves a file marked complete that
  // lacks data.
  auto close_all = [&](bool complete) {
    if (sens) {
      sens->attr("shear_start_time", t_shear);
      if (complete) {
        sens->flush();
        sens->attr_i32("complete", 1);
      }
      sens->close();
    }
    if (frames) {
      if (complete) {
        frames->flush();
        frames->attr_i32("complete", 1);
      }
      frames->close();
    }
  };
  auto progress = [&](bool final) {
    if (!o.progress) return;
    const double te = end_time(), w = wall() - w0;
    const double frac = te > 0 ? std::min(1.0, t / te) : 1.0;
    const double sps = w > 0 ? double(nstep - steps0) / w : 0;
    const double eta = frac > 0 ? w * (1 - frac) / frac : 0;
    char line[200];
    std::snprintf(line, sizeof line, "%s t = %.4g / %.4g s  %.3g steps/s  ETA %.0f s",
                  stage == 0 && gouge_kind ? "consolidation" : "shear", t, te, sps, eta);
    if (tty) {
      const int width = 24, fill = int(frac * width);
      std::fprintf(stderr, "\r[%.*s%*s] %s", fill, "########################", width - fill, "",
                   line);
      if (final) std::fprintf(stderr, "\n");
    } else {
      const int pct = int(frac * 100);
      if (final || pct / 5 > last_pct / 5) {
        std::fprintf(stderr, "%3d%% %s\n", pct, line);
        last_pct = pct;
      }
    }
  };

  try {
    for (;;) {
      if (t >= next_sample - 1e-9 * M.sensor_interval) {
        const Energies E = sample();
        ++nsamples;
        if (M.prm.flush_samples > 0 && nsamples % M.prm.flush_samples == 0) {
          if (sens) sens->flush();
          if (frames) frames->flush();
        }
        if (o.on_sample) o.on_sample(*this);
        next_sample += M.sensor_interval;
        if (next_sample <= t) next_sample = t + M.sensor_interval;
        if (gouge_kind && stage == 0) {
          const bool settled = t >= M.prm.consolidation_min_fraction * M.consolidation_time &&
                               E.kinetic / ke_scale < M.consolidation_ke &&
                               std::abs(last_fn / fn_target - 1) < 0.02;
          if (settled || t >= M.consolidation_time) {
            set_stage(1);
            t_shear = t;
            sum.t_shear_start = t;
            if (o.stop_at_shear) break;
          }
        }
      }
      if (t >= next_frame - 1e-9 * M.frame_interval) {
        frame();
        next_frame += M.frame_interval;
        if (next_frame <= t) next_frame = t + M.frame_interval;
      }
      if (gouge_kind ? (stage == 1 && t >= t_shear + M.duration) : t >= M.duration) break;
      if (o.until > 0 && t >= o.until) break;
      if (o.max_steps >= 0 && nstep - steps0 >= o.max_steps) break;
      if (o.interrupt && *o.interrupt) {
        const int s = int(*o.interrupt);
        close_all(false);
        throw SolverError("interrupted by signal " + std::to_string(s) + " at t = " +
                          std::to_string(t) + " s; the HDF5 files hold every sample so far");
      }
      step();
      pairs_acc += double(C.size());
      if ((nstep & 15) == 0) { // touching pairs, sampled every 16th step (cheap)
        std::size_t c = 0;
        for (std::size_t k = 0; k < C.size(); ++k)
          c += C.touch[k];
        touch_acc += 16.0 * double(c);
      }
      if (wall() - last_flush > M.flush_interval) {
        const double ti = wall();
        if (sens) sens->flush();
        if (frames) frames->flush();
        last_flush = wall();
        timing_.io += last_flush - ti;
      }
      if ((nstep & 63) == 0 && (wall() - last_prog > 0.5 || !tty)) {
        progress(false);
        last_prog = wall();
      }
    }
    if (sens) sample();
    progress(true);
    close_all(true);
  } catch (...) {
    if (o.progress) std::fprintf(stderr, "\n");
    if (sens) try {
        sens->attr("shear_start_time", t_shear);
      } catch (...) {
      }
    abandon_files();
    throw;
  }
  sum.steps = nstep - steps0;
  sum.t_end = t;
  sum.wall_s = wall() - w0;
  sum.energy = energies();
  sum.time = timing_;
  sum.mean_pairs = sum.steps ? pairs_acc / double(sum.steps) : 0;
  sum.mean_touching = sum.steps ? touch_acc / double(sum.steps) : 0;
  sum.rebuilds = S.rebuilds;
  return sum;
}

} // namespace gouge::solver
