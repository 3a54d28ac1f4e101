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
  static long steps = 2000;
  static double max_cons = 2e-3;
  static std::vector<int> scales{1};
  static std::vector<int> threads{1, 2};
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_option("--steps", steps, "timed shear steps");
  cmd->add_option("--consolidation", max_cons, "longest untimed consolidation before timing [s]");
  cmd->add_option("--scale", scales,
                  "cell lengths as multiples of the scene's (grain count grows alike)");
  cmd->add_option("--threads", threads, "thread counts to time");
  cmd->callback([&action] {
    action = [] {
      const scene::Scene s = scene::load(scene_path);
      const mesh::Built b = mesh::build_mesh(s);
      solver::Solver base(b.mesh, s);
      solver::consolidate(base, max_cons);
      std::printf("consolidated to t = %.4g s, dt = %.4g s\n", base.t, base.dt);
      std::printf("%-6s %-8s %-8s %-12s %-12s %-9s %-9s %-30s %s\n", "scale", "elements", "threads",
                  "elem-step/s", "grain-el/s", "pairs/st", "touch/st",
                  "elem/detect/contact/update %", "B/elem");
      for (int k : scales) {
        std::vector<double> st[4];
        const mesh::Mesh tm = solver::tile(base, k, st);
        scene::Scene sk = s;
        sk.geometry.layer_length *= k;
        solver::Solver sv(tm, sk);
        sv.x = st[0];
        sv.y = st[1];
        sv.vx = st[2];
        sv.vy = st[3];
        sv.set_stage(1);
        for (int t : threads) {
          const auto r = solver::bench_shear(sv, steps, t);
          const double tot = r.time.elements + r.time.detection + r.time.contact + r.time.update;
          std::printf("%-6d %-8zu %-8d %-12.3g %-12.3g %-9.0f %-9.0f %5.1f/%5.1f/%5.1f/%5.1f       "
                      "   %.0f\n",
                      k, r.elements, t, r.elem_steps_per_s, r.grain_elem_steps_per_s,
                      r.pairs_per_step, r.touching_per_step, 100 * r.time.elements / tot,
                      100 * r.time.detection / tot, 100 * r.time.contact / tot,
                      100 * r.time.update / tot, r.bytes_per_element);
        }
      }
      std::printf("peak RSS %.1f MB\n", double(solver::peak_rss_bytes()) / 1048576.0);
      return int(ok);
    };
  });
}

} // namespace gouge::app
