// Scene to mesh. Gouge scenes: gmsh blocks + CGAL packing + per-disk CSTs,
// assembled into one flat Mesh. Bodies scenes: structured rectangles and
// fan/ring disks.
#include "gouge/mesh/build.hpp"
#include "gouge/mesh/check.hpp"
#include "gouge/mesh/estimate.hpp"
#include "gouge/mesh/quality.hpp"
#include "gouge/mesh/shape.hpp"

#include "gouge/geometry/blocks.hpp"
#include "gouge/geometry/packing.hpp"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <set>
#include <stdexcept>

namespace gouge::mesh {

namespace {

geometry::DiskPattern pattern_of(const std::string& s) {
  return s == "ring" ? geometry::DiskPattern::ring : geometry::DiskPattern::fan;
}

// splitmix64 (Steele, Lea & Flood 2014): a fixed, portable stream for the
// per-disk pattern rotation, so that meshes are identical on every platform.
uint64_t splitmix(uint64_t& s) {
  uint64_t z = (s += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

void append_disk(Mesh& m, const geometry::DiskMesh& d, int32_t body, int32_t particle) {
  int32_t base = int32_t(m.num_nodes());
  m.x.insert(m.x.end(), d.x.begin(), d.x.end());
  m.y.insert(m.y.end(), d.y.begin(), d.y.end());
  for (int32_t v : d.tri)
    m.tri.push_back(base + v);
  for (std::size_t t = 0; t < d.tri.size() / 3; ++t) {
    m.body.push_back(body);
    m.particle.push_back(particle);
  }
}

Built build_gouge(const scene::Scene& s, bool verbose, const Progress& progress) {
  const auto& g = s.geometry;
  geometry::BlockParams bp;
  bp.length = g.layer_length;
  bp.layer_thickness = g.layer_thickness;
  bp.block_thickness = g.block_thickness;
  bp.periodic = g.periodic;
  geometry::RoughnessParams rp;
  rp.profile = g.roughness.profile;
  rp.amplitude = g.roughness.amplitude;
  rp.wavelength = g.roughness.wavelength;
  rp.hurst = g.roughness.hurst;
  rp.seed = uint64_t(g.roughness.seed);
  bp.rough_lower = rp;
  bp.rough_upper = rp;
  // The upper face gets its own random realisation, and periodic patterns are
  // shifted by half a wavelength so that asperities do not face each other.
  bp.rough_upper.seed = rp.seed + 1;
  bp.rough_upper.phase = 0.5 * rp.wavelength;
  bp.interface_size = g.interface_size > 0 ? g.interface_size : s.sensors.spacing;
  bp.farfield_size = g.farfield_size;
  bp.grading = g.grading;
  bp.sensor_count = s.sensors.count;
  bp.sensor_spacing = s.sensors.spacing;
  bp.sensor_center = s.sensors.center >= 0 ? s.sensors.center : g.layer_length / 2;
  bp.farfield_points = s.sensors.farfield;
  bp.verbose = verbose;
  if (progress) progress("meshing the formation blocks (gmsh)");
  geometry::BlockMesh bm = geometry::build_blocks(bp);

  geometry::PackingParams pp;
  pp.length = g.layer_length;
  pp.periodic = g.periodic;
  for (int32_t v : bm.lower_face)
    pp.lower_x.push_back(bm.x[v]), pp.lower_y.push_back(bm.y[v]);
  for (int32_t v : bm.upper_face)
    pp.upper_x.push_back(bm.x[v]), pp.upper_y.push_back(bm.y[v]);
  pp.d_small = s.grains.d_small;
  pp.d_large = s.grains.d_large;
  pp.number_ratio = s.grains.number_ratio;
  pp.seed = uint64_t(s.grains.seed);
  const auto pat = pattern_of(s.grains.pattern);
  pp.polygon_sides = geometry::disk_boundary_nodes(pat, s.grains.triangles);
  pp.nominal_area = g.layer_length * g.layer_thickness;
  pp.verbose = verbose;
  if (progress) progress("packing the disks (CGAL)");
  geometry::PackingResult pr = geometry::pack_disks(pp);

  Built out;
  Mesh& m = out.mesh;
  m.bodies = {{"formation_lower", BodyKind::formation, "formation_lower"},
              {"formation_upper", BodyKind::formation, "formation_upper"},
              {"gouge", BodyKind::gouge, "grain"}};
  m.x = bm.x;
  m.y = bm.y;
  m.tri = bm.tri;
  for (auto b : bm.tri_block) {
    m.body.push_back(b == 0 ? 0 : 1);
    m.particle.push_back(-1);
  }
  const std::size_t block_tris = m.num_triangles();
  if (progress) progress("triangulating " + std::to_string(pr.disks.size()) + " disks");
  uint64_t rs = uint64_t(s.grains.seed) * 0x2545F4914F6CDD1Dull + 7;
  for (std::size_t p = 0; p < pr.disks.size(); ++p) {
    const auto& d = pr.disks[p];
    double rot = double(splitmix(rs) >> 11) * 0x1.0p-53 * 2 * M_PI;
    append_disk(m, geometry::mesh_disk(d.x, d.y, d.r, s.grains.triangles, pat, rot), 2, int32_t(p));
  }
  m.node_sets["drive_edge"] = bm.drive_edge;
  m.node_sets["load_edge"] = bm.load_edge;
  m.node_sets["face_lower"] = bm.lower_face;
  m.node_sets["face_upper"] = bm.upper_face;
  m.node_sets["sensors_top"] = bm.sensors_top;
  m.node_sets["sensors_bottom"] = bm.sensors_bottom;
  if (!bm.farfield.empty()) m.node_sets["farfield"] = bm.farfield;
  if (g.periodic) {
    m.periodic_x = true;
    m.period = g.layer_length;
    // Lower block first, then upper, each by y: the order write_msh keeps.
    auto pairs = bm.periodic;
    std::stable_sort(pairs.begin(), pairs.end(), [&](auto& a, auto& b) {
      bool la = m.y[a.first] < 0, lb = m.y[b.first] < 0;
      if (la != lb) return la;
      return m.y[a.first] < m.y[b.first];
    });
    m.periodic_pairs = pairs;
  }
  out.disks = pr.disks;
  auto& r = out.report;
  r.disks = pr.disks.size();
  r.packing_fraction = pr.polygon_fraction;
  r.disk_fraction = pr.disk_fraction;
  r.min_clearance = pr.min_clearance;
  r.block_triangles = block_tris;
  r.grain_triangles = m.num_triangles() - block_tris;
  r.farfield_h = bm.farfield_h;
  for (std::size_t i = 0; i < bm.farfield.size(); ++i) {
    // The run's shear speed (mass scaling slows it), as `gouge check` reports.
    const auto& mat = m.y[bm.farfield[i]] > 0 ? s.upper : s.lower;
    const double cs = scene::wave_speeds(mat, s.run.mass_scaling).cs;
    r.farfield_cutoff.push_back(cs / (10 * bm.farfield_h[i]));
  }
  return out;
}

void add_extreme_sets(Mesh& m, const std::string& name, const std::vector<int32_t>& nodes) {
  // left/right/top/bottom of a disk: the single extreme node (lowest index on ties).
  auto pick = [&](auto better) {
    int32_t best = nodes.front();
    for (int32_t v : nodes)
      if (better(v, best)) best = v;
    return best;
  };
  m.node_sets[name + ".top"] = {pick([&](int32_t a, int32_t b) { return m.y[a] > m.y[b]; })};
  m.node_sets[name + ".bottom"] = {pick([&](int32_t a, int32_t b) { return m.y[a] < m.y[b]; })};
  m.node_sets[name + ".left"] = {pick([&](int32_t a, int32_t b) { return m.x[a] < m.x[b]; })};
  m.node_sets[name + ".right"] = {pick([&](int32_t a, int32_t b) { return m.x[a] > m.x[b]; })};
}

Built build_bodies(const scene::Scene& s) {
  Built out;
  Mesh& m = out.mesh;
  int32_t particle = 0;
  for (std::size_t b = 0; b < s.bodies.size(); ++b) {
    const auto& spec = s.bodies[b];
    int32_t base = int32_t(m.num_nodes());
    if (spec.shape == "disk") {
      m.bodies.push_back({spec.name, BodyKind::disk, spec.material});
      auto d = geometry::mesh_disk(spec.center[0], spec.center[1], spec.radius, spec.triangles,
                                   pattern_of(spec.pattern), spec.rotation);
      append_disk(m, d, int32_t(b), particle++);
      std::vector<int32_t> bnd;
      for (int32_t v : d.boundary)
        bnd.push_back(base + v);
      add_extreme_sets(m, spec.name, bnd);
      if (d.center >= 0) m.node_sets[spec.name + ".center"] = {base + d.center};
      out.disks.push_back({spec.center[0], spec.center[1], spec.radius});
    } else {
      m.bodies.push_back({spec.name, BodyKind::solid, spec.material});
      const int nx = spec.cells[0], ny = spec.cells[1];
      const double x0 = spec.origin[0], y0 = spec.origin[1];
      const double hx = spec.size[0] / nx, hy = spec.size[1] / ny;
      auto id = [&](int i, int j) { return base + j * (nx + 1) + i; };
      for (int j = 0; j <= ny; ++j)
        for (int i = 0; i <= nx; ++i) {
          // Corners exact; interior nodes from the index, not accumulated.
          m.x.push_back(i == nx ? x0 + spec.size[0] : x0 + i * hx);
          m.y.push_back(j == ny ? y0 + spec.size[1] : y0 + j * hy);
        }
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          int a = id(i, j), bb = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
          // Alternate the diagonal cell by cell (a checkerboard), which keeps
          // the structured mesh free of a preferred direction on average.
          if ((i + j) % 2 == 0) {
            for (int v : {a, bb, c, a, c, d})
              m.tri.push_back(v);
          } else {
            for (int v : {a, bb, d, bb, c, d})
              m.tri.push_back(v);
          }
          for (int k = 0; k < 2; ++k)
            m.body.push_back(int32_t(b)), m.particle.push_back(-1);
        }
      auto& L = m.node_sets[spec.name + ".left"];
      auto& R = m.node_sets[spec.name + ".right"];
      for (int j = 0; j <= ny; ++j)
        L.push_back(id(0, j)), R.push_back(id(nx, j));
      auto& B = m.node_sets[spec.name + ".bottom"];
      auto& T = m.node_sets[spec.name + ".top"];
      for (int i = 0; i <= nx; ++i)
        B.push_back(id(i, 0)), T.push_back(id(i, ny));
    }
    std::vector<int32_t> all;
    for (int32_t v = base; v < int32_t(m.num_nodes()); ++v)
      all.push_back(v);
    m.node_sets[spec.name + ".all"] = all;
  }
  out.report.disks = out.disks.size();
  return out;
}

} // namespace

Built build_mesh(const scene::Scene& s, bool verbose, const Progress& progress) {
  check_size(s); // before the packer: a scene too large to index never starts
  auto t0 = std::chrono::steady_clock::now();
  Built b = s.kind == "gouge" ? build_gouge(s, verbose, progress) : build_bodies(s);
  b.mesh.provenance = provenance(s);
  auto& r = b.report;
  r.nodes = b.mesh.num_nodes();
  r.triangles = b.mesh.num_triangles();
  if (s.kind != "gouge") r.grain_triangles = r.triangles;
  // quality() and every later stage index the arrays unchecked.
  assert(indices_valid(b.mesh));
  Quality q = quality(b.mesh);
  if (q.inverted > 0)
    throw std::runtime_error("the mesh has " + std::to_string(q.inverted) +
                             " triangles with non-positive area (first: " +
                             std::to_string(q.first_inverted) + "); this is a bug");
  r.min_angle_deg = q.min_angle_deg;
  r.min_angle_blocks_deg = q.min_angle_by_kind[int(BodyKind::formation)];
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return b;
}

} // namespace gouge::mesh
