// HDF5 time-series and snapshot writer (see output.hpp).
#include "gouge/solver/output.hpp"

#include <hdf5.h>

#include <stdexcept>

namespace gouge::solver {
namespace {
// Creates the parent groups of `name` (timestamps off, for identical bytes).
void ensure_parents(hid_t file, const std::string& name) {
  std::size_t pos = 0;
  while ((pos = name.find('/', pos + 1)) != std::string::npos) {
    const std::string g = name.substr(0, pos);
    if (g.empty() || g == "/") continue;
    if (H5Lexists(file, g.c_str(), H5P_DEFAULT) > 0) continue;
    hid_t gc = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_obj_track_times(gc, 0);
    hid_t id = H5Gcreate2(file, g.c_str(), H5P_DEFAULT, gc, H5P_DEFAULT);
    H5Pclose(gc);
    if (id >= 0) H5Gclose(id);
  }
}
hid_t dcpl_plain() {
  hid_t p = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_obj_track_times(p, 0);
  return p;
}
} // namespace

void H5File::check(bool ok, const std::string& what) const {
  if (!ok)
    throw std::runtime_error("HDF5: cannot " + what + " in '" + path_ +
                             "' (disk full, permissions, or path missing?)");
}

H5File::H5File(const std::string& path) : path_(path) {
  // HDF5 1.10 closes every file again at exit, and one whose H5Fclose failed
  // (a full disk) crashes it there (SIGSEGV in H5F__close_cb). Every file is
  // closed explicitly here, so its exit handler is not needed. Effective only
  // before HDF5's first call in the process; a no-op after.
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(fcpl, 0);
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  H5Pclose(fcpl);
  if (file_ < 0)
    throw std::runtime_error("cannot create HDF5 file '" + path +
                             "' (does the directory exist and is it writable?)");
}

H5File::~H5File() {
  try {
    close();
  } catch (...) {
  }
}

void H5File::close() {
  if (file_ < 0) return;
  bool ok = true;
  for (auto& [n, s] : series_)
    ok = H5Dclose(s.id) >= 0 && ok;
  series_.clear();
  // The last metadata reaches the disk here: a full disk shows up at close as
  // often as at a write, so the result is checked, not assumed.
  ok = H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0 && ok;
  ok = H5Fclose(file_) >= 0 && ok;
  file_ = -1;
  check(ok, "close the file");
}

void H5File::flush() {
  if (file_ >= 0) check(H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0, "flush");
}

void H5File::append(const std::string& name, const double* v, std::size_t n, bool row) {
  const int rank = n == 1 && !row ? 1 : 2;
  auto it = series_.find(name);
  if (it == series_.end()) {
    hsize_t dims[2] = {0, n}, maxd[2] = {H5S_UNLIMITED, n};
    hsize_t chunk[2] = {std::max<hsize_t>(1, 8192 / (n * 8)), n};
    if (rank == 1) chunk[0] = 1024;
    hid_t sp = H5Screate_simple(rank, dims, maxd);
    hid_t p = dcpl_plain();
    H5Pset_chunk(p, rank, chunk);
    ensure_parents(file_, name);
    hid_t d = H5Dcreate2(file_, name.c_str(), H5T_IEEE_F64LE, sp, H5P_DEFAULT, p, H5P_DEFAULT);
    H5Pclose(p);
    H5Sclose(sp);
    check(d >= 0, "create dataset " + name);
    it = series_.emplace(name, Series{d, n, 0}).first;
  }
  Series& s = it->second;
  check(s.cols == n, "append a row of different width to " + name);
  hsize_t newd[2] = {s.rows + 1, n};
  check(H5Dset_extent(s.id, newd) >= 0, "extend " + name);
  hid_t fs = H5Dget_space(s.id);
  hsize_t start[2] = {s.rows, 0}, count[2] = {1, n};
  H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
  hid_t ms = H5Screate_simple(rank, count, nullptr);
  const herr_t e = H5Dwrite(s.id, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, v);
  H5Sclose(ms);
  H5Sclose(fs);
  check(e >= 0, "write " + name);
  ++s.rows;
}

static void write_fixed(hid_t file, const std::string& name, hid_t ftype, hid_t mtype,
                        const void* v, std::size_t rows, std::size_t cols, const H5File& self,
                        bool& ok) {
  (void)self;
  hsize_t dims[2] = {rows, cols};
  hid_t sp = H5Screate_simple(cols ? 2 : 1, dims, nullptr);
  hid_t p = dcpl_plain();
  ensure_parents(file, name);
  hid_t d = H5Dcreate2(file, name.c_str(), ftype, sp, H5P_DEFAULT, p, H5P_DEFAULT);
  H5Pclose(p);
  ok = d >= 0;
  if (ok && rows) ok = H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) >= 0;
  if (d >= 0) H5Dclose(d);
  H5Sclose(sp);
}

void H5File::write_f64(const std::string& name, const double* v, std::size_t rows,
                       std::size_t cols) {
  bool ok;
  write_fixed(file_, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v, rows, cols, *this, ok);
  check(ok, "write " + name);
}
void H5File::write_i32(const std::string& name, const int32_t* v, std::size_t rows,
                       std::size_t cols) {
  bool ok;
  write_fixed(file_, name, H5T_STD_I32LE, H5T_NATIVE_INT32, v, rows, cols, *this, ok);
  check(ok, "write " + name);
}
void H5File::write_u8(const std::string& name, const uint8_t* v, std::size_t rows) {
  bool ok;
  write_fixed(file_, name, H5T_STD_U8LE, H5T_NATIVE_UINT8, v, rows, 0, *this, ok);
  check(ok, "write " + name);
}

void H5File::attr(const std::string& name, const std::string& value) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, value.size() + 1);
  H5Tset_strpad(t, H5T_STR_NULLTERM);
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(file_, name.c_str(), t, sp, H5P_DEFAULT, H5P_DEFAULT);
  bool ok = a >= 0 && H5Awrite(a, t, value.empty() ? "" : value.c_str()) >= 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(t);
  check(ok, "write attribute " + name);
}

void H5File::attr_i32(const std::string& name, int32_t value) {
  // Overwritten in place when present: `complete` goes 0 -> 1 at the end.
  hid_t a = -1;
  if (H5Aexists(file_, name.c_str()) > 0) {
    a = H5Aopen(file_, name.c_str(), H5P_DEFAULT);
  } else {
    hid_t sp = H5Screate(H5S_SCALAR);
    a = H5Acreate2(file_, name.c_str(), H5T_STD_I32LE, sp, H5P_DEFAULT, H5P_DEFAULT);
    H5Sclose(sp);
  }
  bool ok = a >= 0 && H5Awrite(a, H5T_NATIVE_INT32, &value) >= 0;
  if (a >= 0) H5Aclose(a);
  check(ok, "write attribute " + name);
}

bool h5_readable(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return false;
  H5Fclose(f);
  return true;
}

void H5File::attr(const std::string& name, double value) {
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(file_, name.c_str(), H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
  bool ok = a >= 0 && H5Awrite(a, H5T_NATIVE_DOUBLE, &value) >= 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  check(ok, "write attribute " + name);
}

} // namespace gouge::solver
