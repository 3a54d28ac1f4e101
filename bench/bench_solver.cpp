// Sample runs:
//   build/bench_solver data/scenes/demo.toml               # 1x, 1 and 2 threads
//   build/bench_solver data/scenes/demo.toml 2000 1 4 16   # steps, then scales
//   GOUGE_BENCH_ORDER=hilbert build/bench_solver data/scenes/demo.toml 2000 16
//       # the tiled pack renumbered along a Hilbert curve (or random, or mesh)
//   GOUGE_BENCH_CONSOLIDATION=0 GOUGE_BENCH_THREADS=1 build/bench_solver data/scenes/paper.toml 50
//       # paper.toml from its reference positions, one thread
//   GOUGE_BENCH_FROM=D build/bench_solver data/scenes/demo.toml 200 1
//       # from D/checkpoint.h5 of `gouge run data/scenes/demo.toml -o D` (no consolidation)
//   GOUGE_BENCH_ORDER=mesh,hilbert mpirun -np 2 build/bench_solver SCENE 300 1
//       # on MPI ranks, as `gouge bench` (each rank's share is a range of the numbering)
// Description:
//   Times the solver's shear stage (after an untimed consolidation warm-up)
//   and prints element-steps/s on 1 and 2 threads, counting every element
//   (grains and blocks) and grains alone, contact pairs per step, the time
//   split and memory per element. Prints figures; never fails on time.
#include "gouge/mesh/build.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/bench.hpp"
#include "gouge/solver/checkpoint.hpp"
#include "gouge/solver/comm.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  using namespace gouge;
  solver::comm_init(&argc, &argv); // (mpirun: the ranks of gouge bench; else one)
  if (solver::Comm::world().rank() != 0 && !std::freopen("/dev/null", "w", stdout))
    return 1; // rank 0 alone prints the table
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
  std::printf("scene %s\n", argv[1]);
  // GOUGE_BENCH_MESH=FILE: read the scene's mesh (`gouge mesh` output)
  // instead of building it (paper.toml's takes minutes)
  const char* msh = std::getenv("GOUGE_BENCH_MESH");
  mesh::Built b;
  if (msh) {
    b.mesh = mesh::read_msh(msh);
    for (int32_t p : b.mesh.particle) // disks = particles
      b.disks.resize(std::max<std::size_t>(b.disks.size(), std::size_t(p + 1)));
  } else {
    b = mesh::build_mesh(s);
  }
  const char* order = std::getenv("GOUGE_BENCH_ORDER"); // mesh | hilbert | random, or a list
  const char* thr = std::getenv("GOUGE_BENCH_THREADS"); // "1": 1 thread only
  const std::vector<int> threads =
      thr && std::atoi(thr) == 1 ? std::vector<int>{1} : std::vector<int>{1, 2};
  // GOUGE_BENCH_FROM=DIR: start from DIR/checkpoint.h5 (of `gouge run` on
  // this scene) instead of consolidating, as `gouge bench --from-checkpoint`
  const char* from = std::getenv("GOUGE_BENCH_FROM");
  solver::Checkpoint ck;
  if (from) ck = solver::read_checkpoint(std::string(from) + "/" + solver::kCheckpointFile);
  // several numberings (comma-separated) are timed one after the other in
  // this process, so that their ratios come from the same run
  std::string orders = order ? order : "mesh";
  for (std::size_t p = 0; p <= orders.size();) {
    const std::size_t q = std::min(orders.find(',', p), orders.size());
    solver::bench_table(b.mesh, b.disks.size(), s, steps, scales, threads, max_cons,
                        from ? &ck.state : nullptr, orders.substr(p, q - p));
    p = q + 1;
  }
  solver::comm_finalize();
  return 0;
}
