// HDF5 readers and writers of sensors.h5 / frames.h5 (io.hpp). The layout is
// the solver's (solver/src/run.cpp, solver/src/output.cpp).
#include "gouge/postproc/io.hpp"

#include <hdf5.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <sys/stat.h>
#include <tuple>
#include <type_traits>

namespace gouge::postproc {
namespace {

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
  const double v = read_num_attr(f, "complete", -1);
  return v < 0 ? -1 : v > 0 ? 1 : 0;
}

std::string incomplete_warning(const std::string& path) {
  return "'" + path +
         "' is marked incomplete (complete = 0): the run was stopped before it ended (an error, "
         "a signal, a full disk) or is still running; using what it holds";
}

hid_t open_read(const std::string& path, const char* what) {
  H5dont_atexit(); // as in solver/src/output.cpp: a file whose close failed crashes HDF5's exit
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (!file_exists(path))
    throw InputError("no " + std::string(what) + ": '" + path +
                     "' does not exist (was `gouge run` run into this directory?)");
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0)
    throw InputError("'" + path +
                     "' is not a readable HDF5 file (truncated or still being written?)");
  return f;
}
} // namespace

SensorData read_sensors(const std::string& path, std::size_t expected) {
  hid_t f = open_read(path, "sensor file");
  SensorData s;
  struct Closer {
    hid_t f;
    ~Closer() { H5Fclose(f); }
  } closer{f};
  std::size_t r, c;
  if (!read_ds(f, "/time", s.time, r, c) || r == 0)
    throw InputError(
        "'" + path +
        "' holds no samples (/time missing or empty, expected a one-dimensional array of "
        "sample times" +
        what_is(f, "/time") + "): the run stopped before its first sample?");
  std::size_t nt = r;
  // 1-D series; a missing one stays empty (and is reported).
  struct S1 {
    const char* name;
    std::vector<double>* v;
    bool needed;
  };
  const S1 one[] = {{"/stage", &s.stage, false},
                    {"/friction", &s.friction, true},
                    {"/friction_upper", &s.friction_upper, false},
                    {"/friction_lower", &s.friction_lower, false},
                    {"/shear_force", &s.shear_force, false},
                    {"/normal_force", &s.normal_force, false},
                    {"/layer_thickness", &s.layer_thickness, false}};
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
  };
  std::size_t ntop = 0, nbot = 0, w = 0;
  const S2 two[] = {{"/sensors/top/vx", &s.top_vx, &ntop}, {"/sensors/top/vy", &s.top_vy, &w},
                    {"/sensors/top/x", &s.top_x, &w},      {"/sensors/bottom/vx", &s.bot_vx, &nbot},
                    {"/sensors/bottom/vy", &s.bot_vy, &w}, {"/sensors/bottom/x", &s.bot_x, &w},
                    {"/farfield/vx", &s.ff_vx, &s.nff},    {"/farfield/vy", &s.ff_vy, &w}};
  std::map<std::string, std::size_t> width;
  for (const auto& q : two) {
    if (!read_ds(f, q.name, *q.v, r, c, 2)) {
      const std::string is = what_is(f, q.name);
      if (std::string(q.name).rfind("/farfield", 0) != 0)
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
    throw InputError("'" + path + "': /sensors/top/vx has no columns (no sensor pairs)");
  if (ntop != nbot)
    throw InputError("sensor count mismatch in '" + path + "': " + std::to_string(ntop) +
                     " top sensors but " + std::to_string(nbot) + " bottom sensors");
  for (const char* n :
       {"/sensors/top/vy", "/sensors/top/x", "/sensors/bottom/vy", "/sensors/bottom/x"})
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
  s.scene_toml = read_str_attr(f, "scene");
  s.complete = read_complete_attr(f);
  if (s.complete == 0) s.warnings.push_back(incomplete_warning(path));
  s.shear_start_time = read_num_attr(f, "shear_start_time", -1);
  if (s.shear_start_time < 0)
    for (std::size_t i = 0; i < s.stage.size(); ++i)
      if (s.stage[i] >= 1) {
        s.shear_start_time = s.time[i];
        break;
      }
  return s;
}

FramesFile::FramesFile(const std::string& path) : path_(path) {
  hid_t f = open_read(path, "frame file");
  file_ = f;
  std::size_t r, c, r2, c2;
  if (!read_ds(f, "/mesh/tri", mesh_.tri, r, c, 2) || c != 3) {
    H5Fclose(f);
    file_ = -1;
    throw InputError("'" + path +
                     "' has no /mesh/tri (n x 3): not a frames file, or the run stopped before "
                     "writing its mesh");
  }
  mesh_.ne = r;
  read_ds(f, "/mesh/x0", mesh_.x0, r, c);
  read_ds(f, "/mesh/y0", mesh_.y0, r2, c2);
  mesh_.nn = std::min(mesh_.x0.size(), mesh_.y0.size());
  // Every consumer (export, render, chains) indexes nodes through tri unchecked.
  for (std::size_t q = 0; q < mesh_.tri.size(); ++q)
    if (mesh_.tri[q] < 0 || std::size_t(mesh_.tri[q]) >= mesh_.nn) {
      H5Fclose(f);
      file_ = -1;
      throw InputError("'" + path + "': /mesh/tri row " + std::to_string(q / 3) +
                       " refers to node " + std::to_string(mesh_.tri[q]) +
                       ", but /mesh/x0 and /mesh/y0 hold " + std::to_string(mesh_.nn) +
                       " nodes; the file is corrupt");
    }
  if (!read_ds(f, "/mesh/body", mesh_.body, r, c) || mesh_.body.size() != mesh_.ne)
    mesh_.body.assign(mesh_.ne, 0);
  if (!read_ds(f, "/mesh/particle", mesh_.particle, r, c) || mesh_.particle.size() != mesh_.ne)
    mesh_.particle.assign(mesh_.ne, -1);
  // Every consumer indexes bodies through /mesh/body unchecked (the node
  // indices of /mesh/tri are checked above).
  std::string bad;
  for (std::size_t e = 0; e < mesh_.ne && bad.empty(); ++e)
    if (mesh_.body[e] < 0 || std::size_t(mesh_.body[e]) >= mesh_.ne)
      bad = "/mesh/body[" + std::to_string(e) + "] = " + std::to_string(mesh_.body[e]) +
            " is not a body index (0 .. number of elements - 1)";
  if (!bad.empty()) {
    H5Fclose(f);
    file_ = -1;
    throw InputError("'" + path + "': " + bad);
  }
  scene_ = read_str_attr(f, "scene");
  complete_ = read_complete_attr(f);
  if (complete_ == 0) warnings_.push_back(incomplete_warning(path));
  std::vector<double> ft;
  read_ds(f, "/frame_time", ft, r, c);
  // Frame groups are /frames/000000, 000001, ... in write order.
  for (long k = 0;; ++k) {
    char g[64];
    std::snprintf(g, sizeof g, "/frames/%06ld", k);
    if (!exists(f, g)) break;
    const std::string G = g;
    bool ok = k < long(ft.size());
    for (const char* n : {"/x", "/y", "/vx", "/vy"}) {
      if (!ok) break;
      hid_t d = exists(f, G + n) ? H5Dopen2(f, (G + n).c_str(), H5P_DEFAULT) : -1;
      ok = d >= 0;
      if (ok) {
        hid_t sp = H5Dget_space(d);
        ok = hsize_t(H5Sget_simple_extent_npoints(sp)) == mesh_.nn;
        H5Sclose(sp);
        H5Dclose(d);
      }
    }
    for (const char* n : {"/stress_xx", "/stress_yy", "/stress_xy", "/sigma1", "/sigma2"}) {
      if (!ok) break;
      hid_t d = exists(f, G + n) ? H5Dopen2(f, (G + n).c_str(), H5P_DEFAULT) : -1;
      ok = d >= 0;
      if (ok) {
        hid_t sp = H5Dget_space(d);
        ok = hsize_t(H5Sget_simple_extent_npoints(sp)) == mesh_.ne;
        H5Sclose(sp);
        H5Dclose(d);
      }
    }
    for (const char* n : {"/contacts/pair", "/contacts/normal_force"})
      if (ok) ok = exists(f, G + n);
    if (!ok) {
      warnings_.push_back("frame " + G +
                          " is incomplete (run interrupted while writing it?): skipped");
      continue;
    }
    names_.push_back(G);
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
  if (i >= names_.size())
    throw InputError("frame index " + std::to_string(i) + " out of range (" +
                     std::to_string(names_.size()) + " frames in '" + path_ + "')");
  const hid_t f = hid_t(file_);
  const std::string& G = names_[i];
  Frame fr;
  fr.time = times_[i];
  std::size_t r, c;
  struct Q {
    const char* n;
    std::vector<double>* v;
  };
  for (const Q& q : {Q{"/x", &fr.x}, Q{"/y", &fr.y}, Q{"/vx", &fr.vx}, Q{"/vy", &fr.vy},
                     Q{"/stress_xx", &fr.sxx}, Q{"/stress_yy", &fr.syy}, Q{"/stress_xy", &fr.sxy},
                     Q{"/sigma1", &fr.sigma1}, Q{"/sigma2", &fr.sigma2},
                     Q{"/contacts/normal_force", &fr.contact_fn},
                     Q{"/contacts/tangential_force", &fr.contact_ft},
                     Q{"/contacts/nx", &fr.contact_nx}, Q{"/contacts/ny", &fr.contact_ny}})
    if (!read_ds(f, G + q.n, *q.v, r, c) && q.v != &fr.contact_ft && q.v != &fr.contact_nx &&
        q.v != &fr.contact_ny)
      throw InputError("cannot read " + G + q.n + " from '" + path_ + "' (corrupted file?)");
  read_ds(f, G + "/contacts/pair", fr.contact_pair, r, c, 2);
  read_ds(f, G + "/contacts/sliding", fr.contact_sliding, r, c);
  const std::size_t nc = fr.contact_fn.size();
  if (fr.contact_pair.size() != 2 * nc)
    throw InputError(G + "/contacts: pair (" + std::to_string(fr.contact_pair.size()) +
                     " values) is not 2 x normal_force (" + std::to_string(nc) + ") in '" + path_ +
                     "'");
  // The analyses index elements and contacts through these unchecked.
  for (std::size_t k = 0; k < fr.contact_pair.size(); ++k)
    if (fr.contact_pair[k] < 0 || std::size_t(fr.contact_pair[k]) >= mesh_.ne)
      throw InputError(G + "/contacts/pair row " + std::to_string(k / 2) + " refers to element " +
                       std::to_string(fr.contact_pair[k]) + ", outside 0.." +
                       std::to_string(mesh_.ne) + " - 1, in '" + path_ + "'");
  for (const auto& [n, size] : {std::pair{"tangential_force", fr.contact_ft.size()},
                                {"nx", fr.contact_nx.size()},
                                {"ny", fr.contact_ny.size()},
                                {"sliding", fr.contact_sliding.size()}})
    if (size != 0 && size != nc)
      throw InputError(G + "/contacts/" + n + " has " + std::to_string(size) + " values for " +
                       std::to_string(nc) + " contacts in '" + path_ + "'");
  return fr;
}

// ---- writers ---------------------------------------------------------------
namespace {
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
  void ds(const std::string& name, hid_t ft, hid_t mt, const void* v, std::size_t rows,
          std::size_t cols) {
    group(name);
    hsize_t dims[2] = {rows, cols};
    hid_t sp = H5Screate_simple(cols ? 2 : 1, dims, nullptr);
    hid_t p = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_obj_track_times(p, 0);
    hid_t d = H5Dcreate2(f, name.c_str(), ft, sp, H5P_DEFAULT, p, H5P_DEFAULT);
    H5Pclose(p);
    bool ok = d >= 0 && (rows == 0 || H5Dwrite(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0);
    if (d >= 0) H5Dclose(d);
    H5Sclose(sp);
    if (!ok) throw std::runtime_error("HDF5: cannot write " + name);
  }
  void f64(const std::string& n, const std::vector<double>& v, std::size_t cols = 0) {
    ds(n, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), cols ? v.size() / cols : v.size(), cols);
  }
  void i32(const std::string& n, const std::vector<int32_t>& v, std::size_t cols = 0) {
    ds(n, H5T_STD_I32LE, H5T_NATIVE_INT32, v.data(), cols ? v.size() / cols : v.size(), cols);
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
    hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, value.size() + 1);
    hid_t sp = H5Screate(H5S_SCALAR);
    hid_t a = H5Acreate2(f, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) {
      H5Awrite(a, t, value.c_str());
      H5Aclose(a);
    }
    H5Sclose(sp);
    H5Tclose(t);
  }
};
hid_t create(const std::string& path) {
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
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
} // namespace

void write_sensors_h5(const std::string& path, const SensorData& s) {
  W w{create(path)};
  try {
    for (auto [n, v] : {std::pair{"/time", &s.time},
                        {"/stage", &s.stage},
                        {"/friction", &s.friction},
                        {"/friction_upper", &s.friction_upper},
                        {"/friction_lower", &s.friction_lower},
                        {"/shear_force", &s.shear_force},
                        {"/normal_force", &s.normal_force},
                        {"/layer_thickness", &s.layer_thickness}})
      if (!v->empty()) w.f64(n, *v);
    const std::size_t ns = s.ns, nf = s.nff;
    for (auto [n, v, c] : {std::tuple{"/sensors/top/vx", &s.top_vx, ns},
                           {"/sensors/top/vy", &s.top_vy, ns},
                           {"/sensors/top/x", &s.top_x, ns},
                           {"/sensors/bottom/vx", &s.bot_vx, ns},
                           {"/sensors/bottom/vy", &s.bot_vy, ns},
                           {"/sensors/bottom/x", &s.bot_x, ns},
                           {"/farfield/vx", &s.ff_vx, nf},
                           {"/farfield/vy", &s.ff_vy, nf}})
      if (!v->empty() && c > 0) w.f64(n, *v, c);
    if (!s.scene_toml.empty()) w.attr("scene", s.scene_toml);
    if (s.complete >= 0) w.attr_i32("complete", s.complete);
  } catch (...) {
    H5Fclose(w.f);
    throw;
  }
  close_checked(w.f, path);
}

void write_frames_h5(const std::string& path, const FrameMesh& m, const std::vector<Frame>& frames,
                     const std::string& scene_toml, int complete) {
  W w{create(path)};
  try {
    w.i32("/mesh/tri", m.tri, 3);
    w.i32("/mesh/body", m.body);
    w.i32("/mesh/particle", m.particle);
    w.f64("/mesh/x0", m.x0);
    w.f64("/mesh/y0", m.y0);
    std::vector<double> ft;
    ft.reserve(frames.size());
    for (const auto& fr : frames)
      ft.push_back(fr.time);
    w.f64("/frame_time", ft);
    for (std::size_t k = 0; k < frames.size(); ++k) {
      char g[64];
      std::snprintf(g, sizeof g, "/frames/%06zu", k);
      const std::string G = g;
      const Frame& fr = frames[k];
      for (auto [n, v] : {std::pair{"/x", &fr.x},
                          {"/y", &fr.y},
                          {"/vx", &fr.vx},
                          {"/vy", &fr.vy},
                          {"/stress_xx", &fr.sxx},
                          {"/stress_yy", &fr.syy},
                          {"/stress_xy", &fr.sxy},
                          {"/sigma1", &fr.sigma1},
                          {"/sigma2", &fr.sigma2},
                          {"/contacts/normal_force", &fr.contact_fn},
                          {"/contacts/tangential_force", &fr.contact_ft},
                          {"/contacts/nx", &fr.contact_nx},
                          {"/contacts/ny", &fr.contact_ny}})
        w.f64(G + n, *v);
      w.i32(G + "/contacts/pair", fr.contact_pair, 2);
      w.ds(G + "/contacts/sliding", H5T_STD_U8LE, H5T_NATIVE_UINT8, fr.contact_sliding.data(),
           fr.contact_sliding.size(), 0);
    }
    if (!scene_toml.empty()) w.attr("scene", scene_toml);
    if (complete >= 0) w.attr_i32("complete", complete);
  } catch (...) {
    H5Fclose(w.f);
    throw;
  }
  close_checked(w.f, path);
}

void write_arrays_h5(const std::string& path, const std::vector<H5Array>& arrays) {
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

} // namespace gouge::postproc
