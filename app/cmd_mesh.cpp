// `gouge mesh SCENE -o DIR`: scene file in, DIR/mesh.msh, mesh.vtu,
// sensors.csv and packing.csv out (docs/mesh-format.md).
#include "commands.hpp"

#include "gouge/mesh/build.hpp"
#include "gouge/mesh/outputs.hpp"
#include "gouge/scene/scene.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>

namespace gouge::app {

void print_mesh_report(const mesh::MeshReport& r, const scene::Scene& s) {
  std::printf("mesh report\n");
  if (s.kind == "gouge") {
    std::printf("  disks               %zu\n", r.disks);
    std::printf("  packing fraction    %.4f (meshed polygon area / L H; circles %.4f)\n",
                r.packing_fraction, r.disk_fraction);
    std::printf("  min clearance       %.3g m\n", r.min_clearance);
    std::printf("  grain triangles     %zu\n", r.grain_triangles);
    std::printf("  block triangles     %zu\n", r.block_triangles);
    std::printf("  min angle blocks    %.2f deg\n", r.min_angle_blocks_deg);
  } else {
    std::printf("  bodies              %zu (disks %zu)\n", s.bodies.size(), r.disks);
  }
  std::printf("  triangles           %zu\n", r.triangles);
  std::printf("  nodes               %zu\n", r.nodes);
  std::printf("  min angle           %.2f deg\n", r.min_angle_deg);
  for (std::size_t i = 0; i < r.farfield_h.size(); ++i)
    std::printf("  farfield %-3zu        h = %.3g m, cutoff c_s/(10 h) = %.4g Hz\n", i,
                r.farfield_h[i], r.farfield_cutoff[i]);
  std::printf("  time                %.2f s\n", r.seconds);
}

namespace {
// What `gouge run` compares before it reuses this mesh (docs/mesh-format.md).
void print_provenance(const mesh::Provenance& p) {
  std::printf("  shape hash          %s (mesher version %d)\n", p.shape_hash.c_str(),
              p.mesher_version);
}
} // namespace

void add_mesh(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("mesh", "build the mesh of a scene: DIR/mesh.msh, mesh.vtu, "
                                         "sensors.csv, packing.csv");
  static std::string scene_path, dir;
  static bool verbose = false, quiet = false;
  cmd->add_option("scene", scene_path, "scene file (TOML)")->required();
  cmd->add_option("-o,--out", dir, "output directory")->required();
  cmd->add_flag("-v,--verbose", verbose, "also print gmsh's and the packer's own output");
  cmd->add_flag("-q,--quiet", quiet, "no stage lines on stderr");
  cmd->callback([&action] {
    action = [] {
      // Parse and validate everything before anything touches the disk.
      scene::Scene s = scene::load(scene_path);
      auto t0 = std::chrono::steady_clock::now();
      mesh::Progress progress;
      if (!quiet)
        progress = [t0](const std::string& stage) {
          double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          std::fprintf(stderr, "gouge mesh [%6.1f s] %s\n", t, stage.c_str());
        };
      mesh::Built b = mesh::build_mesh(s, verbose, progress);
      if (progress) progress("writing " + dir);
      if (s.kind == "gouge" && b.report.packing_fraction < 0.80)
        std::fprintf(stderr,
                     "gouge mesh: warning: packing fraction %.3f is below 0.80; rough faces "
                     "with large amplitude leave voids\n",
                     b.report.packing_fraction);
      mesh::write_outputs(b, dir);
      print_mesh_report(b.report, s);
      print_provenance(b.mesh.provenance);
      std::printf("wrote %s/mesh.msh, mesh.vtu, sensors.csv, packing.csv\n", dir.c_str());
      return int(ok);
    };
  });
}

} // namespace gouge::app
