// The run driver: stages, sampling on a simulated-time grid, HDF5 output,
// progress, the interrupt flag and the blow-up checks. The files' layout is
// docs/output-format.md; writing them is RunOutput's (output.cpp).
#include "gouge/solver/checkpoint.hpp"
#include "gouge/solver/guards.hpp"
#include "gouge/solver/output.hpp"
#include "gouge/solver/solver.hpp"

#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <csignal>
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

static_assert(int(Role::grain) == int(layout::BodyRole::grain) &&
                  int(Role::upper_block) == int(layout::BodyRole::upper_block) &&
                  int(Role::lower_block) == int(layout::BodyRole::lower_block) &&
                  int(Role::other) == int(layout::BodyRole::other),
              "the solver's roles are written as the layout's body roles");

RunSummary Solver::run(const RunOptions& o) {
  RunSummary sum;
  const double w0 = wall();
  if (st_.stage == 1 && st_.shear_t0 >= 0) sum.t_shear_start = st_.shear_t0; // resumed in shear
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

  // The run's files (output.hpp): the solver hands over plain arrays, the
  // writer owns every dataset name and the crash semantics.
  std::unique_ptr<RunOutput> files;
  // On several ranks every rank holds the same State and runs this driver
  // alike; rank 0 alone writes the files.
  sh_.signal = o.interrupt;
  sh_.agreed_signal = 0;
  struct ForgetSignal { // the flag is the caller's: not read after run() returns
    Share& h;
    ~ForgetSignal() { h.signal = nullptr; }
  } forget{sh_};
  if (!o.out_dir.empty() && sh_.rank == 0) {
    MeshOut mo;
    mo.nn = nn;
    mo.ne = ne;
    mo.x0 = M.x0.data();
    mo.y0 = M.y0.data();
    mo.tri = tri.data();
    mo.body = M.body.data();
    mo.particle = M.particle.data();
    // A body's role is the Model's (solver::Role and layout::BodyRole share
    // their codes: 0 grain, 1 upper block, 2 lower block, 3 other).
    for (Role r : M.body_roles)
      mo.body_roles.push_back(layout::BodyRole(int(r)));
    mo.body_names = M.body_names;
    const RunMeta meta{M.scene_toml,
                       "gouge FDEM: " + std::string(ElementLaw::name) + " element law (CST), " +
                           M.contact.law + " contact law, leapfrog",
                       M.dt, M.dt_stable};
    if (o.resume) {
      files = std::make_unique<RunOutput>(o.out_dir, meta, *o.resume);
    } else {
      // A fresh run's files never sit beside another run's checkpoint.
      if (o.checkpoint) std::remove((o.out_dir + "/" + kCheckpointFile).c_str());
      files = std::make_unique<RunOutput>(o.out_dir, meta, mo);
    }
  }
  // Checkpoints (checkpoint.hpp): the files are flushed and fsynced first,
  // so that every row the checkpoint counts is on the disk before it is.
  const bool ckpt = o.checkpoint && files;
  const Identity ident = ckpt ? identity_of(*this) : Identity{};
  const std::string ckpt_path = o.out_dir + "/" + kCheckpointFile;
  // (rank 0 alone writes it; every rank calls sync_nodes() first)
  const bool any_ckpt = o.checkpoint && !o.out_dir.empty();
  auto checkpoint = [&]() {
    const double ti = wall();
    const OutputMark mark = files->sync();
    write_checkpoint(ckpt_path, ident, st_, mark);
    timing_.io += wall() - ti;
    ++sum.checkpoints;
    sum.checkpoint_s += wall() - ti;
  };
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
  long& nsamples = sch.nsamples;
  double last_flush = wall();
  const bool tty = isatty(2);
  double last_prog = wall();
  // The shear stage's start is the State's (set_stage(1) sets it, so a run of
  // a solver put into shear from outside ends after run.duration as well).
  const double& t_shear = S.shear_t0;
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
      if (sa == 0 && (sb == 1 || sb == 2)) {
        Fx[sb] += f[6] + f[8] + f[10];
        Fy[sb] += f[7] + f[9] + f[11];
      } else if (sb == 0 && (sa == 1 || sa == 2)) {
        Fx[sa] += f[0] + f[2] + f[4];
        Fy[sa] += f[1] + f[3] + f[5];
      }
    }
  };
  double& last_fn = sch.last_fn;
  // The block faces (mesh node sets face_upper, face_lower; masters, in the
  // sets' order): the grains' contact force on each face node is summed every
  // step and written as its mean over the sample interval, the impulse the
  // block received (the far-field prediction's input, docs/farfield.md).
  std::vector<int32_t> face_nodes[2];
  std::vector<int32_t> face_slot;
  // (Sized for every gouge run, so that a checkpoint's face/ fields have
  // their shape; summed only when there are files to write them to.)
  if (gouge_kind) {
    face_slot.assign(nn, -1);
    int32_t slot = 0;
    const char* names[2] = {"face_upper", "face_lower"};
    for (int b = 0; b < 2; ++b) {
      const auto it = mesh_->node_sets.find(names[b]);
      if (it == mesh_->node_sets.end()) continue;
      for (int32_t i : it->second) {
        const int32_t m = M.slave_of[i] >= 0 ? M.slave_of[i] : i;
        if (face_slot[m] >= 0) continue;
        face_slot[m] = slot++;
        face_nodes[b].push_back(m);
      }
    }
    if (S.face_fsum.size() != 2 * std::size_t(slot)) { // a fresh run (a resume keeps its sums)
      S.face_fsum.assign(2 * std::size_t(slot), 0.0);
      S.face_steps = 0;
    }
  }
  // On several ranks with the grain law per rank (Share::local) a rank
  // holds the touching pairs' forces at its own nodes only: each rank sums
  // its own face nodes, and rank 0 takes the others' at each sample and
  // checkpoint (gather_face). Otherwise rank 0 sums them all.
  const bool face_ranks = sh_.local && !o.out_dir.empty() && M.face_record && gouge_kind;
  const std::size_t nface =
      (files || face_ranks) && M.face_record ? face_nodes[0].size() + face_nodes[1].size() : 0;
  face_nodes_.clear();
  if (face_ranks) {
    face_nodes_ = face_nodes[0];
    face_nodes_.insert(face_nodes_.end(), face_nodes[1].begin(), face_nodes[1].end());
  }
  // before a checkpoint: every rank's face sums on rank 0, which writes it
  auto whole = [&]() {
    sync_nodes();
    if (face_ranks) gather_face(false, false);
  };
  // After a step: its list of touching pairs (tlist_, ascending) is the
  // pairs whose touch flag is set, in the order a scan of every pair takes
  // them (the law's finish leaves the flags as the pass set them).
  auto accumulate_face = [&]() {
    double* fs = S.face_fsum.data();
    assert(tlist_.size() == std::size_t(std::count(C.touch.begin(), C.touch.end(), uint8_t(1))));
    for (const int32_t kk : tlist_) {
      const std::size_t k = std::size_t(kk);
      const int sa = int(M.role[C.a[k]]), sb = int(M.role[C.b[k]]);
      int32_t e;
      const double* f;
      if (sa == 0 && (sb == 1 || sb == 2)) {
        e = C.b[k];
        f = &C.force[12 * k + 6];
      } else if (sb == 0 && (sa == 1 || sa == 2)) {
        e = C.a[k];
        f = &C.force[12 * k];
      } else {
        continue;
      }
      for (int q = 0; q < 3; ++q) {
        int32_t i = tri[3 * e + q];
        if (M.slave_of[i] >= 0) i = M.slave_of[i];
        const int32_t sl = face_slot[i];
        if (sl < 0 || (face_ranks && !owns_face(i))) continue;
        fs[2 * sl] += f[2 * q];
        fs[2 * sl + 1] += f[2 * q + 1];
      }
    }
    ++S.face_steps;
  };
  auto end_time = [&]() {
    double e =
        gouge_kind ? (t_shear >= 0 ? t_shear : M.consolidation_time) + M.duration : M.duration;
    if (o.until > 0) e = std::min(e, o.until);
    return e;
  };
  double pairs_acc = 0, touch_acc = 0;
  long steps0 = nstep;
  // The run guards (guards.hpp): dissipation after every step, the book at
  // every sample, penetration and forces every check_interval steps.
  Guards guards(M, S);

  // The nodes a gouge scene's sample reads (the files' sensors, faces, load
  // and drive edges); on several ranks they alone reach rank 0, where a
  // bodies scene's sample, which reads every node, makes them all whole.
  std::vector<int32_t> sampled;
  if (gouge_kind && !o.out_dir.empty()) {
    const std::vector<int32_t>* sets[] = {&M.sens_top,   &M.sens_bot,    &M.farfield,
                                          &M.load_nodes, &M.drive_nodes, &face_nodes[0],
                                          &face_nodes[1]};
    for (const std::vector<int32_t>* set : sets)
      sampled.insert(sampled.end(), set->begin(), set->end());
    std::sort(sampled.begin(), sampled.end());
    sampled.erase(std::unique(sampled.begin(), sampled.end()), sampled.end());
  }
  auto sample = [&]() {
    struct Timed { // (every way out of the sample, a throw included)
      Timings& tm;
      double t0 = wall();
      ~Timed() {
        tm.sample += wall() - t0;
        ++tm.samples;
      }
    } timed{timing_};
    // (the interface forces read every touching pair's, the energy every
    // contact's spring)
    sync_contacts();
    // (energies() needs no node made whole, where the law gives its
    // contact energy by pair)
    if (!gouge_kind || law_->energy_terms() == 0)
      sync_nodes(false);
    else if (!sampled.empty())
      gather_to_root(sampled);
    const double ti = wall();
    const Energies E = energies();
    // a non-finite term: the guard names its node or element, as the
    // serial run does, from every node's values
    if (!E.finite()) sync_nodes();
    guards.at_sample(M, S, E); // before the growth check: its causes are the more specific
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
    if (face_ranks) gather_face(false, true); // (each rank's own sums then start again)
    if (!files) return E;
    SampleOut so;
    so.time = t;
    so.stage = double(stage);
    so.kinetic = E.kinetic;
    so.elastic = E.elastic;
    so.contact = E.contact;
    so.boundary_work = E.boundary_work + E.initial;
    so.damping = E.damping;
    so.friction_diss = E.friction;
    so.gouge = gouge_kind;
    std::vector<double> rows[8];      // sensor rows: top vx vy x, bottom vx vy x, far field vx vy
    std::vector<double> face_rows[8]; // face rows: upper fx fy ux uy, lower fx fy ux uy
    std::vector<double> m, cx, cy, cvx, cvy;
    if (gouge_kind) {
      const double mu_u = Fy[1] != 0 ? -Fx[1] / Fy[1] : 0, mu_l = Fy[2] != 0 ? -Fx[2] / Fy[2] : 0;
      so.friction = 0.5 * (mu_u + mu_l);
      so.friction_upper = mu_u;
      so.friction_lower = mu_l;
      so.shear_force = 0.5 * (Fx[2] - Fx[1]);
      so.normal_force = 0.5 * (Fy[1] - Fy[2]);
      auto fill = [&](const std::vector<int32_t>& s, std::vector<double>* r, bool with_x) {
        for (int32_t i : s) {
          r[0].push_back(vx[i]);
          r[1].push_back(vy[i]);
          if (with_x) r[2].push_back(wrap(x[i], period));
        }
      };
      fill(M.sens_top, rows, true);
      fill(M.sens_bot, rows + 3, true);
      fill(M.farfield, rows + 6, false);
      so.n_top = M.sens_top.size();
      so.n_bottom = M.sens_bot.size();
      so.n_farfield = M.farfield.size();
      so.top_vx = rows[0].data();
      so.top_vy = rows[1].data();
      so.top_x = rows[2].data();
      so.bottom_vx = rows[3].data();
      so.bottom_vy = rows[4].data();
      so.bottom_x = rows[5].data();
      so.ff_vx = rows[6].data();
      so.ff_vy = rows[7].data();
      double yt = 0, yb = 0;
      for (int32_t i : M.sens_top)
        yt += y[i];
      for (int32_t i : M.sens_bot)
        yb += y[i];
      double thick = H;
      if (!M.sens_top.empty() && !M.sens_bot.empty())
        thick = yt / M.sens_top.size() - yb / M.sens_bot.size();
      so.layer_thickness = thick;
      double ly = 0;
      for (int32_t i : M.load_nodes)
        ly += y[i] - M.y0[i];
      so.load_displacement = ly / double(M.load_nodes.size());
      so.load_velocity = S.load_v;
      if (nface) {
        const double inv = S.face_steps > 0 ? 1.0 / double(S.face_steps) : 0.0;
        std::size_t sl = 0;
        for (int b = 0; b < 2; ++b)
          for (int32_t i : face_nodes[b]) {
            face_rows[4 * b].push_back(S.face_fsum[2 * sl] * inv);
            face_rows[4 * b + 1].push_back(S.face_fsum[2 * sl + 1] * inv);
            face_rows[4 * b + 2].push_back(x[i] - M.x0[i]);
            face_rows[4 * b + 3].push_back(y[i] - M.y0[i]);
            ++sl;
          }
        std::fill(S.face_fsum.begin(), S.face_fsum.end(), 0.0);
        S.face_steps = 0;
        so.n_face_upper = face_nodes[0].size();
        so.n_face_lower = face_nodes[1].size();
        so.face_upper_node = face_nodes[0].data();
        so.face_lower_node = face_nodes[1].data();
        so.fu_fx = face_rows[0].data();
        so.fu_fy = face_rows[1].data();
        so.fu_ux = face_rows[2].data();
        so.fu_uy = face_rows[3].data();
        so.fl_fx = face_rows[4].data();
        so.fl_fy = face_rows[5].data();
        so.fl_ux = face_rows[6].data();
        so.fl_uy = face_rows[7].data();
      }
      // The drive's and the load's displacement: the truncated edges'
      // anchors when the scene has them, else the kinematic edges' nodes.
      bool drive_anchor = false, load_anchor = false;
      for (const AbsorbingEdge& e : M.absorbing.edges) {
        drive_anchor = drive_anchor || e.anchor == Anchor::drive;
        load_anchor = load_anchor || e.anchor == Anchor::load;
      }
      double dx = 0;
      for (int32_t i : M.drive_nodes)
        dx += x[i] - M.x0[i];
      so.drive_x = drive_anchor            ? S.absorbing.drive_x
                   : M.drive_nodes.empty() ? 0.0
                                           : dx / double(M.drive_nodes.size());
      so.load_y = load_anchor ? S.absorbing.load_y : so.load_displacement;
    } else {
      const std::size_t nbod = M.body_names.size();
      m.assign(nbod, 0);
      cx.assign(nbod, 0);
      cy.assign(nbod, 0);
      cvx.assign(nbod, 0);
      cvy.assign(nbod, 0);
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
      so.n_bodies = nbod;
      so.body_x = cx.data();
      so.body_y = cy.data();
      so.body_vx = cvx.data();
      so.body_vy = cvy.data();
    }
    files->sample(so);
    timing_.io += wall() - ti;
    return E;
  };

  auto frame = [&]() {
    sync_nodes(false); // collective: before the ranks without files return (no force is read)
    if (!files) return;
    const double ti = wall();
    std::vector<double> st(3 * ne), s1(ne), s2(ne);
    for (std::size_t e = 0; e < ne; ++e) {
      const int32_t* tn = &tri[3 * e];
      const double X[3] = {x[tn[0]], x[tn[1]], x[tn[2]]}, Y[3] = {y[tn[0]], y[tn[1]], y[tn[2]]};
      const double VX[3] = {vx[tn[0]], vx[tn[1]], vx[tn[2]]},
                   VY[3] = {vy[tn[0]], vy[tn[1]], vy[tn[2]]};
      CstOut c;
      ElementLaw::eval(X, Y, VX, VY, M.ref[e], {M.emu[e], M.elam[e], M.eks[e]}, c);
      for (int q = 0; q < 3; ++q)
        st[3 * e + q] = c.s[q];
      principal(c.s, s1[e], s2[e]);
    }
    std::vector<int32_t> pr;
    std::vector<double> fn, ft, nrm;
    std::vector<uint8_t> sl;
    for (std::size_t k = 0; k < C.size(); ++k) {
      if (!C.touch[k]) continue;
      pr.push_back(C.a[k]);
      pr.push_back(C.b[k]);
      fn.push_back(C.fn[k]);
      ft.push_back(C.ft[k]);
      nrm.push_back(C.nx[k]);
      nrm.push_back(C.ny[k]);
      sl.push_back(C.slide[k]);
    }
    // grain contacts as the law sees them (law "pair": each touching pair)
    std::vector<int32_t> gb, gq, gp;
    std::vector<double> gpt, gn, gfn, gft;
    std::vector<uint8_t> gsl;
    const GrainContacts& G = st_.grains;
    if (!G.start.empty()) {
      for (std::size_t c = 0; c < G.size(); ++c) {
        gb.push_back(M.part_body[G.part_a[c]]);
        gb.push_back(M.part_body[G.part_b[c]]);
        gq.push_back(M.part_particle[G.part_a[c]]);
        gq.push_back(M.part_particle[G.part_b[c]]);
        gp.push_back(G.start[c + 1] - G.start[c]);
        gpt.push_back(G.px[c]);
        gpt.push_back(G.py[c]);
        gn.push_back(G.nx[c]);
        gn.push_back(G.ny[c]);
        gfn.push_back(G.fn[c]);
        gft.push_back(G.ft[c]);
        gsl.push_back(G.slide[c]);
      }
    } else {
      for (std::size_t k = 0; k < C.size(); ++k) {
        if (!C.touch[k]) continue;
        gb.push_back(M.body[C.a[k]]);
        gb.push_back(M.body[C.b[k]]);
        gq.push_back(M.particle[C.a[k]]);
        gq.push_back(M.particle[C.b[k]]);
        gp.push_back(1);
        double cx[3], cy[3], tx[3], ty[3];
        pair_coords(M, st_, k, cx, cy, tx, ty);
        double px = 0, py = 0;
        for (int q = 0; q < 3; ++q) {
          px += C.w[6 * k + q] * cx[q];
          py += C.w[6 * k + q] * cy[q];
        }
        gpt.push_back(px);
        gpt.push_back(py);
        gn.push_back(C.nx[k]);
        gn.push_back(C.ny[k]);
        gfn.push_back(C.fn[k]);
        gft.push_back(C.ft[k]);
        gsl.push_back(C.slide[k]);
      }
    }
    FrameOut fo;
    fo.gc = gfn.size();
    fo.g_bodies = gb.data();
    fo.g_particles = gq.data();
    fo.g_pairs = gp.data();
    fo.g_point = gpt.data();
    fo.g_normal = gn.data();
    fo.g_fn = gfn.data();
    fo.g_ft = gft.data();
    fo.g_sliding = gsl.data();
    fo.time = t;
    fo.nn = nn;
    fo.ne = ne;
    fo.nc = fn.size();
    fo.x = x.data();
    fo.y = y.data();
    fo.vx = vx.data();
    fo.vy = vy.data();
    fo.stress = st.data();
    fo.sigma1 = s1.data();
    fo.sigma2 = s2.data();
    fo.pair = pr.data();
    fo.fn = fn.data();
    fo.ft = ft.data();
    fo.normal = nrm.data();
    fo.sliding = sl.data();
    fo.x0 = M.x0.data();
    fo.y0 = M.y0.data();
    fo.tri = tri.data();
    fo.particle = M.particle.data();
    fo.period = period;
    files->frame(fo);
    timing_.io += wall() - ti;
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
        sch.sampled_step = nstep;
        ++nsamples;
        if (M.prm.flush_samples > 0 && nsamples % M.prm.flush_samples == 0) {
          if (files) files->flush();
        }
        if (o.on_sample) {
          sync_nodes(); // (a caller's hook may read any node's force)
          o.on_sample(*this);
        }
        next_sample += M.sensor_interval;
        if (next_sample <= t) next_sample = t + M.sensor_interval;
        if (gouge_kind && stage == 0) {
          const bool settled = t >= M.prm.consolidation_min_fraction * M.consolidation_time &&
                               E.kinetic / ke_scale < M.consolidation_ke &&
                               std::abs(last_fn / fn_target - 1) < 0.02;
          if (settled || t >= M.consolidation_time) {
            set_stage(1);
            sum.t_shear_start = t;
            if (files) files->set_shear_start(t);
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
      // on several ranks, the signal any rank saw by the end of the last step
      const int sig = sh_.size > 1 ? sh_.agreed_signal : (o.interrupt ? int(*o.interrupt) : 0);
      if (sig) {
        const int s = sig;
        whole();
        if (ckpt) checkpoint();
        if (files) files->abandon();
        throw SolverError("interrupted by signal " + std::to_string(s) + " at t = " +
                          std::to_string(t) + " s; the HDF5 files hold every sample so far" +
                          (ckpt ? "; " + ckpt_path + " continues it (gouge run --resume)" : ""));
      }
      if (nstep == o.kill_at_step) std::raise(SIGKILL); // test-only fault hook
      // At absolute step counts, so that a resumed run checkpoints where the
      // uninterrupted one does; not at the step it resumed from.
      if (any_ckpt && o.checkpoint_interval > 0 && nstep > steps0 &&
          nstep % o.checkpoint_interval == 0) {
        whole();
        if (ckpt) checkpoint();
      }
      step();
      if (nface) accumulate_face();
      guards.after_step(M, S, [this] { sync_nodes(); });
      if (M.prm.check_interval > 0 && nstep % M.prm.check_interval == 0) {
        // (several ranks: the step's check_ranks() holds the verdict; the
        // nodes are made whole for a serial scan only where a force is not
        // finite, so that the error is the serial run's)
        if (sh_.size > 1 && !sh_.check_force) {
          guards.scan(M, S, &sh_.check_pen);
        } else {
          sync_nodes();
          guards.scan(M, S);
        }
      }
      pairs_acc += double(C.size());
      if ((nstep & 15) == 0) // touching pairs, sampled every 16th step
        touch_acc += 16.0 * double(tlist_.size());
      if (wall() - last_flush > M.flush_interval) {
        const double ti = wall();
        if (files) files->flush();
        last_flush = wall();
        timing_.io += last_flush - ti;
      }
      if ((nstep & 63) == 0 && (wall() - last_prog > 0.5 || !tty)) {
        progress(false);
        last_prog = wall();
      }
    }
    // The last checkpoint is the loop's state at the end, before the final
    // sample: a resume with a later end (--until, run.duration) goes on
    // from here as if the run had never stopped. The final sample is the
    // state the run ends in, unless the loop's last sample was of it.
    whole(); // the State a caller reads after run() is whole on every rank
    if (ckpt) checkpoint();
    // (not `files`: every rank takes the same branch, sample() is collective)
    if (!o.out_dir.empty() && nstep != sch.sampled_step)
      sample();
    else
      guards.at_sample(M, S, energies());
    progress(true);
    if (files) files->finish();
  } catch (...) {
    if (o.progress) std::fprintf(stderr, "\n");
    if (files) files->abandon();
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
  sum.guards = guards.report();
  return sum;
}

} // namespace gouge::solver
