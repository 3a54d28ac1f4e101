// Integration tests on data/scenes/tiny.toml: consolidation under the load
// edge, the sensors.h5 layout, energy balance and byte-identical reruns.
#include "gouge/layout/layout.hpp"
#include "gouge/mesh/build.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>
#include <omp.h>

#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>

using namespace gouge;
namespace fs = std::filesystem;
namespace LS = gouge::layout::sensors;

namespace {
std::vector<double> read1(hid_t f, const std::string& name, std::size_t* cols = nullptr) {
  hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) return {};
  hid_t sp = H5Dget_space(d);
  hsize_t dims[2] = {0, 1};
  const int r = H5Sget_simple_extent_dims(sp, dims, nullptr);
  std::vector<double> v(dims[0] * (r == 2 ? dims[1] : 1));
  if (!v.empty()) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  if (cols) *cols = r == 2 ? dims[1] : 1;
  H5Sclose(sp);
  H5Dclose(d);
  return v;
}
std::string bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}
struct Tiny {
  scene::Scene s;
  mesh::Built b;
  Tiny()
      : s(scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml")),
        b(mesh::build_mesh(s)) {}
};
} // namespace

TEST_CASE("tiny scene: load edge holds the normal stress, sensors.h5 complete, energy closes",
          "[gouge][integration]") {
  Tiny T;
  T.s.run.duration = 3e-4; // short shear stage
  solver::Solver sv(T.b.mesh, T.s);
  const fs::path dir = fs::path(GOUGE_BINARY_DIR) / "test_out" / "solver_tiny";
  fs::create_directories(dir);
  solver::RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  const auto r = sv.run(o);
  REQUIRE(r.t_shear_start > 0);
  INFO("consolidated at t = " << r.t_shear_start << " s after " << r.steps << " steps");
  hid_t f = H5Fopen((dir / "sensors.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  // Every series of a gouge scene (the body-scene centroids are not written).
  std::vector<const char*> names;
  for (const layout::Dataset* d : layout::sensors::all)
    if (d != &LS::body_x && d != &LS::body_y && d != &LS::body_vx && d != &LS::body_vy)
      names.push_back(d->path);
  const auto time = read1(f, LS::time.path);
  REQUIRE(time.size() > 10);
  for (const char* n : names) {
    std::size_t cols = 0;
    const auto v = read1(f, n, &cols);
    INFO(n);
    REQUIRE(!v.empty());
    CHECK(v.size() == time.size() * cols);
    bool finite = true;
    for (double x : v)
      finite &= std::isfinite(x);
    CHECK(finite);
  }
  std::size_t ns = 0;
  const auto sx = read1(f, LS::top_x.path, &ns);
  CHECK(ns == std::size_t(T.s.sensors.count));
  // sensors are material points reported in the periodic cell [0, L)
  bool inside = true;
  for (double v : sx)
    inside &= v >= 0 && v < T.b.mesh.period;
  CHECK(inside);
  // mean normal stress over the shear stage against the target
  const auto nf = read1(f, LS::normal_force.path), stage = read1(f, LS::stage.path);
  double sum = 0;
  int n = 0;
  for (std::size_t i = 0; i < nf.size(); ++i)
    if (stage[i] == 1) {
      sum += nf[i];
      ++n;
    }
  REQUIRE(n > 5);
  const double target = T.s.drive.normal_stress * T.b.mesh.period;
  INFO("mean normal force " << sum / n << " N/m, target " << target);
  CHECK(std::fabs(sum / n / target - 1) < 0.02);
  // energy balance from t = 0 to the end
  const auto W = read1(f, LS::boundary_work.path), K = read1(f, LS::kinetic.path),
             U = read1(f, LS::elastic.path), C = read1(f, LS::contact.path),
             D = read1(f, LS::damping_dissipated.path), F = read1(f, LS::friction_dissipated.path);
  const std::size_t e = W.size() - 1;
  const double res = W[e] - (K[e] + U[e] + C[e] + D[e] + F[e]);
  INFO("work " << W[e] << " residual " << res);
  CHECK(std::fabs(res) < 0.01 * W[e]);
  H5Fclose(f);
}

TEST_CASE("tiny scene reruns give byte-identical HDF5 files, also on another thread count",
          "[gouge][determinism]") {
  Tiny T;
  // Wall-clock flushes would make the file layout depend on timing; the
  // deterministic flush every SolverParams::flush_samples samples stays on.
  T.s.output.flush_interval = 1e9;
  const fs::path base = fs::path(GOUGE_BINARY_DIR) / "test_out" / "solver_rerun";
  auto go = [&](const std::string& sub, int threads) {
    const fs::path d = base / sub;
    fs::create_directories(d);
    solver::SolverParams p;
    p.parallel_min = 0;
    p.flush_samples = 2; // exercise the deterministic flushes
    omp_set_num_threads(threads);
    solver::Solver sv(T.b.mesh, T.s, p);
    solver::RunOptions o;
    o.out_dir = d.string();
    o.progress = false;
    o.max_steps = 4000;
    sv.run(o);
    omp_set_num_threads(omp_get_num_procs());
    return bytes((d / "sensors.h5").string()) + bytes((d / "frames.h5").string());
  };
  // 3 threads on this 2-core machine: more threads than cores, the waits
  // between them yield (and the contact law's finish is shared three ways)
  const std::string a = go("a", 1), b = go("b", 1), c = go("c", 2), d = go("d", 3);
  REQUIRE(a.size() > 1000);
  CHECK(a == b);
  CHECK(a == c);
  CHECK(a == d);
}

TEST_CASE("SIGINT during a run flushes, closes and reports; the files stay readable",
          "[gouge][robustness]") {
  Tiny T;
  const fs::path dir = fs::path(GOUGE_BINARY_DIR) / "test_out" / "solver_sigint";
  fs::create_directories(dir);
  solver::Solver sv(T.b.mesh, T.s);
  solver::RunOptions o;
  o.out_dir = dir.string();
  o.progress = false;
  int samples = 0;
  // The library installs no handler: like the app, the test owns one that
  // sets the flag the run polls.
  static volatile std::sig_atomic_t flag = 0;
  flag = 0;
  auto old = std::signal(SIGINT, [](int s) { flag = s; });
  o.interrupt = &flag;
  o.on_sample = [&](const solver::Solver&) {
    if (++samples == 5) std::raise(SIGINT);
  };
  std::string msg;
  try {
    sv.run(o);
  } catch (const solver::SolverError& e) {
    msg = e.what();
  }
  INFO(msg);
  std::signal(SIGINT, old);
  CHECK_THAT(msg, Catch::Contains("interrupted by signal"));
  hid_t f = H5Fopen((dir / "sensors.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  CHECK(read1(f, LS::time.path).size() == 5);
  CHECK(read1(f, LS::kinetic.path).size() == 5);
  H5Fclose(f);
}

TEST_CASE("drive.ramp_time starts the drive smoothly: V = V0 (1 - cos(pi s / ramp)) / 2",
          "[gouge][integration]") {
  Tiny T;
  T.s.run.duration = 2e-4;
  T.s.drive.ramp_time = 1e-4;
  solver::Solver sv(T.b.mesh, T.s);
  solver::RunOptions o;
  o.progress = false;
  std::vector<std::pair<double, double>> seen; // (time since shear start, drive velocity)
  o.on_sample = [&](const solver::Solver& s) {
    if (s.state().stage == 1 && s.state().shear_t0 >= 0)
      seen.emplace_back(s.t() - s.state().shear_t0, s.state().drive_v);
  };
  sv.run(o);
  REQUIRE(seen.size() > 10);
  const double V0 = T.s.drive.velocity, R = T.s.drive.ramp_time;
  int inside = 0;
  for (auto [s, v] : seen) {
    // drive_v belongs to the half step after the sample: allow one step of slope
    const double sh = std::min(1.0, (s - 0.5 * sv.dt()) / R);
    const double want = s >= R + sv.dt() ? V0 : V0 * 0.5 * (1 - std::cos(M_PI * std::max(0.0, sh)));
    INFO("s = " << s << " s: drive " << v << " m/s, expected " << want);
    CHECK(std::fabs(v - want) <= V0 * M_PI * sv.dt() / R + 1e-12 * V0);
    inside += s > 0.2 * R && s < 0.8 * R;
  }
  CHECK(inside > 3); // the ramp was sampled, not only its ends
}

TEST_CASE("set_positions / set_velocities: a solver started from another's state sees the same "
          "contacts and forces",
          "[gouge][integration]") {
  // What bench_solver does with a consolidated, tiled pack. Friction off, so
  // that the tangential history (which a restart does not carry) plays no part.
  Tiny T;
  T.s.contact.friction_grain = T.s.contact.friction_block = 0;
  solver::Solver a(T.b.mesh, T.s);
  while (a.state().rebuilds < 12) // far enough that the t = 0 pair list is stale
    a.step();
  solver::Solver b(T.b.mesh, T.s);
  b.set_positions(a.state().x, a.state().y);
  b.set_velocities(a.state().vx, a.state().vy);
  b.set_stage(a.state().stage);
  a.forces();
  b.forces();
  auto touching = [](const solver::Solver& s) {
    std::vector<std::pair<int32_t, int32_t>> v;
    const auto& C = s.state().contacts;
    for (std::size_t k = 0; k < C.size(); ++k)
      if (C.touch[k]) v.emplace_back(C.a[k], C.b[k]);
    return v;
  };
  const auto ta = touching(a), tb = touching(b);
  REQUIRE(ta.size() >= 5);
  CHECK(ta == tb);
  std::size_t same = 0;
  for (std::size_t i = 0; i < a.model().nn; ++i)
    same += a.state().fx[i] == b.state().fx[i] && a.state().fy[i] == b.state().fy[i];
  CHECK(same == a.model().nn);
  // A solver that keeps its t = 0 list at those positions (the old benchmark)
  // would miss pairs: the fresh list is not the initial one.
  solver::Solver c(T.b.mesh, T.s);
  CHECK(c.state().contacts.a != b.state().contacts.a);
  // Its energy book restarts there: nothing done, nothing dissipated yet.
  CHECK(b.state().book.boundary == 0);
  CHECK(b.state().book.initial > 0);
}
