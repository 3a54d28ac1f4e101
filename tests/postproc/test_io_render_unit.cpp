// HDF5 readers on complete, interrupted and mismatched files; VTU export read
// back by meshio; a headless render through the private Xvfb.
#include "synthetic.hpp"

#include "gouge/layout/layout.hpp"
#include "gouge/postproc/export.hpp"
#include "gouge/postproc/io.hpp"
#include "gouge/postproc/render.hpp"
#include "gouge/postproc/run.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

using namespace gouge::postproc;
namespace fs = std::filesystem;
namespace LS = gouge::layout::sensors;
namespace LF = gouge::layout::frames;
using gouge::layout::in_frame;

namespace {
std::string out_dir(const std::string& name) {
  const fs::path d = fs::path(GOUGE_BINARY_DIR) / "test-out" / "postproc" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

SensorData small_sensors(std::size_t nt, std::size_t ns) {
  SensorData s;
  s.nt = nt;
  s.ns = ns;
  s.nff = 1;
  for (std::size_t t = 0; t < nt; ++t) {
    s.time.push_back(1e-4 * t);
    s.stage.push_back(t < 3 ? 0 : 1);
    s.friction.push_back(0.4 + 1e-3 * t);
    s.layer_thickness.push_back(2e-3);
    s.ff_vx.push_back(0);
    s.ff_vy.push_back(0);
    for (std::size_t n = 0; n < ns; ++n) {
      s.top_vx.push_back(1.0 + t);
      s.top_vy.push_back(0);
      s.top_x.push_back(1e-3 * n);
      s.bot_vx.push_back(-1.0 - t);
      s.bot_vy.push_back(0);
      s.bot_x.push_back(1e-3 * n);
    }
  }
  return s;
}

void replace(const std::string& file, const std::string& name, std::size_t rows, std::size_t cols) {
  synth::replace_dataset(file, name, rows, cols);
}
} // namespace

TEST_CASE("io: sensors.h5 round trip, a killed run, and clear errors", "[postproc][io]") {
  const std::string d = out_dir("sensors");
  const std::string p = d + "/sensors.h5";
  write_sensors_h5(p, small_sensors(10, 4));
  SensorData s = read_sensors(p);
  CHECK(s.nt == 10);
  CHECK(s.ns == 4);
  CHECK(s.nff == 1);
  CHECK(s.top_vx[9 * 4 + 2] == 10.0);
  CHECK(s.shear_start_time == Approx(3e-4));
  CHECK(s.warnings.size() == 4); // friction_upper/lower, shear and normal force absent

  SECTION("series of unequal length: cut to the shortest, with a warning") {
    replace(p, LS::friction.path, 7, 0);
    SensorData k = read_sensors(p);
    CHECK(k.nt == 7);
    CHECK(k.time.size() == 7);
    CHECK(k.bot_x.size() == 7 * 4);
    CHECK(k.warnings.back().find("interrupted") != std::string::npos);
  }
  SECTION("top and bottom sensor counts differ") {
    replace(p, LS::bottom_vx.path, 10, 3);
    CHECK_THROWS_AS(read_sensors(p), InputError);
    CHECK_THROWS_WITH(read_sensors(p), Catch::Contains("sensor count mismatch") &&
                                           Catch::Contains("4 top") && Catch::Contains("3 bottom"));
  }
  SECTION("the scene declares another count") {
    CHECK_THROWS_WITH(read_sensors(p, 80), Catch::Contains("scene declares 80"));
  }
  SECTION("missing file, empty file") {
    CHECK_THROWS_AS(read_sensors(d + "/none.h5"), InputError);
    replace(p, LS::time.path, 0, 0);
    CHECK_THROWS_WITH(read_sensors(p), Catch::Contains("no samples"));
  }
}

TEST_CASE("io: frames.h5 skips a frame cut short and reports none when empty", "[postproc][io]") {
  const std::string d = out_dir("frames");
  synth::Lattice L = synth::lattice(6, 3, 1e-3, 0.1e6);
  FrameMesh m;
  Frame f;
  synth::lattice_frames(L, m, f);
  std::vector<Frame> frames(3, f);
  frames[1].time = 0.6;
  frames[2].time = 0.7;
  write_frames_h5(d + "/frames.h5", m, frames);
  {
    FramesFile ff(d + "/frames.h5");
    REQUIRE(ff.size() == 3);
    CHECK(ff.mesh().ne == m.ne);
    CHECK(ff.time(2) == 0.7);
    Frame r = ff.read(1);
    CHECK(r.contact_pair == f.contact_pair);
    CHECK(r.sigma2 == f.sigma2);
  }
  // A kill while frame 2 was being written: its sigma1 has the wrong size.
  synth::replace_dataset(d + "/frames.h5", in_frame(2, LF::sigma1), 5, 0);
  {
    FramesFile ff(d + "/frames.h5");
    CHECK(ff.size() == 2);
    REQUIRE(ff.warnings().size() == 1);
    CHECK(ff.warnings()[0].find("000002") != std::string::npos);
  }
  write_frames_h5(d + "/frames.h5", m, {});
  CHECK(FramesFile(d + "/frames.h5").size() == 0);
  CHECK_THROWS_WITH(export_run(d), Catch::Contains("no complete frame"));
  CHECK_THROWS_AS(FramesFile(d + "/missing.h5"), InputError);
  CHECK_THROWS_AS(export_run(d + "/nonexistent"), InputError);
}

TEST_CASE("export: VTU frames and a PVD that meshio reads back", "[postproc][export]") {
  const std::string d = out_dir("export");
  synth::Lattice L = synth::lattice(8, 4, 1e-3, 0.1e6);
  for (int j = 0; j < 4; ++j)
    L.load_grain(2, j, 1e6); // one spanning chain of 16 elements
  FrameMesh m;
  Frame f;
  synth::lattice_frames(L, m, f);
  std::vector<Frame> frames(4, f);
  for (int k = 0; k < 4; ++k)
    frames[std::size_t(k)].time = 0.1 * k;
  write_frames_h5(d + "/frames.h5", m, frames);
  ExportParams ep;
  ep.every = 2;
  ep.chains.layer_thickness = 4e-3; // the default scene's H would do too; be explicit
  ExportSummary s = export_run(d, ep);
  CHECK(s.frames == 2);
  CHECK(fs::exists(d + "/vtu/frame_00000.vtu"));
  CHECK(fs::exists(d + "/vtu/frame_00002.vtu"));
  CHECK_FALSE(fs::exists(d + "/vtu/frame_00001.vtu"));
  std::ifstream pvd(d + "/fields.pvd");
  const std::string text((std::istreambuf_iterator<char>(pvd)), std::istreambuf_iterator<char>());
  CHECK(text.find("file=\"vtu/frame_00002.vtu\"") != std::string::npos);
  CHECK(text.find("timestep=\"0.20000000000000001\"") != std::string::npos);
  // meshio sees every field; node 7's vx is 1e-4 x its x.
  char vx[32];
  std::snprintf(vx, sizeof vx, "%.17g", 1e-4 * L.in.x[7]);
  const std::string cmd = std::string(GOUGE_PYTHON) + " " + GOUGE_SOURCE_DIR +
                          "/tests/postproc/read_vtu.py " + d + "/vtu/frame_00002.vtu " +
                          std::to_string(m.nn) + " " + std::to_string(m.ne) + " 16 7 " + vx;
  CHECK(std::system(cmd.c_str()) == 0);
  // VTK's own XML reader, the one ParaView uses, sees the same.
  const VtuInfo vi = read_vtu_info(d + "/vtu/frame_00002.vtu");
  CHECK(vi.points == long(m.nn));
  CHECK(vi.cells == long(m.ne));
  CHECK(vi.point_arrays == std::vector<std::string>{"velocity", "displacement"});
  CHECK(vi.cell_arrays ==
        std::vector<std::string>{"stress", "sigma_1", "sigma_2", "particle", "body", "chain_id"});
}

TEST_CASE("render: a headless PNG of the chain fabric and of sigma1", "[postproc][render]") {
  const std::string d = out_dir("render");
  synth::Lattice L = synth::lattice(16, 4, 1e-3, 0.1e6);
  for (int j = 0; j < 4; ++j)
    L.load_grain(3, j, 1e6);
  for (int j = 1; j < 3; ++j)
    L.load_grain(10, j, 1e6);
  FrameMesh m;
  Frame f;
  synth::lattice_frames(L, m, f);
  XServer x; // starts Xvfb only when DISPLAY is unset
  RenderParams p;
  p.width = 320;
  p.height = 120;
  p.layer_thickness = 4e-3;
  p.chains.layer_thickness = 4e-3;
  p.field = "chains";
  render_frame(m, f, p, d + "/chains.png");
  ImageStats st = image_stats(d + "/chains.png");
  CHECK(st.width == 320);
  CHECK(st.height == 120);
  CHECK(st.colours >= 3);          // background, pale grains, black / red chain at least
  CHECK(st.dark_fraction > 0.001); // the scale bar and its label at least
  p.field = "sigma1";
  p.window = true;
  p.x0 = 2e-3;
  p.x1 = 8e-3;
  render_frame(m, f, p, d + "/sigma1.png");
  CHECK(image_stats(d + "/sigma1.png").colours >= 3);
  p.field = "nonsense";
  CHECK_THROWS_AS(render_frame(m, f, p, d + "/x.png"), InputError);
}

TEST_CASE("io: frames.h5 whose connectivity names a missing node is refused", "[postproc][io]") {
  const std::string d = out_dir("frames-bad-tri");
  synth::Lattice L = synth::lattice(6, 3, 1e-3, 0.1e6);
  FrameMesh m;
  Frame f;
  synth::lattice_frames(L, m, f);
  m.tri[4] = int32_t(m.nn); // one past the last node: export and render would read past x0
  write_frames_h5(d + "/frames.h5", m, {f});
  CHECK_THROWS_AS(FramesFile(d + "/frames.h5"), InputError);
  CHECK_THROWS_WITH(FramesFile(d + "/frames.h5"),
                    Catch::Contains(std::string(LF::tri.path) + " row 1") &&
                        Catch::Contains("the file is corrupt"));
}
