// The canonical text of the scene values that shape the mesh (shape.hpp).
// Keep it in step with build.cpp: every scene value that build_gouge or
// build_bodies (and the geometry calls they make) reads is listed here.
#include "gouge/mesh/shape.hpp"

#include "gouge/mesh/provenance.hpp"

#include <charconv>
#include <stdexcept>
#include <system_error>

namespace gouge::mesh {

namespace {

struct Key {
  std::string text;

  void line(const std::string& key, const std::string& value) {
    text += key + " = " + value + "\n";
  }
  static std::string real(double v) {
    // Shortest decimal that reads back to the same double: independent of
    // the locale and of printf's rounding, so the text is the same everywhere.
    char buf[64];
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    if (r.ec != std::errc()) throw std::runtime_error("shape_key: cannot format a real");
    return std::string(buf, r.ptr);
  }
  void real(const std::string& k, double v) { line(k, real(v)); }
  void integer(const std::string& k, int64_t v) { line(k, std::to_string(v)); }
  void boolean(const std::string& k, bool v) { line(k, v ? "true" : "false"); }
  void str(const std::string& k, const std::string& v) { line(k, quote(v)); }
  void pair(const std::string& k, double a, double b) {
    line(k, "[" + real(a) + ", " + real(b) + "]");
  }
};

} // namespace

std::string shape_key(const scene::Scene& s) {
  Key k;
  k.str("kind", s.kind);
  if (s.kind == "gouge") {
    const auto& g = s.geometry;
    k.real("geometry.layer_length", g.layer_length);
    k.real("geometry.layer_thickness", g.layer_thickness);
    k.real("geometry.block_thickness", g.block_thickness);
    k.boolean("geometry.periodic", g.periodic);
    k.real("geometry.interface_size", g.interface_size);
    k.real("geometry.farfield_size", g.farfield_size);
    k.real("geometry.grading", g.grading);
    k.str("geometry.roughness.profile", g.roughness.profile);
    k.real("geometry.roughness.amplitude", g.roughness.amplitude);
    k.real("geometry.roughness.wavelength", g.roughness.wavelength);
    k.real("geometry.roughness.hurst", g.roughness.hurst);
    k.integer("geometry.roughness.seed", g.roughness.seed);
    k.real("grains.diameter_small", s.grains.d_small);
    k.real("grains.diameter_large", s.grains.d_large);
    k.real("grains.number_ratio", s.grains.number_ratio);
    k.integer("grains.triangles", s.grains.triangles);
    k.str("grains.pattern", s.grains.pattern);
    k.integer("grains.seed", s.grains.seed);
    // The sensors and far-field points are nodes of the block mesh.
    k.integer("sensors.count", s.sensors.count);
    k.real("sensors.spacing", s.sensors.spacing);
    k.real("sensors.center", s.sensors.center);
    k.integer("sensors.farfield.count", int64_t(s.sensors.farfield.size()));
    for (std::size_t i = 0; i < s.sensors.farfield.size(); ++i)
      k.pair("sensors.farfield[" + std::to_string(i) + "]", s.sensors.farfield[i][0],
             s.sensors.farfield[i][1]);
  } else {
    k.integer("body.count", int64_t(s.bodies.size()));
    for (std::size_t i = 0; i < s.bodies.size(); ++i) {
      const auto& b = s.bodies[i];
      const std::string p = "body[" + std::to_string(i) + "].";
      k.str(p + "name", b.name);
      k.str(p + "shape", b.shape);
      k.str(p + "material", b.material); // the mesh names each body's material
      if (b.shape == "disk") {
        k.pair(p + "center", b.center[0], b.center[1]);
        k.real(p + "radius", b.radius);
        k.integer(p + "triangles", b.triangles);
        k.str(p + "pattern", b.pattern);
        k.real(p + "rotation", b.rotation);
      } else {
        k.pair(p + "origin", b.origin[0], b.origin[1]);
        k.pair(p + "size", b.size[0], b.size[1]);
        k.line(p + "cells",
               "[" + std::to_string(b.cells[0]) + ", " + std::to_string(b.cells[1]) + "]");
      }
    }
  }
  return k.text;
}

uint64_t shape_hash(const scene::Scene& s) {
  return fnv1a64(shape_key(s));
}

Provenance provenance(const scene::Scene& s) {
  Provenance p;
  p.mesher_version = mesher_version;
  p.shape_key = shape_key(s);
  p.shape_hash = hash_hex(fnv1a64(p.shape_key));
  return p;
}

} // namespace gouge::mesh
