// Readers for a run directory's HDF5 files (layout 2: gouge/layout/layout.hpp,
// docs/output-format.md), tolerant of a run that was killed midway: they keep
// every complete sample and frame and say what they dropped. A file of
// another layout_version (1, before the attribute existed, or a newer one) is
// refused with an InputError that says what to do. Also writers of the same
// layout, for synthetic tests.
#pragma once

#include "gouge/layout/layout.hpp"
#include "gouge/postproc/common.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gouge::postproc {

/// DIR/sensors.h5. Per-sensor arrays are nt x ns (or nt x nff), row-major.
struct SensorData {
  std::size_t nt = 0, ns = 0, nff = 0;
  std::vector<double> time, stage, friction, friction_upper, friction_lower;
  std::vector<double> shear_force, normal_force, layer_thickness;
  std::vector<double> top_vx, top_vy, top_x, bot_vx, bot_vy, bot_x;
  std::vector<double> ff_vx, ff_vy;
  std::string scene_toml;       ///< root attribute "scene" ("" if absent)
  double shear_start_time = -1; ///< root attribute, or first time with stage == 1, or -1
  /// Root attribute "complete": 1 when the run ended well, 0 when it was
  /// stopped (error, signal, full disk) or is still running, -1 if absent
  /// (files from before the attribute existed).
  int complete = -1;
  std::vector<std::string> warnings; ///< what was truncated or missing
};

/// Throws InputError (missing file, layout_version not 2, no /time, T and B
/// sensor counts that differ, expected_sensors > 0 that does not match) or
/// std::runtime_error.
/// Series of unequal length (a killed run) are cut to the shortest.
SensorData read_sensors(const std::string& path, std::size_t expected_sensors = 0);

/// The element connectivity stored once in frames.h5 (/mesh). x0, y0 are
/// /mesh/reference_position de-interleaved; body_role and body_name have one
/// entry per body (role codes of gouge::layout::BodyRole).
struct FrameMesh {
  std::size_t nn = 0, ne = 0;
  std::vector<int32_t> tri, body, particle;
  std::vector<double> x0, y0;
  std::vector<int32_t> body_role;
  std::vector<std::string> body_name;
};

/// One frame (/frames/NNNNNN), de-interleaved: x, y from position, vx, vy
/// from velocity, sxx, syy, sxy from stress, contact_nx, contact_ny from
/// contacts/normal. Stress is Cauchy, tension positive [Pa]; sigma1 >= sigma2
/// are its principal values as the solver wrote them.
struct Frame {
  double time = 0;
  std::vector<double> x, y, vx, vy;
  std::vector<double> sxx, syy, sxy, sigma1, sigma2;
  std::vector<int32_t> contact_pair; ///< 2 elements per contact
  std::vector<double> contact_fn, contact_ft, contact_nx, contact_ny;
  std::vector<uint8_t> contact_sliding;
  std::size_t num_contacts() const { return contact_fn.size(); }
  /// grain_contacts/ (empty in files that lack the group): per contact its
  /// two particles (-1: a body not split into particles), normal force [N/m]
  /// and sliding flag.
  std::vector<int32_t> grain_particles;
  std::vector<double> grain_fn;
  std::vector<uint8_t> grain_sliding;
  /// grain_contacts/point (2 per contact, x y) and tangential_force; empty
  /// when absent (the contact network then has no block ends).
  std::vector<double> grain_point, grain_ft;
};

/// DIR/frames.h5 opened for reading. The constructor lists the complete
/// frames (every dataset present with the mesh's size); a frame cut short by
/// a kill is skipped with a warning. Throws InputError if the file, /mesh or
/// its body roles are missing or inconsistent, or the layout_version is not
/// 2; an empty list is not an error here (callers decide).
class FramesFile {
public:
  explicit FramesFile(const std::string& path);
  ~FramesFile();
  FramesFile(const FramesFile&) = delete;
  FramesFile& operator=(const FramesFile&) = delete;

  const FrameMesh& mesh() const { return mesh_; }
  std::size_t size() const { return numbers_.size(); }
  double time(std::size_t i) const { return times_[i]; }
  /// Index into this list of the frame with the given number in the file (-1 if absent).
  long index_of_number(long number) const;
  long number(std::size_t i) const { return numbers_[i]; }
  Frame read(std::size_t i) const;
  const std::vector<std::string>& warnings() const { return warnings_; }
  const std::string& scene_toml() const { return scene_; }
  /// Root attribute "complete" (1, 0, or -1 if absent; as SensorData::complete).
  int complete() const { return complete_; }

private:
  long file_ = -1;
  int complete_ = -1;
  std::string path_, scene_;
  FrameMesh mesh_;
  std::vector<std::string> warnings_;
  std::vector<long> numbers_;
  std::vector<double> times_;
};

/// Writers of the same layout (tests and tools): layout_version 2, units and
/// description on every dataset, timestamps off. write_frames_h5 needs
/// m.body_role (one per body); an empty m.body_name writes "body<i>".
void write_sensors_h5(const std::string& path, const SensorData& s);
/// write_sensors_h5 writes "complete" when s.complete >= 0; write_frames_h5
/// when complete >= 0.
void write_frames_h5(const std::string& path, const FrameMesh& m, const std::vector<Frame>& frames,
                     const std::string& scene_toml = "", int complete = -1);

/// A plain array for write_arrays_h5 (analysis outputs such as dipole.h5, not
/// the run layout): exactly one of f64 / i32 set; cols 0 = 1-D.
struct H5Array {
  std::string name;
  const std::vector<double>* f64 = nullptr;
  const std::vector<int32_t>* i32 = nullptr;
  std::size_t cols = 0;
};
void write_arrays_h5(const std::string& path, const std::vector<H5Array>& arrays);

/// A new HDF5 file written one dataset at a time (timestamps off, parent
/// groups created, `units` and `description` from the layout entry `d`).
/// Throws std::runtime_error naming the path on any failure; close() reports
/// a failure of the final write. A file never closed is left as it is (the
/// callers write to a temporary name and rename).
class H5Out {
public:
  explicit H5Out(const std::string& path);
  ~H5Out();
  H5Out(const H5Out&) = delete;
  H5Out& operator=(const H5Out&) = delete;
  void f64(const std::string& path, const layout::Dataset& d, const std::vector<double>& v,
           std::size_t cols = 0);
  void i32(const std::string& path, const layout::Dataset& d, const std::vector<int32_t>& v,
           std::size_t cols = 0);
  void u8(const std::string& path, const layout::Dataset& d, const std::vector<uint8_t>& v);
  void attr_i32(const char* name, int32_t value);
  void close();

private:
  long f_ = -1;
  std::string path_;
};

} // namespace gouge::postproc
