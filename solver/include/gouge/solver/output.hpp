// The run's HDF5 output, DIR/sensors.h5 (time series) and DIR/frames.h5
// (mesh + snapshots), in layout 2 (gouge/layout/layout.hpp,
// docs/output-format.md). The solver hands plain arrays to RunOutput; every
// dataset path, unit and description comes from the layout header.
//
// Default file format (no SWMR, no latest-format), object timestamps off, so
// identical runs give identical bytes and a killed run leaves a file that
// opens with every flushed sample. The root attribute `complete` is 0 from
// the first flush and becomes 1 only when a run ends well, so a reader can
// tell a partial run from a finished one.
#pragma once

#include "gouge/layout/layout.hpp"

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace gouge::solver {

/// One extendible dataset of an output file: its rows and the FNV-1a 64 of
/// their bytes, as a checkpoint records them (a resumed run checks both
/// before it appends, so a file damaged below the checkpoint is refused).
struct SeriesMark {
  std::string path;
  uint64_t rows = 0, hash = 0;
};

/// Where the run's files stood at a checkpoint.
struct OutputMark {
  long frames = 0;         ///< frame groups written
  double shear_start = -1; ///< sensors.h5 shear_start_time [s]
  std::vector<SeriesMark> sensors, frames_series;
};

/// True when `path` opens as an HDF5 file (read-only probe, errors silenced).
bool h5_readable(const std::string& path);

/// One HDF5 file holding extendible time series and fixed arrays, each
/// created with the `units` and `description` attributes of its layout entry.
/// Not copyable. Throws std::runtime_error naming the path on any failure.
class H5File {
public:
  explicit H5File(const std::string& path);
  /// Reopens an existing file to append to it: each series of `marks` is
  /// checked (at least its rows, their hash) and cut back to its rows.
  H5File(const std::string& path, const std::vector<SeriesMark>& marks);
  /// The checks of the reopening constructor on a read-only open: throws
  /// when `path` does not open or a series lacks its rows or its hash.
  static void verify(const std::string& path, const std::vector<SeriesMark>& marks);
  ~H5File();
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;

  /// Appends one row of `n` values to the extendible dataset `d` (created on
  /// first use with width n; n == 1 gives a 1-D dataset unless `row`, so that
  /// a per-sensor series stays (rows x 1) when there is one sensor).
  void append(const layout::Dataset& d, const double* v, std::size_t n, bool row = false);
  void append(const layout::Dataset& d, double v) { append(d, &v, 1); }
  /// Writes a fixed array once at `path` (rows x cols; cols == 0 gives 1-D)
  /// with the metadata of `d`.
  void write_f64(const std::string& path, const layout::Dataset& d, const double* v,
                 std::size_t rows, std::size_t cols = 0);
  void write_i32(const std::string& path, const layout::Dataset& d, const int32_t* v,
                 std::size_t rows, std::size_t cols = 0);
  void write_u8(const std::string& path, const layout::Dataset& d, const uint8_t* v,
                std::size_t rows);
  /// A 1-D array of fixed-length, NUL-terminated strings.
  void write_strings(const std::string& path, const layout::Dataset& d,
                     const std::vector<std::string>& v);
  /// String attribute on the dataset at `path`.
  void dataset_attr(const std::string& path, const char* name, const std::string& value);
  /// String attribute on the root group.
  void attr(const std::string& name, const std::string& value);
  void attr(const std::string& name, double value);
  /// Integer attribute on the root group, overwritten when it exists.
  void attr_i32(const std::string& name, int32_t value);
  /// Removes a root attribute when present (a resumed file rewrites them).
  void remove_attr(const std::string& name);
  void flush();
  /// flush(), then fsync: what was written is on the disk.
  void sync();
  void close();
  const std::string& path() const { return path_; }
  /// Rows and content hash of every extendible dataset, by path.
  std::vector<SeriesMark> marks() const;
  int64_t id() const { return file_; }

private:
  struct Series {
    int64_t id;
    std::size_t cols, rows;
    uint64_t hash; ///< FNV-1a 64 of every row's bytes so far
  };
  int64_t file_ = -1;
  std::string path_;
  std::map<std::string, Series> series_;
  void check(bool ok, const std::string& what) const;
  void describe(int64_t dataset, const layout::Dataset& d);
};

/// What the files say about the run (root attributes of both).
struct RunMeta {
  std::string scene_toml; ///< the resolved scene
  std::string solver;     ///< one line naming the method
  double dt = 0, dt_stable = 0;
};

/// The mesh, written once to frames.h5 /mesh. Pointers to arrays of the
/// stated sizes; body_names and body_roles have one entry per body.
struct MeshOut {
  std::size_t nn = 0, ne = 0;
  const double *x0 = nullptr, *y0 = nullptr;          ///< nn each
  const int32_t* tri = nullptr;                       ///< 3 ne
  const int32_t *body = nullptr, *particle = nullptr; ///< ne each
  std::vector<std::string> body_names;
  std::vector<layout::BodyRole> body_roles;
};

/// One row of sensors.h5. `gouge` picks the series of a gouge scene
/// (friction ... load edge, sensor rows) or of a body scene (body centroids).
struct SampleOut {
  double time = 0, stage = 0;
  double kinetic = 0, elastic = 0, contact = 0, boundary_work = 0, damping = 0, friction_diss = 0;
  bool gouge = true;
  double friction = 0, friction_upper = 0, friction_lower = 0, shear_force = 0, normal_force = 0,
         layer_thickness = 0, load_displacement = 0, load_velocity = 0;
  std::size_t n_top = 0, n_bottom = 0, n_farfield = 0; ///< a group of 0 is not written
  const double *top_vx = nullptr, *top_vy = nullptr, *top_x = nullptr;
  const double *bottom_vx = nullptr, *bottom_vy = nullptr, *bottom_x = nullptr;
  const double *ff_vx = nullptr, *ff_vy = nullptr;
  // block faces (gouge): per face node the mean grain contact force since
  // the last sample and the displacement; the drive and load displacements
  std::size_t n_face_upper = 0, n_face_lower = 0;
  const int32_t *face_upper_node = nullptr, *face_lower_node = nullptr;
  const double *fu_fx = nullptr, *fu_fy = nullptr, *fu_ux = nullptr, *fu_uy = nullptr;
  const double *fl_fx = nullptr, *fl_fy = nullptr, *fl_ux = nullptr, *fl_uy = nullptr;
  double drive_x = 0, load_y = 0;
  std::size_t n_bodies = 0;
  const double *body_x = nullptr, *body_y = nullptr, *body_vx = nullptr, *body_vy = nullptr;
};

/// One frame of frames.h5. Node arrays nn long, element arrays ne long,
/// stress 3 ne (xx, yy, xy interleaved), contact arrays nc long (pair and
/// normal 2 nc, interleaved).
struct FrameOut {
  double time = 0;
  std::size_t nn = 0, ne = 0, nc = 0;
  const double *x = nullptr, *y = nullptr, *vx = nullptr, *vy = nullptr;
  const double *stress = nullptr, *sigma1 = nullptr, *sigma2 = nullptr;
  const int32_t* pair = nullptr;
  const double *fn = nullptr, *ft = nullptr, *normal = nullptr;
  const uint8_t* sliding = nullptr;
  // grain contacts (gc of them)
  std::size_t gc = 0;
  const int32_t *g_bodies = nullptr, *g_particles = nullptr, *g_pairs = nullptr;
  const double *g_point = nullptr, *g_normal = nullptr, *g_fn = nullptr, *g_ft = nullptr;
  const uint8_t* g_sliding = nullptr;
  // For the XDMF datasets (displacement3, velocity3, network/): the mesh
  // (reference positions nn each, tri 3 ne, particle ne) and the period [m].
  const double *x0 = nullptr, *y0 = nullptr;
  const int32_t *tri = nullptr, *particle = nullptr;
  double period = 0;
};

/// DIR/sensors.h5 and DIR/frames.h5 of one run. The constructor removes the
/// previous run's files first (so no old file is left beside a new one),
/// creates both marked complete = 0 with layout_version, writes /mesh and
/// flushes; on failure it abandons (below) and throws.
class RunOutput {
public:
  RunOutput(const std::string& dir, const RunMeta& meta, const MeshOut& mesh);
  /// Continues the files of a run at a checkpoint's mark: both are reopened,
  /// checked against the mark (throws std::runtime_error naming what is
  /// wrong when a file does not open or lacks rows the mark says it has),
  /// cut back to it (series to its rows, frame groups to its count) and
  /// marked complete = 0 again, with `meta` as their root attributes.
  RunOutput(const std::string& dir, const RunMeta& meta, const OutputMark& resume);
  ~RunOutput();
  RunOutput(const RunOutput&) = delete;
  RunOutput& operator=(const RunOutput&) = delete;

  void sample(const SampleOut& s);
  void frame(const FrameOut& f);
  void flush();
  /// Flushes both files and fsyncs them, and returns where they stand: what
  /// a checkpoint records.
  OutputMark sync();
  /// Root attribute shear_start_time of sensors.h5 (-1: never began).
  void set_shear_start(double t) { shear_start_ = t; }
  /// A run that ended well: writes shear_start_time, flushes every sample,
  /// then sets complete = 1 (in that order, so a failure at the end never
  /// leaves a file marked complete that lacks data) and closes both files.
  void finish();
  /// After a failure or a signal: writes shear_start_time where it can,
  /// closes each file on its own (a failure on one still closes the other;
  /// `complete` stays 0), then removes any that no longer opens, with a
  /// message on stderr. Never throws.
  void abandon() noexcept;

private:
  std::string sens_path_, frames_path_;
  std::unique_ptr<H5File> sens_, frames_;
  long frame_no_ = 0;
  double shear_start_ = -1;
  bool finished_ = false;   ///< finish() succeeded: nothing to abandon
  bool scaled_ = false;     ///< sensors.h5's dimension scales written (after the first sample)
  std::vector<double> buf_; ///< interleaving scratch
};

} // namespace gouge::solver
