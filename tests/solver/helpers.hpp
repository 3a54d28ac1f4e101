// In-memory meshes and scenes for the solver tests (no files, no parser).
#pragma once

#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"

#include <cmath>
#include <string>

namespace gouge::test {

inline scene::Material material(double E = 1e9, double nu = 0.25, double rho = 2500,
                                double xi = 0) {
  scene::Material m;
  m.name = "m";
  m.youngs_modulus = E;
  m.poisson_ratio = nu;
  m.density = rho;
  m.damping = xi;
  return m;
}

/// A "bodies" scene with one material "m"; bodies added by the helpers below.
inline scene::Scene bodies_scene(const scene::Material& m = material()) {
  scene::Scene s = scene::defaults();
  s.kind = "bodies";
  s.bodies.clear();
  s.loads.clear();
  s.materials.clear();
  s.materials["m"] = m;
  s.materials["m"].name = "m";
  s.contact.normal_damping = 0;
  s.contact.friction_grain = s.contact.friction_block = 0;
  return s;
}

/// A single free triangle (body "t", fairly distorted: altitudes 0.05-0.8 mm)
/// in mesh M, and its body in scene S; for the single-element dt tests.
inline void add_single_element(mesh::Mesh& M, scene::Scene& S) {
  M.x = {0, 1e-3, 0.35e-3};
  M.y = {0, 0.05e-3, 0.8e-3};
  M.tri = {0, 1, 2};
  M.body = {0};
  M.particle = {-1};
  M.bodies.push_back({"t", mesh::BodyKind::solid, "m"});
  M.node_sets["t.all"] = {0, 1, 2};
  scene::BodySpec b;
  b.name = "t";
  b.shape = "rectangle";
  b.material = "m";
  S.bodies.push_back(b);
}

/// Appends a 24-wedge fan disk as body `name` (particle = body index).
inline void add_fan(mesh::Mesh& M, scene::Scene& S, const std::string& name, double cx, double cy,
                    double r, int n = 24, double rot = 0) {
  const int32_t b = int32_t(M.bodies.size());
  M.bodies.push_back({name, mesh::BodyKind::disk, "m"});
  const int32_t c = int32_t(M.x.size());
  M.x.push_back(cx);
  M.y.push_back(cy);
  auto& all = M.node_sets[name + ".all"];
  all.push_back(c);
  for (int i = 0; i < n; ++i) {
    const double a = rot + 2 * M_PI * i / n;
    M.x.push_back(cx + r * std::cos(a));
    M.y.push_back(cy + r * std::sin(a));
    all.push_back(c + 1 + i);
  }
  for (int i = 0; i < n; ++i) {
    M.tri.insert(M.tri.end(), {c, c + 1 + i, c + 1 + (i + 1) % n});
    M.body.push_back(b);
    M.particle.push_back(b);
  }
  M.node_sets[name + ".center"] = {c};
  scene::BodySpec bs;
  bs.name = name;
  bs.shape = "disk";
  bs.material = "m";
  bs.center = {cx, cy};
  bs.radius = r;
  bs.triangles = n;
  S.bodies.push_back(bs);
}

/// Appends an nx x ny structured rectangle (each cell cut along a diagonal).
inline void add_rect(mesh::Mesh& M, scene::Scene& S, const std::string& name, double x0, double y0,
                     double w, double h, int nx, int ny, bool fixed = false) {
  const int32_t b = int32_t(M.bodies.size());
  M.bodies.push_back({name, mesh::BodyKind::solid, "m"});
  const int32_t base = int32_t(M.x.size());
  auto id = [&](int i, int j) { return base + j * (nx + 1) + i; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      M.x.push_back(x0 + w * i / nx);
      M.y.push_back(y0 + h * j / ny);
      M.node_sets[name + ".all"].push_back(id(i, j));
      if (i == 0) M.node_sets[name + ".left"].push_back(id(i, j));
      if (i == nx) M.node_sets[name + ".right"].push_back(id(i, j));
      if (j == 0) M.node_sets[name + ".bottom"].push_back(id(i, j));
      if (j == ny) M.node_sets[name + ".top"].push_back(id(i, j));
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      M.tri.insert(M.tri.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      M.tri.insert(M.tri.end(), {id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      for (int k = 0; k < 2; ++k) {
        M.body.push_back(b);
        M.particle.push_back(-1);
      }
    }
  scene::BodySpec bs;
  bs.name = name;
  bs.shape = "rectangle";
  bs.material = "m";
  bs.origin = {x0, y0};
  bs.size = {w, h};
  bs.cells = {nx, ny};
  bs.fixed = fixed;
  S.bodies.push_back(bs);
}

} // namespace gouge::test
