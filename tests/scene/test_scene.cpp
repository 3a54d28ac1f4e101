// Unit tests of the scene format: defaults, every kind of bad input, and the
// agreement between the declarations and the shipped scenes.
#include "gouge/scene/scene.hpp"
#include "gouge/scene/schema.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>

using gouge::scene::parse;
using gouge::scene::SceneError;

namespace {
// The message of the SceneError that parsing `text` raises ("" if none).
std::string error_of(const std::string& text) {
  try {
    parse(text, "t.toml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}
} // namespace

TEST_CASE("an empty file gives the declared defaults", "[scene]") {
  auto s = gouge::scene::defaults();
  CHECK(s.kind == "gouge");
  CHECK(s.geometry.layer_thickness == 0.01);
  CHECK(s.grains.triangles == 24);
  CHECK(s.sensors.count == 80);
  CHECK(s.sensors.spacing == 0.24e-3);
  CHECK(s.drive.normal_stress == 28e3);
  CHECK(s.grain.youngs_modulus > 0);
  // interface size 0 resolves to the sensor spacing
  CHECK(s.geometry.interface_size == s.sensors.spacing);
  // the default sensor window lands on the interface grid
  double x0 = s.sensors.center - 0.5 * (s.sensors.count - 1) * s.sensors.spacing;
  CHECK(std::fabs(x0 / s.geometry.interface_size - std::round(x0 / s.geometry.interface_size)) <
        1e-9);
}

TEST_CASE("every parameter is declared with unit, default, range and help", "[scene]") {
  std::set<std::string> keys;
  for (auto& p : gouge::scene::parameters()) {
    INFO(p.key);
    CHECK(!p.unit.empty());
    CHECK(!p.def.empty());
    CHECK(!p.help.empty());
    CHECK(!p.kinds.empty());
    CHECK(keys.insert(p.key).second); // declared once
  }
  CHECK(keys.count("geometry.layer_length"));
  CHECK(keys.count("materials.NAME.poisson_ratio"));
  CHECK(keys.count("body[].radius"));
  CHECK(keys.count("load[].nodes"));
}

TEST_CASE("values are read in SI units and echoed in the resolved text", "[scene]") {
  auto s = parse(R"(
[geometry]
layer_length = 0.024
layer_thickness = 0.008
[materials.grain]
youngs_modulus = 2e9
[drive]
velocity = 1e-3
)");
  CHECK(s.geometry.layer_length == 0.024);
  CHECK(s.geometry.layer_thickness == 0.008);
  CHECK(s.grain.youngs_modulus == 2e9);
  CHECK(s.drive.velocity == 1e-3);
  CHECK(s.resolved_toml.find("layer_length = 0.024") != std::string::npos);
  CHECK(s.resolved_toml.find("[materials.grain]") != std::string::npos);
  // The resolved text is itself a valid scene that resolves to the same text.
  auto again = parse(s.resolved_toml, "resolved");
  CHECK(again.resolved_toml == s.resolved_toml);
}

TEST_CASE("TOML syntax errors are reported with file and line", "[scene][bad-input]") {
  auto msg = error_of("[geometry]\nlayer_length = = 3\n");
  CHECK(msg.find("t.toml:2") != std::string::npos);
  CHECK(msg.find("syntax") != std::string::npos);
}

TEST_CASE("unknown keys get a did-you-mean suggestion", "[scene][bad-input]") {
  auto msg = error_of("[geometry]\nlayer_lenght = 0.02\n");
  CHECK(msg.find("t.toml:2") != std::string::npos);
  CHECK(msg.find("unknown key") != std::string::npos);
  CHECK(msg.find("did you mean \"geometry.layer_length\"") != std::string::npos);
  auto msg2 = error_of("[grain]\ndiameter_small = 1e-3\n");
  CHECK(msg2.find("did you mean \"grains\"") != std::string::npos);
  auto msg3 = error_of("[materials.grian]\ndensity = 1000.0\n");
  CHECK(msg3.find("did you mean \"grain\"") != std::string::npos);
}

TEST_CASE("wrong types are rejected", "[scene][bad-input]") {
  auto msg = error_of("[geometry]\nlayer_length = \"long\"\n");
  CHECK(msg.find("geometry.layer_length") != std::string::npos);
  CHECK(msg.find("expected a number") != std::string::npos);
  CHECK(error_of("[sensors]\ncount = 2.5\n").find("expected an integer") != std::string::npos);
  CHECK(error_of("[geometry]\nperiodic = 1\n").find("expected true or false") != std::string::npos);
}

TEST_CASE("out-of-range values say what is allowed", "[scene][bad-input]") {
  auto neg = error_of("[geometry]\nlayer_length = -0.02\n");
  CHECK(neg.find("out of range") != std::string::npos);
  CHECK(neg.find("(0, 10]") != std::string::npos);
  auto nu = error_of("[materials.grain]\npoisson_ratio = 0.5\n");
  CHECK(nu.find("materials.grain.poisson_ratio") != std::string::npos);
  CHECK(nu.find("[0, 0.5)") != std::string::npos);
  auto thin = error_of("[geometry]\nlayer_thickness = 1.5e-3\n");
  CHECK(thin.find("thinner than the largest grain") != std::string::npos);
  auto many = error_of("[sensors]\ncount = 200\n");
  CHECK(many.find("do not fit") != std::string::npos);
  auto choice = error_of("[geometry.roughness]\nprofile = \"sinus\"\n");
  CHECK(choice.find("did you mean \"sinusoid\"") != std::string::npos);
  auto ring = error_of("[grains]\npattern = \"ring\"\ntriangles = 25\n");
  CHECK(ring.find("6 K^2") != std::string::npos);
  auto far = error_of("[sensors]\nfarfield = [[0.01, 0.0]]\n");
  CHECK(far.find("not inside a block") != std::string::npos);
  auto tips = error_of("[geometry.roughness]\nwavelength = 1.2e-3\n");
  CHECK(tips.find("tips are mesh nodes") != std::string::npos);
  auto periods = error_of("[geometry.roughness]\nwavelength = 2.16e-3\n");
  CHECK(periods.find("whole number of roughness periods") != std::string::npos);
  auto grid = error_of("[geometry]\nlayer_length = 0.0241\n");
  CHECK(grid.find("nearest valid length") != std::string::npos);
}

TEST_CASE("a missing file is a SceneError naming the path", "[scene][bad-input]") {
  try {
    gouge::scene::load("/nonexistent/scene.toml");
    FAIL("no error");
  } catch (const SceneError& e) {
    CHECK(std::string(e.what()).find("/nonexistent/scene.toml") != std::string::npos);
  }
}

TEST_CASE("bodies scenes list disks, rectangles, materials and loads", "[scene]") {
  auto s = parse(R"(
kind = "bodies"
gravity = [0.0, -9.81]
[materials.glass]
density = 2500.0
youngs_modulus = 7e10
poisson_ratio = 0.22
[[body]]
name = "disk"
shape = "disk"
material = "glass"
radius = 0.01
triangles = 384
pattern = "ring"
[[body]]
name = "plate"
shape = "rectangle"
material = "glass"
size = [0.1, 0.02]
cells = [50, 10]
fixed = true
[[load]]
nodes = "disk.top"
type = "force"
value = [0.0, -100.0]
)");
  REQUIRE(s.bodies.size() == 2);
  CHECK(s.bodies[0].triangles == 384);
  CHECK(s.bodies[1].cells[0] == 50);
  CHECK(s.bodies[1].fixed);
  CHECK(s.gravity[1] == -9.81);
  REQUIRE(s.loads.size() == 1);
  CHECK(s.loads[0].value[1] == -100.0);
  CHECK(s.material("glass").youngs_modulus == 7e10);
}

TEST_CASE("bodies scenes reject inconsistent entries", "[scene][bad-input]") {
  const std::string head = "kind = \"bodies\"\n[materials.glass]\ndensity = 2500.0\n";
  CHECK(error_of(head).find("at least one [[body]]") != std::string::npos);
  CHECK(error_of(head + "[[body]]\nname = \"a\"\nmaterial = \"glas\"\n")
            .find("did you mean \"glass\"") != std::string::npos);
  CHECK(error_of(
            head +
            "[[body]]\nname = \"a\"\nmaterial = \"glass\"\nshape = \"rectangle\"\nradius = 1.0\n")
            .find("does not apply") != std::string::npos);
  CHECK(
      error_of(head + "[[body]]\nname = \"a\"\nmaterial = \"glass\"\n[[load]]\nnodes = \"b.top\"\n")
          .find("no body named") != std::string::npos);
  CHECK(
      error_of(head + "[[body]]\nname = \"a\"\nmaterial = \"glass\"\n[[load]]\nnodes = \"a.tpo\"\n")
          .find("did you mean \"top\"") != std::string::npos);
  CHECK(error_of(head +
                 "[geometry]\nlayer_length = 0.02\n[[body]]\nname = \"a\"\nmaterial = \"glass\"\n")
            .find("only to kind = \"gouge\"") != std::string::npos);
  CHECK(error_of("[[body]]\nname = \"a\"\n").find("kind = \"bodies\"") != std::string::npos);
}

TEST_CASE("wave speeds: plane strain, and mass scaling multiplies the density", "[scene]") {
  gouge::scene::Material m;
  m.density = 2500;
  m.youngs_modulus = 1e9;
  m.poisson_ratio = 0.25;
  // nu = 1/4: lambda = mu = E / 2.5 = 4e8 Pa, so c_p = sqrt(3 mu / rho), c_s = sqrt(mu / rho).
  const auto w = gouge::scene::wave_speeds(m, 1);
  CHECK(w.cs == Approx(400.0).epsilon(1e-14));
  CHECK(w.cp == Approx(std::sqrt(3.0) * 400.0).epsilon(1e-14));
  // Four times the density: every wave at half the speed.
  const auto s = gouge::scene::wave_speeds(m, 4);
  CHECK(s.cs == Approx(200.0).epsilon(1e-14));
  CHECK(s.cp == Approx(std::sqrt(3.0) * 200.0).epsilon(1e-14));
  m.density = 0;
  CHECK(gouge::scene::wave_speeds(m, 1).cp == 0);
  CHECK(gouge::scene::wave_speeds(m, 1).cs == 0);
}
