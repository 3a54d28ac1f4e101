// Sample runs:
//   build/bench_solver data/scenes/demo.toml               # 1x, 1 and 2 threads
//   build/bench_solver data/scenes/demo.toml 2000 1 4 16   # steps, then scales
// Description:
//   Times the solver's shear stage (after an untimed consolidation warm-up)
//   and prints element-steps/s on 1 and 2 threads, counting every element
//   (grains and blocks) and grains alone, contact pairs per step, the time
//   split and memory per element. Prints figures; never fails on time.
#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/bench.hpp"

#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  using namespace gouge;
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_solver SCENE [steps [scale ...]]\n");
    return 2;
  }
  const long steps = argc > 2 ? std::atol(argv[2]) : 2000;
  std::vector<int> scales;
  for (int i = 3; i < argc; ++i)
    scales.push_back(std::atoi(argv[i]));
  if (scales.empty()) scales.push_back(1);
  const scene::Scene s = scene::load(argv[1]);
  const double max_cons = argc > 0 && std::getenv("GOUGE_BENCH_CONSOLIDATION")
                              ? std::atof(std::getenv("GOUGE_BENCH_CONSOLIDATION"))
                              : 2e-3;
  std::printf(
      "scene %s, %ld timed shear steps after an untimed consolidation (criterion or t = %.3g s)\n",
      argv[1], steps, max_cons);
  const mesh::Built b = mesh::build_mesh(s);
  solver::Solver base(b.mesh, s);
  solver::consolidate(base, max_cons);
  std::printf("consolidated 1x cell to t = %.4g s (stage %d), dt = %.4g s\n", base.t, base.stage,
              base.dt);
  std::printf("%-6s %-8s %-7s %-7s %-12s %-12s %-9s %-9s %-34s %s\n", "scale", "elements", "disks",
              "threads", "elem-st/s", "grain-el/s", "pairs/st", "touch/st",
              "elements/detect/contact/update %", "B/elem");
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
    for (int t : {1, 2}) {
      const auto r = solver::bench_shear(sv, steps, t);
      const double tot = r.time.elements + r.time.detection + r.time.contact + r.time.update;
      std::printf("%-6d %-8zu %-7zu %-7d %-12.3g %-12.3g %-9.0f %-9.0f %5.1f / %5.1f / %5.1f / "
                  "%5.1f        %.0f\n",
                  k, r.elements, b.disks.size() * k, t, r.elem_steps_per_s,
                  r.grain_elem_steps_per_s, r.pairs_per_step, r.touching_per_step,
                  100 * r.time.elements / tot, 100 * r.time.detection / tot,
                  100 * r.time.contact / tot, 100 * r.time.update / tot, r.bytes_per_element);
      std::fflush(stdout);
    }
  }
  std::printf("peak RSS %.1f MB\n", double(solver::peak_rss_bytes()) / 1048576.0);
  return 0;
}
