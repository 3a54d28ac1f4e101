#include "gouge/mesh/outputs.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/mesh/vtu.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace gouge::mesh {

namespace {

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

} // namespace

void write_outputs(const Built& b, const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("cannot create output directory \"" + dir + "\": " + ec.message());
  // mesh.msh marks a complete set: drop an old one first, so that a failure
  // below never leaves new CSVs beside a stale mesh.
  std::filesystem::remove(dir + "/mesh.msh", ec);
  const Mesh& m = b.mesh;
  std::string sensors = "side,index,node,x,y\n";
  for (const char* side : {"top", "bottom"}) {
    auto it = m.node_sets.find(std::string("sensors_") + side);
    if (it == m.node_sets.end()) continue;
    for (std::size_t i = 0; i < it->second.size(); ++i) {
      int32_t v = it->second[i];
      sensors += std::string(side) + "," + std::to_string(i) + "," + std::to_string(v) + "," +
                 fmt(m.x[v]) + "," + fmt(m.y[v]) + "\n";
    }
  }
  if (auto it = m.node_sets.find("farfield"); it != m.node_sets.end())
    for (std::size_t i = 0; i < it->second.size(); ++i) {
      int32_t v = it->second[i];
      sensors += "farfield," + std::to_string(i) + "," + std::to_string(v) + "," + fmt(m.x[v]) +
                 "," + fmt(m.y[v]) + "\n";
    }
  std::string packing = "id,x,y,radius\n";
  for (std::size_t i = 0; i < b.disks.size(); ++i)
    packing += std::to_string(i) + "," + fmt(b.disks[i].x) + "," + fmt(b.disks[i].y) + "," +
               fmt(b.disks[i].r) + "\n";
  write_file_atomic(dir + "/sensors.csv", sensors);
  write_file_atomic(dir + "/packing.csv", packing);
  write_vtu(m, dir + "/mesh.vtu");
  write_msh(m, dir + "/mesh.msh");
}

} // namespace gouge::mesh
