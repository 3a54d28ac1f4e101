// Unit tests of the mesh stage: the assembled gouge mesh (disks, sensors,
// periodicity, orientation), the MSH 4.1 round trip, determinism, and the
// meshes of verification bodies.
#include "gouge/mesh/build.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/mesh/outputs.hpp"
#include "gouge/mesh/provenance.hpp"
#include "gouge/mesh/quality.hpp"
#include "gouge/mesh/shape.hpp"
#include "gouge/scene/scene.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

using namespace gouge;

namespace {

const scene::Scene& tiny() {
  static scene::Scene s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/tiny.toml");
  return s;
}
const mesh::Built& tiny_mesh() {
  static mesh::Built b = mesh::build_mesh(tiny());
  return b;
}
std::string slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
std::string tmpdir(const std::string& name) {
  auto d = std::filesystem::temp_directory_path() / ("gouge-test-mesh-" + name);
  std::filesystem::remove_all(d);
  return d.string();
}

} // namespace

TEST_CASE("every triangle is counter-clockwise and the minimum angle is reported", "[mesh]") {
  const auto& m = tiny_mesh().mesh;
  auto q = mesh::quality(m);
  CHECK(q.inverted == 0);
  CHECK(q.min_area > 0);
  std::cout << "tiny mesh: min angle " << q.min_angle_deg << " deg (blocks "
            << q.min_angle_by_kind[0] << " deg, fan wedges " << q.min_angle_by_kind[1] << " deg)\n";
  CHECK(q.min_angle_by_kind[0] > 20); // gmsh blocks
  // A 24-wedge fan has angles 15 deg at the centre and 82.5 deg at the rim.
  CHECK(q.min_angle_by_kind[1] == Approx(15.0).epsilon(1e-9));
}

TEST_CASE("each disk is exactly N triangles with its own particle id", "[mesh]") {
  const auto& b = tiny_mesh();
  const auto& m = b.mesh;
  std::map<int, int> count;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    bool in_gouge = m.bodies[m.body[t]].name == "gouge";
    CHECK(in_gouge == (m.particle[t] >= 0));
    if (m.particle[t] >= 0) count[m.particle[t]]++;
  }
  REQUIRE(count.size() == b.disks.size());
  REQUIRE(!b.disks.empty());
  for (auto& [p, n] : count)
    CHECK(n == tiny().grains.triangles);
}

TEST_CASE("no disk overlaps another or a block", "[mesh][packing]") {
  const auto& b = tiny_mesh();
  CHECK(b.report.min_clearance >= 0);
  const double L = tiny().geometry.layer_length;
  for (std::size_t i = 0; i < b.disks.size(); ++i)
    for (std::size_t j = i + 1; j < b.disks.size(); ++j) {
      double dx = b.disks[i].x - b.disks[j].x;
      dx -= L * std::round(dx / L); // periodic minimum image
      double dy = b.disks[i].y - b.disks[j].y;
      CHECK(std::hypot(dx, dy) >= b.disks[i].r + b.disks[j].r);
    }
  // Against the faces: every disk node lies strictly between the two faces.
  const auto& m = b.mesh;
  auto face_y = [&](const char* set, double x) {
    const auto& f = m.node_sets.at(set);
    x -= L * std::floor(x / L);
    for (std::size_t k = 0; k + 1 < f.size(); ++k) {
      double x0 = m.x[f[k]], x1 = m.x[f[k + 1]];
      if (x >= x0 && x <= x1) return m.y[f[k]] + (m.y[f[k + 1]] - m.y[f[k]]) * (x - x0) / (x1 - x0);
    }
    return double(NAN);
  };
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    if (m.particle[t] < 0) continue;
    for (int k = 0; k < 3; ++k) {
      int v = m.tri[3 * t + k];
      CHECK(m.y[v] > face_y("face_lower", m.x[v]));
      CHECK(m.y[v] < face_y("face_upper", m.x[v]));
    }
  }
}

TEST_CASE("sensor nodes sit at the requested positions, in order, on both faces", "[mesh]") {
  const auto& s = tiny();
  const auto& m = tiny_mesh().mesh;
  for (const char* side : {"sensors_top", "sensors_bottom"}) {
    const auto& ids = m.node_sets.at(side);
    REQUIRE(int(ids.size()) == s.sensors.count);
    for (int n = 0; n < s.sensors.count; ++n) {
      double x = s.sensors.center + (n - 0.5 * (s.sensors.count - 1)) * s.sensors.spacing;
      CHECK(m.x[ids[n]] == Approx(x).margin(1e-12));
    }
    // On the face: each sensor node is a node of the face polyline.
    const auto& face =
        m.node_sets.at(std::string(side) == "sensors_top" ? "face_upper" : "face_lower");
    for (int v : ids)
      CHECK(std::find(face.begin(), face.end(), v) != face.end());
  }
  // T above B
  CHECK(m.y[m.node_sets.at("sensors_top")[0]] > 0);
  CHECK(m.y[m.node_sets.at("sensors_bottom")[0]] < 0);
}

TEST_CASE("periodic nodes at x=0 and x=L match one to one", "[mesh]") {
  const auto& m = tiny_mesh().mesh;
  const double L = tiny().geometry.layer_length;
  REQUIRE(m.periodic_x);
  CHECK(m.period == L);
  REQUIRE(!m.periodic_pairs.empty());
  std::size_t left = 0, right = 0;
  std::vector<char> is_gouge_node(m.num_nodes(), 0);
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
    if (m.particle[t] >= 0)
      for (int k = 0; k < 3; ++k)
        is_gouge_node[m.tri[3 * t + k]] = 1;
  for (std::size_t v = 0; v < m.num_nodes(); ++v) {
    if (is_gouge_node[v]) continue;
    if (m.x[v] == 0) ++left;
    if (m.x[v] == L) ++right;
  }
  CHECK(left == m.periodic_pairs.size());
  CHECK(right == m.periodic_pairs.size());
  for (auto [a, b] : m.periodic_pairs) {
    CHECK(m.x[a] == L);
    CHECK(m.x[b] == 0);
    CHECK(m.y[a] == m.y[b]);
  }
}

TEST_CASE("MSH 4.1 round trip is exact", "[mesh][io]") {
  const auto& m = tiny_mesh().mesh;
  auto dir = tmpdir("roundtrip");
  std::filesystem::create_directories(dir);
  mesh::write_msh(m, dir + "/mesh.msh");
  auto r = mesh::read_msh(dir + "/mesh.msh");
  CHECK(r.x == m.x);
  CHECK(r.y == m.y);
  CHECK(r.tri == m.tri);
  CHECK(r.body == m.body);
  CHECK(r.particle == m.particle);
  REQUIRE(r.bodies.size() == m.bodies.size());
  for (std::size_t b = 0; b < m.bodies.size(); ++b) {
    CHECK(r.bodies[b].name == m.bodies[b].name);
    CHECK(r.bodies[b].kind == m.bodies[b].kind);
    CHECK(r.bodies[b].material == m.bodies[b].material);
  }
  CHECK(r.node_sets == m.node_sets);
  CHECK(r.periodic_x == m.periodic_x);
  CHECK(r.period == m.period);
  CHECK(r.periodic_pairs == m.periodic_pairs);
  CHECK(r.provenance.known());
  CHECK(r.provenance == m.provenance);
  std::filesystem::remove_all(dir);
}

TEST_CASE("the reader rejects broken files with file:line", "[mesh][io]") {
  auto dir = tmpdir("broken");
  std::filesystem::create_directories(dir);
  mesh::write_msh(tiny_mesh().mesh, dir + "/mesh.msh");
  std::string text = slurp(dir + "/mesh.msh");
  // Truncate in the middle of $Elements.
  std::ofstream(dir + "/cut.msh") << text.substr(0, text.find("$Elements") + 200);
  try {
    mesh::read_msh(dir + "/cut.msh");
    FAIL("no error");
  } catch (const std::runtime_error& e) {
    std::string msg = e.what();
    CHECK(msg.find("cut.msh:") != std::string::npos);
  }
  std::ofstream(dir + "/v2.msh") << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n";
  CHECK_THROWS_WITH(mesh::read_msh(dir + "/v2.msh"), Catch::Contains("MSH 4.1"));
  CHECK_THROWS_WITH(mesh::read_msh(dir + "/none.msh"), Catch::Contains("cannot open"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("the same scene and seed give identical files", "[mesh][determinism]") {
  auto d1 = tmpdir("det1"), d2 = tmpdir("det2");
  mesh::write_outputs(mesh::build_mesh(tiny()), d1);
  mesh::write_outputs(mesh::build_mesh(tiny()), d2);
  for (const char* f : {"mesh.msh", "mesh.vtu", "sensors.csv", "packing.csv"}) {
    INFO(f);
    CHECK(slurp(d1 + "/" + f) == slurp(d2 + "/" + f));
    CHECK(!slurp(d1 + "/" + f).empty());
  }
  // No temporary files are left behind.
  for (auto& e : std::filesystem::directory_iterator(d1))
    CHECK(e.path().extension() != ".tmp");
  std::filesystem::remove_all(d1);
  std::filesystem::remove_all(d2);
}

TEST_CASE("another packing seed gives another packing", "[mesh][determinism]") {
  auto s = tiny();
  s.grains.seed += 1;
  auto b = mesh::build_mesh(s);
  const auto& a = tiny_mesh();
  bool differ = b.disks.size() != a.disks.size();
  for (std::size_t i = 0; !differ && i < a.disks.size(); ++i)
    differ = a.disks[i].x != b.disks[i].x || a.disks[i].y != b.disks[i].y;
  CHECK(differ);
}

TEST_CASE("verification bodies: structured rectangle and ring disk", "[mesh]") {
  auto s = scene::parse(R"(
kind = "bodies"
[materials.glass]
[[body]]
name = "plate"
shape = "rectangle"
material = "glass"
origin = [0.0, -0.01]
size = [0.04, 0.01]
cells = [8, 2]
[[body]]
name = "disk"
shape = "disk"
material = "glass"
center = [0.02, 0.005]
radius = 0.005
triangles = 384
pattern = "ring"
)",
                        "bodies.toml");
  auto b = mesh::build_mesh(s);
  const auto& m = b.mesh;
  CHECK(m.num_triangles() == 8 * 2 * 2 + 384);
  CHECK(mesh::quality(m).inverted == 0);
  CHECK(m.node_sets.at("plate.left").size() == 3);
  CHECK(m.node_sets.at("plate.top").size() == 9);
  for (int v : m.node_sets.at("plate.top"))
    CHECK(m.y[v] == 0.0);
  CHECK(m.node_sets.at("plate.all").size() == 9 * 3);
  REQUIRE(m.node_sets.at("disk.bottom").size() == 1);
  CHECK(m.y[m.node_sets.at("disk.bottom")[0]] == Approx(0.0).margin(1e-12));
  CHECK(m.node_sets.count("disk.center"));
  CHECK(m.bodies[1].kind == mesh::BodyKind::disk);
  // round trip keeps kinds and sets
  auto dir = tmpdir("bodies");
  std::filesystem::create_directories(dir);
  mesh::write_msh(m, dir + "/mesh.msh");
  auto r = mesh::read_msh(dir + "/mesh.msh");
  CHECK(r.node_sets == m.node_sets);
  CHECK(r.bodies[1].kind == mesh::BodyKind::disk);
  CHECK(r.bodies[0].kind == mesh::BodyKind::solid);
  CHECK(r.x == m.x);
  std::filesystem::remove_all(dir);
}

TEST_CASE("the demo scene packs to at least 0.80", "[mesh][packing]") {
  auto s = scene::load(std::string(GOUGE_SOURCE_DIR) + "/data/scenes/demo.toml");
  auto b = mesh::build_mesh(s);
  std::cout << "demo: " << b.report.disks << " disks, packing fraction "
            << b.report.packing_fraction << ", " << b.report.triangles << " triangles, "
            << b.report.nodes << " nodes\n";
  CHECK(b.report.packing_fraction >= 0.80);
  CHECK(b.report.min_clearance >= 0);
  CHECK(mesh::quality(b.mesh).inverted == 0);
}

namespace {

const char* two_bodies = R"(
kind = "bodies"
[materials.steel]
youngs_modulus = 2e11
[materials.rubber]
youngs_modulus = 1e7
[[body]]
name = "plate"
shape = "rectangle"
material = "steel"
origin = [0.0, -0.01]
size = [0.04, 0.01]
cells = [4, 2]
[[body]]
name = "ball"
shape = "disk"
material = "rubber"
center = [0.02, 0.005]
radius = 0.005
triangles = 24
velocity = [0.0, -1.0]
)";

} // namespace

TEST_CASE("bodies scene: the msh round trip keeps each body's name, kind and material",
          "[mesh][io]") {
  // `gouge run` into a directory that already holds the mesh reads it back;
  // the solver then finds each body's material by name, so it must survive.
  const auto s = scene::parse(two_bodies, "two_bodies.toml");
  const auto b = mesh::build_mesh(s);
  REQUIRE(b.mesh.bodies.size() == 2);
  CHECK(b.mesh.bodies[0].material == "steel");
  CHECK(b.mesh.bodies[1].material == "rubber");
  auto dir = tmpdir("bodies-materials");
  std::filesystem::create_directories(dir);
  mesh::write_msh(b.mesh, dir + "/mesh.msh");
  const auto r = mesh::read_msh(dir + "/mesh.msh");
  REQUIRE(r.bodies.size() == b.mesh.bodies.size());
  for (std::size_t i = 0; i < r.bodies.size(); ++i) {
    INFO("body " << i);
    CHECK(r.bodies[i].name == b.mesh.bodies[i].name);
    CHECK(r.bodies[i].kind == b.mesh.bodies[i].kind);
    CHECK(r.bodies[i].material == b.mesh.bodies[i].material);
  }
  CHECK(r.provenance == b.mesh.provenance);
  CHECK(mesh::mismatch(r.provenance, mesh::provenance(s)).empty());
  std::filesystem::remove_all(dir);
}

TEST_CASE("build_mesh records the scene's provenance", "[mesh][provenance]") {
  const auto& m = tiny_mesh().mesh;
  CHECK(m.provenance.mesher_version == mesh::mesher_version);
  CHECK(m.provenance.shape_key == mesh::shape_key(tiny()));
  CHECK(m.provenance.shape_hash == mesh::hash_hex(mesh::shape_hash(tiny())));
  CHECK(m.provenance == mesh::provenance(tiny()));
}

TEST_CASE("the shape hash follows the values that shape the mesh, and only those",
          "[mesh][provenance]") {
  const auto& t = tiny();
  const uint64_t h = mesh::shape_hash(t);
  auto differs = [&](auto edit) {
    scene::Scene s = t;
    edit(s);
    return mesh::shape_hash(s) != h;
  };
  // Each of these changes the mesh.
  CHECK(differs([](scene::Scene& s) { s.grains.seed += 1; }));
  CHECK(differs([](scene::Scene& s) { s.grains.d_small *= 1.01; }));
  CHECK(differs([](scene::Scene& s) { s.grains.triangles = 54; }));
  CHECK(differs([](scene::Scene& s) { s.geometry.layer_length *= 2; }));
  CHECK(differs([](scene::Scene& s) { s.geometry.roughness.amplitude *= 2; }));
  CHECK(differs([](scene::Scene& s) { s.geometry.periodic = !s.geometry.periodic; }));
  CHECK(differs([](scene::Scene& s) { s.geometry.grading *= 1.1; }));
  CHECK(differs([](scene::Scene& s) { s.sensors.count += 1; }));
  CHECK(differs([](scene::Scene& s) { s.sensors.farfield.push_back({1e-3, -3e-3}); }));
  // These do not: materials, drive, contact, run and output are the solver's.
  CHECK_FALSE(differs([](scene::Scene& s) { s.grain.youngs_modulus *= 2; }));
  CHECK_FALSE(differs([](scene::Scene& s) { s.drive.velocity *= 2; }));
  CHECK_FALSE(differs([](scene::Scene& s) { s.contact.penalty_factor *= 2; }));
  CHECK_FALSE(differs([](scene::Scene& s) { s.run.duration *= 2; }));
  CHECK_FALSE(differs([](scene::Scene& s) { s.run.mass_scaling *= 2; }));
  CHECK_FALSE(differs([](scene::Scene& s) { s.source = "elsewhere.toml"; }));
  scene::Scene s2 = t;
  s2.grains.seed = 4;
  CHECK(mesh::mismatch(mesh::provenance(t), mesh::provenance(s2)) == "grains.seed changed: 3 -> 4");

  const auto b = scene::parse(two_bodies, "two_bodies.toml");
  const uint64_t hb = mesh::shape_hash(b);
  auto body_differs = [&](auto edit) {
    scene::Scene s = b;
    edit(s);
    return mesh::shape_hash(s) != hb;
  };
  CHECK(body_differs([](scene::Scene& s) { s.bodies[1].radius *= 1.5; }));
  CHECK(body_differs([](scene::Scene& s) { s.bodies[1].material = "steel"; }));
  CHECK(body_differs([](scene::Scene& s) { s.bodies[0].cells[0] += 1; }));
  CHECK(body_differs([](scene::Scene& s) { std::swap(s.bodies[0], s.bodies[1]); }));
  CHECK_FALSE(body_differs([](scene::Scene& s) { s.bodies[1].velocity = {3.0, 0.0}; }));
  CHECK_FALSE(body_differs([](scene::Scene& s) { s.bodies[0].fixed = true; }));
  CHECK_FALSE(body_differs([](scene::Scene& s) { s.materials["steel"].density *= 2; }));
}

TEST_CASE("the shape key and hash of a fixed scene are pinned", "[mesh][provenance]") {
  // Defined on the text, so the same on every machine. This test fails when
  // the key text changes: then every existing mesh.msh is rebuilt by the next
  // `gouge run`, which is a change to say in the commit.
  const auto s = scene::parse(two_bodies, "two_bodies.toml");
  CHECK(mesh::shape_key(s) == "kind = \"bodies\"\n"
                              "body.count = 2\n"
                              "body[0].name = \"plate\"\n"
                              "body[0].shape = \"rectangle\"\n"
                              "body[0].material = \"steel\"\n"
                              "body[0].origin = [0, -0.01]\n"
                              "body[0].size = [0.04, 0.01]\n"
                              "body[0].cells = [4, 2]\n"
                              "body[1].name = \"ball\"\n"
                              "body[1].shape = \"disk\"\n"
                              "body[1].material = \"rubber\"\n"
                              "body[1].center = [0.02, 0.005]\n"
                              "body[1].radius = 0.005\n"
                              "body[1].triangles = 24\n"
                              "body[1].pattern = \"fan\"\n"
                              "body[1].rotation = 0\n");
  CHECK(mesh::hash_hex(mesh::shape_hash(s)) == mesh::hash_hex(mesh::fnv1a64(mesh::shape_key(s))));
  CHECK(mesh::hash_hex(mesh::shape_hash(s)) ==
        "346f5d9e8cfa8186"); // FNV-1a of the text above, also computed in Python
}
