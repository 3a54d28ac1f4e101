// `gouge bench SCENE`: times the shear stage on 1 and 2 threads and prints
// element-steps/s, contact pairs per step, the time split and memory per
// element (docs/performance.md). A program that prints figures, never a test.
#include "commands.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/bench.hpp"

#include <cstdio>

namespace gouge::app {

void add_bench(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("bench", "benchmark the solver's shear stage on a scene");
  static std::string scene_path;
  static long steps = 2000, warmup = 2000;
  static std::vector<int> scales{1};
  static std::vector<int> threads{1, 2};
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_option("--steps", steps, "timed shear steps");
  cmd->add_option("--warmup", warmup, "untimed consolidation steps before");
  cmd->add_option("--scale", scales, "cell lengths as multiples of the scene's (grain count grows alike)");
  cmd->add_option("--threads", threads, "thread counts to time");
  cmd->callback([&action] {
    action = [] {
      const scene::Scene base = scene::load(scene_path);
      std::printf("%-6s %-8s %-8s %-8s %-12s %-12s %-9s %-9s %-28s %s\n", "scale", "elements", "grains", "threads",
                  "elem-step/s", "grain-el/s", "pairs/st", "touch/st", "split elem/detect/contact/upd",
                  "B/elem");
      for (int k : scales) {
        scene::Scene s = base;
        s.geometry.layer_length *= k;
        const mesh::Built b = mesh::build_mesh(s);
        for (int t : threads) {
          const auto r = solver::bench_shear(b.mesh, s, warmup, steps, t);
          const double tot = r.time.elements + r.time.detection + r.time.contact + r.time.update;
          std::printf("%-6d %-8zu %-8zu %-8d %-12.3g %-12.3g %-9.0f %-9.0f %5.1f/%5.1f/%5.1f/%5.1f %%       %.0f\n", k,
                      r.elements, b.disks.size(), t, r.elem_steps_per_s, r.grain_elem_steps_per_s,
                      r.pairs_per_step, r.touching_per_step, 100 * r.time.elements / tot,
                      100 * r.time.detection / tot, 100 * r.time.contact / tot, 100 * r.time.update / tot,
                      r.bytes_per_element);
        }
      }
      std::printf("peak RSS %.1f MB\n", double(solver::peak_rss_bytes()) / 1048576.0);
      return int(ok);
    };
  });
}

} // namespace gouge::app
