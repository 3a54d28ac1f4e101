// `gouge status DIR`: how far the run in DIR got, from its files
// (sensors.h5, frames.h5, checkpoint.h5), and whether `gouge run --resume`
// can continue it.
#include "commands.hpp"

#include "gouge/solver/checkpoint.hpp"

#include <cstdio>
#include <filesystem>
#include <stdexcept>

namespace gouge::app {

void add_status(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand(
      "status", "how far the run in DIR got and whether gouge run --resume can continue it");
  static std::string dir;
  cmd->add_option("dir", dir, "run directory (gouge run -o DIR)")->required();
  cmd->callback([&action] {
    action = [] {
      if (!std::filesystem::is_directory(dir))
        throw std::invalid_argument("status: '" + dir + "' is not a directory");
      const solver::RunStatus r = solver::run_status(dir);
      if (!r.sensors && !r.frames && !r.checkpoint)
        throw std::invalid_argument("status: '" + dir +
                                    "' holds no run: no readable sensors.h5, frames.h5 or "
                                    "checkpoint.h5 (gouge run SCENE -o DIR writes them)");
      std::printf("%s: ", dir.c_str());
      if (r.complete == 1)
        std::printf("complete");
      else if (r.sensors)
        std::printf("incomplete (complete = %d)", r.complete);
      else
        std::printf("no readable sensors.h5");
      if (r.sensors) std::printf(", %ld samples up to t = %.6g s", r.samples, r.last_time);
      if (r.frames) std::printf(", %ld frames", r.frame_count);
      if (r.shear_start >= 0) std::printf(", shear from t = %.6g s", r.shear_start);
      std::printf("\n");
      if (!r.checkpoint) {
        std::printf("checkpoint: none; not resumable%s\n",
                    r.complete == 1 ? "" : " (gouge run SCENE -o DIR starts it anew)");
        return int(ok);
      }
      if (!r.checkpoint_error.empty()) {
        std::printf("checkpoint: %s\nnot resumable\n", r.checkpoint_error.c_str());
        return int(ok);
      }
      std::printf("checkpoint: step %ld, t = %.6g s, %s, %ld samples, %ld frames; scene hash %s\n",
                  r.ck_step, r.ck_time,
                  r.ck_stage == 0 ? "stage 0 (consolidation)" : "stage 1 (shear)", r.ck_samples,
                  r.ck_frames, r.ck_scene_hash.c_str());
      std::printf("checkpoint build: %s\n", r.ck_build.c_str());
      if (!r.build_matches)
        std::printf("not resumable by this gouge: it was written by another build (this one: "
                    "%s)\n",
                    solver::build_identity().c_str());
      else if (!r.outputs_error.empty())
        std::printf("not resumable: %s\n", r.outputs_error.c_str());
      else
        std::printf("resumable: gouge run SCENE -o %s --resume (SCENE: the scene it ran; a "
                    "longer run.duration or --until continues it further)\n",
                    dir.c_str());
      return int(ok);
    };
  });
}

} // namespace gouge::app
