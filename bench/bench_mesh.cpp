// bench_mesh: time and memory of `gouge mesh` on a scene (the paper scene by
// default). Prints figures; never fails on time (docs/performance.md).
//
//   build/bench_mesh [SCENE] [REPEATS]
#include "gouge/mesh/build.hpp"
#include "gouge/mesh/quality.hpp"
#include "gouge/scene/scene.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  std::string path =
      argc > 1 ? argv[1] : std::string(GOUGE_BENCH_SOURCE_DIR) + "/data/scenes/paper.toml";
  int repeats = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  auto s = gouge::scene::load(path);
  std::vector<double> secs;
  gouge::mesh::Built b;
  for (int i = 0; i < repeats; ++i) {
    auto t0 = std::chrono::steady_clock::now();
    b = gouge::mesh::build_mesh(s);
    secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(secs.begin(), secs.end());
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  auto q = gouge::mesh::quality(b.mesh);
  const auto& r = b.report;
  std::printf("scene            %s\n", path.c_str());
  std::printf("disks            %zu\n", r.disks);
  std::printf("packing fraction %.4f (polygon area / L H), circles %.4f\n", r.packing_fraction,
              r.disk_fraction);
  std::printf("min clearance    %.3g m\n", r.min_clearance);
  std::printf("triangles        %zu (grains %zu, blocks %zu)\n", r.triangles, r.grain_triangles,
              r.block_triangles);
  std::printf("nodes            %zu\n", r.nodes);
  std::printf("min angle        %.2f deg (blocks %.2f deg)\n", q.min_angle_deg,
              q.min_angle_by_kind[0]);
  std::printf("wall time        median %.2f s of %d (min %.2f, max %.2f)\n", secs[secs.size() / 2],
              repeats, secs.front(), secs.back());
  std::printf("peak memory      %.0f MB (max RSS)\n", ru.ru_maxrss / 1024.0);
  return 0;
}
