// HDF5 error-reporting policy: the process-wide part belongs to executables
// (app/main.cpp, test and fuzz mains), the libraries only silence HDF5 for
// the duration of their own calls and restore the caller's setting.
#pragma once

#include <hdf5.h>

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

namespace gouge::layout {

/// The process-wide HDF5 policy of gouge's executables; call once at start-up,
/// before any other HDF5 call.
/// - H5dont_atexit: HDF5 1.10 closes every open file again at exit, and a
///   file whose H5Fclose already failed (a full disk) crashes it there
///   (SIGSEGV in H5F__close_cb). gouge closes every file explicitly, so the
///   exit handler has nothing to do. Effective only before HDF5's first call.
/// - No automatic error stack printing: every failure gouge cares about is
///   turned into its own message naming the file and dataset.
inline void h5_process_policy() {
  H5dont_atexit();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

/// Packs strings into one buffer of fixed-width, NUL-terminated cells (the
/// layout's string datasets, e.g. /mesh/body_name); returns the cell width,
/// the longest string + 1.
inline std::size_t pack_strings(const std::vector<std::string>& v, std::vector<char>& buf) {
  std::size_t w = 1;
  for (const auto& s : v)
    w = std::max(w, s.size() + 1);
  buf.assign(w * v.size(), 0);
  for (std::size_t i = 0; i < v.size(); ++i)
    std::copy(v[i].begin(), v[i].end(), buf.begin() + std::ptrdiff_t(i * w));
  return w;
}

/// Writes a scalar fixed-length (NUL-terminated) string attribute on `obj`;
/// false on failure (the caller names the file and object).
inline bool write_string_attr(hid_t obj, const char* name, const std::string& value) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, value.size() + 1);
  H5Tset_strpad(t, H5T_STR_NULLTERM);
  hid_t sp = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
  const bool ok = a >= 0 && H5Awrite(a, t, value.c_str()) >= 0;
  if (a >= 0) H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(t);
  return ok;
}

/// Silences HDF5's automatic error printing on this thread's default stack
/// while it lives and restores the caller's handler after (exception-safe,
/// unlike H5E_BEGIN_TRY / H5E_END_TRY, which a throw would skip). The
/// libraries put one around each public call that probes or may fail, so a
/// library user's HDF5 settings are left as they were.
class H5Quiet {
public:
  H5Quiet() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~H5Quiet() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  H5Quiet(const H5Quiet&) = delete;
  H5Quiet& operator=(const H5Quiet&) = delete;

private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

} // namespace gouge::layout
