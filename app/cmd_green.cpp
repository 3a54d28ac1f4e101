// `gouge green DIR`: the formation blocks' numerical Green's function for the
// far-field prediction (solver/include/gouge/solver/green.hpp, docs/farfield.md).
// Reads DIR/sensors.h5 (the scene, the sample grid, the face record) and
// DIR/mesh.msh, runs one impulse per far-field receiver component and face
// condition (free, clamped) on the receiver's block, and writes DIR/green.h5,
// which `gouge analyze` then uses.
#include "commands.hpp"

#include "gouge/layout/layout.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/mesh/provenance.hpp"
#include "gouge/mesh/shape.hpp"
#include "gouge/postproc/common.hpp"
#include "gouge/postproc/farfield.hpp"
#include "gouge/postproc/io.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/green.hpp"
#include "gouge/solver/solver.hpp"

#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

namespace gouge::app {
namespace {
namespace fs = std::filesystem;
using postproc::InputError;
} // namespace

void add_green(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "green", "the blocks' Green's function for the far-field prediction: one impulse run per "
               "far-field receiver component and face condition, written to DIR/green.h5");
  static std::string dir;
  static double length = 8e-3;
  static int threads = 0;
  static bool quiet = false;
  cmd->add_option("dir", dir, "run directory (holds sensors.h5 with the face record, mesh.msh)")
      ->required();
  cmd->add_option("--length", length,
                  "duration of each kernel [s]; the block's response must have decayed by then "
                  "(gouge analyze reports the kernels' tail)")
      ->capture_default_str()
      ->check(positive_number());
  cmd->add_option("--threads", threads, "threads (default: all processors); one impulse run each")
      ->check(CLI::Range(0, 4096));
  cmd->add_flag("-q,--quiet", quiet, "no progress bar");
  cmd->callback([&action] {
    action = [] {
      if (!fs::is_directory(dir)) throw InputError("run directory '" + dir + "' does not exist");
      const std::string sens = dir + "/" + layout::kSensorsFile, msh = dir + "/mesh.msh";
      if (!fs::exists(msh))
        throw InputError("'" + msh + "' does not exist: gouge green needs the run's mesh");
      const postproc::SensorData sd = postproc::read_sensors(sens);
      if (sd.scene_toml.empty()) throw InputError("'" + sens + "' has no scene attribute");
      const postproc::FarfieldInput in = postproc::read_farfield_input(sens);
      if (in.nff == 0)
        throw InputError("'" + sens +
                         "' has no far-field points: the scene's sensors.farfield "
                         "is empty, so there is no receiver to compute a Green's function for");
      scene::Scene s = scene::parse(sd.scene_toml, sens + " (scene attribute)");
      mesh::Mesh m = mesh::read_msh(msh);
      const std::string why = mesh::mismatch(m.provenance, mesh::provenance(s));
      if (!why.empty())
        throw InputError("'" + msh + "' is not the mesh of the run in '" + sens + "': " + why);
      solver::Solver sv(m, s);
      const solver::Model& M = sv.model();
      if (in.nt < 3) throw InputError("'" + sens + "' has fewer than 3 samples");
      // The sample grid: the run samples at the first step at or after each
      // multiple of output.sensor_interval, so intervals are whole steps.
      std::vector<double> d;
      for (std::size_t k = 1; k < in.nt; ++k)
        d.push_back(in.time[k] - in.time[k - 1]);
      std::nth_element(d.begin(), d.begin() + long(d.size() / 2), d.end());
      const double interval = d[d.size() / 2];
      const long sps = std::max(1L, long(std::lround(interval / M.dt)));
      const std::size_t ns =
          std::min(in.nt, std::size_t(std::ceil(length / (double(sps) * M.dt))) + 1);
      solver::LinearBlock LB[2] = {
          solver::linear_block(M, solver::Role::upper_block, in.face[0].node),
          solver::linear_block(M, solver::Role::lower_block, in.face[1].node)};
      postproc::GreenFile g;
      g.interval = double(sps) * M.dt;
      g.dt = M.dt;
      g.steps_per_sample = sps;
      g.nsamples = ns;
      g.receivers.resize(in.nff);
      struct Job {
        std::size_t r;
        int b, c;
        solver::FaceCondition fc;
      };
      std::vector<Job> jobs;
      for (std::size_t r = 0; r < in.nff; ++r) {
        const int32_t node = M.farfield[r];
        const int32_t master = M.slave_of[node] >= 0 ? M.slave_of[node] : node;
        int b = -1;
        for (int q = 0; q < 2; ++q)
          if (LB[q].local[master] >= 0) b = q;
        if (b < 0)
          throw InputError("far-field point " + std::to_string(r) + " (node " +
                           std::to_string(node) + ") is not in a formation block");
        postproc::GreenReceiver& R = g.receivers[r];
        R.node = master;
        R.block = b + 1;
        bool moving = false;
        for (int8_t a : LB[b].anchor_dir)
          moving = moving || a >= 0;
        R.anchored = moving ? 1 : 0;
        R.face_node = in.face[b].node;
        for (int32_t a : R.face_node)
          R.face_x0.push_back(M.x0[a]);
        for (int c = 0; c < 2; ++c)
          for (auto fc : {solver::FaceCondition::free, solver::FaceCondition::clamped})
            jobs.push_back({r, b, c, fc});
      }
      std::vector<solver::ImpulseResponse> out(jobs.size());
      std::vector<std::atomic<double>> done(jobs.size());
      for (auto& x : done)
        x = 0;
      const int nt = threads > 0 ? threads : omp_get_num_procs();
      const bool tty = isatty(2);
      const auto w0 = std::chrono::steady_clock::now();
      std::fprintf(stderr,
                   "gouge green: %zu impulse runs (%zu receivers x 2 components x free, clamped "
                   "face), %zu samples of %ld steps each (%.4g s), blocks of %zu and %zu nodes, "
                   "%d thread%s\n",
                   jobs.size(), in.nff, ns, sps, double(ns) * g.interval, LB[0].node.size(),
                   LB[1].node.size(), nt, nt == 1 ? "" : "s");
      auto show = [&](bool final) {
        if (quiet) return;
        double f = 0;
        for (auto& x : done)
          f += x.load();
        f /= double(jobs.size());
        const double w =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
        const int width = 24, fill = int(f * width);
        std::fprintf(stderr, "%s[%.*s%*s] %3.0f%%  %.0f s, ETA %.0f s%s", tty ? "\r" : "", fill,
                     "########################", width - fill, "", 100 * f, w,
                     f > 0 ? w * (1 - f) / f : 0.0, tty && !final ? "" : "\n");
      };
      std::atomic<int> shown{-1};
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
      for (std::size_t q = 0; q < jobs.size(); ++q) {
        const Job& j = jobs[q];
        const solver::LinearBlock& B = LB[j.b];
        out[q] = solver::impulse_response(
            B, B.local[g.receivers[j.r].node], j.c, j.fc, sps, ns, [&, q](double f) {
              done[q] = f;
              if (omp_get_thread_num() == 0) {
                double tot = 0;
                for (auto& x : done)
                  tot += x.load();
                const int pct = int(100 * tot / double(jobs.size()));
                if (pct / (tty ? 1 : 10) != shown.load() / (tty ? 1 : 10)) {
                  shown = pct;
#pragma omp critical(green_progress)
                  show(false);
                }
              }
            });
      }
      if (shown.load() < 100) show(true);
      for (std::size_t q = 0; q < jobs.size(); ++q) {
        const Job& j = jobs[q];
        postproc::GreenReceiver& R = g.receivers[j.r];
        if (j.fc == solver::FaceCondition::free) {
          R.free_face[j.c] = std::move(out[q].face);
          R.free_gk[j.c] = std::move(out[q].gk);
          R.free_gc[j.c] = std::move(out[q].gc);
        } else {
          R.clamped_face[j.c] = std::move(out[q].face);
          R.clamped_gk[j.c] = std::move(out[q].gk);
          R.clamped_gc[j.c] = std::move(out[q].gc);
        }
      }
      const std::string path = dir + "/" + postproc::kGreenFile;
      postproc::write_green(path, g);
      std::printf("wrote %s (%zu receivers, %zu samples per kernel)\n", path.c_str(), in.nff, ns);
      return int(ok);
    };
  });
}

} // namespace gouge::app
