// HDF5 writers of a run directory (output.hpp; layout in
// gouge/layout/layout.hpp and docs/output-format.md).
#include "gouge/solver/output.hpp"
#include "gouge/layout/network.hpp"

#include "gouge/layout/h5.hpp"

#include <hdf5.h>
#include <hdf5_hl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <stdexcept>

namespace gouge::solver {
namespace {
using layout::H5Quiet;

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
// A scalar fixed-length string attribute on `obj`.
bool string_attr(hid_t obj, const char* name, const std::string& value) {
  return layout::write_string_attr(obj, name, value);
}
// FNV-1a 64 over bytes, continued from h (the series' content hash).
uint64_t fnv_add(uint64_t h, const void* p, std::size_t n) {
  const unsigned char* c = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= c[i];
    h *= 1099511628211ull;
  }
  return h;
}
constexpr uint64_t kFnvBasis = 14695981039346656037ull;
} // namespace

void H5File::check(bool ok, const std::string& what) const {
  if (!ok)
    throw std::runtime_error("HDF5: cannot " + what + " in '" + path_ +
                             "' (disk full, permissions, or path missing?)");
}

void H5File::describe(int64_t dataset, const layout::Dataset& d) {
  check(string_attr(dataset, layout::attr::units, d.units) &&
            string_attr(dataset, layout::attr::description, d.description),
        std::string("describe ") + d.path);
}

H5File::H5File(const std::string& path) : path_(path) {
  H5Quiet quiet;
  hid_t fcpl = H5Pcreate(H5P_FILE_CREATE);
  H5Pset_obj_track_times(fcpl, 0);
  file_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
  H5Pclose(fcpl);
  if (file_ < 0)
    throw std::runtime_error("cannot create HDF5 file '" + path +
                             "' (does the directory exist and is it writable?)");
}

namespace {
// Checks that every series of `marks` in the open file has at least its
// rows and that their bytes hash to its hash; returns the widths. Throws a
// runtime_error naming the first that does not.
std::vector<std::size_t> verify_marks(hid_t file, const std::vector<SeriesMark>& marks) {
  std::vector<std::size_t> widths;
  for (const SeriesMark& m : marks) {
    hid_t d = H5Dopen2(file, m.path.c_str(), H5P_DEFAULT);
    if (d < 0) throw std::runtime_error("it has no dataset " + m.path);
    hid_t sp = H5Dget_space(d);
    const int rank = H5Sget_simple_extent_ndims(sp);
    hsize_t dims[2] = {0, 1};
    if (rank == 1 || rank == 2) H5Sget_simple_extent_dims(sp, dims, nullptr);
    H5Sclose(sp);
    const std::size_t cols = rank == 2 ? dims[1] : 1;
    if ((rank != 1 && rank != 2) || dims[0] < m.rows) {
      H5Dclose(d);
      throw std::runtime_error(m.path + " has " + std::to_string(dims[0]) +
                               " rows, the checkpoint " + std::to_string(m.rows));
    }
    std::vector<double> v(m.rows * cols);
    bool ok = true;
    if (m.rows) {
      hid_t fs = H5Dget_space(d);
      hsize_t start[2] = {0, 0}, count[2] = {m.rows, cols};
      H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr);
      hid_t ms = H5Screate_simple(rank, count, nullptr);
      ok = H5Dread(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, v.data()) >= 0;
      H5Sclose(ms);
      H5Sclose(fs);
    }
    H5Dclose(d);
    if (!ok || fnv_add(kFnvBasis, v.data(), v.size() * sizeof(double)) != m.hash)
      throw std::runtime_error("the first " + std::to_string(m.rows) + " rows of " + m.path +
                               " are not the ones the checkpoint recorded (damaged)");
    widths.push_back(cols);
  }
  return widths;
}
} // namespace

void H5File::verify(const std::string& path, const std::vector<SeriesMark>& marks) {
  H5Quiet quiet;
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0)
    throw std::runtime_error("cannot resume '" + path +
                             "': it does not open (missing, or left unreadable by the kill)");
  try {
    verify_marks(f, marks);
  } catch (const std::runtime_error& e) {
    H5Fclose(f);
    throw std::runtime_error("cannot resume '" + path + "': " + e.what());
  }
  H5Fclose(f);
}

H5File::H5File(const std::string& path, const std::vector<SeriesMark>& marks) : path_(path) {
  H5Quiet quiet;
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file_ < 0)
    throw std::runtime_error("cannot reopen '" + path +
                             "' to resume (missing, or left unreadable by the kill)");
  try {
    const std::vector<std::size_t> cols = verify_marks(file_, marks);
    for (std::size_t i = 0; i < marks.size(); ++i) {
      const SeriesMark& m = marks[i];
      hid_t d = H5Dopen2(file_, m.path.c_str(), H5P_DEFAULT);
      hsize_t newd[2] = {m.rows, cols[i]};
      if (d < 0 || H5Dset_extent(d, newd) < 0) {
        if (d >= 0) H5Dclose(d);
        throw std::runtime_error("cannot cut " + m.path + " back to " + std::to_string(m.rows) +
                                 " rows");
      }
      series_.emplace(m.path, Series{d, cols[i], std::size_t(m.rows), m.hash});
    }
  } catch (const std::runtime_error& e) {
    close();
    throw std::runtime_error("cannot resume '" + path + "': " + e.what());
  }
}

H5File::~H5File() {
  try {
    close();
  } catch (...) {
  }
}

void H5File::close() {
  if (file_ < 0) return;
  H5Quiet quiet;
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
  H5Quiet quiet;
  if (file_ >= 0) check(H5Fflush(file_, H5F_SCOPE_GLOBAL) >= 0, "flush");
}

void H5File::sync() {
  flush();
  H5Quiet quiet;
  void* handle = nullptr;
  // The default (sec2) driver's handle is the file descriptor.
  check(H5Fget_vfd_handle(file_, H5P_DEFAULT, &handle) >= 0 && handle &&
            fsync(*static_cast<int*>(handle)) == 0,
        "fsync");
}

void H5File::remove_attr(const std::string& name) {
  H5Quiet quiet;
  if (H5Aexists(file_, name.c_str()) > 0)
    check(H5Adelete(file_, name.c_str()) >= 0, "remove attribute " + name);
}

std::vector<SeriesMark> H5File::marks() const {
  std::vector<SeriesMark> m;
  for (const auto& [name, s] : series_)
    m.push_back({name, s.rows, s.hash});
  return m;
}

void H5File::append(const layout::Dataset& ds, const double* v, std::size_t n, bool row) {
  H5Quiet quiet;
  const std::string name = ds.path;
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
    it = series_.emplace(name, Series{d, n, 0, kFnvBasis}).first;
    describe(d, ds);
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
  s.hash = fnv_add(s.hash, v, n * sizeof(double));
}

namespace {
// A fixed (non-extendible) dataset; returns its id (caller closes) or -1.
hid_t write_fixed(hid_t file, const std::string& name, hid_t ftype, hid_t mtype, const void* v,
                  std::size_t rows, std::size_t cols) {
  hsize_t dims[2] = {rows, cols};
  hid_t sp = H5Screate_simple(cols ? 2 : 1, dims, nullptr);
  hid_t p = dcpl_plain();
  ensure_parents(file, name);
  hid_t d = H5Dcreate2(file, name.c_str(), ftype, sp, H5P_DEFAULT, p, H5P_DEFAULT);
  H5Pclose(p);
  H5Sclose(sp);
  if (d >= 0 && rows && H5Dwrite(d, mtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, v) < 0) {
    H5Dclose(d);
    return -1;
  }
  return d;
}
} // namespace

void H5File::write_f64(const std::string& path, const layout::Dataset& ds, const double* v,
                       std::size_t rows, std::size_t cols) {
  H5Quiet quiet;
  const hid_t d = write_fixed(file_, path, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v, rows, cols);
  check(d >= 0, "write " + path);
  describe(d, ds);
  H5Dclose(d);
}
void H5File::write_i32(const std::string& path, const layout::Dataset& ds, const int32_t* v,
                       std::size_t rows, std::size_t cols) {
  H5Quiet quiet;
  const hid_t d = write_fixed(file_, path, H5T_STD_I32LE, H5T_NATIVE_INT32, v, rows, cols);
  check(d >= 0, "write " + path);
  describe(d, ds);
  H5Dclose(d);
}
void H5File::write_u8(const std::string& path, const layout::Dataset& ds, const uint8_t* v,
                      std::size_t rows) {
  H5Quiet quiet;
  const hid_t d = write_fixed(file_, path, H5T_STD_U8LE, H5T_NATIVE_UINT8, v, rows, 0);
  check(d >= 0, "write " + path);
  describe(d, ds);
  H5Dclose(d);
}
void H5File::write_strings(const std::string& path, const layout::Dataset& ds,
                           const std::vector<std::string>& v) {
  H5Quiet quiet;
  std::vector<char> buf;
  const std::size_t w = layout::pack_strings(v, buf);
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, w);
  H5Tset_strpad(t, H5T_STR_NULLTERM);
  const hid_t d = write_fixed(file_, path, t, t, buf.data(), v.size(), 0);
  H5Tclose(t);
  check(d >= 0, "write " + path);
  describe(d, ds);
  H5Dclose(d);
}

void H5File::dataset_attr(const std::string& path, const char* name, const std::string& value) {
  H5Quiet quiet;
  hid_t d = H5Dopen2(file_, path.c_str(), H5P_DEFAULT);
  const bool ok = d >= 0 && string_attr(d, name, value);
  if (d >= 0) H5Dclose(d);
  check(ok, "write attribute " + std::string(name) + " of " + path);
}

void H5File::attr(const std::string& name, const std::string& value) {
  H5Quiet quiet;
  check(string_attr(file_, name.c_str(), value), "write attribute " + name);
}

void H5File::attr(const std::string& name, double value) {
  H5Quiet quiet;
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(file_, name.c_str(), H5T_IEEE_F64LE, sp, H5P_DEFAULT, H5P_DEFAULT);
  bool ok = a >= 0 && H5Awrite(a, H5T_NATIVE_DOUBLE, &value) >= 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  check(ok, "write attribute " + name);
}

void H5File::attr_i32(const std::string& name, int32_t value) {
  H5Quiet quiet;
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
  H5Quiet quiet;
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f < 0) return false;
  H5Fclose(f);
  return true;
}

// ---- RunOutput --------------------------------------------------------------

RunOutput::RunOutput(const std::string& dir, const RunMeta& meta, const MeshOut& m)
    : sens_path_(dir + "/" + layout::kSensorsFile), frames_path_(dir + "/" + layout::kFramesFile) {
  namespace A = layout::attr;
  namespace F = layout::frames;
  // The previous run's files go first: if creating one of the new ones
  // fails, no file of the old run is left beside a file of the new one.
  std::remove(sens_path_.c_str());
  std::remove(frames_path_.c_str());
  try {
    sens_ = std::make_unique<H5File>(sens_path_);
    // Marked incomplete before anything else: a run killed or stopped by an
    // error leaves files that say so (set to 1 in finish).
    sens_->attr_i32(A::complete, 0);
    frames_ = std::make_unique<H5File>(frames_path_);
    frames_->attr_i32(A::complete, 0);
    for (H5File* f : {sens_.get(), frames_.get()}) {
      f->attr_i32(A::layout_version, layout::kVersion);
      f->attr(A::scene, meta.scene_toml);
      f->attr(A::dt, meta.dt);
      f->attr(A::dt_stable, meta.dt_stable);
      f->attr(A::solver, meta.solver);
    }
    frames_->write_i32(F::tri.path, F::tri, m.tri, m.ne, 3);
    frames_->write_i32(F::body.path, F::body, m.body, m.ne);
    frames_->write_i32(F::particle.path, F::particle, m.particle, m.ne);
    buf_.resize(2 * m.nn);
    for (std::size_t i = 0; i < m.nn; ++i) {
      buf_[2 * i] = m.x0[i];
      buf_[2 * i + 1] = m.y0[i];
    }
    frames_->write_f64(F::reference_position.path, F::reference_position, buf_.data(), m.nn, 2);
    frames_->write_strings(F::body_name.path, F::body_name, m.body_names);
    std::vector<int32_t> roles;
    for (layout::BodyRole r : m.body_roles)
      roles.push_back(int32_t(r));
    frames_->write_i32(F::body_role.path, F::body_role, roles.data(), roles.size());
    frames_->dataset_attr(F::body_role.path, A::role_codes, layout::kRoleCodes);
    sens_->flush();
    frames_->flush();
  } catch (...) {
    abandon();
    throw;
  }
}

RunOutput::RunOutput(const std::string& dir, const RunMeta& meta, const OutputMark& mk)
    : sens_path_(dir + "/" + layout::kSensorsFile), frames_path_(dir + "/" + layout::kFramesFile),
      frame_no_(mk.frames), shear_start_(mk.shear_start), scaled_(true) {
  namespace A = layout::attr;
  // Both files are checked before either changes: a refused resume leaves
  // them as the kill left them.
  H5File::verify(sens_path_, mk.sensors);
  H5File::verify(frames_path_, mk.frames_series);
  try {
    sens_ = std::make_unique<H5File>(sens_path_, mk.sensors);
    sens_->attr_i32(A::complete, 0);
    frames_ = std::make_unique<H5File>(frames_path_, mk.frames_series);
    frames_->attr_i32(A::complete, 0);
    // The frame groups after the checkpoint's (the kill may have left one
    // half written) go; the groups before it must all be there.
    {
      H5Quiet quiet;
      const hid_t f = frames_->id();
      if (mk.frames > 0 &&
          H5Lexists(f, layout::frames::frame_group(mk.frames - 1).c_str(), H5P_DEFAULT) <= 0)
        throw std::runtime_error("cannot resume '" + frames_path_ + "': it has no " +
                                 layout::frames::frame_group(mk.frames - 1));
      for (long k = mk.frames;; ++k) {
        const std::string g = layout::frames::frame_group(k);
        if (H5Lexists(f, g.c_str(), H5P_DEFAULT) <= 0) break;
        if (H5Ldelete(f, g.c_str(), H5P_DEFAULT) < 0)
          throw std::runtime_error("cannot remove " + g + " from '" + frames_path_ + "'");
      }
    }
    // The root attributes of a fresh run, in its order of values (a resumed
    // run may have a longer run.duration: its scene is the one written).
    for (H5File* f : {sens_.get(), frames_.get()}) {
      for (const char* a : {A::scene, A::dt, A::dt_stable, A::solver, A::shear_start_time})
        f->remove_attr(a);
      f->attr(A::scene, meta.scene_toml);
      f->attr(A::dt, meta.dt);
      f->attr(A::dt_stable, meta.dt_stable);
      f->attr(A::solver, meta.solver);
    }
    sens_->flush();
    frames_->flush();
  } catch (...) {
    // Closed, never removed: the files are the user's record of the run.
    sens_.reset();
    frames_.reset();
    finished_ = true;
    throw;
  }
}

OutputMark RunOutput::sync() {
  OutputMark m;
  sens_->sync();
  frames_->sync();
  m.frames = frame_no_;
  m.shear_start = shear_start_;
  m.sensors = sens_->marks();
  m.frames_series = frames_->marks();
  return m;
}

RunOutput::~RunOutput() {
  abandon();
}

void RunOutput::sample(const SampleOut& s) {
  namespace S = layout::sensors;
  H5File& f = *sens_;
  f.append(S::time, s.time);
  f.append(S::stage, s.stage);
  f.append(S::kinetic, s.kinetic);
  f.append(S::elastic, s.elastic);
  f.append(S::contact, s.contact);
  f.append(S::boundary_work, s.boundary_work);
  f.append(S::damping_dissipated, s.damping);
  f.append(S::friction_dissipated, s.friction_diss);
  if (s.gouge) {
    f.append(S::friction, s.friction);
    f.append(S::friction_upper, s.friction_upper);
    f.append(S::friction_lower, s.friction_lower);
    f.append(S::shear_force, s.shear_force);
    f.append(S::normal_force, s.normal_force);
    // Rows stay 2-D (samples x sensors) even for a single sensor.
    if (s.n_top) {
      f.append(S::top_vx, s.top_vx, s.n_top, true);
      f.append(S::top_vy, s.top_vy, s.n_top, true);
      f.append(S::top_x, s.top_x, s.n_top, true);
    }
    if (s.n_bottom) {
      f.append(S::bottom_vx, s.bottom_vx, s.n_bottom, true);
      f.append(S::bottom_vy, s.bottom_vy, s.n_bottom, true);
      f.append(S::bottom_x, s.bottom_x, s.n_bottom, true);
    }
    if (s.n_farfield) {
      f.append(S::farfield_vx, s.ff_vx, s.n_farfield, true);
      f.append(S::farfield_vy, s.ff_vy, s.n_farfield, true);
    }
    f.append(S::layer_thickness, s.layer_thickness);
    f.append(S::load_displacement, s.load_displacement);
    f.append(S::load_velocity, s.load_velocity);
    if (s.n_face_upper) {
      f.append(S::face_upper_fx, s.fu_fx, s.n_face_upper, true);
      f.append(S::face_upper_fy, s.fu_fy, s.n_face_upper, true);
      f.append(S::face_upper_ux, s.fu_ux, s.n_face_upper, true);
      f.append(S::face_upper_uy, s.fu_uy, s.n_face_upper, true);
    }
    if (s.n_face_lower) {
      f.append(S::face_lower_fx, s.fl_fx, s.n_face_lower, true);
      f.append(S::face_lower_fy, s.fl_fy, s.n_face_lower, true);
      f.append(S::face_lower_ux, s.fl_ux, s.n_face_lower, true);
      f.append(S::face_lower_uy, s.fl_uy, s.n_face_lower, true);
    }
    f.append(S::anchor_drive_x, s.drive_x);
    f.append(S::anchor_load_y, s.load_y);
  } else if (s.n_bodies) {
    f.append(S::body_x, s.body_x, s.n_bodies, true);
    f.append(S::body_y, s.body_y, s.n_bodies, true);
    f.append(S::body_vx, s.body_vx, s.n_bodies, true);
    f.append(S::body_vy, s.body_vy, s.n_bodies, true);
  }
  if (!scaled_) {
    // Once every series exists (after its first row): /time labels the
    // first axis of each, the index scales the second axis of the tables.
    // A resumed run's files have them from before its checkpoint.
    scaled_ = true;
    H5Quiet quiet;
    const hid_t fid = f.id();
    auto index = [&](const layout::Dataset& d, std::size_t n) {
      std::vector<int32_t> v(n);
      for (std::size_t i = 0; i < n; ++i)
        v[i] = int32_t(i);
      f.write_i32(d.path, d, v.data(), n);
    };
    if (s.gouge && (s.n_top || s.n_bottom)) index(S::sensor_index, std::max(s.n_top, s.n_bottom));
    if (s.gouge && s.n_farfield) index(S::farfield_index, s.n_farfield);
    if (!s.gouge && s.n_bodies) index(S::body_index, s.n_bodies);
    if (s.gouge && s.n_face_upper)
      f.write_i32(S::face_upper_node.path, S::face_upper_node, s.face_upper_node, s.n_face_upper);
    if (s.gouge && s.n_face_lower)
      f.write_i32(S::face_lower_node.path, S::face_lower_node, s.face_lower_node, s.n_face_lower);
    auto set_scale = [&](const char* path) {
      hid_t d = H5Dopen2(fid, path, H5P_DEFAULT);
      const char* name = std::strrchr(path, '/') + 1;
      const bool ok = d >= 0 && H5DSset_scale(d, name) >= 0;
      if (d >= 0) H5Dclose(d);
      if (!ok) throw std::runtime_error("cannot make " + std::string(path) + " a dimension scale");
    };
    set_scale(S::time.path);
    for (const layout::Dataset* sc : S::scales)
      if (H5Lexists(fid, sc->path, H5P_DEFAULT) > 0) set_scale(sc->path);
    for (const layout::Dataset* d : S::all) {
      if (d == &S::time || H5Lexists(fid, d->path + 1, H5P_DEFAULT) <= 0) continue;
      const std::string sh = d->shape;
      const layout::Dataset* second = sh == "(samples, sensors)"      ? &S::sensor_index
                                      : sh == "(samples, farfield)"   ? &S::farfield_index
                                      : sh == "(samples, bodies)"     ? &S::body_index
                                      : sh == "(samples, face_upper)" ? &S::face_upper_node
                                      : sh == "(samples, face_lower)" ? &S::face_lower_node
                                                                      : nullptr;
      hid_t ds = H5Dopen2(fid, d->path, H5P_DEFAULT);
      hid_t t = H5Dopen2(fid, S::time.path, H5P_DEFAULT);
      bool ok = ds >= 0 && t >= 0 && H5DSattach_scale(ds, t, 0) >= 0;
      if (ok && second) {
        hid_t q = H5Dopen2(fid, second->path, H5P_DEFAULT);
        ok = q >= 0 && H5DSattach_scale(ds, q, 1) >= 0;
        if (q >= 0) H5Dclose(q);
      }
      if (t >= 0) H5Dclose(t);
      if (ds >= 0) H5Dclose(ds);
      if (!ok)
        throw std::runtime_error("cannot attach the dimension scales to " + std::string(d->path) +
                                 " in '" + sens_path_ + "'");
    }
  }
}

void RunOutput::frame(const FrameOut& fr) {
  namespace F = layout::frames;
  H5File& f = *frames_;
  const long k = frame_no_++;
  f.append(F::frame_time, fr.time);
  auto interleave = [&](const double* a, const double* b, std::size_t n) {
    buf_.resize(2 * n);
    for (std::size_t i = 0; i < n; ++i) {
      buf_[2 * i] = a[i];
      buf_[2 * i + 1] = b[i];
    }
    return buf_.data();
  };
  f.write_f64(layout::in_frame(k, F::position), F::position, interleave(fr.x, fr.y, fr.nn), fr.nn,
              2);
  f.write_f64(layout::in_frame(k, F::velocity), F::velocity, interleave(fr.vx, fr.vy, fr.nn), fr.nn,
              2);
  f.write_f64(layout::in_frame(k, F::stress), F::stress, fr.stress, fr.ne, 3);
  f.write_f64(layout::in_frame(k, F::sigma1), F::sigma1, fr.sigma1, fr.ne);
  f.write_f64(layout::in_frame(k, F::sigma2), F::sigma2, fr.sigma2, fr.ne);
  f.write_i32(layout::in_frame(k, F::contact_pair), F::contact_pair, fr.pair, fr.nc, 2);
  f.write_f64(layout::in_frame(k, F::contact_normal_force), F::contact_normal_force, fr.fn, fr.nc);
  f.write_f64(layout::in_frame(k, F::contact_tangential_force), F::contact_tangential_force, fr.ft,
              fr.nc);
  f.write_f64(layout::in_frame(k, F::contact_normal), F::contact_normal, fr.normal, fr.nc, 2);
  f.write_u8(layout::in_frame(k, F::contact_sliding), F::contact_sliding, fr.sliding, fr.nc);
  f.write_i32(layout::in_frame(k, F::grain_bodies), F::grain_bodies, fr.g_bodies, fr.gc, 2);
  f.write_i32(layout::in_frame(k, F::grain_particles), F::grain_particles, fr.g_particles, fr.gc,
              2);
  f.write_f64(layout::in_frame(k, F::grain_point), F::grain_point, fr.g_point, fr.gc, 2);
  f.write_f64(layout::in_frame(k, F::grain_normal), F::grain_normal, fr.g_normal, fr.gc, 2);
  f.write_f64(layout::in_frame(k, F::grain_normal_force), F::grain_normal_force, fr.g_fn, fr.gc);
  f.write_f64(layout::in_frame(k, F::grain_tangential_force), F::grain_tangential_force, fr.g_ft,
              fr.gc);
  f.write_u8(layout::in_frame(k, F::grain_sliding), F::grain_sliding, fr.g_sliding, fr.gc);
  f.write_i32(layout::in_frame(k, F::grain_pairs), F::grain_pairs, fr.g_pairs, fr.gc);
  // The XDMF datasets (layout.hpp): node vectors with z = 0, the network.
  if (fr.x0 && fr.tri) {
    auto xyz = [&](const double* a, const double* b, const double* a0, const double* b0) {
      buf_.resize(3 * fr.nn);
      for (std::size_t i = 0; i < fr.nn; ++i) {
        buf_[3 * i] = a[i] - (a0 ? a0[i] : 0.0);
        buf_[3 * i + 1] = b[i] - (b0 ? b0[i] : 0.0);
        buf_[3 * i + 2] = 0.0;
      }
      return buf_.data();
    };
    f.write_f64(layout::in_frame(k, F::displacement3), F::displacement3,
                xyz(fr.x, fr.y, fr.x0, fr.y0), fr.nn, 3);
    f.write_f64(layout::in_frame(k, F::velocity3), F::velocity3,
                xyz(fr.vx, fr.vy, nullptr, nullptr), fr.nn, 3);
    const layout::Network n =
        layout::build_network(fr.nn, fr.x, fr.y, fr.ne, fr.tri, fr.particle, fr.period, fr.gc,
                              fr.g_particles, fr.g_point, fr.g_fn, fr.g_ft, fr.g_sliding);
    f.write_f64(layout::in_frame(k, F::net_point), F::net_point, n.point.data(), n.points(), 3);
    f.write_i32(layout::in_frame(k, F::net_line), F::net_line, n.line.data(), n.lines(), 2);
    f.write_i32(layout::in_frame(k, F::net_contact), F::net_contact, n.contact.data(), n.lines());
    f.write_f64(layout::in_frame(k, F::net_normal_force), F::net_normal_force, n.fn.data(),
                n.lines());
    f.write_f64(layout::in_frame(k, F::net_tangential_force), F::net_tangential_force, n.ft.data(),
                n.lines());
    f.write_u8(layout::in_frame(k, F::net_sliding), F::net_sliding, n.sliding.data(), n.lines());
  }
}

void RunOutput::flush() {
  if (sens_) sens_->flush();
  if (frames_) frames_->flush();
}

void RunOutput::finish() {
  sens_->attr(layout::attr::shear_start_time, shear_start_);
  sens_->flush();
  sens_->attr_i32(layout::attr::complete, 1);
  sens_->close();
  frames_->flush();
  frames_->attr_i32(layout::attr::complete, 1);
  frames_->close();
  sens_.reset();
  frames_.reset();
  finished_ = true;
}

void RunOutput::abandon() noexcept {
  // Also when a file was never opened: H5Fcreate may have left one behind.
  if (finished_) return;
  if (sens_) try {
      sens_->attr(layout::attr::shear_start_time, shear_start_);
    } catch (...) {
    }
  for (H5File* f : {sens_.get(), frames_.get()})
    if (f) try {
        f->close();
      } catch (...) {
      }
  sens_.reset();
  frames_.reset();
  // A file HDF5 could not finish (a full disk while writing its metadata)
  // may not open at all: it is removed rather than left unreadable under the
  // final name. One that opens says complete = 0.
  for (const std::string& p : {sens_path_, frames_path_})
    if (access(p.c_str(), F_OK) == 0 && !h5_readable(p)) {
      std::remove(p.c_str());
      std::fprintf(stderr, "gouge run: removed '%s': it could not be reopened after the failure\n",
                   p.c_str());
    }
}

} // namespace gouge::solver
