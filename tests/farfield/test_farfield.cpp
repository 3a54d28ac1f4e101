// The far-field prediction on cases with planted answers (docs/farfield.md):
// a block of tiny.toml (truncated edges) forced at its face by planted force
// histories, or moved at its face by a planted velocity or dipole field,
// stepped directly; the receiver's motion against the convolution of the
// reciprocal kernels. Then the whole chain on a short FDEM run of tiny.toml.
#include "gouge/mesh/build.hpp"
#include "gouge/postproc/farfield.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/green.hpp"
#include "gouge/solver/solver.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

using namespace gouge;

namespace {

scene::Scene tiny() {
  scene::Scene s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  s.geometry.block_thickness_equivalent = 10 * s.geometry.block_thickness;
  s.run.threads = 1;
  return s;
}

std::vector<int32_t> face_of(const mesh::Mesh& m, const solver::Model& M, const char* set) {
  std::vector<int32_t> f;
  std::vector<uint8_t> seen(M.nn, 0);
  for (int32_t i : m.node_sets.at(set)) {
    const int32_t q = M.slave_of[i] >= 0 ? M.slave_of[i] : i;
    if (!seen[q]) f.push_back(q);
    seen[q] = 1;
  }
  return f;
}

// A smooth random history per face node and component: a few Gaussian pulses.
std::vector<double> planted(std::size_t nt, std::size_t nf, double scale, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  std::vector<double> v(nt * nf, 0.0);
  for (std::size_t a = 0; a < nf; ++a)
    for (int p = 0; p < 3; ++p) {
      const double t0 = U(rng) * double(nt), w = 3 + 10 * U(rng), A = scale * (2 * U(rng) - 1);
      for (std::size_t k = 1; k < nt; ++k)
        v[k * nf + a] += A * std::exp(-0.5 * std::pow((double(k) - t0) / w, 2));
    }
  return v;
}

struct Fixture {
  scene::Scene s = tiny();
  mesh::Built b = mesh::build_mesh(s);
  solver::Solver sv{b.mesh, s};
  const solver::Model& M = sv.model();
  std::vector<int32_t> face = face_of(b.mesh, M, "face_upper");
  solver::LinearBlock B = solver::linear_block(M, solver::Role::upper_block, face);
  int32_t rec = B.local[M.farfield.at(0)];
};

// A synthetic sensors.h5 content for the upper block only.
postproc::FarfieldInput input_for(const Fixture& F, std::size_t nt, long sps) {
  postproc::FarfieldInput in;
  in.nt = nt;
  in.nff = 1;
  for (std::size_t k = 0; k < nt; ++k)
    in.time.push_back(double(k) * double(sps) * F.B.dt);
  in.face[0].node = F.face;
  const std::size_t nf = F.face.size();
  for (auto* v : {&in.face[0].fx, &in.face[0].fy, &in.face[0].ux, &in.face[0].uy})
    v->assign(nt * nf, 0.0);
  in.drive_x.assign(nt, 0.0);
  in.load_y.assign(nt, 0.0);
  in.ff_vx.assign(nt, 0.0);
  in.ff_vy.assign(nt, 0.0);
  return in;
}

postproc::GreenFile green_for(const Fixture& F, long sps, std::size_t ns) {
  postproc::GreenFile g;
  g.dt = F.B.dt;
  g.steps_per_sample = sps;
  g.interval = double(sps) * F.B.dt;
  g.nsamples = ns;
  postproc::GreenReceiver R;
  R.node = F.B.node[std::size_t(F.rec)];
  R.block = 1;
  R.anchored = 1;
  R.face_node = F.face;
  for (int c = 0; c < 2; ++c) {
    auto fr = solver::impulse_response(F.B, F.rec, c, solver::FaceCondition::free, sps, ns);
    auto cl = solver::impulse_response(F.B, F.rec, c, solver::FaceCondition::clamped, sps, ns);
    R.free_face[c] = fr.face;
    R.free_gk[c] = fr.gk;
    R.free_gc[c] = fr.gc;
    R.clamped_face[c] = cl.face;
    R.clamped_gk[c] = cl.gk;
    R.clamped_gc[c] = cl.gc;
  }
  g.receivers.push_back(std::move(R));
  return g;
}

// Direct stepping of the block with face forces (or face velocities) held
// constant over each sample interval; the receiver's velocity at each sample.
void direct(const Fixture& F, postproc::FarfieldInput& in, long sps, bool motion) {
  const std::size_t nf = F.face.size(), n = F.B.node.size();
  solver::LinearState st = solver::linear_state(F.B);
  std::vector<double> fext(2 * n, 0.0), vcl(2 * n, 0.0);
  std::vector<uint8_t> clamp;
  if (motion) {
    clamp.assign(n, 0);
    for (int32_t a : F.B.face)
      clamp[std::size_t(a)] = 1;
  }
  const double T = double(sps) * F.B.dt;
  for (std::size_t k = 0; k < in.nt; ++k) {
    in.ff_vx[k] = st.vx[std::size_t(F.rec)];
    in.ff_vy[k] = st.vy[std::size_t(F.rec)];
    if (k + 1 == in.nt) break;
    // interval k + 1 covers the steps from t_k to t_{k+1}
    for (std::size_t a = 0; a < nf; ++a) {
      const std::size_t l = std::size_t(F.B.face[a]);
      if (motion) {
        vcl[2 * l] = in.face[0].ux[(k + 1) * nf + a] / T; // planted du over the interval
        vcl[2 * l + 1] = in.face[0].uy[(k + 1) * nf + a] / T;
      } else {
        fext[2 * l] = in.face[0].fx[(k + 1) * nf + a];
        fext[2 * l + 1] = in.face[0].fy[(k + 1) * nf + a];
      }
    }
    for (long q = 0; q < sps; ++q)
      solver::linear_step(F.B, st, motion ? nullptr : fext.data(), clamp,
                          motion ? vcl.data() : nullptr);
  }
}

} // namespace

TEST_CASE("far field: convolution against a direct sum", "[farfield]") {
  std::mt19937 rng(5);
  std::normal_distribution<double> N(0, 1);
  std::vector<double> x(300), g(77), y, ref(300, 0.0);
  for (double& v : x)
    v = N(rng);
  for (double& v : g)
    v = N(rng);
  x[0] = 0;
  postproc::convolve_add(x, g, y);
  for (std::size_t k = 0; k < x.size(); ++k)
    for (std::size_t j = 1; j <= k; ++j)
      if (k - j + 1 < g.size()) ref[k] += x[j] * g[k - j + 1];
  double e = 0, s = 0;
  for (std::size_t k = 0; k < x.size(); ++k) {
    e = std::max(e, std::fabs(y[k] - ref[k]));
    s = std::max(s, std::fabs(ref[k]));
  }
  CHECK(e < 1e-12 * s);
}

TEST_CASE("far field: agreement of planted signals", "[farfield]") {
  postproc::FarfieldInput in;
  in.nt = 200;
  in.nff = 1;
  in.time.resize(200);
  postproc::Prediction p;
  for (std::size_t k = 0; k < 200; ++k) {
    const double s = std::sin(0.21 * double(k)) * std::exp(-std::pow((double(k) - 90) / 25.0, 2));
    in.ff_vx.push_back(s);
    in.ff_vy.push_back(0.3 * s);
    p.vx.push_back(0.5 * s);
    p.vy.push_back(0.15 * s);
  }
  postproc::Agreement A = postproc::agreement(in, p, 0, 200, 0, false);
  CHECK(A.xcorr == Approx(1).margin(1e-12));
  CHECK(A.energy_fraction == Approx(0.75).margin(1e-12)); // 1 - (1 - 0.5)^2
  CHECK(A.energy_ratio == Approx(0.25).margin(1e-12));
  // a copy 4 rows late: the best lag is +4
  for (std::size_t k = 0; k < 200; ++k) {
    p.vx[k] = k >= 4 ? in.ff_vx[k - 4] : 0;
    p.vy[k] = k >= 4 ? in.ff_vy[k - 4] : 0;
  }
  A = postproc::agreement(in, p, 0, 200, 10, false);
  CHECK(A.lag == 4);
  CHECK(A.xcorr_max > 0.999);
  CHECK(A.xcorr < 0.9);
}

TEST_CASE("far field: planted face forces through the free-face kernels (reciprocity)",
          "[farfield]") {
  Fixture F;
  REQUIRE(F.rec >= 0);
  REQUIRE(F.B.has_absorbing);
  const long sps = 8;
  const std::size_t nt = 240, ns = 240;
  postproc::FarfieldInput in = input_for(F, nt, sps);
  const std::size_t nf = F.face.size();
  in.face[0].fx = planted(nt, nf, 1.0, 1);
  in.face[0].fy = planted(nt, nf, 1.0, 2);
  direct(F, in, sps, false);
  const postproc::GreenFile g = green_for(F, sps, ns);
  const postproc::Prediction P = postproc::predict_from_forces(in, g);
  const postproc::Agreement A = postproc::agreement(in, P, 0, nt, 0, false);
  std::printf("[farfield] planted forces on %zu face nodes: xcorr %.12f, energy error %.3g\n", nf,
              A.xcorr, A.energy_error);
  // Exact but for round-off: the same recursion, read the other way round.
  CHECK(A.energy_error < 1e-16);
  CHECK(A.xcorr > 1 - 1e-12);
  // A kernel from the other component (a transposed reading) is far off.
  postproc::GreenFile h = g;
  std::swap(h.receivers[0].free_face[0], h.receivers[0].free_face[1]);
  const postproc::Agreement B =
      postproc::agreement(in, postproc::predict_from_forces(in, h), 0, nt, 0, false);
  CHECK(B.energy_error > 0.1);
}

TEST_CASE("far field: planted face motion and a planted dipole field through the clamped-face "
          "kernels",
          "[farfield]") {
  Fixture F;
  const long sps = 8;
  const std::size_t nt = 240, ns = 240;
  const std::size_t nf = F.face.size();
  const postproc::GreenFile g = green_for(F, sps, ns);
  {
    postproc::FarfieldInput in = input_for(F, nt, sps);
    in.face[0].ux = planted(nt, nf, 1e-9, 3); // here: du per interval [m]
    in.face[0].uy = planted(nt, nf, 1e-9, 4);
    direct(F, in, sps, true);
    postproc::FaceMotion m;
    m.du[0].assign(nt * nf * 2, 0.0);
    m.du[1].clear();
    for (std::size_t k = 0; k < nt; ++k)
      for (std::size_t a = 0; a < nf; ++a) {
        m.du[0][(k * nf + a) * 2] = in.face[0].ux[k * nf + a];
        m.du[0][(k * nf + a) * 2 + 1] = in.face[0].uy[k * nf + a];
      }
    const postproc::Prediction P = postproc::predict_from_motion(in, g, m, true);
    const postproc::Agreement A = postproc::agreement(in, P, 0, nt, 0, false);
    std::printf("[farfield] planted face motion: xcorr %.12f, energy error %.3g\n", A.xcorr,
                A.energy_error);
    CHECK(A.energy_error < 1e-16);
    CHECK(A.xcorr > 1 - 1e-12);
  }
  {
    // A planted dipole field on 6 sensors sitting on face nodes: the upper
    // face moves by +D in x there and nowhere else.
    postproc::FarfieldInput in = input_for(F, nt, sps);
    const std::size_t ns6 = 6;
    postproc::DipoleField D;
    D.nt = nt;
    D.ns = ns6;
    D.D.assign(nt * ns6, 0.0);
    D.pair.assign(nt * ns6, -1); // no lower face in this case
    std::vector<int32_t> fu;
    for (std::size_t n = 0; n < ns6; ++n)
      fu.push_back(int32_t(2 + 2 * n));
    const double T = double(sps) * F.B.dt;
    for (std::size_t k = 0; k < nt; ++k)
      for (std::size_t n = 0; n < ns6; ++n)
        D.D[k * ns6 + n] =
            1e-3 * std::exp(-0.5 * std::pow((double(k) - 60 - 5 * double(n)) / 6.0, 2));
    const postproc::FaceMotion m = postproc::dipole_motion(in, D, fu, {});
    // the planted answer: the face stepped with the trapezoid of D
    for (std::size_t k = 1; k < nt; ++k)
      for (std::size_t n = 0; n < ns6; ++n)
        in.face[0].ux[k * nf + std::size_t(fu[n])] =
            0.5 * (D.D[(k - 1) * ns6 + n] + D.D[k * ns6 + n]) * T;
    for (std::size_t k = 0; k < nt; ++k)
      for (std::size_t a = 0; a < nf; ++a)
        CHECK(m.du[0][(k * nf + a) * 2] == Approx(in.face[0].ux[k * nf + a]).margin(1e-18));
    direct(F, in, sps, true);
    const postproc::Prediction P = postproc::predict_from_motion(in, g, m, false);
    const postproc::Agreement A = postproc::agreement(in, P, 0, nt, 0, false);
    std::printf("[farfield] planted dipole field: xcorr %.12f, energy error %.3g\n", A.xcorr,
                A.energy_error);
    CHECK(A.energy_error < 1e-16);
    CHECK(A.energy_ratio > 0);
  }
}

TEST_CASE("far field: a short FDEM run of tiny.toml against the prediction from its face record",
          "[farfield]") {
  scene::Scene s = tiny();
  s.drive.consolidation_time = 1e-3;
  s.drive.ramp_time = 0.3e-3;
  s.run.duration = 1e-3;
  // An eighth of the default sample interval (half the grain transit time,
  // 1.75 us here): the interval-mean forces then carry the content the block
  // transmits (docs/farfield.md: 0.956 at 1.75 us, 0.9937 at 0.875 us).
  s.output.sensor_interval = 0.21875e-6;
  mesh::Built b = mesh::build_mesh(s);
  const std::string dir = std::string(GOUGE_BINARY_DIR) + "/test-out/farfield-tiny";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  solver::Solver sv(b.mesh, s);
  const solver::Model& M = sv.model();
  solver::RunOptions o;
  o.progress = false;
  o.out_dir = dir;
  sv.run(o);
  const postproc::FarfieldInput in = postproc::read_farfield_input(dir + "/sensors.h5");
  REQUIRE(in.nff == 1);
  REQUIRE(in.face[0].node == face_of(b.mesh, M, "face_upper"));
  // the recorded impulse on the faces carries the layer's load: mean normal
  // force on the upper face over the shear stage ~ N L (the grains push it up)
  double fy = 0;
  std::size_t rows = 0;
  for (std::size_t k = 0; k < in.nt; ++k)
    if (in.time[k] >= in.shear_start_time) {
      for (std::size_t a = 0; a < in.face[0].node.size(); ++a)
        fy += in.face[0].fy[k * in.face[0].node.size() + a];
      ++rows;
    }
  REQUIRE(rows > 10);
  CHECK(fy / double(rows) == Approx(s.drive.normal_stress * s.geometry.layer_length).epsilon(0.1));
  const long sps = std::lround((in.time[2] - in.time[1]) / M.dt);
  solver::LinearBlock B = solver::linear_block(M, solver::Role::upper_block, in.face[0].node);
  postproc::GreenFile g;
  g.dt = M.dt;
  g.steps_per_sample = sps;
  g.interval = double(sps) * M.dt;
  g.nsamples = in.nt;
  postproc::GreenReceiver R;
  R.node = M.farfield[0];
  R.block = 1;
  R.anchored = 1;
  R.face_node = in.face[0].node;
  for (int32_t a : R.face_node)
    R.face_x0.push_back(M.x0[std::size_t(a)]);
  for (int c = 0; c < 2; ++c) {
    auto fr =
        solver::impulse_response(B, B.local[R.node], c, solver::FaceCondition::free, sps, in.nt);
    auto cl =
        solver::impulse_response(B, B.local[R.node], c, solver::FaceCondition::clamped, sps, in.nt);
    R.free_face[c] = fr.face;
    R.free_gk[c] = fr.gk;
    R.free_gc[c] = fr.gc;
    R.clamped_face[c] = cl.face;
    R.clamped_gk[c] = cl.gk;
    R.clamped_gc[c] = cl.gc;
  }
  g.receivers.push_back(R);
  postproc::write_green(dir + "/green.h5", g);
  const postproc::GreenFile g2 = postproc::read_green(dir + "/green.h5");
  REQUIRE(g2.receivers.size() == 1);
  CHECK(g2.receivers[0].free_face[1] == R.free_face[1]);
  const postproc::Prediction P = postproc::predict_from_forces(in, g2);
  const postproc::Prediction Q =
      postproc::predict_from_motion(in, g2, postproc::recorded_motion(in, false), true);
  // Consolidation damps every node (mass-proportional and local damping): the
  // linearised block is the shear stage's, so the comparison starts there.
  std::size_t i0 = 0;
  while (i0 < in.nt && in.time[i0] < in.shear_start_time)
    ++i0;
  const postproc::Agreement A = postproc::agreement(in, P, i0, in.nt, 0, false);
  const postproc::Agreement C = postproc::agreement(in, Q, i0, in.nt, 0, false);
  std::printf("[farfield] tiny FDEM run, %zu samples: from the face forces xcorr %.6f, energy "
              "error %.3g; from the face motion xcorr %.6f, energy error %.3g\n",
              in.nt, A.xcorr, A.energy_error, C.xcorr, C.energy_error);
  CHECK(A.xcorr > 0.9995);
  CHECK(A.energy_error < 1e-3);
  CHECK(C.xcorr > 0.9995);
  CHECK(C.energy_error < 1e-3);
}
