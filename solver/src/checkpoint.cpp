// DIR/checkpoint.h5 (checkpoint.hpp): the State field by field as HDF5
// datasets named after visit_state's names, the identity of the scene, mesh
// and build as root attributes, and the marks of the run's output files.
#include "gouge/solver/checkpoint.hpp"

#include "gouge/layout/h5.hpp"
#include "gouge/mesh/provenance.hpp"
#include "gouge/solver/solver.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <type_traits>

#ifndef GOUGE_VERSION
#define GOUGE_VERSION "unknown"
#endif

namespace gouge::solver {
namespace {
using layout::H5Quiet;

template <class T> struct H5Type;
template <> struct H5Type<double> {
  static hid_t file() { return H5T_IEEE_F64LE; }
  static hid_t mem() { return H5T_NATIVE_DOUBLE; }
};
template <> struct H5Type<int32_t> {
  static hid_t file() { return H5T_STD_I32LE; }
  static hid_t mem() { return H5T_NATIVE_INT32; }
};
template <> struct H5Type<int64_t> {
  static hid_t file() { return H5T_STD_I64LE; }
  static hid_t mem() { return H5T_NATIVE_INT64; }
};
template <> struct H5Type<uint64_t> {
  static hid_t file() { return H5T_STD_U64LE; }
  static hid_t mem() { return H5T_NATIVE_UINT64; }
};
template <> struct H5Type<uint8_t> {
  static hid_t file() { return H5T_STD_U8LE; }
  static hid_t mem() { return H5T_NATIVE_UINT8; }
};

// A State field as a flat array of one storage type: vectors as they are,
// scalars as one value (long as int64, bool as uint8).
template <class T> struct Field;
template <class E> struct Field<std::vector<E>> { using Elem = E; };
template <> struct Field<double> { using Elem = double; };
template <> struct Field<long> { using Elem = int64_t; };
template <> struct Field<int> { using Elem = int32_t; };
template <> struct Field<bool> { using Elem = uint8_t; };

template <class E> std::vector<E> as_array(const std::vector<E>& v) {
  return v;
}
template <class T> std::vector<typename Field<T>::Elem> as_array(const T& v) {
  return {typename Field<T>::Elem(v)};
}
template <class E> void from_array(std::vector<E>& v, std::vector<E>&& a, const std::string&) {
  v = std::move(a);
}
template <class T>
void from_array(T& v, std::vector<typename Field<T>::Elem>&& a, const std::string& name) {
  if (a.size() != 1)
    throw CheckpointDamaged("field " + name + " holds " + std::to_string(a.size()) +
                            " values, not 1");
  v = T(a[0]);
}

// Bytes of one field for the content hash: its length, then its values.
template <class T> void hash_field(Fnv1a& h, const T& v) {
  const auto a = as_array(v);
  const uint64_t n = a.size();
  h.add(&n, sizeof n);
  if (n) h.add(a.data(), n * sizeof(a[0]));
}

void ensure_parents(hid_t file, const std::string& name) {
  std::size_t pos = 0;
  while ((pos = name.find('/', pos + 1)) != std::string::npos) {
    const std::string g = name.substr(0, pos);
    if (H5Lexists(file, g.c_str(), H5P_DEFAULT) > 0) continue;
    hid_t gc = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_obj_track_times(gc, 0);
    hid_t id = H5Gcreate2(file, g.c_str(), H5P_DEFAULT, gc, H5P_DEFAULT);
    H5Pclose(gc);
    if (id >= 0) H5Gclose(id);
  }
}

template <class E> bool write_array(hid_t file, const std::string& name, const std::vector<E>& v) {
  ensure_parents(file, name);
  hsize_t n = v.size();
  hid_t sp = H5Screate_simple(1, &n, nullptr);
  hid_t p = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_obj_track_times(p, 0);
  hid_t d = H5Dcreate2(file, name.c_str(), H5Type<E>::file(), sp, H5P_DEFAULT, p, H5P_DEFAULT);
  H5Pclose(p);
  H5Sclose(sp);
  if (d < 0) return false;
  const bool ok =
      n == 0 || H5Dwrite(d, H5Type<E>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0;
  return H5Dclose(d) >= 0 && ok;
}

template <class E> std::vector<E> read_array(hid_t file, const std::string& name) {
  if (H5Lexists(file, name.c_str(), H5P_DEFAULT) <= 0)
    throw CheckpointDamaged("it has no dataset " + name);
  hid_t d = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  if (d < 0) throw CheckpointDamaged("dataset " + name + " does not open");
  hid_t sp = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(sp);
  hsize_t n = 0;
  if (rank == 1) H5Sget_simple_extent_dims(sp, &n, nullptr);
  H5Sclose(sp);
  hid_t t = H5Dget_type(d);
  const bool same = H5Tequal(t, H5Type<E>::file()) > 0;
  H5Tclose(t);
  if (rank != 1 || !same) {
    H5Dclose(d);
    throw CheckpointDamaged("dataset " + name + " has another shape or type than a checkpoint's");
  }
  std::vector<E> v(n);
  const bool ok =
      n == 0 || H5Dread(d, H5Type<E>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) >= 0;
  H5Dclose(d);
  if (!ok) throw CheckpointDamaged("dataset " + name + " does not read");
  return v;
}

bool write_str(hid_t obj, const char* name, const std::string& v) {
  return layout::write_string_attr(obj, name, v);
}
std::string read_str(hid_t obj, const char* name) {
  if (H5Aexists(obj, name) <= 0)
    throw CheckpointDamaged(std::string("it has no attribute ") + name);
  hid_t a = H5Aopen(obj, name, H5P_DEFAULT);
  hid_t t = H5Aget_type(a);
  std::string v;
  bool ok = a >= 0 && H5Tget_class(t) == H5T_STRING;
  if (ok && H5Tis_variable_str(t) > 0) { // as h5py writes a str
    char* p = nullptr;
    hid_t mt = H5Tcopy(H5T_C_S1);
    H5Tset_size(mt, H5T_VARIABLE);
    H5Tset_cset(mt, H5Tget_cset(t));
    ok = H5Aread(a, mt, &p) >= 0 && p;
    if (ok) v = p;
    if (p) H5free_memory(p);
    H5Tclose(mt);
  } else if (ok) {
    std::vector<char> buf(H5Tget_size(t) + 1, 0);
    ok = H5Aread(a, t, buf.data()) >= 0;
    v = buf.data();
  }
  H5Tclose(t);
  H5Aclose(a);
  if (!ok) throw CheckpointDamaged(std::string("attribute ") + name + " does not read");
  return v;
}

// The marks of one output file's series: three parallel datasets.
void write_marks(hid_t f, const std::string& g, const std::vector<SeriesMark>& m, bool& ok) {
  std::vector<std::string> names;
  std::vector<uint64_t> rows, hash;
  for (const SeriesMark& s : m) {
    names.push_back(s.path);
    rows.push_back(s.rows);
    hash.push_back(s.hash);
  }
  std::string joined;
  for (const std::string& n : names)
    joined += n + "\n";
  std::vector<uint8_t> bytes(joined.begin(), joined.end());
  ok = write_array(f, g + "/paths", bytes) && ok;
  ok = write_array(f, g + "/rows", rows) && ok;
  ok = write_array(f, g + "/hash", hash) && ok;
}
std::vector<SeriesMark> read_marks(hid_t f, const std::string& g) {
  const std::vector<uint8_t> bytes = read_array<uint8_t>(f, g + "/paths");
  const std::vector<uint64_t> rows = read_array<uint64_t>(f, g + "/rows");
  const std::vector<uint64_t> hash = read_array<uint64_t>(f, g + "/hash");
  std::vector<SeriesMark> m;
  std::string cur;
  for (uint8_t c : bytes)
    if (c == '\n') {
      m.push_back({cur, 0, 0});
      cur.clear();
    } else {
      cur += char(c);
    }
  if (!cur.empty() || m.size() != rows.size() || m.size() != hash.size())
    throw CheckpointDamaged("its output marks under " + g + " do not match each other");
  for (std::size_t i = 0; i < m.size(); ++i) {
    m[i].rows = rows[i];
    m[i].hash = hash[i];
  }
  return m;
}

std::string errno_text() {
  return std::strerror(errno);
}
} // namespace

uint64_t state_hash(const State& s) {
  Fnv1a h;
  visit_state(s, [&](const char*, const auto& v) { hash_field(h, v); });
  return h.h;
}

std::string state_difference(const State& a, const State& b) {
  std::vector<std::string> fields;
  visit_state(a, [&](const char* name, const auto&) { fields.emplace_back(name); });
  // Walk both in step: the visitor is the same, so field i of a is field i of b.
  std::vector<std::vector<unsigned char>> bytes_a, bytes_b;
  auto grab = [](std::vector<std::vector<unsigned char>>& out) {
    return [&out](const char*, const auto& v) {
      const auto arr = as_array(v);
      const unsigned char* p = reinterpret_cast<const unsigned char*>(arr.data());
      out.emplace_back(p, p + arr.size() * sizeof(arr[0]));
    };
  };
  visit_state(a, grab(bytes_a));
  visit_state(b, grab(bytes_b));
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (bytes_a[i] == bytes_b[i]) continue;
    if (bytes_a[i].size() != bytes_b[i].size())
      return fields[i] + ": " + std::to_string(bytes_a[i].size()) + " bytes against " +
             std::to_string(bytes_b[i].size());
    std::size_t k = 0;
    while (bytes_a[i][k] == bytes_b[i][k])
      ++k;
    return fields[i] + ": first differing byte " + std::to_string(k);
  }
  return "";
}

std::string build_identity() {
  std::string b = std::string("gouge ") + GOUGE_VERSION + "; ";
#if defined(__clang__)
  b += "clang " __clang_version__;
#elif defined(__GNUC__)
  b += "gcc " __VERSION__;
#else
  b += "unknown compiler";
#endif
  // The macros that change the generated floating-point code.
#ifdef __OPTIMIZE__
  b += "; optimised";
#else
  b += "; not optimised";
#endif
#ifdef __FAST_MATH__
  b += "; fast-math";
#endif
#ifdef _OPENMP
  b += "; openmp " + std::to_string(_OPENMP);
#endif
  b += "; simd:";
#ifdef __SSE2__
  b += " sse2";
#endif
#ifdef __SSE4_2__
  b += " sse4.2";
#endif
#ifdef __AVX__
  b += " avx";
#endif
#ifdef __AVX2__
  b += " avx2";
#endif
#ifdef __FMA__
  b += " fma";
#endif
#ifdef __AVX512F__
  b += " avx512f";
#endif
#ifdef __ARM_NEON
  b += " neon";
#endif
  return b;
}

std::string trajectory_scene(const std::string& resolved) {
  // Keys whose value does not change a single bit of the trajectory or of
  // the samples written before the run ends (the run guards only read the
  // state: a run stopped by one may be resumed with it relaxed).
  static const char* const skip[][2] = {
      {"output", "flush_interval"}, {"output", "checkpoint_interval"},
      {"run", "threads"},           {"solver", "parallel_min"},
      {"run", "duration"},          {"solver", "guard_dissipation"},
      {"solver", "guard_residual"}, {"solver", "guard_penetration"}};
  std::istringstream in(resolved);
  std::string line, section, out;
  while (std::getline(in, line)) {
    if (!line.empty() && line[0] == '[') {
      section = line.substr(1, line.find(']') - 1);
    } else {
      const std::size_t eq = line.find(" = ");
      bool drop = false;
      if (eq != std::string::npos)
        for (const auto& s : skip)
          drop = drop ||
                 (section == s[0] && line.compare(0, eq, s[1]) == 0 && std::strlen(s[1]) == eq);
      if (drop) continue;
    }
    out += line + "\n";
  }
  return out;
}

Identity identity_of(const Solver& sv) {
  const Model& M = sv.model();
  Identity id;
  id.scene = trajectory_scene(M.scene_toml);
  id.scene_hash = mesh::hash_hex(mesh::fnv1a64(id.scene));
  Fnv1a h;
  auto add = [&](const auto& v) {
    const uint64_t n = v.size();
    h.add(&n, sizeof n);
    if (n) h.add(v.data(), n * sizeof(v[0]));
  };
  add(M.x0);
  add(M.y0);
  add(M.tri);
  add(M.body);
  add(M.particle);
  id.mesh_hash = mesh::hash_hex(h.h);
  id.build = build_identity();
  return id;
}

std::string identity_mismatch(const Identity& c, const Identity& now) {
  std::vector<std::string> why;
  // The checkpoint's scene filtered again: a key this build no longer counts
  // as shaping the trajectory (solver.parallel_min, since the threads'
  // shares changed no bit) does not refuse an older checkpoint.
  const std::string cscene = trajectory_scene(c.scene);
  if (mesh::hash_hex(mesh::fnv1a64(cscene)) != now.scene_hash) {
    // Name the keys: the scene text is one "key = value" line per key under
    // its [section]; report the first few that changed.
    auto lines = [](const std::string& t) {
      std::vector<std::pair<std::string, std::string>> kv;
      std::istringstream in(t);
      std::string line, sec;
      while (std::getline(in, line)) {
        if (!line.empty() && line[0] == '[') {
          sec = line.substr(1, line.find(']') - 1);
          continue;
        }
        const std::size_t eq = line.find(" = ");
        if (eq == std::string::npos) continue;
        kv.push_back({(sec.empty() ? "" : sec + ".") + line.substr(0, eq), line.substr(eq + 3)});
      }
      return kv;
    };
    const auto a = lines(cscene), b = lines(now.scene);
    std::vector<std::string> keys;
    for (std::size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
      if (i < a.size() && i < b.size() && a[i] == b[i]) continue;
      if (i < a.size() && i < b.size() && a[i].first == b[i].first)
        keys.push_back(a[i].first + " changed: " + a[i].second + " -> " + b[i].second);
      else
        keys.push_back(i < a.size() ? a[i].first + " differs" : b[i].first + " differs");
      if (keys.size() == 3) break;
    }
    std::string s = "the scene differs (";
    for (std::size_t i = 0; i < keys.size(); ++i)
      s += (i ? "; " : "") + keys[i];
    if (keys.empty()) s += "its text changed";
    why.push_back(s + ")");
  }
  if (c.mesh_hash != now.mesh_hash)
    why.push_back("the mesh differs (hash " + c.mesh_hash + " in the checkpoint, " + now.mesh_hash +
                  " now)");
  if (c.build != now.build)
    why.push_back("the build differs (checkpoint: " + c.build + "; this gouge: " + now.build + ")");
  std::string s;
  for (std::size_t i = 0; i < why.size(); ++i)
    s += (i ? "; " : "") + why[i];
  return s;
}

void Solver::restore_state(const State& s) {
  const Model& M = model_;
  const std::size_t nn = M.nn;
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw std::invalid_argument("restore_state: " + what);
  };
  for (const std::vector<double>* v :
       {&s.x, &s.y, &s.vx, &s.vy, &s.fx, &s.fy, &s.fext_x, &s.fext_y, &s.pvx, &s.pvy})
    need(v->size() == nn, "a node array holds " + std::to_string(v->size()) + " values for " +
                              std::to_string(nn) + " nodes");
  const ContactList& C = s.contacts;
  const std::size_t n = C.size();
  need(C.history_size == law_->history_size(),
       "the contact history has " + std::to_string(C.history_size) + " values per pair, the law " +
           std::to_string(law_->history_size()));
  for (std::size_t w :
       {C.b.size(), C.shift.size(), C.fn.size(), C.ft.size(), C.nx.size(), C.ny.size(), C.fd.size(),
        C.vn.size(), C.vt.size(), C.ds.size(), C.touch.size(), C.slide.size()})
    need(w == n, "the contact arrays do not all have one value per pair");
  need(C.hist.size() == std::size_t(C.history_size) * n && C.w.size() == 6 * n &&
           C.force.size() == 12 * n,
       "the per-pair blocks of the contact list do not match its " + std::to_string(n) + " pairs");
  for (std::size_t k = 0; k < n; ++k)
    need(C.a[k] >= 0 && C.a[k] < C.b[k] && std::size_t(C.b[k]) < M.ne &&
             (k == 0 || C.a[k - 1] < C.a[k] || (C.a[k - 1] == C.a[k] && C.b[k - 1] < C.b[k])),
         "contact pair " + std::to_string(k) + " is not a sorted pair of this mesh's elements");
  st_ = s;
  index_contacts();
  sh_.touch_holds = false; // (the file's history is taken as it is)
}

void write_checkpoint(const std::string& path, const Identity& id, const State& state,
                      const OutputMark& out) {
  const std::string tmp = path + ".tmp";
  H5Quiet quiet;
  std::remove(tmp.c_str());
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(fcpl, 0);
  hid_t f = H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  H5Pclose(fcpl);
  if (f < 0)
    throw std::runtime_error("cannot create checkpoint '" + tmp +
                             "' (does the directory exist and is it writable?)");
  bool ok = true;
  visit_state(state, [&](const char* name, const auto& v) {
    ok = ok && write_array(f, std::string("state/") + name, as_array(v));
  });
  write_marks(f, "output/sensors", out.sensors, ok);
  write_marks(f, "output/frames", out.frames_series, ok);
  ok = write_array(f, "output/frame_count", std::vector<int64_t>{out.frames}) && ok;
  ok = write_array(f, "output/shear_start", std::vector<double>{out.shear_start}) && ok;
  ok = ok && H5Aexists(f, "format") <= 0;
  {
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, "format", H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    ok = a >= 0 && H5Awrite(a, H5T_NATIVE_INT32, &kCheckpointFormat) >= 0 && ok;
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
  }
  ok = write_str(f, "scene", id.scene) && ok;
  ok = write_str(f, "scene_hash", id.scene_hash) && ok;
  ok = write_str(f, "mesh_hash", id.mesh_hash) && ok;
  ok = write_str(f, "build", id.build) && ok;
  ok = write_str(f, "state_hash", mesh::hash_hex(state_hash(state))) && ok;
  ok = H5Fflush(f, H5F_SCOPE_GLOBAL) >= 0 && ok;
  ok = H5Fclose(f) >= 0 && ok;
  // On the disk before the rename, so that the name never points at data
  // still in flight (ext4 and xfs do not order a rename after the writes).
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  ok = fd >= 0 && ::fsync(fd) == 0 && ok;
  const std::string why = errno_text();
  if (fd >= 0) ::close(fd);
  if (!ok) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write checkpoint '" + tmp + "': " + why +
                             " (disk full or not writable?); the previous checkpoint is kept");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string w = errno_text();
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + w);
  }
  // The rename itself reaches the disk with the directory's fsync.
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : path.substr(0, slash);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  H5Quiet quiet;
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0)
    throw CheckpointDamaged("checkpoint '" + path +
                            "' does not open as an HDF5 file (truncated or damaged)");
  Checkpoint c;
  try {
    int32_t format = 0;
    if (H5Aexists(f, "format") <= 0) throw CheckpointDamaged("it has no attribute format");
    hid_t a = H5Aopen(f, "format", H5P_DEFAULT);
    const bool fok = a >= 0 && H5Aread(a, H5T_NATIVE_INT32, &format) >= 0;
    if (a >= 0) H5Aclose(a);
    if (!fok) throw CheckpointDamaged("its attribute format does not read as an integer");
    if (format != kCheckpointFormat) {
      // Another version of the state's layout, not damage: written by an
      // older or newer gouge (exit 2, nothing changed).
      H5Fclose(f);
      throw CheckpointMismatch("checkpoint '" + path + "' has checkpoint format " +
                               std::to_string(format) + "; this gouge reads format " +
                               std::to_string(kCheckpointFormat) +
                               ". Resume it with the gouge that wrote it, or run without --resume "
                               "to start anew");
    }
    c.id.scene = read_str(f, "scene");
    c.id.scene_hash = read_str(f, "scene_hash");
    c.id.mesh_hash = read_str(f, "mesh_hash");
    c.id.build = read_str(f, "build");
    const std::string sh = read_str(f, "state_hash");
    visit_state(c.state, [&](const char* name, auto& v) {
      using T = std::remove_reference_t<decltype(v)>;
      from_array(v, read_array<typename Field<T>::Elem>(f, std::string("state/") + name), name);
    });
    c.out.sensors = read_marks(f, "output/sensors");
    c.out.frames_series = read_marks(f, "output/frames");
    const auto fc = read_array<int64_t>(f, "output/frame_count");
    const auto ss = read_array<double>(f, "output/shear_start");
    if (fc.size() != 1 || ss.size() != 1)
      throw CheckpointDamaged("its output frame count or shear start is not one value");
    c.out.frames = long(fc[0]);
    c.out.shear_start = ss[0];
    if (mesh::hash_hex(state_hash(c.state)) != sh)
      throw CheckpointDamaged("its state does not match its content hash (" + sh + ")");
    if (mesh::hash_hex(mesh::fnv1a64(c.id.scene)) != c.id.scene_hash)
      throw CheckpointDamaged("its scene text does not match its scene hash");
  } catch (const CheckpointDamaged& e) {
    H5Fclose(f);
    throw CheckpointDamaged("checkpoint '" + path + "' is damaged: " + e.what());
  }
  H5Fclose(f);
  return c;
}

RunStatus run_status(const std::string& dir) {
  namespace L = layout;
  RunStatus r;
  H5Quiet quiet;
  auto rows = [](hid_t f, const char* path) -> long {
    if (H5Lexists(f, path + 1, H5P_DEFAULT) <= 0) return 0;
    hid_t d = H5Dopen2(f, path, H5P_DEFAULT);
    if (d < 0) return 0;
    hid_t sp = H5Dget_space(d);
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(sp, dims, nullptr);
    H5Sclose(sp);
    H5Dclose(d);
    return long(dims[0]);
  };
  auto attr_f64 = [](hid_t f, const char* name, double& v) {
    if (H5Aexists(f, name) <= 0) return false;
    hid_t a = H5Aopen(f, name, H5P_DEFAULT);
    const bool ok = a >= 0 && H5Aread(a, H5T_NATIVE_DOUBLE, &v) >= 0;
    if (a >= 0) H5Aclose(a);
    return ok;
  };
  const std::string sp = dir + "/" + L::kSensorsFile, fp = dir + "/" + L::kFramesFile;
  if (hid_t f = H5Fopen(sp.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT); f >= 0) {
    r.sensors = true;
    if (H5Aexists(f, L::attr::complete) > 0) {
      hid_t a = H5Aopen(f, L::attr::complete, H5P_DEFAULT);
      int32_t c = -1;
      if (a >= 0 && H5Aread(a, H5T_NATIVE_INT32, &c) >= 0) r.complete = c;
      if (a >= 0) H5Aclose(a);
    }
    r.samples = rows(f, L::sensors::time.path);
    if (r.samples > 0) {
      hid_t d = H5Dopen2(f, L::sensors::time.path, H5P_DEFAULT);
      hid_t fs = H5Dget_space(d);
      hsize_t start = hsize_t(r.samples - 1), count = 1;
      H5Sselect_hyperslab(fs, H5S_SELECT_SET, &start, nullptr, &count, nullptr);
      hid_t ms = H5Screate_simple(1, &count, nullptr);
      H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, &r.last_time);
      H5Sclose(ms);
      H5Sclose(fs);
      H5Dclose(d);
    }
    attr_f64(f, L::attr::shear_start_time, r.shear_start);
    H5Fclose(f);
  }
  if (hid_t f = H5Fopen(fp.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT); f >= 0) {
    r.frames = true;
    r.frame_count = rows(f, L::frames::frame_time.path);
    H5Fclose(f);
  }
  const std::string cp = dir + "/" + kCheckpointFile;
  r.checkpoint = access(cp.c_str(), F_OK) == 0;
  if (!r.checkpoint) return r;
  try {
    const Checkpoint c = read_checkpoint(cp);
    r.ck_step = c.state.nstep;
    r.ck_time = c.state.t;
    r.ck_stage = c.state.stage;
    r.ck_samples = c.state.schedule.nsamples;
    r.ck_frames = c.out.frames;
    r.ck_build = c.id.build;
    r.ck_scene_hash = c.id.scene_hash;
    r.build_matches = c.id.build == build_identity();
    try {
      H5File::verify(sp, c.out.sensors);
      H5File::verify(fp, c.out.frames_series);
    } catch (const std::exception& e) {
      r.outputs_error = e.what();
    }
  } catch (const std::exception& e) {
    r.checkpoint_error = e.what();
  }
  return r;
}

} // namespace gouge::solver
