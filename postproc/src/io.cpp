// HDF5 readers and writers of sensors.h5 / frames.h5 (io.hpp). Every name
// comes from the layout header (gouge/layout/layout.hpp).
#include "gouge/postproc/io.hpp"

#include "gouge/layout/h5.hpp"
#include "gouge/layout/layout.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <sys/stat.h>
#include <tuple>
#include <type_traits>

namespace gouge::postproc {
namespace {
namespace L = gouge::layout;
namespace LS = gouge::layout::sensors;
namespace LF = gouge::layout::frames;
using gouge::layout::H5Quiet;

bool file_exists(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0;
}

// True if every component of an absolute path exists.
bool exists(hid_t f, const std::string& name) {
  std::size_t pos = 0;
  while (true) {
    pos = name.find('/', pos + 1);
    const std::string part = name.substr(0, pos);
    if (H5Lexists(f, part.c_str(), H5P_DEFAULT) <= 0) return false;
    if (pos == std::string::npos) return true;
  }
}

// Reads a dataset of rank 1 .. max_rank as doubles or int32 (converted by
// HDF5). Returns false if absent, of another rank, or unreadable (a string,
// say); rows/cols get its shape (cols 1 for 1-D). A series (max_rank 1) of
// another rank would otherwise be flattened into a longer series, and a 2-D
// table with 0 columns would pass for rows of nothing.
template <class T>
bool read_ds(hid_t f, const std::string& name, std::vector<T>& out, std::size_t& rows,
             std::size_t& cols, int max_rank = 1) {
  rows = cols = 0;
  out.clear();
  if (!exists(f, name)) return false;
  hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) return false;
  hid_t sp = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(sp);
  hsize_t dims[2] = {0, 1};
  bool ok = rank >= 1 && rank <= max_rank && H5Sget_simple_extent_dims(sp, dims, nullptr) >= 0 &&
            (rank == 1 || dims[1] > 0 || dims[0] == 0);
  if (rank == 1) dims[1] = 1;
  if (ok) {
    rows = dims[0];
    cols = dims[1];
    // A corrupted or hand-made header may declare more values than any file
    // of this size holds (unallocated chunks cost nothing on disk): refused
    // before the allocation. 64 x leaves room for compressed datasets.
    hsize_t fsize = 0;
    H5Fget_filesize(f, &fsize);
    const double declared = double(rows) * double(cols) * sizeof(T);
    if (declared > 64.0 * double(fsize) + 65536.0) {
      H5Sclose(sp);
      H5Dclose(d);
      char fname[1024] = "";
      H5Fget_name(f, fname, sizeof fname);
      throw InputError("'" + std::string(fname) + "': " + name + " declares " +
                       std::to_string(rows) + " x " + std::to_string(cols) +
                       " values, more than a file of " + std::to_string(fsize) +
                       " bytes can hold (corrupted file?)");
    }
    out.resize(rows * cols);
    hid_t mt = std::is_same<T, double>::value    ? H5T_NATIVE_DOUBLE
               : std::is_same<T, int32_t>::value ? H5T_NATIVE_INT32
                                                 : H5T_NATIVE_UINT8;
    if (!out.empty()) ok = H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) >= 0;
  }
  H5Sclose(sp);
  H5Dclose(d);
  if (!ok) {
    out.clear();
    rows = cols = 0;
  }
  return ok;
}

// True if attribute `a` holds exactly one value: H5Aread writes every element
// of its dataspace, and the buffers below have room for one.
bool single_value(hid_t a) {
  hid_t sp = H5Aget_space(a);
  const hssize_t n = sp >= 0 ? H5Sget_simple_extent_npoints(sp) : -1;
  if (sp >= 0) H5Sclose(sp);
  return n == 1;
}

// A string attribute, "" if absent or not a single string.
// For messages: what a dataset that read_ds refused actually is ("" when it
// is absent), e.g. " (it is 3-D, 2 x 2 x 2, HDF5 type class 3)".
std::string what_is(hid_t f, const std::string& name) {
  if (!exists(f, name)) return "";
  hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) return " (present but cannot be opened)";
  hid_t sp = H5Dget_space(d), t = H5Dget_type(d);
  const int rank = H5Sget_simple_extent_ndims(sp);
  std::string s = " (it is ";
  if (rank >= 0 && rank <= H5S_MAX_RANK) {
    std::vector<hsize_t> dims(std::size_t(rank) + 1, 0);
    H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
    s += rank == 0 ? "a scalar" : std::to_string(rank) + "-D,";
    for (int k = 0; k < rank; ++k)
      s += (k ? " x " : " ") + std::to_string(dims[std::size_t(k)]);
  }
  const H5T_class_t c = H5Tget_class(t);
  s += c == H5T_STRING    ? ", of strings"
       : c == H5T_INTEGER ? ", of integers"
       : c == H5T_FLOAT   ? ", of floats"
                          : ", of a non-numeric type";
  s += ")";
  H5Tclose(t);
  H5Sclose(sp);
  H5Dclose(d);
  return s;
}

std::string read_str_attr(hid_t f, const char* name) {
  if (H5Aexists(f, name) <= 0) return "";
  hid_t a = H5Aopen(f, name, H5P_DEFAULT);
  if (a < 0) return "";
  hid_t t = H5Aget_type(a);
  std::string s;
  if (!single_value(a)) {
    // Not the solver's layout; an empty scene falls back to the defaults
    // with a warning.
  } else if (H5Tget_class(t) == H5T_STRING && H5Tis_variable_str(t) > 0) {
    // Variable-length (h5py's default for str attributes).
    hid_t mt = H5Tcopy(H5T_C_S1);
    H5Tset_size(mt, H5T_VARIABLE);
    H5Tset_cset(mt, H5Tget_cset(t));
    char* p = nullptr;
    if (H5Aread(a, mt, &p) >= 0 && p) {
      s = p;
      H5free_memory(p);
    }
    H5Tclose(mt);
  } else if (H5Tget_class(t) == H5T_STRING) {
    std::vector<char> buf(H5Tget_size(t) + 1, 0);
    hid_t mt = H5Tcopy(t);
    if (H5Aread(a, mt, buf.data()) >= 0) s = buf.data();
    H5Tclose(mt);
  }
  H5Tclose(t);
  H5Aclose(a);
  return s;
}

// A numeric attribute, `dflt` if absent or not a single number.
double read_num_attr(hid_t f, const char* name, double dflt) {
  if (H5Aexists(f, name) <= 0) return dflt;
  hid_t a = H5Aopen(f, name, H5P_DEFAULT);
  if (a < 0) return dflt;
  double v = dflt;
  if (!single_value(a) || H5Aread(a, H5T_NATIVE_DOUBLE, &v) < 0) v = dflt;
  H5Aclose(a);
  return v;
}

int read_complete_attr(hid_t f) {
  const double v = read_num_attr(f, L::attr::complete, -1);
  return v < 0 ? -1 : v > 0 ? 1 : 0;
}

std::string incomplete_warning(const std::string& path) {
  return "'" + path +
         "' is marked incomplete (complete = 0): the run was stopped before it ended (an error, "
         "a signal, a full disk) or is still running; using what it holds";
}

// Refuses a file of any layout but this one: layout 1 (no layout_version
// attribute) had other dataset names and no body roles, and a newer layout
// may mean anything.
void check_layout(hid_t f, const std::string& path) {
  const std::string what = "'" + path + "'";
  if (H5Aexists(f, L::attr::layout_version) <= 0)
    throw InputError(what +
                     " has no layout_version attribute: it was written by an older gouge "
                     "(layout 1), which this gouge no longer reads; rerun `gouge run` on "
                     "the scene to write layout " +
                     std::to_string(L::kVersion));
  const double v = read_num_attr(f, L::attr::layout_version, -1);
  if (v == double(L::kVersion)) return;
  if (v > double(L::kVersion) && v == std::floor(v))
    throw InputError(what + " has layout_version " + std::to_string(long(v)) +
                     ", newer than this gouge reads (" + std::to_string(L::kVersion) +
                     "): use the gouge that wrote it, or a newer one");
  throw InputError(what + ": layout_version is not a known layout (expected the integer " +
                   std::to_string(L::kVersion) + "; see docs/output-format.md)");
}

hid_t open_read(const std::string& path, const char* what) {
  if (!file_exists(path))
    throw InputError("no " + std::string(what) + ": '" + path +
                     "' does not exist (was `gouge run` run into this directory?)");
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0)
    throw InputError("'" + path +
                     "' is not a readable HDF5 file (truncated or still being written?)");
  try {
    check_layout(f, path);
  } catch (...) {
    H5Fclose(f);
    throw;
  }
  return f;
}

// A 1-D array of strings (fixed-length or variable), false if absent or of
// another kind.
bool read_strings(hid_t f, const std::string& name, std::vector<std::string>& out) {
  out.clear();
  if (!exists(f, name)) return false;
  hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) return false;
  hid_t t = H5Dget_type(d), sp = H5Dget_space(d);
  hsize_t n = 0;
  bool ok = H5Tget_class(t) == H5T_STRING && H5Sget_simple_extent_ndims(sp) == 1 &&
            H5Sget_simple_extent_dims(sp, &n, nullptr) >= 0;
  hsize_t fsize = 0;
  H5Fget_filesize(f, &fsize);
  ok = ok && double(n) <= double(fsize) + 1;
  if (ok && H5Tis_variable_str(t) > 0) {
    hid_t mt = H5Tcopy(H5T_C_S1);
    H5Tset_size(mt, H5T_VARIABLE);
    std::vector<char*> p(n, nullptr);
    ok = n == 0 || H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()) >= 0;
    for (char* c : p) {
      if (ok) out.emplace_back(c ? c : "");
      if (c) H5free_memory(c);
    }
    H5Tclose(mt);
  } else if (ok) {
    const std::size_t w = H5Tget_size(t);
    ok = w > 0 && double(w) * double(n) <= 64.0 * double(fsize) + 65536.0;
    if (ok) {
      std::vector<char> buf(w * n + 1, 0);
      hid_t mt = H5Tcopy(t);
      ok = n == 0 || H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) >= 0;
      H5Tclose(mt);
      for (std::size_t i = 0; ok && i < n; ++i) {
        const char* c = buf.data() + i * w;
        out.emplace_back(c, std::find(c, c + w, '\0'));
      }
    }
  }
  H5Tclose(t);
  H5Sclose(sp);
  H5Dclose(d);
  if (!ok) out.clear();
  return ok;
}
} // namespace

SensorData read_sensors(const std::string& path, std::size_t expected) {
  H5Quiet quiet;
  hid_t f = open_read(path, "sensor file");
  SensorData s;
  struct Closer {
    hid_t f;
    ~Closer() { H5Fclose(f); }
  } closer{f};
  std::size_t r, c;
  if (!read_ds(f, LS::time.path, s.time, r, c) || r == 0)
    throw InputError(
        "'" + path +
        "' holds no samples (/time missing or empty, expected a one-dimensional array of "
        "sample times" +
        what_is(f, LS::time.path) + "): the run stopped before its first sample?");
  std::size_t nt = r;
  // 1-D series; a missing one stays empty (and is reported).
  struct S1 {
    const char* name;
    std::vector<double>* v;
    bool needed;
  };
  const S1 one[] = {{LS::stage.path, &s.stage, false},
                    {LS::friction.path, &s.friction, true},
                    {LS::friction_upper.path, &s.friction_upper, false},
                    {LS::friction_lower.path, &s.friction_lower, false},
                    {LS::shear_force.path, &s.shear_force, false},
                    {LS::normal_force.path, &s.normal_force, false},
                    {LS::layer_thickness.path, &s.layer_thickness, false}};
  for (const auto& q : one) {
    if (!read_ds(f, q.name, *q.v, r, c)) {
      const std::string is = what_is(f, q.name);
      if (q.needed)
        throw InputError("'" + path + "' has no " + q.name +
                         (is.empty() ? " (not a gouge-scene run?)"
                                     : " usable as a one-dimensional numeric series" + is));
      s.warnings.push_back(
          std::string(q.name) +
          (is.empty() ? " missing" : " ignored: not a one-dimensional numeric series" + is));
      continue;
    }
    nt = std::min(nt, r);
  }

  struct S2 {
    const char* name;
    std::vector<double>* v;
    std::size_t* width;
    bool optional; // the far field: a scene may have none
  };
  std::size_t ntop = 0, nbot = 0, w = 0;
  const S2 two[] = {
      {LS::top_vx.path, &s.top_vx, &ntop, false},     {LS::top_vy.path, &s.top_vy, &w, false},
      {LS::top_x.path, &s.top_x, &w, false},          {LS::bottom_vx.path, &s.bot_vx, &nbot, false},
      {LS::bottom_vy.path, &s.bot_vy, &w, false},     {LS::bottom_x.path, &s.bot_x, &w, false},
      {LS::farfield_vx.path, &s.ff_vx, &s.nff, true}, {LS::farfield_vy.path, &s.ff_vy, &w, true}};
  std::map<std::string, std::size_t> width;
  for (const auto& q : two) {
    if (!read_ds(f, q.name, *q.v, r, c, 2)) {
      const std::string is = what_is(f, q.name);
      if (!q.optional)
        throw InputError("'" + path + "' has no " + q.name +
                         (is.empty() ? "" : " usable as a numeric table (samples x sensors)" + is));
      s.warnings.push_back(std::string(q.name) +
                           (is.empty() ? " missing (no far-field sensors)"
                                       : " ignored: not a numeric table (samples x sensors)" + is));
      continue;
    }
    *q.width = c;
    width[q.name] = c;
    nt = std::min(nt, r);
  }
  if (nt == 0)
    throw InputError("'" + path +
                     "' holds no complete sample: a series or sensor table has no rows");
  if (ntop == 0)
    throw InputError("'" + path + "': " + LS::top_vx.path + " has no columns (no sensor pairs)");
  if (ntop != nbot)
    throw InputError("sensor count mismatch in '" + path + "': " + std::to_string(ntop) +
                     " top sensors but " + std::to_string(nbot) + " bottom sensors");
  for (const char* n : {LS::top_vy.path, LS::top_x.path, LS::bottom_vy.path, LS::bottom_x.path})
    if (width[n] != ntop)
      throw InputError(std::string("sensor count mismatch in '") + path + "': " + n + " has " +
                       std::to_string(width[n]) + " columns, expected " + std::to_string(ntop));
  if (expected > 0 && ntop != expected)
    throw InputError("sensor count mismatch: '" + path + "' has " + std::to_string(ntop) +
                     " sensor pairs but the scene declares " + std::to_string(expected));
  s.ns = ntop;
  if (nt < s.time.size())
    s.warnings.push_back("series of unequal length (run interrupted?): kept the first " +
                         std::to_string(nt) + " of " + std::to_string(s.time.size()) + " samples");
  s.nt = nt;
  for (auto* v : {&s.time, &s.stage, &s.friction, &s.friction_upper, &s.friction_lower,
                  &s.shear_force, &s.normal_force, &s.layer_thickness})
    if (v->size() > nt) v->resize(nt);
  for (auto* v : {&s.top_vx, &s.top_vy, &s.top_x, &s.bot_vx, &s.bot_vy, &s.bot_x})
    v->resize(nt * s.ns);
  if (s.ff_vx.size() >= nt * s.nff && s.ff_vy.size() >= nt * s.nff) {
    s.ff_vx.resize(nt * s.nff);
    s.ff_vy.resize(nt * s.nff);
  } else {
    s.ff_vx.clear();
    s.ff_vy.clear();
    s.nff = 0;
  }
  s.scene_toml = read_str_attr(f, L::attr::scene);
  s.complete = read_complete_attr(f);
  if (s.complete == 0) s.warnings.push_back(incomplete_warning(path));
  s.shear_start_time = read_num_attr(f, L::attr::shear_start_time, -1);
  if (s.shear_start_time < 0)
    for (std::size_t i = 0; i < s.stage.size(); ++i)
      if (s.stage[i] >= 1) {
        s.shear_start_time = s.time[i];
        break;
      }
  return s;
}

namespace {
// Extents of dataset `name` (empty when absent or unopenable).
std::vector<hsize_t> shape_of(hid_t f, const std::string& name) {
  if (!exists(f, name)) return {};
  hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
  if (d < 0) return {};
  hid_t sp = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(sp);
  std::vector<hsize_t> dims;
  if (rank >= 1 && rank <= H5S_MAX_RANK) {
    dims.assign(std::size_t(rank), 0);
    H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
  }
  H5Sclose(sp);
  H5Dclose(d);
  return dims;
}
// Splits an (n, 2) interleaved array into its two columns.
void split2(const std::vector<double>& v, std::vector<double>& a, std::vector<double>& b) {
  const std::size_t n = v.size() / 2;
  a.resize(n);
  b.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = v[2 * i];
    b[i] = v[2 * i + 1];
  }
}
} // namespace

FramesFile::FramesFile(const std::string& path) : path_(path) {
  H5Quiet quiet;
  hid_t f = open_read(path, "frame file");
  file_ = f;
  auto fail = [&](const std::string& why) {
    H5Fclose(f);
    file_ = -1;
    throw InputError("'" + path + "'" + why);
  };
  std::size_t r, c;
  if (!read_ds(f, LF::tri.path, mesh_.tri, r, c, 2) || c != 3)
    fail(std::string(" has no ") + LF::tri.path +
         " (n x 3): not a frames file, or the run stopped before writing its mesh");
  mesh_.ne = r;
  std::vector<double> ref;
  if (!read_ds(f, LF::reference_position.path, ref, r, c, 2) || c != 2)
    fail(std::string(" has no ") + LF::reference_position.path + " (nodes x 2)" +
         what_is(f, LF::reference_position.path));
  split2(ref, mesh_.x0, mesh_.y0);
  mesh_.nn = r;
  // Every consumer (export, render, chains) indexes nodes through tri unchecked.
  for (std::size_t q = 0; q < mesh_.tri.size(); ++q)
    if (mesh_.tri[q] < 0 || std::size_t(mesh_.tri[q]) >= mesh_.nn)
      fail(std::string(": ") + LF::tri.path + " row " + std::to_string(q / 3) + " refers to node " +
           std::to_string(mesh_.tri[q]) + ", but " + LF::reference_position.path + " holds " +
           std::to_string(mesh_.nn) + " nodes; the file is corrupt");
  // Body roles decide which block is which; the analyses need them.
  if (!read_ds(f, LF::body_role.path, mesh_.body_role, r, c) || mesh_.body_role.empty())
    fail(std::string(" has no ") + LF::body_role.path + " (one role per body: " + L::kRoleCodes +
         ")" + what_is(f, LF::body_role.path));
  const std::size_t nb = mesh_.body_role.size();
  for (std::size_t b = 0; b < nb; ++b)
    if (mesh_.body_role[b] < 0 || mesh_.body_role[b] >= L::kNumRoles)
      fail(std::string(": ") + LF::body_role.path + "[" + std::to_string(b) +
           "] = " + std::to_string(mesh_.body_role[b]) + " is not a role (" + L::kRoleCodes + ")");
  if (!read_strings(f, LF::body_name.path, mesh_.body_name) || mesh_.body_name.size() != nb) {
    if (exists(f, LF::body_name.path))
      warnings_.push_back(std::string(LF::body_name.path) +
                          " is not one string per body: bodies are named by index");
    mesh_.body_name.clear();
    for (std::size_t b = 0; b < nb; ++b)
      mesh_.body_name.push_back("body" + std::to_string(b));
  }
  if (!read_ds(f, LF::body.path, mesh_.body, r, c) || mesh_.body.size() != mesh_.ne)
    fail(std::string(" has no ") + LF::body.path + " of one body per element" +
         what_is(f, LF::body.path));
  if (!read_ds(f, LF::particle.path, mesh_.particle, r, c) || mesh_.particle.size() != mesh_.ne)
    mesh_.particle.assign(mesh_.ne, -1);
  // Every consumer indexes bodies through /mesh/body unchecked (the node
  // indices of /mesh/tri are checked above).
  for (std::size_t e = 0; e < mesh_.ne; ++e)
    if (mesh_.body[e] < 0 || std::size_t(mesh_.body[e]) >= nb)
      fail(std::string(": ") + LF::body.path + "[" + std::to_string(e) +
           "] = " + std::to_string(mesh_.body[e]) + " is not a body index (0 .. " +
           std::to_string(nb) + " - 1, the rows of " + LF::body_role.path + ")");
  scene_ = read_str_attr(f, L::attr::scene);
  complete_ = read_complete_attr(f);
  if (complete_ == 0) warnings_.push_back(incomplete_warning(path));
  std::vector<double> ft;
  read_ds(f, LF::frame_time.path, ft, r, c);
  // Frame groups are /frames/000000, 000001, ... in write order. A frame is
  // listed when each of its arrays has the mesh's shape.
  const std::vector<hsize_t> node2{mesh_.nn, 2}, elem3{mesh_.ne, 3}, elem1{mesh_.ne};
  for (long k = 0;; ++k) {
    const std::string G = LF::frame_group(k);
    if (!exists(f, G)) break;
    bool ok = k < long(ft.size());
    for (const auto& [d, want] : {std::pair{&LF::position, &node2},
                                  {&LF::velocity, &node2},
                                  {&LF::stress, &elem3},
                                  {&LF::sigma1, &elem1},
                                  {&LF::sigma2, &elem1}})
      ok = ok && shape_of(f, L::in_frame(k, *d)) == *want;
    for (const L::Dataset* d : {&LF::contact_pair, &LF::contact_normal_force})
      ok = ok && exists(f, L::in_frame(k, *d));
    if (!ok) {
      warnings_.push_back("frame " + G +
                          " is incomplete (run interrupted while writing it?): skipped");
      continue;
    }
    numbers_.push_back(k);
    times_.push_back(ft[std::size_t(k)]);
  }
}

FramesFile::~FramesFile() {
  if (file_ >= 0) H5Fclose(hid_t(file_));
}

long FramesFile::index_of_number(long number) const {
  auto it = std::find(numbers_.begin(), numbers_.end(), number);
  return it == numbers_.end() ? -1 : long(it - numbers_.begin());
}

Frame FramesFile::read(std::size_t i) const {
  H5Quiet quiet;
  if (i >= numbers_.size())
    throw InputError("frame index " + std::to_string(i) + " out of range (" +
                     std::to_string(numbers_.size()) + " frames in '" + path_ + "')");
  const hid_t f = hid_t(file_);
  const long k = numbers_[i];
  Frame fr;
  fr.time = times_[i];
  std::size_t r, c;
  auto need = [&](const L::Dataset& d, std::vector<double>& v, int rank) {
    if (!read_ds(f, L::in_frame(k, d), v, r, c, rank))
      throw InputError("cannot read " + L::in_frame(k, d) + " from '" + path_ +
                       "' (corrupted file?)");
  };
  std::vector<double> v;
  need(LF::position, v, 2);
  split2(v, fr.x, fr.y);
  need(LF::velocity, v, 2);
  split2(v, fr.vx, fr.vy);
  need(LF::stress, v, 2);
  const std::size_t ne = v.size() / 3;
  fr.sxx.resize(ne);
  fr.syy.resize(ne);
  fr.sxy.resize(ne);
  for (std::size_t e = 0; e < ne; ++e) {
    fr.sxx[e] = v[3 * e];
    fr.syy[e] = v[3 * e + 1];
    fr.sxy[e] = v[3 * e + 2];
  }
  need(LF::sigma1, fr.sigma1, 1);
  need(LF::sigma2, fr.sigma2, 1);
  need(LF::contact_normal_force, fr.contact_fn, 1);
  read_ds(f, L::in_frame(k, LF::contact_tangential_force), fr.contact_ft, r, c);
  if (read_ds(f, L::in_frame(k, LF::contact_normal), v, r, c, 2) && c == 2)
    split2(v, fr.contact_nx, fr.contact_ny);
  else if (!v.empty() || r != 0)
    throw InputError(L::in_frame(k, LF::contact_normal) + " is not (contacts x 2) in '" + path_ +
                     "'");
  read_ds(f, L::in_frame(k, LF::contact_pair), fr.contact_pair, r, c, 2);
  read_ds(f, L::in_frame(k, LF::contact_sliding), fr.contact_sliding, r, c);
  const std::size_t nc = fr.contact_fn.size();
  if (fr.contact_pair.size() != 2 * nc)
    throw InputError(L::in_frame(k, LF::contact_pair) + " (" +
                     std::to_string(fr.contact_pair.size()) + " values) is not 2 x " +
                     LF::contact_normal_force.path + " (" + std::to_string(nc) + ") in '" + path_ +
                     "'");
  // The analyses index elements and contacts through these unchecked.
  for (std::size_t q = 0; q < fr.contact_pair.size(); ++q)
    if (fr.contact_pair[q] < 0 || std::size_t(fr.contact_pair[q]) >= mesh_.ne)
      throw InputError(L::in_frame(k, LF::contact_pair) + " row " + std::to_string(q / 2) +
                       " refers to element " + std::to_string(fr.contact_pair[q]) +
                       ", outside 0.." + std::to_string(mesh_.ne) + " - 1, in '" + path_ + "'");
  read_ds(f, L::in_frame(k, LF::grain_particles), fr.grain_particles, r, c, 2);
  read_ds(f, L::in_frame(k, LF::grain_normal_force), fr.grain_fn, r, c);
  read_ds(f, L::in_frame(k, LF::grain_sliding), fr.grain_sliding, r, c);
  if (fr.grain_particles.size() != 2 * fr.grain_fn.size() ||
      fr.grain_sliding.size() != fr.grain_fn.size())
    throw InputError(L::in_frame(k, LF::grain_normal_force) + ": grain_contacts/ datasets of " +
                     std::to_string(fr.grain_fn.size()) + " contacts, " +
                     std::to_string(fr.grain_particles.size()) + " particle ids and " +
                     std::to_string(fr.grain_sliding.size()) + " sliding flags in '" + path_ + "'");
  read_ds(f, L::in_frame(k, LF::grain_point), fr.grain_point, r, c, 2);
  read_ds(f, L::in_frame(k, LF::grain_tangential_force), fr.grain_ft, r, c);
  if ((!fr.grain_point.empty() && fr.grain_point.size() != 2 * fr.grain_fn.size()) ||
      (!fr.grain_ft.empty() && fr.grain_ft.size() != fr.grain_fn.size()))
    throw InputError(L::in_frame(k, LF::grain_point) +
                     ": grain_contacts/ point and "
                     "tangential_force do not hold one row per contact (" +
                     std::to_string(fr.grain_fn.size()) + ") in '" + path_ + "'");
  for (const auto& [d, size] : {std::pair{&LF::contact_tangential_force, fr.contact_ft.size()},
                                {&LF::contact_normal, fr.contact_nx.size()},
                                {&LF::contact_sliding, fr.contact_sliding.size()}})
    if (size != 0 && size != nc)
      throw InputError(L::in_frame(k, *d) + " has " + std::to_string(size) + " values for " +
                       std::to_string(nc) + " contacts in '" + path_ + "'");
  return fr;
}

// ---- writers ---------------------------------------------------------------
namespace {
// A scalar string attribute on `obj`; false on failure.
bool str_attr(hid_t obj, const char* name, const std::string& value) {
  return layout::write_string_attr(obj, name, value);
}
struct W {
  hid_t f;
  void group(const std::string& name) {
    std::size_t pos = 0;
    while ((pos = name.find('/', pos + 1)) != std::string::npos) {
      const std::string g = name.substr(0, pos);
      if (H5Lexists(f, g.c_str(), H5P_DEFAULT) > 0) continue;
      hid_t gc = H5Pcreate(H5P_GROUP_CREATE);
      H5Pset_obj_track_times(gc, 0);
      hid_t id = H5Gcreate2(f, g.c_str(), H5P_DEFAULT, gc, H5P_DEFAULT);
      H5Pclose(gc);
      if (id >= 0) H5Gclose(id);
    }
  }
  // Writes dataset `name`; with `meta`, its units and description too.
  void ds(const std::string& name, hid_t ft, hid_t mt, const void* v, std::size_t rows,
          std::size_t cols, const L::Dataset* meta = nullptr) {
    group(name);
    hsize_t dims[2] = {rows, cols};
    hid_t sp = H5Screate_simple(cols ? 2 : 1, dims, nullptr);
    hid_t p = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(p, 0);
    hid_t d = H5Dcreate2(f, name.c_str(), ft, sp, H5P_DEFAULT, p, H5P_DEFAULT);
    H5Pclose(p);
    bool ok = d >= 0 && (rows == 0 || H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0);
    if (ok && meta)
      ok = str_attr(d, L::attr::units, meta->units) &&
           str_attr(d, L::attr::description, meta->description);
    if (d >= 0) H5Dclose(d);
    H5Sclose(sp);
    if (!ok) throw std::runtime_error("HDF5: cannot write " + name);
  }
  void f64(const std::string& n, const std::vector<double>& v, std::size_t cols = 0,
           const L::Dataset* meta = nullptr) {
    ds(n, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), cols ? v.size() / cols : v.size(), cols,
       meta);
  }
  void i32(const std::string& n, const std::vector<int32_t>& v, std::size_t cols = 0,
           const L::Dataset* meta = nullptr) {
    ds(n, H5T_STD_I32LE, H5T_NATIVE_INT32, v.data(), cols ? v.size() / cols : v.size(), cols, meta);
  }
  // The layout's dataset `d` (absolute path).
  void f64(const L::Dataset& d, const std::vector<double>& v, std::size_t cols = 0) {
    f64(d.path, v, cols, &d);
  }
  void i32(const L::Dataset& d, const std::vector<int32_t>& v, std::size_t cols = 0) {
    i32(d.path, v, cols, &d);
  }
  void attr_i32(const char* name, int32_t value) {
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, name, H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    const bool ok = a >= 0 && H5Awrite(a, H5T_NATIVE_INT32, &value) >= 0;
    if (a >= 0) H5Aclose(a);
    H5Sclose(sp);
    if (!ok) throw std::runtime_error(std::string("HDF5: cannot write attribute ") + name);
  }
  void attr(const char* name, const std::string& value) {
    if (!str_attr(f, name, value))
      throw std::runtime_error(std::string("HDF5: cannot write attribute ") + name);
  }
};
hid_t create(const std::string& path) {
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(fcpl, 0);
  hid_t f = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  H5Pclose(fcpl);
  if (f < 0)
    throw std::runtime_error("cannot create '" + path +
                             "' (disk full, or the directory is not writable?)");
  return f;
}
// The data reach the disk at close: its result is the write's result.
void close_checked(hid_t f, const std::string& path) {
  if (H5Fclose(f) < 0)
    throw std::runtime_error("cannot finish writing '" + path +
                             "' (HDF5 close failed: disk full or file system error?)");
}
// Interleaves two equal-length columns into (n, 2).
std::vector<double> join2(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> v(2 * std::min(a.size(), b.size()));
  for (std::size_t i = 0; i < v.size() / 2; ++i) {
    v[2 * i] = a[i];
    v[2 * i + 1] = b[i];
  }
  return v;
}
} // namespace

void write_sensors_h5(const std::string& path, const SensorData& s) {
  H5Quiet quiet;
  W w{create(path)};
  try {
    w.attr_i32(L::attr::layout_version, L::kVersion);
    for (auto [d, v] : {std::pair{&LS::time, &s.time},
                        {&LS::stage, &s.stage},
                        {&LS::friction, &s.friction},
                        {&LS::friction_upper, &s.friction_upper},
                        {&LS::friction_lower, &s.friction_lower},
                        {&LS::shear_force, &s.shear_force},
                        {&LS::normal_force, &s.normal_force},
                        {&LS::layer_thickness, &s.layer_thickness}})
      if (!v->empty()) w.f64(*d, *v);
    const std::size_t ns = s.ns, nf = s.nff;
    for (auto [d, v, c] : {std::tuple{&LS::top_vx, &s.top_vx, ns},
                           {&LS::top_vy, &s.top_vy, ns},
                           {&LS::top_x, &s.top_x, ns},
                           {&LS::bottom_vx, &s.bot_vx, ns},
                           {&LS::bottom_vy, &s.bot_vy, ns},
                           {&LS::bottom_x, &s.bot_x, ns},
                           {&LS::farfield_vx, &s.ff_vx, nf},
                           {&LS::farfield_vy, &s.ff_vy, nf}})
      if (!v->empty() && c > 0) w.f64(*d, *v, c);
    if (!s.scene_toml.empty()) w.attr(L::attr::scene, s.scene_toml);
    if (s.complete >= 0) w.attr_i32(L::attr::complete, s.complete);
  } catch (...) {
    H5Fclose(w.f);
    throw;
  }
  close_checked(w.f, path);
}

void write_frames_h5(const std::string& path, const FrameMesh& m, const std::vector<Frame>& frames,
                     const std::string& scene_toml, int complete) {
  H5Quiet quiet;
  W w{create(path)};
  try {
    w.attr_i32(L::attr::layout_version, L::kVersion);
    w.i32(LF::tri, m.tri, 3);
    w.i32(LF::body, m.body);
    w.i32(LF::particle, m.particle);
    w.f64(LF::reference_position, join2(m.x0, m.y0), 2);
    w.i32(LF::body_role, m.body_role);
    std::vector<std::string> names = m.body_name;
    for (std::size_t b = names.size(); b < m.body_role.size(); ++b)
      names.push_back("body" + std::to_string(b));
    std::vector<char> buf;
    const std::size_t width = layout::pack_strings(names, buf);
    hid_t st = H5Tcopy(H5T_C_S1);
    H5Tset_size(st, width);
    try {
      w.ds(LF::body_name.path, st, st, buf.data(), names.size(), 0, &LF::body_name);
    } catch (...) {
      H5Tclose(st);
      throw;
    }
    H5Tclose(st);
    std::vector<double> ft;
    ft.reserve(frames.size());
    for (const auto& fr : frames)
      ft.push_back(fr.time);
    w.f64(LF::frame_time, ft);
    for (std::size_t q = 0; q < frames.size(); ++q) {
      const long k = long(q);
      const Frame& fr = frames[q];
      auto put = [&](const L::Dataset& d, const std::vector<double>& v, std::size_t cols = 0) {
        w.f64(L::in_frame(k, d), v, cols, &d);
      };
      put(LF::position, join2(fr.x, fr.y), 2);
      put(LF::velocity, join2(fr.vx, fr.vy), 2);
      std::vector<double> stress;
      for (std::size_t e = 0; e < fr.sxx.size() && e < fr.syy.size() && e < fr.sxy.size(); ++e)
        stress.insert(stress.end(), {fr.sxx[e], fr.syy[e], fr.sxy[e]});
      put(LF::stress, stress, 3);
      put(LF::sigma1, fr.sigma1);
      put(LF::sigma2, fr.sigma2);
      put(LF::contact_normal_force, fr.contact_fn);
      put(LF::contact_tangential_force, fr.contact_ft);
      put(LF::contact_normal, join2(fr.contact_nx, fr.contact_ny), 2);
      w.i32(L::in_frame(k, LF::contact_pair), fr.contact_pair, 2, &LF::contact_pair);
      w.ds(L::in_frame(k, LF::contact_sliding), H5T_STD_U8LE, H5T_NATIVE_UINT8,
           fr.contact_sliding.data(), fr.contact_sliding.size(), 0, &LF::contact_sliding);
      if (!fr.grain_fn.empty()) {
        w.i32(L::in_frame(k, LF::grain_particles), fr.grain_particles, 2, &LF::grain_particles);
        put(LF::grain_normal_force, fr.grain_fn);
        w.ds(L::in_frame(k, LF::grain_sliding), H5T_STD_U8LE, H5T_NATIVE_UINT8,
             fr.grain_sliding.data(), fr.grain_sliding.size(), 0, &LF::grain_sliding);
        if (!fr.grain_point.empty()) put(LF::grain_point, fr.grain_point, 2);
        if (!fr.grain_ft.empty()) put(LF::grain_tangential_force, fr.grain_ft);
      }
    }
    if (!scene_toml.empty()) w.attr(L::attr::scene, scene_toml);
    if (complete >= 0) w.attr_i32(L::attr::complete, complete);
  } catch (...) {
    H5Fclose(w.f);
    throw;
  }
  close_checked(w.f, path);
}

void write_arrays_h5(const std::string& path, const std::vector<H5Array>& arrays) {
  H5Quiet quiet;
  W w{create(path)};
  try {
    for (const auto& a : arrays) {
      if (a.f64)
        w.f64(a.name, *a.f64, a.cols);
      else if (a.i32)
        w.i32(a.name, *a.i32, a.cols);
    }
  } catch (...) {
    H5Fclose(w.f);
    throw;
  }
  close_checked(w.f, path);
}

H5Out::H5Out(const std::string& path) : path_(path) {
  H5Quiet quiet;
  f_ = create(path);
}
H5Out::~H5Out() {
  if (f_ >= 0) H5Fclose(hid_t(f_));
}
void H5Out::f64(const std::string& path, const layout::Dataset& d, const std::vector<double>& v,
                std::size_t cols) {
  H5Quiet quiet;
  W{hid_t(f_)}.f64(path, v, cols, &d);
}
void H5Out::i32(const std::string& path, const layout::Dataset& d, const std::vector<int32_t>& v,
                std::size_t cols) {
  H5Quiet quiet;
  W{hid_t(f_)}.i32(path, v, cols, &d);
}
void H5Out::u8(const std::string& path, const layout::Dataset& d, const std::vector<uint8_t>& v) {
  H5Quiet quiet;
  W{hid_t(f_)}.ds(path, H5T_STD_U8LE, H5T_NATIVE_UINT8, v.data(), v.size(), 0, &d);
}
void H5Out::attr_i32(const char* name, int32_t value) {
  H5Quiet quiet;
  W{hid_t(f_)}.attr_i32(name, value);
}
void H5Out::close() {
  H5Quiet quiet;
  const hid_t f = hid_t(f_);
  f_ = -1;
  close_checked(f, path_);
}

} // namespace gouge::postproc
