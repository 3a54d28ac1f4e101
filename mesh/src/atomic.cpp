// write_file_atomic (io.hpp): every file of the mesh and analysis stages is
// written beside its final name and renamed, so that a crash or a full disk
// never leaves a truncated file that looks complete.
#include "gouge/mesh/io.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace gouge::mesh {

void write_file_atomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write \"" + tmp + "\": " + std::strerror(errno));
    out << bytes;
    // Flushed before the check: a small file is only written at close, so
    // without it a full disk would go unnoticed.
    out.flush();
    if (!out) {
      const std::string why = std::strerror(errno);
      out.close();
      std::remove(tmp.c_str()); // never leave a truncated file behind
      throw std::runtime_error("cannot write \"" + path + "\": " + why);
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot rename \"" + tmp + "\" to \"" + path + "\": " + why);
  }
}

} // namespace gouge::mesh
