// `gouge bench SCENE`: times the shear stage on 1 and 2 threads and prints
// element-steps/s, contact pairs per step, the time split and memory per
// element (docs/performance.md). A program that prints figures, never a test.
#include "commands.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/bench.hpp"
#include "gouge/solver/checkpoint.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace gouge::app {

void add_bench(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("bench", "benchmark the solver's shear stage on a scene");
  static std::string scene_path;
  static long steps = 2000;
  static double max_cons = 2e-3;
  static std::vector<int> scales{1};
  static std::vector<int> threads{1, 2};
  static std::string from;
  static bool phases = false;
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_option("--steps", steps, "timed shear steps");
  cmd->add_option("--consolidation", max_cons, "longest untimed consolidation before timing [s]");
  cmd->add_option("--scale", scales,
                  "cell lengths as multiples of the scene's (grain count grows alike)");
  cmd->add_option("--threads", threads, "thread counts to time");
  cmd->add_option("--from-checkpoint", from,
                  "start from DIR/checkpoint.h5 of a gouge run of this scene (e.g. one stopped "
                  "with --until after consolidation) instead of consolidating from t = 0; one "
                  "written during the consolidation is consolidated on, untimed, to its "
                  "criterion or to t = --consolidation (give e.g. 1e-9 to time it as it is)");
  cmd->add_flag("--phases", phases,
                "also print each rank's step by phase (us per step, waits included), e.g. to "
                "see where ranks wait for each other");
  cmd->callback([&action] {
    action = [] {
      const scene::Scene s = scene::load(scene_path);
      solver::Checkpoint ck;
      if (!from.empty() && !std::filesystem::exists(from + "/" + solver::kCheckpointFile))
        throw std::invalid_argument("--from-checkpoint: " + from + "/" + solver::kCheckpointFile +
                                    " does not exist (gouge run SCENE -o DIR writes it)");
      if (!from.empty()) // read before the mesh is built: a bad path fails at once
        ck = solver::read_checkpoint(from + "/" + solver::kCheckpointFile);
      const mesh::Built b = mesh::build_mesh(s);
      if (!from.empty()) {
        const std::string why =
            solver::identity_mismatch(ck.id, solver::identity_of(solver::Solver(b.mesh, s)));
        if (!why.empty())
          throw solver::CheckpointMismatch("--from-checkpoint: " + from + "/" +
                                           solver::kCheckpointFile +
                                           " is not of this scene and build: " + why);
      }
      solver::bench_table(b.mesh, b.disks.size(), s, steps, scales, threads, max_cons,
                          from.empty() ? nullptr : &ck.state, "mesh", phases);
      return int(ok);
    };
  });
}

} // namespace gouge::app
