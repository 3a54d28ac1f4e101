// The contact network (layout/network.hpp) on planted geometry, and the XDMF
// files of a run whose frames.h5 lacks the XDMF datasets (copy mode).
#include "synthetic.hpp"

#include "gouge/layout/layout.hpp"
#include "gouge/layout/network.hpp"
#include "gouge/postproc/io.hpp"
#include "gouge/postproc/xdmf.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

using namespace gouge::postproc;
namespace fs = std::filesystem;
namespace L = gouge::layout;

namespace {
std::string out_dir(const std::string& name) {
  const fs::path d = fs::path(GOUGE_BINARY_DIR) / "test-out" / "postproc" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}
std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
} // namespace

TEST_CASE("network: centroids, a line split at the periodic wrap, a block end",
          "[postproc][xdmf]") {
  // Three square grains of two triangles each, side 0.5, in a cell of L = 10:
  // p0 at x = 1, p1 at x = 9.2 (nearest image -0.8: 1.8 from p0 across the
  // wrap), p2 at x = 2; p1's right edge at 9.45 stays unwrapped.
  std::vector<double> x, y;
  std::vector<int32_t> tri, particle;
  for (auto [p, cx] : {std::pair{0, 1.0}, {1, 9.2}, {2, 2.0}}) {
    const int32_t b = int32_t(x.size());
    for (auto [dx, dy] : {std::pair{-0.25, -0.25}, {0.25, -0.25}, {0.25, 0.25}, {-0.25, 0.25}}) {
      x.push_back(cx + dx);
      y.push_back(dy);
    }
    tri.insert(tri.end(), {b, b + 1, b + 2, b, b + 2, b + 3});
    particle.insert(particle.end(), {p, p});
  }
  // contacts: 0-2 (direct), 0-1 (across the wrap), 2-block, block-block
  const std::vector<int32_t> gp{0, 2, 1, 0, 2, -1, -1, -1};
  const std::vector<double> pt{1.5, 0, 0.1, 0, 2.0, -0.6, 0, -1};
  const std::vector<double> fn{5, 7, 11, 13}, ft{1, 2, 3, 4};
  const std::vector<uint8_t> sl{0, 1, 0, 1};
  const L::Network n =
      L::build_network(x.size(), x.data(), y.data(), particle.size(), tri.data(), particle.data(),
                       10.0, 4, gp.data(), pt.data(), fn.data(), ft.data(), sl.data());
  REQUIRE(n.particles == 3);
  REQUIRE(n.points() == 3 + 2 + 1);
  CHECK(n.point[0] == Approx(1.0));
  CHECK(n.point[3] == Approx(9.2));
  CHECK(n.point[6] == Approx(2.0));
  CHECK(n.point[2] == 0.0);
  REQUIRE(n.lines() == 4);
  CHECK(n.line == std::vector<int32_t>{0, 2, 1, 3, 0, 4, 2, 5});
  CHECK(n.contact == std::vector<int32_t>{0, 1, 1, 2});
  CHECK(n.fn == std::vector<double>{5, 7, 7, 11});
  CHECK(n.ft == std::vector<double>{1, 2, 2, 3});
  CHECK(n.sliding == std::vector<uint8_t>{0, 1, 1, 0});
  // the halves: from p1 (9.2) half way to p0's image at 11 -> 10.1; from p0 half way to p1's at
  // -0.8 -> 0.1
  CHECK(n.point[9] == Approx(10.1));
  CHECK(n.point[12] == Approx(0.1));
  // the block end: the contact point, at the image nearest p2
  CHECK(n.point[15] == Approx(2.0));
  CHECK(n.point[16] == Approx(-0.6));
  // Without a period the 0-1 contact is one long line.
  const L::Network q =
      L::build_network(x.size(), x.data(), y.data(), particle.size(), tri.data(), particle.data(),
                       0.0, 4, gp.data(), pt.data(), fn.data(), ft.data(), sl.data());
  CHECK(q.lines() == 3);
  CHECK(q.points() == 4);
}

TEST_CASE("xdmf: a run without the XDMF datasets is left out, then copied by export --xdmf",
          "[postproc][xdmf]") {
  const std::string d = out_dir("xdmf-old");
  synth::Lattice Lt = synth::lattice(8, 4, 1e-3, 0.1e6);
  FrameMesh m;
  Frame f;
  synth::lattice_frames(Lt, m, f);
  f.grain_particles = {0, 1};
  f.grain_fn = {5.0};
  f.grain_ft = {1.5};
  f.grain_sliding = {1};
  f.grain_point = {0.0, 0.0};
  std::vector<Frame> frames(3, f);
  for (int k = 0; k < 3; ++k) {
    frames[std::size_t(k)].time = 0.1 * k;
    for (double& v : frames[std::size_t(k)].x)
      v += 1e-5 * k;
  }
  write_frames_h5(d + "/frames.h5", m, frames, "", 1);
  // Without copying, no frame can be described.
  CHECK_THROWS_AS(write_xdmf(d), InputError);
  CHECK_FALSE(fs::exists(d + "/frames.xmf"));
  XdmfParams p;
  p.copy_missing = true;
  const XdmfSummary s = write_xdmf(d, p);
  CHECK(s.frames == 3);
  CHECK(s.copied_frames == 3);
  CHECK(s.copied_bytes > 3 * 6 * 8 * m.nn);
  CHECK(s.complete == 1);
  REQUIRE(fs::exists(d + "/xdmf.h5"));
  const std::string fx = slurp(d + "/frames.xmf"), cx = slurp(d + "/contacts.xmf");
  CHECK(fx.find("xdmf.h5:/frames/000002/displacement3") != std::string::npos);
  CHECK(fx.find("frames.h5:/frames/000002/sigma1") != std::string::npos);
  CHECK(fx.find("<Information Name=\"complete\" Value=\"1\"/>") != std::string::npos);
  CHECK(cx.find("xdmf.h5:/frames/000001/network/line") != std::string::npos);
  CHECK(cx.find("NumberOfElements=\"1\"") != std::string::npos); // the one grain contact
  CHECK(fx.find("HyperSlab") == std::string::npos);
  // Now a plain rewrite (as gouge analyze does) finds them in xdmf.h5.
  const XdmfSummary r = write_xdmf(d);
  CHECK(r.frames == 3);
  CHECK(r.left_out == 0);
  CHECK(r.copied_frames == 0);
  // The copied network is the one built from the frame.
  const Frame back = FramesFile(d + "/frames.h5").read(1);
  const L::Network n = frame_network(m, back, 0.0);
  CHECK(n.lines() == 1);
  CHECK(n.fn == std::vector<double>{5.0});
  CHECK(n.sliding == std::vector<uint8_t>{1});
}
