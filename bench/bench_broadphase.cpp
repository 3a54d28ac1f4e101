// Sample runs:
//   build/bench_broadphase data/scenes/demo.toml 20 D   # D: a `gouge run` directory
//   build/bench_broadphase data/scenes/paper.toml 5 P   # P: `gouge mesh` output (mesh.msh)
// Description:
//   Times the broad phase of a contact-list rebuild (BroadPhase::find on the
//   contact-capable elements, what Solver's rebuild runs) at the state of
//   DIR/checkpoint.h5 when there is one, else at the reference positions,
//   with the width classes (the solver's, on 1 and on OMP_NUM_THREADS threads) and with a single
//   grid as wide as the widest box (max_levels = 1, the grid before the width classes), alternated,
//   and prints the medians, the pair counts and whether the two lists are identical. DIR/mesh.msh
//   is read when present (paper.toml's mesh takes minutes to build), else the scene's mesh is
//   built. Prints figures; never fails on time.
#include "gouge/mesh/build.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/checkpoint.hpp"
#include "gouge/solver/solver.hpp"

#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}
} // namespace

int main(int argc, char** argv) {
  using namespace gouge;
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_broadphase SCENE [repeats [DIR]]\n");
    return 2;
  }
  const int reps = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const std::string dir = argc > 3 ? argv[3] : "";
  const scene::Scene s = scene::load(argv[1]);
  mesh::Mesh m;
  if (!dir.empty() && std::filesystem::exists(dir + "/mesh.msh"))
    m = mesh::read_msh(dir + "/mesh.msh");
  else
    m = mesh::build_mesh(s).mesh;
  solver::Solver sv(m, s);
  const bool from_ck = !dir.empty() && std::filesystem::exists(dir + "/" + solver::kCheckpointFile);
  if (from_ck) sv.restore_state(solver::read_checkpoint(dir + "/" + solver::kCheckpointFile).state);
  const solver::Model& M = sv.model();
  const solver::State& S = sv.state();
  std::vector<double> wid;
  for (int32_t e : M.celems) {
    const int32_t* t = &M.tri[3 * e];
    const double w = std::max(
        std::max({S.x[t[0]], S.x[t[1]], S.x[t[2]]}) - std::min({S.x[t[0]], S.x[t[1]], S.x[t[2]]}),
        std::max({S.y[t[0]], S.y[t[1]], S.y[t[2]]}) - std::min({S.y[t[0]], S.y[t[1]], S.y[t[2]]}));
    wid.push_back(w + M.skin);
  }
  std::printf("scene %s: %zu elements, %zu contact-capable, state at t = %.4g s (%s)\n", argv[1],
              M.ne, M.celems.size(), S.t, from_ck ? "checkpoint" : "reference positions");
  std::printf("grown box width: median %.3g m, largest %.3g m; skin %.3g m\n", median(wid),
              *std::max_element(wid.begin(), wid.end()), M.skin);
  solver::BroadPhase multi, single, par;
  single.max_levels = 1;
  par.parallel = true; // on the OpenMP threads (OMP_NUM_THREADS)
  std::vector<int32_t> a1, b1, a2, b2, a3, b3;
  std::vector<double> s1, s2, s3;
  std::vector<double> t_multi, t_single, t_par;
  for (int r = 0; r < reps; ++r) {
    double t0 = now();
    multi.find(M.celems, M.group, M.tri.data(), S.x.data(), S.y.data(), M.skin, M.period, a1, b1,
               s1);
    double t1 = now();
    single.find(M.celems, M.group, M.tri.data(), S.x.data(), S.y.data(), M.skin, M.period, a2, b2,
                s2);
    double t2 = now();
    par.find(M.celems, M.group, M.tri.data(), S.x.data(), S.y.data(), M.skin, M.period, a3, b3, s3);
    double t3 = now();
    t_multi.push_back(t1 - t0);
    t_single.push_back(t2 - t1);
    t_par.push_back(t3 - t2);
  }
  std::vector<int32_t> in_pair(a1);
  in_pair.insert(in_pair.end(), b1.begin(), b1.end());
  std::sort(in_pair.begin(), in_pair.end());
  in_pair.erase(std::unique(in_pair.begin(), in_pair.end()), in_pair.end());
  const bool same = a1 == a2 && b1 == b2 && s1 == s2 && a1 == a3 && b1 == b3 && s1 == s3;
  std::printf("candidate pairs %zu; elements in a pair %zu of %zu contact-capable\n", a1.size(),
              in_pair.size(), M.celems.size());
  std::printf("width classes: %d (min / median / max of %d runs)\n", multi.levels, reps);
  std::printf("  width classes      %.3f / %.3f / %.3f ms\n",
              1e3 * *std::min_element(t_multi.begin(), t_multi.end()), 1e3 * median(t_multi),
              1e3 * *std::max_element(t_multi.begin(), t_multi.end()));
  std::printf("  one grid (before)  %.3f / %.3f / %.3f ms\n",
              1e3 * *std::min_element(t_single.begin(), t_single.end()), 1e3 * median(t_single),
              1e3 * *std::max_element(t_single.begin(), t_single.end()));
  std::printf("  width classes, %d threads  %.3f / %.3f / %.3f ms\n", omp_get_max_threads(),
              1e3 * *std::min_element(t_par.begin(), t_par.end()), 1e3 * median(t_par),
              1e3 * *std::max_element(t_par.begin(), t_par.end()));
  std::printf("  ratio of medians   %.1f (one grid / width classes), %.2f (1 / %d threads)\n",
              median(t_single) / median(t_multi), median(t_multi) / median(t_par),
              omp_get_max_threads());
  std::printf("identical pair lists: %s\n", same ? "yes" : "NO");
  return same ? 0 : 1;
}
