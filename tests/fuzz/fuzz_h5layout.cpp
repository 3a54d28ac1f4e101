// Fuzz target: postproc's layout checks on run directories. libhdf5 itself
// is not fuzzed: the input is a recipe, read byte by byte, for a structurally
// valid sensors.h5 and frames.h5 (which datasets exist, their rank and shape,
// their type among f64 / f32 / i32 / u8 / string, their values, NaN, Inf,
// huge and negative ones included, and the root attributes), written with
// the HDF5 C API. The readers (read_sensors, FramesFile), what `gouge export`
// does with a frame short of writing VTK, and `gouge analyze` without renders
// and plots then run on it. Allowed outcomes: success, postproc::InputError
// or std::runtime_error. Exhausted recipe bytes read as 0, and 0 everywhere
// means "the layout the solver writes", so short inputs are valid runs.
#include "fuzz_common.hpp"

#include "gouge/layout/h5.hpp"
#include "gouge/layout/layout.hpp"
#include "gouge/postproc/analyze.hpp"
#include "gouge/postproc/chains.hpp"
#include "gouge/postproc/io.hpp"
#include "gouge/postproc/run.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;
namespace L = gouge::layout;
namespace LS = gouge::layout::sensors;
namespace LF = gouge::layout::frames;
using gouge::fuzz::require;

struct Recipe {
  const uint8_t* p;
  std::size_t n, i = 0;
  uint8_t byte() { return i < n ? p[i++] : 0; }
  double raw_double() {
    uint64_t u = 0;
    for (int k = 0; k < 8; ++k)
      u = (u << 8) | byte();
    double d;
    std::memcpy(&d, &u, sizeof d);
    return d;
  }
};

const double kNan = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// Values the layout checks must survive, indexed by a recipe byte.
double special(uint8_t b, Recipe& r) {
  switch (b % 16) {
  case 0:
    return 0;
  case 1:
    return 1;
  case 2:
    return -1;
  case 3:
    return kNan;
  case 4:
    return kInf;
  case 5:
    return -kInf;
  case 6:
    return 1e300;
  case 7:
    return -1e300;
  case 8:
    return 2147483647.0;
  case 9:
    return -2147483648.0;
  case 10:
    return 1e-310;
  case 11:
    return 0.5;
  case 12:
    return 3;
  case 13:
    return 1e6;
  case 14:
    return -1e6;
  default:
    return r.raw_double();
  }
}

// How one dataset is written: shape, file type and values.
enum class Type { f64, f32, i32, u8, str };

struct Spec {
  bool present = true;
  std::vector<hsize_t> dims; // empty = scalar
  Type type = Type::f64;
  int values = 0;
};

// One recipe byte (plus a few for perturbed shapes): bits 7-6 shape (0, 1:
// the expected one; 2: each extent nudged by -2..+2; 3: absent), bits 5-3
// type (0-2 the expected one, then f32, i32, u8, string, random shape),
// bits 2-0 values (0-1 plausible, 2 from the recipe, 3 NaN, 4 +-Inf, 5 huge,
// 6 negative, 7 zero).
Spec spec(Recipe& r, const std::vector<hsize_t>& expected, Type natural) {
  Spec s;
  const uint8_t b = r.byte();
  s.dims = expected;
  s.type = natural;
  switch (b >> 6) {
  case 2:
    for (auto& d : s.dims) {
      const int delta = int(r.byte() % 5) - 2;
      d = hsize_t(std::max<long>(0, long(d) + delta));
    }
    break;
  case 3:
    s.present = false;
    return s;
  default:
    break;
  }
  switch ((b >> 3) & 7) {
  case 3:
    s.type = Type::f32;
    break;
  case 4:
    s.type = Type::i32;
    break;
  case 5:
    s.type = Type::u8;
    break;
  case 6:
    s.type = Type::str;
    break;
  case 7: {
    // Any rank 0..3 with small extents.
    const int rank = r.byte() % 4;
    s.dims.assign(std::size_t(rank), 0);
    for (auto& d : s.dims)
      d = r.byte() % 9;
    break;
  }
  default:
    break;
  }
  s.values = b & 7;
  return s;
}

int32_t to_i32(double v) {
  if (!(v == v)) return 0;
  if (v >= 2147483647.0) return 2147483647;
  if (v <= -2147483648.0) return -2147483647 - 1;
  return int32_t(v);
}

struct Writer {
  hid_t f;
  Recipe& r;

  void groups(const std::string& name) {
    for (std::size_t pos = name.find('/', 1); pos != std::string::npos;
         pos = name.find('/', pos + 1)) {
      const std::string g = name.substr(0, pos);
      if (H5Lexists(f, g.c_str(), H5P_DEFAULT) > 0) continue;
      hid_t id = H5Gcreate2(f, g.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      if (id >= 0) H5Gclose(id);
    }
  }

  // Writes dataset `name` per the next recipe entry; `plausible(k)` gives the
  // k-th value of the layout the solver writes.
  void dataset(const std::string& name, const std::vector<hsize_t>& expected, Type natural,
               const std::function<double(std::size_t)>& plausible) {
    const Spec s = spec(r, expected, natural);
    if (!s.present) return;
    std::size_t count = 1;
    for (hsize_t d : s.dims)
      count *= std::size_t(d);
    std::size_t natural_count = 1;
    for (hsize_t d : expected)
      natural_count *= std::size_t(d);
    std::vector<double> v(count);
    for (std::size_t k = 0; k < count; ++k) {
      switch (s.values) {
      case 2:
        v[k] = special(r.byte(), r);
        break;
      case 3:
        v[k] = kNan;
        break;
      case 4:
        v[k] = k % 2 ? -kInf : kInf;
        break;
      case 5:
        v[k] = k % 2 ? -1e300 : 2147483647.0;
        break;
      case 6:
        v[k] = -1.0 - double(k);
        break;
      case 7:
        v[k] = 0;
        break;
      default:
        v[k] = natural_count ? plausible(k % natural_count) : 0;
        break;
      }
    }
    groups(name);
    hid_t sp = s.dims.empty() ? H5Screate(H5S_SCALAR)
                              : H5Screate_simple(int(s.dims.size()), s.dims.data(), nullptr);
    hid_t ft = -1, mt = -1;
    std::vector<int32_t> vi;
    std::vector<uint8_t> vu;
    std::vector<char> vs;
    const void* buf = v.data();
    switch (s.type) {
    case Type::f64:
      ft = H5Tcopy(H5T_IEEE_F64LE);
      mt = H5Tcopy(H5T_NATIVE_DOUBLE);
      break;
    case Type::f32:
      ft = H5Tcopy(H5T_IEEE_F32LE);
      mt = H5Tcopy(H5T_NATIVE_DOUBLE);
      break;
    case Type::i32:
      ft = H5Tcopy(H5T_STD_I32LE);
      mt = H5Tcopy(H5T_NATIVE_INT32);
      for (double x : v)
        vi.push_back(to_i32(x));
      buf = vi.data();
      break;
    case Type::u8:
      ft = H5Tcopy(H5T_STD_U8LE);
      mt = H5Tcopy(H5T_NATIVE_UINT8);
      for (double x : v)
        vu.push_back(uint8_t(to_i32(x) & 0xff));
      buf = vu.data();
      break;
    case Type::str: {
      const std::size_t w = 12;
      ft = H5Tcopy(H5T_C_S1);
      H5Tset_size(ft, w);
      mt = H5Tcopy(ft);
      vs.assign(count * w, 0);
      for (std::size_t k = 0; k < count; ++k) {
        char t[32];
        std::snprintf(t, sizeof t, "%.5g", v[k]);
        std::memcpy(&vs[k * w], t, std::min(w - 1, std::strlen(t)));
      }
      buf = vs.data();
      break;
    }
    }
    hid_t d = H5Dcreate2(f, name.c_str(), ft, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (d >= 0) {
      if (count > 0) H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
      H5Dclose(d);
    }
    H5Tclose(mt);
    H5Tclose(ft);
    H5Sclose(sp);
  }

  // Root attribute "scene": absent, the echo of a scene (defaults, or with
  // the sensor count of the file), TOML text from the recipe, or the wrong
  // kind of attribute (a number, an array of strings, a variable string).
  void scene_attr(std::size_t ns) {
    const uint8_t b = r.byte();
    std::string text;
    switch (b % 8) {
    case 0:
      return;
    case 1:
      text = "[sensors]\ncount = " + std::to_string(ns) + "\n";
      break;
    case 2:
      text = "";
      break;
    case 3:
      text = "kind = \"gouge\"\n";
      break;
    case 4: {
      const std::size_t len = r.byte() % 96;
      for (std::size_t k = 0; k < len; ++k)
        text.push_back(char(r.byte()));
      break;
    }
    case 5: {
      const double v = special(r.byte(), r);
      hid_t sp = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(f, "scene", H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) {
        H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
        H5Aclose(a);
      }
      H5Sclose(sp);
      return;
    }
    case 6: {
      // Three fixed-length strings where the readers expect one.
      const hsize_t n = 3;
      const char s[3][16] = {"[sensors]", "count = 1", "kind = 2"};
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, 16);
      hid_t sp = H5Screate_simple(1, &n, nullptr);
      hid_t a = H5Acreate2(f, "scene", t, sp, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) {
        H5Awrite(a, t, s);
        H5Aclose(a);
      }
      H5Sclose(sp);
      H5Tclose(t);
      return;
    }
    case 7: {
      const char* s = (b & 8) ? "[drive]\nvelocity = -1\n" : "[sensors]\ncount = 2\n";
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, H5T_VARIABLE);
      hid_t sp = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(f, "scene", t, sp, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) {
        H5Awrite(a, t, &s);
        H5Aclose(a);
      }
      H5Sclose(sp);
      H5Tclose(t);
      return;
    }
    }
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, text.size() + 1);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, "scene", t, sp, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) {
      H5Awrite(a, t, text.c_str());
      H5Aclose(a);
    }
    H5Sclose(sp);
    H5Tclose(t);
  }

  // Root attribute "shear_start_time": absent, a number, an array, a string.
  void start_attr() {
    const uint8_t b = r.byte();
    if (b % 5 == 0) return;
    const double v[4] = {special(r.byte(), r), 1, 2, 3};
    if (b % 5 == 3) {
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, 8);
      hid_t sp = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(f, "shear_start_time", t, sp, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) {
        H5Awrite(a, t, "0.001\0\0");
        H5Aclose(a);
      }
      H5Sclose(sp);
      H5Tclose(t);
      return;
    }
    const hsize_t n = 4;
    hid_t sp = b % 5 == 2 ? H5Screate_simple(1, &n, nullptr) : H5Screate(H5S_SCALAR);
    const hid_t ft = b % 5 == 4 ? H5T_STD_I32LE : H5T_IEEE_F64LE;
    hid_t a = H5Acreate2(f, "shear_start_time", ft, sp, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) {
      H5Awrite(a, H5T_NATIVE_DOUBLE, v);
      H5Aclose(a);
    }
    H5Sclose(sp);
  }

  // Root attribute "layout_version": the layout's (byte 0), absent (layout
  // 1), older, newer, fractional, or a string.
  void version_attr() {
    const uint8_t b = r.byte();
    if (b % 6 == 1) return;
    if (b % 6 == 5) {
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, 2);
      hid_t sp = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(f, L::attr::layout_version, t, sp, H5P_DEFAULT, H5P_DEFAULT);
      if (a >= 0) {
        H5Awrite(a, t, "2");
        H5Aclose(a);
      }
      H5Sclose(sp);
      H5Tclose(t);
      return;
    }
    const double v = b % 6 == 0 ? L::kVersion : b % 6 == 2 ? 1 : b % 6 == 3 ? 3 : 2.5;
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, L::attr::layout_version, H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) {
      H5Awrite(a, H5T_NATIVE_DOUBLE, &v);
      H5Aclose(a);
    }
    H5Sclose(sp);
  }
};

hid_t create(const std::string& path) {
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  require(f >= 0, "cannot create " + path);
  return f;
}

// The run the recipe describes. Sizes come first, so that a recipe that
// keeps every "expected" choice is a consistent run of that size.
void write_run(Recipe& r, const std::string& dir) {
  const std::size_t nt = 1 + r.byte() % 40, ns = 1 + r.byte() % 5, nff = r.byte() % 3;
  const uint8_t what = r.byte(); // bit 0: no sensors.h5, bit 1: no frames.h5
  if (!(what & 1)) {
    Writer w{create(dir + "/" + L::kSensorsFile), r};
    const double dt = 1e-5;
    auto time = [&](std::size_t k) { return double(k) * dt; };
    w.dataset(LS::time.path, {nt}, Type::f64, time);
    w.dataset(LS::stage.path, {nt}, Type::f64,
              [&](std::size_t k) { return k >= nt / 4 ? 1.0 : 0.0; });
    w.dataset(LS::friction.path, {nt}, Type::f64,
              [&](std::size_t k) { return 0.6 - 0.05 * double(k % 7 == 6); });
    for (const char* n : {LS::friction_upper.path, LS::friction_lower.path})
      w.dataset(n, {nt}, Type::f64, [](std::size_t) { return 0.6; });
    w.dataset(LS::shear_force.path, {nt}, Type::f64, [](std::size_t) { return 1e3; });
    w.dataset(LS::normal_force.path, {nt}, Type::f64, [](std::size_t) { return 4e3; });
    w.dataset(LS::layer_thickness.path, {nt}, Type::f64, [](std::size_t) { return 4e-3; });
    const double spacing = 0.24e-3;
    for (int top = 1; top >= 0; --top) {
      const double sign = top ? 1 : -1;
      w.dataset(top ? LS::top_vx.path : LS::bottom_vx.path, {nt, ns}, Type::f64,
                [&](std::size_t k) { return sign * 5e-3 * (1 + (k % 5 == 0 ? 30 : 0)); });
      w.dataset(top ? LS::top_vy.path : LS::bottom_vy.path, {nt, ns}, Type::f64,
                [](std::size_t) { return 0.0; });
      w.dataset(top ? LS::top_x.path : LS::bottom_x.path, {nt, ns}, Type::f64,
                [&](std::size_t k) { return spacing * double(k % ns) + 1e-3; });
    }
    for (const char* n : {LS::farfield_vx.path, LS::farfield_vy.path})
      w.dataset(n, {nt, nff}, Type::f64,
                [](std::size_t k) { return k % 11 == 3 ? 1e-2 : 1e-6 * double(k % 3); });
    w.scene_attr(ns);
    w.start_attr();
    w.version_attr();
    H5Fclose(w.f);
  }
  if (!(what & 2)) {
    // A strip of nx x ny squares, two triangles each: the bottom row is the
    // lower block, the top row the upper block, the rows between are grains
    // (one particle per column).
    const std::size_t nx = 1 + r.byte() % 4, ny = 3 + r.byte() % 2;
    const std::size_t nn = (nx + 1) * (ny + 1), ne = 2 * nx * ny;
    const std::size_t nframes = r.byte() % 4, nc = r.byte() % 4;
    std::vector<double> x0(nn), y0(nn);
    std::vector<int32_t> tri, body, particle;
    for (std::size_t j = 0; j <= ny; ++j)
      for (std::size_t i = 0; i <= nx; ++i) {
        x0[j * (nx + 1) + i] = 1e-3 * double(i);
        y0[j * (nx + 1) + i] = 1e-3 * double(j);
      }
    for (std::size_t j = 0; j < ny; ++j)
      for (std::size_t i = 0; i < nx; ++i) {
        const int32_t a = int32_t(j * (nx + 1) + i), b = a + 1, c = a + int32_t(nx + 1), d = c + 1;
        for (int32_t v : {a, b, d, a, d, c})
          tri.push_back(v);
        const int32_t bd = j == 0 ? 0 : j + 1 == ny ? 2 : 1;
        const int32_t pa = bd == 1 ? int32_t(i) : -1;
        for (int k = 0; k < 2; ++k) {
          body.push_back(bd);
          particle.push_back(pa);
        }
      }
    Writer w{create(dir + "/" + L::kFramesFile), r};
    w.dataset(LF::tri.path, {ne, 3}, Type::i32, [&](std::size_t k) { return double(tri[k]); });
    w.dataset(LF::body.path, {ne}, Type::i32, [&](std::size_t k) { return double(body[k]); });
    w.dataset(LF::particle.path, {ne}, Type::i32,
              [&](std::size_t k) { return double(particle[k]); });
    w.dataset(LF::reference_position.path, {nn, 2}, Type::f64,
              [&](std::size_t k) { return k % 2 ? y0[k / 2] : x0[k / 2]; });
    // Bodies 0 lower block, 1 grains, 2 upper block (codes of BodyRole).
    w.dataset(LF::body_role.path, {3}, Type::i32, [](std::size_t k) {
      return k == 0 ? 2.0 : k == 1 ? 0.0 : 1.0;
    });
    w.dataset(LF::body_name.path, {3}, Type::str, [](std::size_t k) { return double(k); });
    w.dataset(LF::frame_time.path, {nframes}, Type::f64,
              [&](std::size_t k) { return 1e-5 * double(k * nt) / double(nframes); });
    for (std::size_t q = 0; q < nframes; ++q) {
      const long fk = long(q);
      w.dataset(L::in_frame(fk, LF::position), {nn, 2}, Type::f64,
                [&](std::size_t k) { return k % 2 ? y0[k / 2] : x0[k / 2] + 1e-6; });
      w.dataset(L::in_frame(fk, LF::velocity), {nn, 2}, Type::f64,
                [](std::size_t) { return 1e-3; });
      w.dataset(L::in_frame(fk, LF::stress), {ne, 3}, Type::f64,
                [](std::size_t k) { return -1e5 * double(k % 3); });
      w.dataset(L::in_frame(fk, LF::sigma1), {ne}, Type::f64,
                [](std::size_t k) { return -1e5 * double(k % 3); });
      w.dataset(L::in_frame(fk, LF::sigma2), {ne}, Type::f64,
                [](std::size_t k) { return -1e6 * double(1 + k % 3); });
      w.dataset(L::in_frame(fk, LF::contact_pair), {nc, 2}, Type::i32,
                [&](std::size_t k) { return double((k / 2 * 2 + 2 + k % 2) % ne); });
      for (const L::Dataset* d : {&LF::contact_normal_force, &LF::contact_tangential_force})
        w.dataset(L::in_frame(fk, *d), {nc}, Type::f64, [](std::size_t) { return 10.0; });
      w.dataset(L::in_frame(fk, LF::contact_normal), {nc, 2}, Type::f64,
                [](std::size_t k) { return k % 2 ? 1.0 : 0.0; });
      w.dataset(L::in_frame(fk, LF::contact_sliding), {nc}, Type::u8,
                [](std::size_t k) { return k % 2; });
    }
    w.scene_attr(0);
    w.version_attr();
    H5Fclose(w.f);
  }
}

std::string scratch_dir() {
  static std::string dir;
  if (dir.empty()) {
    std::string tmpl = (fs::temp_directory_path() / "gouge-fuzz-h5-XXXXXX").string();
    require(mkdtemp(tmpl.data()) != nullptr, "cannot create a scratch directory");
    dir = tmpl;
    std::atexit([] { fs::remove_all(dir); });
    L::h5_process_policy();
  }
  return dir;
}

// What the readers promise their callers when they return.
void check_sensors(const gouge::postproc::SensorData& s) {
  require(s.nt > 0 && s.time.size() == s.nt, "read_sensors: /time holds " +
                                                 std::to_string(s.time.size()) +
                                                 " samples, nt = " + std::to_string(s.nt));
  require(s.friction.size() == s.nt, "read_sensors: /friction does not hold nt samples");
  for (const auto* v : {&s.stage, &s.friction_upper, &s.friction_lower, &s.shear_force,
                        &s.normal_force, &s.layer_thickness})
    require(v->empty() || v->size() == s.nt, "read_sensors: a series is not nt long");
  for (const auto* v : {&s.top_vx, &s.top_vy, &s.top_x, &s.bot_vx, &s.bot_vy, &s.bot_x})
    require(v->size() == s.nt * s.ns, "read_sensors: a sensor array is not nt x ns");
  require(s.ff_vx.size() == s.nt * s.nff && s.ff_vy.size() == s.nt * s.nff,
          "read_sensors: far-field arrays are not nt x nff");
}

void check_frames(const gouge::postproc::FramesFile& ff) {
  const auto& m = ff.mesh();
  require(m.tri.size() == 3 * m.ne, "FramesFile: /mesh/tri is not ne x 3");
  require(m.body.size() == m.ne && m.particle.size() == m.ne,
          "FramesFile: body/particle not one per element");
  require(m.body_name.size() == m.body_role.size(), "FramesFile: not one name per body");
  for (int32_t role : m.body_role)
    require(role >= 0 && role < L::kNumRoles, "FramesFile: a body role outside the codes");
  require(m.x0.size() >= m.nn && m.y0.size() >= m.nn, "FramesFile: x0/y0 shorter than nn");
  for (int32_t v : m.tri)
    require(v >= 0 && std::size_t(v) < m.nn, "FramesFile: /mesh/tri node index out of range");
  for (int32_t b : m.body)
    require(b >= 0 && std::size_t(b) < m.body_role.size(),
            "FramesFile: /mesh/body index without a role");
}

void check_frame(const gouge::postproc::FramesFile& ff, const gouge::postproc::Frame& f) {
  const auto& m = ff.mesh();
  for (const auto* v : {&f.x, &f.y, &f.vx, &f.vy})
    require(v->size() == m.nn, "Frame: a node array is not nn long");
  for (const auto* v : {&f.sxx, &f.syy, &f.sxy, &f.sigma1, &f.sigma2})
    require(v->size() == m.ne, "Frame: an element array is not ne long");
  const std::size_t nc = f.num_contacts();
  require(f.contact_pair.size() == 2 * nc, "Frame: contact pairs are not 2 per contact");
  for (int32_t e : f.contact_pair)
    require(e >= 0 && std::size_t(e) < m.ne, "Frame: contact element index out of range");
  for (const auto* v : {&f.contact_ft, &f.contact_nx, &f.contact_ny})
    require(v->empty() || v->size() == nc, "Frame: a contact array is not nc long");
  require(f.contact_sliding.empty() || f.contact_sliding.size() == nc,
          "Frame: contacts/sliding is not nc long");
}

} // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace pp = gouge::postproc;
  const std::string dir = scratch_dir();
  for (const auto& e : fs::directory_iterator(dir))
    fs::remove_all(e.path());
  Recipe r{data, size};
  write_run(r, dir);

  try {
    check_sensors(pp::read_sensors(dir + "/" + L::kSensorsFile));
  } catch (const pp::InputError&) {
  } catch (const std::runtime_error&) {
  }
  // `gouge export` without the VTK files: frames, block sides, chains.
  try {
    pp::FramesFile ff(dir + "/" + L::kFramesFile);
    check_frames(ff);
    const pp::RunInfo info = pp::run_info(ff.scene_toml());
    pp::ChainParams cp;
    cp.layer_thickness = info.H;
    cp.period = info.period();
    cp.normal_stress = info.normal_stress;
    const auto side = pp::block_side(ff.mesh());
    for (std::size_t i = 0; i < ff.size(); ++i) {
      const pp::Frame f = ff.read(i);
      check_frame(ff, f);
      const pp::ChainAnalysis ca = pp::find_chains(pp::chain_input(ff.mesh(), side, f), cp);
      require(ca.chain_of.size() == ff.mesh().ne, "find_chains: chain_of is not ne long");
    }
  } catch (const pp::InputError&) {
  } catch (const std::runtime_error&) {
  }
  // `gouge analyze` with its tables and summary but no renders and plots.
  try {
    pp::AnalyzeParams ap;
    ap.renders = false;
    ap.plots = false;
    pp::analyze_run(dir, ap);
  } catch (const pp::InputError&) {
  } catch (const std::runtime_error&) {
  }
  return 0;
}
