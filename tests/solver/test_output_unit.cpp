// RunOutput (solver/src/output.cpp) on a two-triangle mesh, without a
// solver: every dataset it writes is one of the layout header's, with that
// entry's units, description and shape; layout_version and `complete`
// follow the documented rules; the caller's HDF5 error handler is left alone.
#include "gouge/layout/layout.hpp"
#include "gouge/solver/output.hpp"

#include <catch2/catch.hpp>
#include <hdf5.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace fs = std::filesystem;
namespace L = gouge::layout;
using namespace gouge::solver;

namespace {
struct Seen {
  std::map<std::string, std::vector<hsize_t>> shape;
  std::map<std::string, std::string> units, description;
};

std::string str_attr(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0) return "<absent>";
  hid_t a = H5Aopen(obj, name, H5P_DEFAULT), t = H5Aget_type(a);
  std::vector<char> buf(H5Tget_size(t) + 1, 0);
  H5Aread(a, t, buf.data());
  H5Tclose(t);
  H5Aclose(a);
  return buf.data();
}

herr_t visit(hid_t obj, const char* name, const H5O_info_t* info, void* data) {
  if (info->type != H5O_TYPE_DATASET) return 0;
  auto& s = *static_cast<Seen*>(data);
  const std::string path = std::string("/") + name;
  hid_t d = H5Dopen2(obj, name, H5P_DEFAULT), sp = H5Dget_space(d);
  std::vector<hsize_t> dims(std::size_t(H5Sget_simple_extent_ndims(sp)));
  H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
  s.shape[path] = dims;
  s.units[path] = str_attr(d, L::attr::units);
  s.description[path] = str_attr(d, L::attr::description);
  H5Sclose(sp);
  H5Dclose(d);
  return 0;
}

Seen walk(const std::string& file) {
  Seen s;
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  REQUIRE(f >= 0);
  H5Ovisit(f, H5_INDEX_NAME, H5_ITER_INC, visit, &s);
  H5Fclose(f);
  return s;
}

int32_t int_attr(const std::string& file, const char* name) {
  hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  int32_t v = -99;
  if (H5Aexists(f, name) > 0) {
    hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    H5Aread(a, H5T_NATIVE_INT32, &v);
    H5Aclose(a);
  }
  H5Fclose(f);
  return v;
}

int g_calls = 0;
herr_t counting(hid_t, void*) {
  ++g_calls;
  return 0;
}

// The layout entry of a written path ("" when none).
const L::Dataset* entry(const std::string& path) {
  for (const L::Dataset* d : L::sensors::all)
    if (path == d->path) return d;
  for (const L::Dataset* d : L::sensors::scales)
    if (path == d->path) return d;
  for (const L::Dataset* d : L::frames::mesh_all)
    if (path == d->path) return d;
  for (const L::Dataset* d : L::frames::frame_all)
    if (path == L::in_frame(0, *d) || path == L::in_frame(1, *d)) return d;
  return nullptr;
}
} // namespace

TEST_CASE("RunOutput writes only the header's datasets, each described, and marks completion",
          "[solver][output]") {
  const fs::path dir = fs::path(GOUGE_BINARY_DIR) / "test_out" / "run_output";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Two triangles of two bodies (lower block, grain) on a unit square.
  const std::vector<double> x{0, 1, 1, 0}, y{0, 0, 1, 1};
  const std::vector<int32_t> tri{0, 1, 2, 0, 2, 3}, body{0, 1}, particle{-1, 0};
  MeshOut m;
  m.nn = 4;
  m.ne = 2;
  m.x0 = x.data();
  m.y0 = y.data();
  m.tri = tri.data();
  m.body = body.data();
  m.particle = particle.data();
  m.body_names = {"formation_lower", "gouge"};
  m.body_roles = {L::BodyRole::lower_block, L::BodyRole::grain};
  H5E_auto2_t saved = nullptr;
  void* saved_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &saved, &saved_data);
  H5Eset_auto2(H5E_DEFAULT, counting, nullptr);
  g_calls = 0;
  const std::string sp = (dir / L::kSensorsFile).string(), fp = (dir / L::kFramesFile).string();
  {
    RunOutput out(dir.string(), RunMeta{"kind = \"gouge\"\n", "test", 1e-6, 2e-6}, m);
    const double v2[2] = {1, 2}, v3[3] = {1, 2, 3};
    SampleOut s;
    s.n_top = s.n_bottom = 2;
    s.n_farfield = 3;
    s.top_vx = s.top_vy = s.top_x = s.bottom_vx = s.bottom_vy = s.bottom_x = v2;
    s.ff_vx = s.ff_vy = v3;
    for (int k = 0; k < 3; ++k) {
      s.time = 1e-4 * k;
      out.sample(s);
    }
    const std::vector<double> st(6, -1.0), s12(2, -1.0), fn{5}, nrm{0, 1};
    const std::vector<int32_t> pair{0, 1};
    const std::vector<uint8_t> sl{1};
    FrameOut f;
    f.nn = 4;
    f.ne = 2;
    f.nc = 1;
    f.x = f.vx = x.data();
    f.y = f.vy = y.data();
    f.stress = st.data();
    f.sigma1 = f.sigma2 = s12.data();
    f.pair = pair.data();
    f.fn = f.ft = fn.data();
    f.normal = nrm.data();
    f.sliding = sl.data();
    out.frame(f);
    out.frame(f);
    out.flush();
    // Flushed but not finished: both files say so.
    CHECK(int_attr(sp, L::attr::complete) == 0);
    CHECK(int_attr(fp, L::attr::complete) == 0);
    out.set_shear_start(1e-4);
    out.finish();
  }
  CHECK(g_calls == 0); // nothing failed, and nothing was printed for the probes
  H5E_auto2_t now = nullptr;
  void* now_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &now, &now_data);
  CHECK(now == &counting); // the caller's handler is still installed
  H5Eset_auto2(H5E_DEFAULT, saved, saved_data);

  for (const std::string& file : {sp, fp}) {
    INFO(file);
    CHECK(int_attr(file, L::attr::complete) == 1);
    CHECK(int_attr(file, L::attr::layout_version) == L::kVersion);
    const Seen s = walk(file);
    REQUIRE_FALSE(s.shape.empty());
    for (const auto& [path, dims] : s.shape) {
      INFO(path);
      const L::Dataset* d = entry(path);
      REQUIRE(d != nullptr);
      CHECK(s.units.at(path) == d->units);
      CHECK(s.description.at(path) == d->description);
      // The shape rule's rank: one entry per comma-separated extent.
      const std::string rule = d->shape;
      std::size_t rank = 1;
      for (char c : rule)
        rank += c == ',';
      if (rule.find(",)") != std::string::npos) rank = 1;
      CHECK(dims.size() == rank);
    }
  }
  const Seen f = walk(fp);
  CHECK(f.shape.at(L::frames::reference_position.path) == std::vector<hsize_t>{4, 2});
  CHECK(f.shape.at(L::in_frame(1, L::frames::position)) == std::vector<hsize_t>{4, 2});
  CHECK(f.shape.at(L::in_frame(1, L::frames::stress)) == std::vector<hsize_t>{2, 3});
  CHECK(f.shape.at(L::in_frame(0, L::frames::contact_normal)) == std::vector<hsize_t>{1, 2});
  CHECK(f.shape.at(L::frames::body_role.path) == std::vector<hsize_t>{2});
  const Seen s = walk(sp);
  CHECK(s.shape.at(L::sensors::top_vx.path) == std::vector<hsize_t>{3, 2});
  CHECK(s.shape.at(L::sensors::farfield_vy.path) == std::vector<hsize_t>{3, 3});
}

TEST_CASE("RunOutput abandoned after a failure leaves readable files marked complete = 0",
          "[solver][output]") {
  const fs::path dir = fs::path(GOUGE_BINARY_DIR) / "test_out" / "run_output_abandon";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::vector<double> x{0, 1, 0}, y{0, 0, 1};
  const std::vector<int32_t> tri{0, 1, 2}, body{0}, particle{0};
  MeshOut m;
  m.nn = 3;
  m.ne = 1;
  m.x0 = x.data();
  m.y0 = y.data();
  m.tri = tri.data();
  m.body = body.data();
  m.particle = particle.data();
  m.body_names = {"gouge"};
  m.body_roles = {L::BodyRole::grain};
  {
    RunOutput out(dir.string(), RunMeta{}, m);
    SampleOut s;
    out.sample(s);
    out.abandon();
    out.abandon(); // idempotent, as the run's error paths may call it twice
  }
  const std::string sp = (dir / L::kSensorsFile).string();
  CHECK(h5_readable(sp));
  CHECK(int_attr(sp, L::attr::complete) == 0);
  CHECK(int_attr(sp, L::attr::layout_version) == L::kVersion);
  CHECK_THROWS_WITH(RunOutput((dir / "no" / "such").string(), RunMeta{}, m),
                    Catch::Contains("cannot create HDF5 file"));
}
