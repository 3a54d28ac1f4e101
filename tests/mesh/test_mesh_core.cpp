// Unit tests of the light mesh library (gouge_mesh_core) on its own: this
// executable links nothing else, so it also checks that the Mesh type, the
// mesh.msh reader and writer and the provenance text need neither the scene
// nor the builders (gmsh, CGAL, VTK). Covered: the $GougeMesh section (each
// body's kind and material, the provenance) round trip, old files without it,
// damaged sections, the FNV-1a hash and the provenance comparison.
#include "gouge/mesh/io.hpp"
#include "gouge/mesh/provenance.hpp"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

using namespace gouge;

namespace {

// Two bodies: a unit square of two triangles, and a one-triangle "disk" made of
// particle 0. Material names with a quote and a space test the quoting.
mesh::Mesh small_mesh() {
  mesh::Mesh m;
  m.x = {0, 1, 1, 0, 2, 3, 2.5};
  m.y = {0, 0, 1, 1, 0, 0, 1};
  m.tri = {0, 1, 2, 0, 2, 3, 4, 5, 6};
  m.body = {0, 0, 1};
  m.particle = {-1, -1, 0};
  m.bodies = {{"plate", mesh::BodyKind::solid, "mild \"steel\""},
              {"ball", mesh::BodyKind::disk, "glass"}};
  m.node_sets["plate.left"] = {0, 3};
  m.node_sets["ball.top"] = {6};
  m.node_sets["plate.all"] = {0, 1, 2, 3};
  m.node_sets["ball.all"] = {4, 5, 6};
  m.provenance.mesher_version = 7;
  m.provenance.shape_key = "kind = \"bodies\"\nbody[0].radius = 0.001\n";
  m.provenance.shape_hash = mesh::hash_hex(mesh::fnv1a64(m.provenance.shape_key));
  return m;
}

std::string msh_text(const mesh::Mesh& m) {
  // (a name of this process's own: ctest -j runs each test case as a process
  // of its own, and two of them writing one name raced)
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("gouge-test-mesh-core-" + std::to_string(getpid()) + ".msh"))
                               .string();
  mesh::write_msh(m, path);
  std::stringstream ss;
  {
    std::ifstream in(path);
    ss << in.rdbuf();
  }
  std::filesystem::remove(path);
  return ss.str();
}

mesh::Mesh read_text(const std::string& text) {
  std::istringstream in(text);
  return mesh::read_msh(in, "edited.msh");
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto at = s.find(from);
  REQUIRE(at != std::string::npos);
  return s.replace(at, from.size(), to);
}

} // namespace

TEST_CASE("FNV-1a 64 matches the published test vectors", "[mesh][provenance]") {
  // Fowler-Noll-Vo reference values.
  CHECK(mesh::fnv1a64("") == 0xcbf29ce484222325ull);
  CHECK(mesh::fnv1a64("a") == 0xaf63dc4c8601ec8cull);
  CHECK(mesh::fnv1a64("foobar") == 0x85944171f73967e8ull);
  CHECK(mesh::hash_hex(0xaf63dc4c8601ec8cull) == "af63dc4c8601ec8c");
  CHECK(mesh::hash_hex(1) == "0000000000000001");
}

TEST_CASE("quote escapes what would break a line", "[mesh][provenance]") {
  CHECK(mesh::quote("glass") == "\"glass\"");
  CHECK(mesh::quote("a\"b\\c") == "\"a\\\"b\\\\c\"");
  CHECK(mesh::quote("x\ny\r\t\x01") == "\"x\\ny\\r\\t\\x01\"");
}

TEST_CASE("the msh round trip keeps each body's kind and material and the provenance",
          "[mesh][io][provenance]") {
  const mesh::Mesh m = small_mesh();
  const mesh::Mesh r = read_text(msh_text(m));
  CHECK(r.bodies == m.bodies);
  CHECK(r.provenance == m.provenance);
  CHECK(r.node_sets == m.node_sets);
  CHECK(r.tri == m.tri);
  CHECK(r.particle == m.particle);
}

TEST_CASE("a kind the names would not give survives the round trip", "[mesh][io]") {
  // Without $GougeMesh a body named "gouge" would read back as the gouge
  // layer with material "grain", and "plate" as kind solid: the section wins.
  mesh::Mesh m = small_mesh();
  m.bodies[0] = {"gouge", mesh::BodyKind::solid, "granite"};
  const mesh::Mesh r = read_text(msh_text(m));
  CHECK(r.bodies == m.bodies);
}

TEST_CASE("a file without $GougeMesh reads with inferred bodies and unknown provenance",
          "[mesh][io][provenance]") {
  const std::string text = msh_text(small_mesh());
  const auto a = text.find("$GougeMesh\n"), b = text.find("$EndGougeMesh\n");
  REQUIRE(a != std::string::npos);
  REQUIRE(b != std::string::npos);
  const std::string old = text.substr(0, a) + text.substr(b + 14);
  const mesh::Mesh r = read_text(old);
  CHECK_FALSE(r.provenance.known());
  REQUIRE(r.bodies.size() == 2);
  CHECK(r.bodies[0].kind == mesh::BodyKind::solid);
  CHECK(r.bodies[1].kind == mesh::BodyKind::disk); // from its particle entities
  CHECK(r.bodies[0].material.empty());             // not in the file: unknown
  CHECK_THAT(mesh::mismatch(r.provenance, small_mesh().provenance),
             Catch::Contains("records no provenance"));
  // A mesh written without provenance has the bodies but no provenance records.
  mesh::Mesh np = small_mesh();
  np.provenance = {};
  const std::string t2 = msh_text(np);
  CHECK(t2.find("shape_hash") == std::string::npos);
  const mesh::Mesh r2 = read_text(t2);
  CHECK(r2.bodies == np.bodies);
  CHECK_FALSE(r2.provenance.known());
}

TEST_CASE("a damaged $GougeMesh section is refused with a reason", "[mesh][io][provenance]") {
  const std::string text = msh_text(small_mesh());
  const std::string hash = small_mesh().provenance.shape_hash;
  // An edited key text no longer hashes to the recorded hash.
  CHECK_THROWS_WITH(read_text(replace(text, "radius = 0.001", "radius = 0.002")),
                    Catch::Contains("not the FNV-1a hash of its shape_key"));
  CHECK_THROWS_WITH(read_text(replace(text, "shape_hash " + hash, "shape_hash 12345")),
                    Catch::Contains("16 lowercase hexadecimal digits"));
  CHECK_THROWS_WITH(read_text(replace(text, "disk \"ball\"", "disk \"bowl\"")),
                    Catch::Contains("lists the bodies \"plate\", \"bowl\""));
  CHECK_THROWS_WITH(read_text(replace(text, "disk \"ball\"", "sphere \"ball\"")),
                    Catch::Contains("KIND one of formation, gouge, solid, disk"));
  CHECK_THROWS_WITH(read_text(replace(text, "mesher_version 7\n", "")),
                    Catch::Contains("part of the provenance"));
  CHECK_THROWS_WITH(read_text(replace(text, "mesher_version 7", "mesher_version 0")),
                    Catch::Contains("mesher_version must be 1 or more"));
  CHECK_THROWS_WITH(read_text(replace(text, "mesher_version 7", "meshed_by 7")),
                    Catch::Contains("unknown $GougeMesh record \"meshed_by\""));
  CHECK_THROWS_WITH(read_text(replace(text, "shape_key 2", "shape_key 99999999")),
                    Catch::Contains("edited.msh:"));
  // Cut inside the section: the reader runs out of lines.
  CHECK_THROWS_WITH(read_text(text.substr(0, text.find("shape_key 2") + 12)),
                    Catch::Contains("unexpected end of file"));
}

TEST_CASE("mismatch names the first differing key", "[mesh][provenance]") {
  auto prov = [](int v, const std::string& key) {
    mesh::Provenance p;
    p.mesher_version = v;
    p.shape_key = key;
    p.shape_hash = mesh::hash_hex(mesh::fnv1a64(key));
    return p;
  };
  const auto a = prov(1, "kind = \"gouge\"\ngrains.seed = 3\ngrains.triangles = 24\n");
  CHECK(mesh::mismatch(a, a).empty());
  CHECK(mesh::mismatch(a, prov(1, "kind = \"gouge\"\ngrains.seed = 4\ngrains.triangles = 24\n")) ==
        "grains.seed changed: 3 -> 4");
  CHECK(mesh::mismatch(a, prov(2, a.shape_key)) ==
        "it was built by mesher version 1, this gouge builds version 2");
  CHECK(mesh::mismatch(a, prov(1, "kind = \"gouge\"\ngrains.seed = 3\n")) ==
        "grains.triangles is gone (was 24)");
  CHECK(mesh::mismatch(prov(1, "kind = \"gouge\"\n"), a) == "grains.seed is new: 3");
  CHECK_THAT(mesh::mismatch(mesh::Provenance{}, a), Catch::Contains("records no provenance"));
}
