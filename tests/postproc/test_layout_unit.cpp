// The run layout (gouge/layout/layout.hpp) as postproc sees it: files of
// another layout_version are refused with a message that says what to do,
// blocks are told apart by /mesh/body_role (not by where they lie), the
// readers leave the caller's HDF5 error handler alone, and
// docs/output-format.md documents every dataset of the header with its
// units and shape.
#include "synthetic.hpp"

#include "gouge/layout/layout.hpp"
#include "gouge/postproc/io.hpp"
#include "gouge/postproc/run.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <iterator>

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

// Root attribute layout_version of `file`: deleted when `v` is null, else
// rewritten as a double (so 1.5 can be stored).
void set_version(const std::string& file, const double* v) {
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  REQUIRE(f >= 0);
  H5Adelete(f, L::attr::layout_version);
  if (v) {
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, L::attr::layout_version, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, v);
    H5Aclose(a);
    H5Sclose(sp);
  }
  H5Fclose(f);
}

SensorData tiny_sensors() {
  SensorData s;
  s.nt = 3;
  s.ns = 1;
  s.time = {0, 1e-4, 2e-4};
  s.friction = {0.4, 0.4, 0.4};
  s.top_vx = s.top_vy = s.top_x = s.bot_vx = s.bot_vy = s.bot_x = {0, 0, 0};
  return s;
}

int g_handler_calls = 0;
herr_t count_handler(hid_t, void*) {
  ++g_handler_calls;
  return 0;
}
} // namespace

TEST_CASE("layout: a file of another layout_version is refused, saying what to do",
          "[postproc][layout]") {
  const std::string d = out_dir("layout-version");
  const std::string sp = d + "/" + L::kSensorsFile, fp = d + "/" + L::kFramesFile;
  write_sensors_h5(sp, tiny_sensors());
  synth::Lattice lat = synth::lattice(3, 2, 1e-3, 0.1e6);
  FrameMesh m;
  Frame f;
  synth::lattice_frames(lat, m, f);
  write_frames_h5(fp, m, {f});
  REQUIRE(read_sensors(sp).nt == 3);
  REQUIRE(FramesFile(fp).size() == 1);

  // Layout 1: the attribute did not exist yet.
  set_version(sp, nullptr);
  set_version(fp, nullptr);
  // (Catch2 matchers are combined inside each check: a stored && keeps
  // references to temporaries.)
  CHECK_THROWS_AS(read_sensors(sp), InputError);
  CHECK_THROWS_WITH(read_sensors(sp),
                    Catch::Contains("layout 1") && Catch::Contains("rerun `gouge run`"));
  CHECK_THROWS_WITH(FramesFile(fp),
                    Catch::Contains("layout 1") && Catch::Contains("rerun `gouge run`"));
  // A newer layout.
  const double newer = L::kVersion + 1;
  set_version(sp, &newer);
  set_version(fp, &newer);
  CHECK_THROWS_WITH(read_sensors(sp), Catch::Contains("layout_version 3") &&
                                          Catch::Contains("newer than this gouge"));
  CHECK_THROWS_WITH(FramesFile(fp), Catch::Contains("layout_version 3") &&
                                        Catch::Contains("newer than this gouge"));
  // Not a layout at all.
  const double odd = 1.5;
  set_version(sp, &odd);
  CHECK_THROWS_WITH(read_sensors(sp), Catch::Contains("not a known layout"));
}

TEST_CASE("layout: blocks come from /mesh/body_role, not from where they lie",
          "[postproc][layout]") {
  const std::string d = out_dir("layout-roles");
  const std::string fp = d + "/" + L::kFramesFile;
  synth::Lattice lat = synth::lattice(4, 2, 1e-3, 0.1e6);
  FrameMesh m;
  Frame f;
  synth::lattice_frames(lat, m, f);
  // Body 0 lies below the grains and body 1 above. Swapping their roles must
  // swap the sides: a reader that looked at mean y would not.
  std::swap(m.body_role[0], m.body_role[1]);
  write_frames_h5(fp, m, {f});
  {
    const FramesFile ff(fp);
    REQUIRE(ff.mesh().body_role == m.body_role);
    CHECK(ff.mesh().body_name == m.body_name);
    const auto side = block_side(ff.mesh());
    std::size_t up = 0, low = 0, grain = 0;
    for (std::size_t e = 0; e < ff.mesh().ne; ++e) {
      const int32_t b = ff.mesh().body[e];
      if (b == 0) up += side[e] == 1;   // below the grains, but upper_block now
      if (b == 1) low += side[e] == -1; // above the grains, but lower_block now
      if (b == 2) grain += side[e] == 0;
    }
    CHECK(up == 4);
    CHECK(low == 4);
    CHECK(grain == 4 * 4 * 2);
  } // closed: the sections below rewrite the file

  SECTION("a role outside the codes is refused") {
    m.body_role[2] = 7;
    write_frames_h5(fp, m, {f});
    CHECK_THROWS_WITH(FramesFile(fp), Catch::Contains(std::string(L::frames::body_role.path) +
                                                      "[2] = 7 is not a role"));
  }
  SECTION("a body index with no role row is refused") {
    m.body[0] = 3;
    write_frames_h5(fp, m, {f});
    CHECK_THROWS_WITH(FramesFile(fp), Catch::Contains("is not a body index (0 .. 3 - 1"));
  }
  SECTION("no roles at all is refused") {
    m.body_role.clear();
    m.body_name.clear();
    write_frames_h5(fp, m, {f});
    CHECK_THROWS_WITH(FramesFile(fp),
                      Catch::Contains(std::string("has no ") + L::frames::body_role.path));
  }
}

TEST_CASE("layout: the readers leave the caller's HDF5 error handler as it was",
          "[postproc][layout]") {
  const std::string d = out_dir("layout-handler");
  // A file that is not HDF5 and a dataset that is missing: both probe HDF5
  // into failures.
  { std::ofstream(d + "/" + L::kSensorsFile) << "not hdf5"; }
  H5E_auto2_t saved_func = nullptr;
  void* saved_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &saved_func, &saved_data);
  H5Eset_auto2(H5E_DEFAULT, count_handler, nullptr);
  g_handler_calls = 0;
  CHECK_THROWS_AS(read_sensors(d + "/" + L::kSensorsFile), InputError);
  write_sensors_h5(d + "/s2.h5", tiny_sensors()); // no far field: probes that fail
  CHECK(read_sensors(d + "/s2.h5").nt == 3);
  H5E_auto2_t now = nullptr;
  void* now_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &now, &now_data);
  CHECK(now == &count_handler);
  CHECK(g_handler_calls == 0); // the library's own probes stayed quiet
  // The handler still works for the caller's own calls.
  CHECK(H5Fopen((d + "/missing.h5").c_str(), H5F_ACC_RDONLY, H5P_DEFAULT) < 0);
  CHECK(g_handler_calls >= 1);
  H5Eset_auto2(H5E_DEFAULT, saved_func, saved_data);
}

TEST_CASE("layout: docs/output-format.md documents every dataset with its units and shape",
          "[postproc][layout]") {
  std::ifstream in(std::string(GOUGE_SOURCE_DIR) + "/docs/output-format.md");
  REQUIRE(in);
  const std::string doc((std::istreambuf_iterator<char>(in)), {});
  // One table row per dataset: | `path` | shape | type | units | description |
  auto row_of = [&](const std::string& path) -> std::string {
    const std::string key = "| `" + path + "` |";
    const std::size_t at = doc.find(key);
    if (at == std::string::npos) return "";
    return doc.substr(at, doc.find('\n', at) - at);
  };
  // Per-frame datasets are documented under /frames/NNNNNN/.
  std::vector<std::pair<std::string, const L::Dataset*>> all;
  for (const L::Dataset* d : L::sensors::all)
    all.emplace_back(d->path, d);
  for (const L::Dataset* d : L::sensors::scales)
    all.emplace_back(d->path, d);
  for (const L::Dataset* d : L::frames::mesh_all)
    all.emplace_back(d->path, d);
  for (const L::Dataset* d : L::frames::frame_all)
    all.emplace_back(std::string("/frames/NNNNNN/") + d->path, d);
  for (const auto& [path, d] : all) {
    INFO(path);
    const std::string row = row_of(path);
    REQUIRE_FALSE(row.empty());
    CHECK(row.find(std::string("| ") + d->shape + " |") != std::string::npos);
    CHECK(row.find(std::string("| ") + (*d->units ? d->units : "-") + " |") != std::string::npos);
  }
  for (const char* a : {L::attr::layout_version, L::attr::complete, L::attr::scene, L::attr::dt,
                        L::attr::dt_stable, L::attr::solver, L::attr::shear_start_time,
                        L::attr::units, L::attr::description, L::attr::role_codes}) {
    INFO(a);
    CHECK(doc.find(std::string("`") + a + "`") != std::string::npos);
  }
  CHECK(doc.find(L::kRoleCodes) != std::string::npos);
}
