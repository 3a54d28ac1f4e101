// `gouge run SCENE -o DIR`: meshes first when DIR/mesh.msh is missing or was
// built from other scene values (its provenance, docs/mesh-format.md), then
// runs the FDEM solver into DIR/sensors.h5 and DIR/frames.h5 (solver/README.md).
#include "commands.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/mesh/estimate.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/mesh/outputs.hpp"
#include "gouge/mesh/provenance.hpp"
#include "gouge/mesh/shape.hpp"
#include "gouge/postproc/xdmf.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/checkpoint.hpp"
#include "gouge/solver/comm.hpp"
#include "gouge/solver/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>

namespace gouge::app {
namespace {
// SIGINT / SIGTERM stop a run cleanly: the solver polls this flag before each
// step, flushes and closes its files and reports. The handler lives here, in
// the application: a library that installs handlers would take them from
// whatever program links it.
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int s) {
  g_signal = s;
}
struct SignalGuard {
  void (*old_int)(int), (*old_term)(int);
  SignalGuard() {
    g_signal = 0;
    old_int = std::signal(SIGINT, on_signal);
    old_term = std::signal(SIGTERM, on_signal);
  }
  ~SignalGuard() {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
  }
};
} // namespace

void add_run(CLI::App& app, Action& action) {
  auto* cmd =
      app.add_subcommand("run", "run the FDEM solver on a scene: DIR/sensors.h5, DIR/frames.h5");
  static std::string scene_path, dir;
  static long steps = -1;
  static double until = -1;
  static int threads = 0;
  static bool quiet = false, keep_mesh = false, resume = false;
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_option("-o,--out", dir,
                  "output directory (its mesh.msh is reused when it was built from this "
                  "scene's mesh values, else rebuilt)")
      ->required();
  cmd->add_flag("--keep-mesh", keep_mesh,
                "never rebuild DIR/mesh.msh: refuse (exit 2) when it was built from other "
                "scene values");
  cmd->add_option("--steps", steps, "stop after N steps (tests)")->check(finite_number(0));
  cmd->add_option("--until", until, "stop at simulated time T [s] (tests)")
      ->check(positive_number());
  cmd->add_option("--threads", threads, "OpenMP threads (0 = scene run.threads, else all cores)")
      ->check(CLI::Range(0, 4096));
  cmd->add_flag("-q,--quiet", quiet, "no progress bar");
  cmd->add_flag("--resume", resume,
                "continue the run in DIR from DIR/checkpoint.h5: its sensors.h5 and frames.h5 "
                "are cut back to the checkpoint and extended (the same bits as a run never "
                "stopped); refused with exit 2 for another scene, mesh or build");
  cmd->callback([&action] {
    action = [] {
      scene::Scene s = scene::load(scene_path);
      namespace fs = std::filesystem;
      const std::string msh = dir + "/mesh.msh";
      const std::string ckpt_path = dir + "/" + solver::kCheckpointFile;
      // A resume changes nothing before everything it needs has been read
      // and checked: the checkpoint, the mesh it was run on, the identity.
      solver::Checkpoint ck;
      if (resume) {
        if (!fs::exists(ckpt_path))
          throw std::invalid_argument(
              "--resume: " + ckpt_path +
              " does not exist: there is no checkpoint to continue from (the run ended before "
              "its first one, or never ran in this directory); run without --resume to start "
              "it anew");
        if (!fs::exists(msh))
          throw std::invalid_argument("--resume: " + msh +
                                      " is missing: the checkpoint's mesh is gone; run without "
                                      "--resume to start anew");
        ck = solver::read_checkpoint(ckpt_path); // CheckpointDamaged: exit 1
        keep_mesh = true;                        // the checkpoint's mesh or nothing
      }
      const solver::Comm& comm = solver::Comm::world();
      mesh::Mesh m;
      // On several ranks, rank 0 alone reads or builds the mesh (and writes
      // its files); the others read mesh.msh once it is there, or stop with
      // rank 0's exit code (rank 0 prints the message).
      auto prepare = [&]() {
        bool build = !fs::exists(msh);
        if (!build) {
          // Reused only when built by this mesher from the same mesh values:
          // a stale mesh would run silently with the old packing or geometry.
          m = mesh::read_msh(msh);
          const std::string why = mesh::mismatch(m.provenance, mesh::provenance(s));
          if (!why.empty()) {
            if (resume)
              throw solver::CheckpointMismatch(
                  "--resume: " + msh + " does not match this scene: " + why +
                  "; nothing was changed. Resume with the scene the run was started with, or run "
                  "without --resume to start anew");
            if (keep_mesh)
              throw std::invalid_argument(
                  msh + " does not match this scene: " + why +
                  ". --keep-mesh forbids rebuilding it: drop --keep-mesh to rebuild it, run the "
                  "scene it was built from, or choose another -o directory");
            if (m.provenance.known())
              std::fprintf(stderr,
                           "gouge run: %s was built from a different scene (%s); rebuilding\n",
                           msh.c_str(), why.c_str());
            else
              std::fprintf(stderr, "gouge run: %s cannot be matched to the scene: %s; rebuilding\n",
                           msh.c_str(), why.c_str());
            build = true;
          }
        } else {
          std::fprintf(stderr, "gouge run: %s missing, meshing the scene first\n", msh.c_str());
        }
        if (build) {
          mesh::check_size(s); // before the directory exists
          fs::create_directories(dir);
          mesh::Built b = mesh::build_mesh(s);
          mesh::write_outputs(b, dir); // the same four files as `gouge mesh`
          // The run takes the mesh as mesh.msh holds it, as a later run, a
          // --resume and the other ranks read it: the file groups the
          // triangles by body, which a bodies scene's mesher need not do.
          m = mesh::read_msh(msh);
        }
      };
      if (!comm.parallel()) {
        prepare();
      } else {
        std::string code = "0";
        if (comm.rank() == 0) {
          try {
            prepare();
          } catch (...) {
            code = std::to_string(exit_code_of(std::current_exception()));
            comm.bcast(code);
            throw;
          }
        }
        comm.bcast(code);
        if (code != "0") return std::stoi(code);
        if (comm.rank() != 0) m = mesh::read_msh(msh);
      }
      // On several ranks of one machine the cores are the ranks' to share.
      int local = 1;
      if (const char* l = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE"))
        local = std::max(1, std::atoi(l));
      const int nt = threads > 0         ? threads
                     : s.run.threads > 0 ? s.run.threads
                                         : std::max(1, omp_get_num_procs() / local);
      omp_set_num_threads(nt);
      solver::Solver sv(m, s);
      if (!resume && fs::exists(ckpt_path))
        std::fprintf(stderr,
                     "gouge run: starting anew: %s of the earlier run in %s goes with its files "
                     "(--resume continues a run instead)\n",
                     ckpt_path.c_str(), dir.c_str());
      if (resume) {
        const std::string why = solver::identity_mismatch(ck.id, solver::identity_of(sv));
        if (!why.empty())
          throw solver::CheckpointMismatch(
              "--resume: " + ckpt_path + " belongs to another run: " + why +
              "; nothing was changed. Resume with the scene and the gouge that wrote it, or run "
              "without --resume to start anew");
        sv.restore_state(ck.state);
        std::fprintf(stderr, "gouge run: resuming from %s at step %ld, t = %.6g s (%s)\n",
                     ckpt_path.c_str(), ck.state.nstep, ck.state.t,
                     ck.state.stage == 0 && sv.model().gouge_kind ? "consolidation" : "shear");
      }
      // The step loop goes parallel only above solver.parallel_min elements
      // (below it the barriers cost more than they save; docs/performance.md).
      const bool serial = sv.model().ne <= std::size_t(s.solver.parallel_min);
      char thr[256];
      if (serial && nt > 1)
        std::snprintf(thr, sizeof thr,
                      "1 thread (%d available; serial below solver.parallel_min = %ld elements)",
                      nt, long(s.solver.parallel_min));
      else
        std::snprintf(thr, sizeof thr, "%d thread%s", nt, nt == 1 ? "" : "s");
      if (comm.parallel()) {
        const std::string t = thr;
        std::snprintf(thr, sizeof thr,
                      "%d ranks x %s per rank (element blocks computed %.2f x "
                      "those owned on rank 0)",
                      comm.size(), t.c_str(), sv.redundancy());
      }
      std::fprintf(stderr,
                   "gouge run: %zu elements, %zu nodes, dt = %.4g s (stable %.4g s, safety %.2f), "
                   "%s, consolidation damping %.3g 1/s\n",
                   sv.model().ne, sv.model().nn, sv.dt(), sv.model().dt_stable, s.run.dt_safety,
                   thr, sv.state().mass_damping);
      solver::RunOptions o;
      o.out_dir = dir;
      o.max_steps = steps;
      o.until = until;
      o.progress = !quiet;
      o.checkpoint = true;
      o.checkpoint_interval = s.output.checkpoint_interval;
      o.resume = resume ? &ck.out : nullptr;
      // Test-only fault hook (tests/cli/resume.sh): SIGKILL before step N.
      if (const char* k = std::getenv("GOUGE_TEST_KILL_AT_STEP")) o.kill_at_step = std::atol(k);
      const SignalGuard signals;
      o.interrupt = &g_signal;
      solver::RunSummary r;
      // frames.xmf / contacts.xmf describe frames.h5 as the run left it: the
      // previous run's go first, the new ones are written (temporary name,
      // rename) once frames.h5 is closed, with its `complete` value. A run
      // killed outright leaves none; `gouge export --xdmf DIR` writes them.
      if (comm.rank() == 0)
        for (const char* x : {layout::kFramesXdmf, layout::kContactsXdmf, layout::kXdmfSideFile})
          std::filesystem::remove(std::filesystem::path(dir) / x);
      auto xdmf = [&]() {
        if (comm.rank() != 0) return false; // rank 0 wrote frames.h5
        try {
          const postproc::XdmfSummary xs = postproc::write_xdmf(dir);
          for (const auto& w : xs.warnings)
            std::cerr << "gouge run: xdmf: " << w << "\n";
          return true;
        } catch (const std::exception& e) {
          std::cerr << "gouge run: no " << layout::kFramesXdmf << ": " << e.what() << "\n";
          return false;
        }
      };
      try {
        try {
          r = sv.run(o);
        } catch (const solver::SolverError&) {
          throw;
        } catch (const std::exception& e) {
          // A failure of one rank (rank 0's files, memory) that the others
          // cannot see: they would wait for it at the next exchange. Its
          // files are closed (run() abandons them first); stop every rank.
          if (!comm.parallel()) throw;
          rank_error(e.what());
          comm.abort(int(failure));
        }
      } catch (const solver::SolverError& e) {
        std::cerr << "gouge run: error: " << e.what() << "\n";
        std::cerr << "gouge run: " << dir << "/sensors.h5 and " << dir
                  << "/frames.h5 hold the samples so far, marked complete = 0\n";
        xdmf();
        return int(failure);
      }
      const bool wrote_xdmf = xdmf();
      const auto& E = r.energy;
      std::printf("steps %ld, t = %.6g s (shear from %.6g s), wall %.2f s, %.3g element-steps/s\n",
                  r.steps, r.t_end, r.t_shear_start, r.wall_s,
                  r.wall_s > 0 ? double(r.steps) * double(sv.model().ne) / r.wall_s : 0);
      // the truncated-block edges' terms only where the scene has such edges
      char edges[160] = "";
      if (E.edge_springs != 0 || E.radiated != 0)
        std::snprintf(edges, sizeof edges, " + edge springs %.6g + radiated %.6g", E.edge_springs,
                      E.radiated);
      std::printf(
          "energy [J/m]: work %.6g = kinetic %.6g + elastic %.6g + contact %.6g + damping %.6g + "
          "friction %.6g%s; residual %.3g (%.3g %% of work)\n",
          E.initial + E.boundary_work, E.kinetic, E.elastic, E.contact, E.damping, E.friction,
          edges, E.residual(),
          E.initial + E.boundary_work != 0 ? 100 * E.residual() / (E.initial + E.boundary_work)
                                           : 0.0);
      std::printf("contact pairs per step %.1f, rebuilds %ld\n", r.mean_pairs, r.rebuilds);
      std::printf("checkpoints %ld (%s/%s), %.3f s = %.2f %% of the wall time\n", r.checkpoints,
                  dir.c_str(), solver::kCheckpointFile, r.checkpoint_s,
                  r.wall_s > 0 ? 100 * r.checkpoint_s / r.wall_s : 0.0);
      std::printf("wrote %s/sensors.h5, %s/frames.h5%s\n", dir.c_str(), dir.c_str(),
                  wrote_xdmf ? (", " + dir + "/" + layout::kFramesXdmf + ", " + dir + "/" +
                                layout::kContactsXdmf)
                                   .c_str()
                             : "");
      return int(ok);
    };
  });
}

} // namespace gouge::app
