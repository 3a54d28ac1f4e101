// HDF5 writers for DIR/sensors.h5 (time series) and DIR/frames.h5 (snapshots).
// Default file format (no SWMR, no latest-format), object timestamps off, so
// identical runs give identical bytes and a killed run leaves a file that
// opens with every flushed sample (layouts: solver/README.md). The root
// attribute `complete` is 0 from the first flush and becomes 1 only when a run
// ends well, so a reader can tell a partial run from a finished one.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace gouge::solver {

/// True when `path` opens as an HDF5 file (read-only probe, errors silenced).
bool h5_readable(const std::string& path);

/// One HDF5 file holding extendible time series: 1-D (rows) for scalars and
/// 2-D (rows x columns) for per-sensor rows. Not copyable. Throws
/// std::runtime_error naming the path on any failure.
class H5File {
public:
  explicit H5File(const std::string& path);
  ~H5File();
  H5File(const H5File&) = delete;
  H5File& operator=(const H5File&) = delete;

  /// Appends one row of `n` values to the extendible dataset `name` (created
  /// on first use with width n; n == 1 gives a 1-D dataset unless `row`, so
  /// that a per-sensor series stays (rows x 1) when there is one sensor).
  void append(const std::string& name, const double* v, std::size_t n, bool row = false);
  void append(const std::string& name, double v) { append(name, &v, 1); }
  /// Writes a fixed array once (rows x cols; cols == 0 gives 1-D).
  void write_f64(const std::string& name, const double* v, std::size_t rows, std::size_t cols = 0);
  void write_i32(const std::string& name, const int32_t* v, std::size_t rows, std::size_t cols = 0);
  void write_u8(const std::string& name, const uint8_t* v, std::size_t rows);
  /// String attribute on the root group.
  void attr(const std::string& name, const std::string& value);
  void attr(const std::string& name, double value);
  /// Integer attribute on the root group, overwritten when it exists.
  void attr_i32(const std::string& name, int32_t value);
  void flush();
  void close();
  const std::string& path() const { return path_; }

private:
  struct Series {
    int64_t id;
    std::size_t cols, rows;
  };
  int64_t file_ = -1;
  std::string path_;
  std::map<std::string, Series> series_;
  void check(bool ok, const std::string& what) const;
};

} // namespace gouge::solver
