// Unit tests of the mesh stage: the assembled gouge mesh (disks, sensors,
// periodicity, orientation), the MSH 4.1 round trip, determinism, and the
// meshes of verification bodies.
#include "gouge/mesh/build.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/mesh/outputs.hpp"
#include "gouge/mesh/quality.hpp"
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
