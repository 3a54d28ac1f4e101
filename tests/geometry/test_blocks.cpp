// Unit tests of the geometry stage: roughness profiles and the gmsh-meshed
// formation blocks (geometry/src/roughness.cpp, geometry/src/blocks.cpp).
// Small scenes only (L = T = 1 cm), so the whole file runs in a few seconds.
#include "gouge/geometry/blocks.hpp"
#include "gouge/geometry/roughness.hpp"

#include <catch2/catch.hpp>
#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <set>

using namespace gouge::geometry;
using Catch::Matchers::Contains;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A small periodic scene with sensors and one far-field point in each block.
// L / interface_size = 41.7 is not whole, so the face grid adjusts its spacing
// between the sensor window and the cell ends.
BlockParams small_scene() {
  BlockParams p;
  p.length = 0.01;
  p.layer_thickness = 0.004;
  p.block_thickness = 0.01;
  p.farfield_size = 2e-3;
  p.interface_size = 0.24e-3;
  p.sensor_count = 20;
  p.sensor_spacing = 0.24e-3;
  p.sensor_center = 0.005;
  p.periodic = true;
  p.rough_lower.profile = "sinusoid";
  p.rough_lower.amplitude = 0.2e-3;
  p.rough_lower.wavelength = 2.5e-3;
  p.rough_upper.profile = "self_affine";
  p.rough_upper.amplitude = 0.1e-3;
  p.rough_upper.wavelength = 1e-3;
  p.rough_upper.seed = 7;
  p.farfield_points = {{0.004, -0.008}, {0.006, 0.009}};
  return p;
}

double min_angle_deg(const BlockMesh& m) {
  double mn = 180.0;
  for (std::size_t t = 0; t < m.tri.size(); t += 3) {
    for (int k = 0; k < 3; ++k) {
      int a = m.tri[t + k], b = m.tri[t + (k + 1) % 3], c = m.tri[t + (k + 2) % 3];
      double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a];
      double vx = m.x[c] - m.x[a], vy = m.y[c] - m.y[a];
      mn = std::min(mn, std::atan2(std::abs(ux * vy - uy * vx), ux * vx + uy * vy) * 180.0 / kPi);
    }
  }
  return mn;
}

double signed_area(const BlockMesh& m, std::size_t t) {
  int a = m.tri[t], b = m.tri[t + 1], c = m.tri[t + 2];
  return 0.5 * ((m.x[b] - m.x[a]) * (m.y[c] - m.y[a]) - (m.x[c] - m.x[a]) * (m.y[b] - m.y[a]));
}

// Mean of h over [0, L] by the trapezoid rule on n intervals.
double mean_of(const Profile& h, double L, int n) {
  double s = 0.5 * (h(0.0) + h(L));
  for (int i = 1; i < n; ++i)
    s += h(L * i / n);
  return s / n;
}

// |Fourier coefficient| of h at harmonic j of L, from n uniform samples.
double mode_magnitude(const Profile& h, double L, int j, int n) {
  double c = 0, s = 0;
  for (int i = 0; i < n; ++i) {
    double x = L * i / n, v = h(x);
    c += v * std::cos(2 * kPi * j * x / L);
    s += v * std::sin(2 * kPi * j * x / L);
  }
  return 2.0 * std::hypot(c, s) / n;
}

const BlockMesh& small_mesh() {
  static const BlockMesh m = build_blocks(small_scene());
  return m;
}

} // namespace

// --- roughness -------------------------------------------------------------

TEST_CASE("roughness: flat profile and zero amplitude give h = 0 everywhere",
          "[geometry][roughness]") {
  RoughnessParams r;
  Profile flat(r, 0.01, true);
  r.profile = "sinusoid";
  r.amplitude = 0.0;
  Profile zero(r, 0.01, true);
  for (double x : {0.0, 0.0031, 0.01}) {
    CHECK(flat(x) == 0.0);
    CHECK(zero(x) == 0.0);
  }
  CHECK(flat.rms() == 0.0);
  CHECK(zero.peak() == 0.0);
  CHECK(zero.flat());
}

TEST_CASE("roughness: periodic sinusoid and sawtooth have zero mean, period dividing L, requested "
          "amplitude",
          "[geometry][roughness]") {
  const double L = 0.01, A = 0.2e-3;
  for (const char* kind : {"sinusoid", "sawtooth"}) {
    INFO(kind);
    RoughnessParams r;
    r.profile = kind;
    r.amplitude = A;
    r.wavelength = 2.7e-3; // L / 2.7e-3 = 3.7 -> rounded to 4 periods
    r.phase = 0.3e-3;
    Profile h(r, L, true);
    CHECK(h.wavelength() == Approx(L / 4).epsilon(1e-14));
    CHECK(h(L) == h(0.0)); // bitwise periodic
    CHECK(h(0.0013 + L) == Approx(h(0.0013)).margin(1e-18));
    CHECK(std::abs(mean_of(h, L, 20000)) < 1e-6 * A);
    CHECK(h.peak() == Approx(A).epsilon(1e-3));
    const double rms = std::string(kind) == "sinusoid" ? A / std::sqrt(2.0) : A / std::sqrt(3.0);
    CHECK(h.rms() == Approx(rms).epsilon(1e-3));
  }
}

TEST_CASE("roughness: non-periodic profiles keep their wavelength and still have zero mean",
          "[geometry][roughness]") {
  const double L = 0.01;
  for (const char* kind : {"sinusoid", "sawtooth"}) {
    INFO(kind);
    RoughnessParams r;
    r.profile = kind;
    r.amplitude = 0.1e-3;
    r.wavelength = 2.7e-3;
    r.phase = 0.4e-3;
    Profile h(r, L, false);
    CHECK(h.wavelength() == 2.7e-3);
    CHECK(std::abs(mean_of(h, L, 200000)) < 1e-8 * r.amplitude);
  }
}

TEST_CASE(
    "roughness: self-affine profile has zero mean, is periodic, matches rms and k^-(1+2H) spectrum",
    "[geometry][roughness]") {
  const double L = 0.02;
  RoughnessParams r;
  r.profile = "self_affine";
  r.amplitude = 0.05e-3;
  r.wavelength = 0.5e-3; // 40 harmonics
  r.hurst = 0.7;
  r.seed = 12345;
  Profile h(r, L, true);
  CHECK(h.wavelength() == Approx(L / 40).epsilon(1e-12));
  CHECK(h(L) == h(0.0));
  CHECK(h.rms() == Approx(r.amplitude).epsilon(1e-10));
  CHECK(std::abs(mean_of(h, L, 4000)) < 1e-12 * r.amplitude);
  // Independent rms measurement on another grid (exact for a trig polynomial).
  double s2 = 0;
  const int n = 1000;
  for (int i = 0; i < n; ++i)
    s2 += h(L * i / n) * h(L * i / n);
  CHECK(std::sqrt(s2 / n) == Approx(r.amplitude).epsilon(1e-10));
  // Power ~ k^-(1+2H): mode amplitude ratio a_1 / a_j = j^(1/2+H).
  const double a1 = mode_magnitude(h, L, 1, 1000), a40 = mode_magnitude(h, L, 40, 1000);
  CHECK(a1 / a40 == Approx(std::pow(40.0, 0.5 + r.hurst)).epsilon(1e-8));
  CHECK(mode_magnitude(h, L, 41, 1000) < 1e-12 * a1); // nothing shorter than `wavelength`
}

TEST_CASE("roughness: self-affine profile is reproducible for a seed and differs for another seed",
          "[geometry][roughness]") {
  RoughnessParams r;
  r.profile = "self_affine";
  r.amplitude = 0.1e-3;
  r.wavelength = 0.5e-3;
  r.seed = 3;
  Profile a(r, 0.01, true), b(r, 0.01, true);
  r.seed = 4;
  Profile c(r, 0.01, true);
  double max_diff = 0;
  for (int i = 0; i <= 100; ++i) {
    double x = 0.01 * i / 100;
    CHECK(a(x) == b(x));
    max_diff = std::max(max_diff, std::abs(a(x) - c(x)));
  }
  CHECK(max_diff > 0.1 * r.amplitude);
  // Pin the generator (splitmix64 phases): if this value moves, every stored
  // scene with a self-affine face silently changes.
  CHECK(a(0.0031) == Approx(1.1633412302293399e-4).epsilon(1e-12));
}

TEST_CASE("roughness: bad parameters throw with a message", "[geometry][roughness]") {
  RoughnessParams r;
  r.profile = "zigzag";
  CHECK_THROWS_WITH(Profile(r, 0.01, true), Contains("unknown profile"));
  r.profile = "self_affine";
  r.amplitude = 1e-4;
  r.hurst = 1.5;
  CHECK_THROWS_WITH(Profile(r, 0.01, true), Contains("hurst"));
  r.profile = "sinusoid";
  r.amplitude = -1;
  CHECK_THROWS_WITH(Profile(r, 0.01, true), Contains("amplitude"));
}

// --- blocks ------------------------------------------------------------------

TEST_CASE("blocks: all triangles are counter-clockwise with positive area and a sane minimum angle",
          "[geometry][blocks]") {
  const BlockMesh& m = small_mesh();
  REQUIRE(m.tri.size() % 3 == 0);
  REQUIRE(m.tri_block.size() == m.tri.size() / 3);
  REQUIRE(m.x.size() == m.y.size());
  double amin = 1e300;
  for (std::size_t t = 0; t < m.tri.size(); t += 3) {
    for (int k = 0; k < 3; ++k)
      REQUIRE((m.tri[t + k] >= 0 && std::size_t(m.tri[t + k]) < m.x.size()));
    amin = std::min(amin, signed_area(m, t));
  }
  CHECK(amin > 0.0);
  const double ang = min_angle_deg(m);
  std::cout << "[blocks] small scene: " << m.x.size() << " nodes, " << m.tri.size() / 3
            << " triangles, min angle " << ang << " deg\n";
  CHECK(ang > 20.0);
  // Each block's triangles stay on its side of the gouge mid-plane.
  for (std::size_t e = 0; e < m.tri_block.size(); ++e)
    for (int k = 0; k < 3; ++k)
      CHECK(((m.y[m.tri[3 * e + k]] > 0) == (m.tri_block[e] == 1)));
  // Every node belongs to a triangle (the renumbering is compact).
  std::vector<char> used(m.x.size(), 0);
  for (int v : m.tri)
    used[v] = 1;
  CHECK(std::count(used.begin(), used.end(), 0) == 0);
}

TEST_CASE(
    "blocks: sensor nodes sit exactly at the requested x on the profile, in order, on both faces",
    "[geometry][blocks]") {
  const BlockParams p = small_scene();
  const BlockMesh& m = small_mesh();
  const Profile hl(p.rough_lower, p.length, true), hu(p.rough_upper, p.length, true);
  REQUIRE(int(m.sensors_bottom.size()) == p.sensor_count);
  REQUIRE(int(m.sensors_top.size()) == p.sensor_count);
  for (int n = 0; n < p.sensor_count; ++n) {
    const double xs = p.sensor_center + (n - 0.5 * (p.sensor_count - 1)) * p.sensor_spacing;
    const int b = m.sensors_bottom[n], t = m.sensors_top[n];
    CHECK(std::abs(m.x[b] - xs) <= 1e-12);
    CHECK(std::abs(m.x[t] - xs) <= 1e-12);
    CHECK(m.y[b] == Approx(-0.5 * p.layer_thickness + hl(m.x[b])).margin(1e-15));
    CHECK(m.y[t] == Approx(0.5 * p.layer_thickness - hu(m.x[t])).margin(1e-15));
  }
  CHECK(std::is_sorted(m.sensors_bottom.begin(), m.sensors_bottom.end(),
                       [&](int a, int b) { return m.x[a] < m.x[b]; }));
}

TEST_CASE("blocks: sensors off the interface grid are still exact nodes (non-periodic cell)",
          "[geometry][blocks]") {
  BlockParams p = small_scene();
  p.periodic = false;
  p.sensor_spacing = 0.31e-3;
  p.sensor_center = 0.0047;
  p.sensor_count = 9;
  const BlockMesh m = build_blocks(p);
  CHECK(m.periodic.empty());
  for (int n = 0; n < p.sensor_count; ++n) {
    const double xs = p.sensor_center + (n - 0.5 * (p.sensor_count - 1)) * p.sensor_spacing;
    CHECK(std::abs(m.x[m.sensors_bottom[n]] - xs) <= 1e-12);
    CHECK(std::abs(m.x[m.sensors_top[n]] - xs) <= 1e-12);
  }
  CHECK(min_angle_deg(m) > 20.0);
}

TEST_CASE("blocks: each rough face is the polyline of its nodes, one mesh edge per segment",
          "[geometry][blocks]") {
  const BlockParams p = small_scene();
  const BlockMesh& m = small_mesh();
  std::map<std::pair<int, int>, int> edge_count;
  for (std::size_t t = 0; t < m.tri.size(); t += 3)
    for (int k = 0; k < 3; ++k) {
      int a = m.tri[t + k], b = m.tri[t + (k + 1) % 3];
      edge_count[{std::min(a, b), std::max(a, b)}]++;
    }
  const Profile hl(p.rough_lower, p.length, true), hu(p.rough_upper, p.length, true);
  for (int side = 0; side < 2; ++side) {
    const auto& f = side ? m.upper_face : m.lower_face;
    REQUIRE(f.size() >= 2);
    CHECK(m.x[f.front()] == 0.0);
    CHECK(m.x[f.back()] == p.length);
    for (std::size_t i = 0; i + 1 < f.size(); ++i) {
      CHECK(m.x[f[i + 1]] > m.x[f[i]]);
      const double dx = m.x[f[i + 1]] - m.x[f[i]];
      CHECK(dx == Approx(p.interface_size).epsilon(0.5)); // within [h/2, 3h/2]
      CHECK(edge_count[{std::min(f[i], f[i + 1]), std::max(f[i], f[i + 1])}] == 1);
    }
    for (int v : f) {
      const double y =
          side ? 0.5 * p.layer_thickness - hu(m.x[v]) : -0.5 * p.layer_thickness + hl(m.x[v]);
      CHECK(m.y[v] == y);
    }
  }
  // No block node lies inside the gap between the two face polylines.
  const auto& lf = m.lower_face;
  const auto& uf = m.upper_face;
  for (std::size_t v = 0; v < m.x.size(); ++v) {
    auto it =
        std::upper_bound(lf.begin(), lf.end(), m.x[v], [&](double x, int a) { return x < m.x[a]; });
    std::size_t i =
        std::min<std::size_t>(std::max<std::ptrdiff_t>(it - lf.begin() - 1, 0), lf.size() - 2);
    double t = (m.x[v] - m.x[lf[i]]) / (m.x[lf[i + 1]] - m.x[lf[i]]);
    double ylo = m.y[lf[i]] + t * (m.y[lf[i + 1]] - m.y[lf[i]]);
    double yhi = m.y[uf[i]] + t * (m.y[uf[i + 1]] - m.y[uf[i]]);
    CHECK_FALSE((m.y[v] > ylo + 1e-15 && m.y[v] < yhi - 1e-15));
  }
}

TEST_CASE("blocks: drive and load edges are the outer edges, ordered by x", "[geometry][blocks]") {
  const BlockParams p = small_scene();
  const BlockMesh& m = small_mesh();
  const double ytop = 0.5 * p.layer_thickness + p.block_thickness;
  for (int side = 0; side < 2; ++side) {
    const auto& e = side ? m.drive_edge : m.load_edge;
    REQUIRE(e.size() >= 3);
    CHECK(m.x[e.front()] == 0.0);
    CHECK(m.x[e.back()] == p.length);
    for (std::size_t i = 0; i < e.size(); ++i) {
      CHECK(m.y[e[i]] == (side ? ytop : -ytop));
      if (i) CHECK(m.x[e[i]] > m.x[e[i - 1]]);
    }
    // The outer size approaches farfield_size.
    const double dx = (m.x[e.back()] - m.x[e.front()]) / double(e.size() - 1);
    CHECK(dx == Approx(p.farfield_size).epsilon(0.35));
  }
}

TEST_CASE("blocks: periodic sides match node for node, shifted by exactly L",
          "[geometry][blocks]") {
  const BlockParams p = small_scene();
  const BlockMesh& m = small_mesh();
  REQUIRE(!m.periodic.empty());
  std::set<int> partners_left, partners_right;
  for (auto [r, l] : m.periodic) {
    CHECK(m.x[r] == p.length);
    CHECK(m.x[l] == 0.0);
    CHECK(m.x[r] - m.x[l] == p.length);
    CHECK(m.y[r] == m.y[l]);
    partners_right.insert(r);
    partners_left.insert(l);
  }
  CHECK(partners_left.size() == m.periodic.size());
  CHECK(partners_right.size() == m.periodic.size());
  for (std::size_t v = 0; v < m.x.size(); ++v) {
    if (m.x[v] == 0.0) CHECK(partners_left.count(int(v)) == 1);
    if (m.x[v] == p.length) CHECK(partners_right.count(int(v)) == 1);
  }
}

TEST_CASE("blocks: two builds give bitwise identical meshes", "[geometry][blocks]") {
  const BlockMesh& a = small_mesh();
  const BlockMesh b = build_blocks(small_scene());
  CHECK(a.x == b.x);
  CHECK(a.y == b.y);
  CHECK(a.tri == b.tri);
  CHECK(a.tri_block == b.tri_block);
  CHECK(a.drive_edge == b.drive_edge);
  CHECK(a.load_edge == b.load_edge);
  CHECK(a.lower_face == b.lower_face);
  CHECK(a.upper_face == b.upper_face);
  CHECK(a.sensors_bottom == b.sensors_bottom);
  CHECK(a.sensors_top == b.sensors_top);
  CHECK(a.farfield == b.farfield);
  CHECK(a.farfield_h == b.farfield_h);
  CHECK(a.periodic == b.periodic);
}

TEST_CASE("blocks: far-field points are embedded exactly as nodes with their local size",
          "[geometry][blocks]") {
  const BlockParams p = small_scene();
  const BlockMesh& m = small_mesh();
  REQUIRE(m.farfield.size() == p.farfield_points.size());
  REQUIRE(m.farfield_h.size() == p.farfield_points.size());
  for (std::size_t k = 0; k < m.farfield.size(); ++k) {
    CHECK(m.x[m.farfield[k]] == p.farfield_points[k][0]);
    CHECK(m.y[m.farfield[k]] == p.farfield_points[k][1]);
    CHECK(m.farfield_h[k] > p.interface_size);
    CHECK(m.farfield_h[k] < 1.5 * p.farfield_size);
  }
}

TEST_CASE("blocks: flat faces and sawtooth faces mesh too", "[geometry][blocks]") {
  BlockParams p = small_scene();
  p.rough_lower = RoughnessParams{};
  p.rough_upper.profile = "sawtooth";
  p.rough_upper.amplitude = 0.3e-3;
  p.rough_upper.wavelength = 1.2e-3;
  const BlockMesh m = build_blocks(p);
  for (int v : m.lower_face)
    CHECK(m.y[v] == -0.5 * p.layer_thickness);
  for (std::size_t t = 0; t < m.tri.size(); t += 3)
    CHECK(signed_area(m, t) > 0);
  CHECK(min_angle_deg(m) > 20.0);
}

TEST_CASE("blocks: impossible geometry and bad input throw with a clear message",
          "[geometry][blocks]") {
  auto base = [] {
    BlockParams p = small_scene();
    p.farfield_points.clear();
    return p;
  };
  BlockParams p = base();
  p.interface_size = 0;
  CHECK_THROWS_WITH(build_blocks(p), Contains("interface_size must be > 0"));
  p = base();
  p.block_thickness = -1;
  CHECK_THROWS_WITH(build_blocks(p), Contains("block_thickness must be > 0"));
  p = base();
  p.farfield_size = 1e-4;
  CHECK_THROWS_WITH(build_blocks(p), Contains("farfield_size"));
  p = base();
  p.sensor_center = 0.0095;
  CHECK_THROWS_WITH(build_blocks(p), Contains("sensor window"));
  p = base();
  p.rough_lower.amplitude = 1.5e-3; // crests of 1.5 mm and 3 mm in a 4 mm gap
  p.rough_upper.profile = "sinusoid";
  p.rough_upper.amplitude = 3e-3;
  p.rough_upper.wavelength = 2.5e-3;
  CHECK_THROWS_WITH(build_blocks(p), Contains("touch or overlap"));
  p = base();
  p.block_thickness = 0.3e-3;
  CHECK_THROWS_WITH(build_blocks(p), Contains("less than 2x its profile peak"));
  p = base();
  p.rough_lower.wavelength = 0.3e-3;
  CHECK_THROWS_WITH(build_blocks(p), Contains("cannot resolve"));
  p = base();
  p.farfield_points = {{0.005, 0.0}};
  CHECK_THROWS_WITH(build_blocks(p), Contains("lies in the gouge layer"));
  p = base();
  p.farfield_points = {{0.005, -0.0115}};
  CHECK_THROWS_WITH(build_blocks(p), Contains("too close to a block edge"));
  p = base();
  p.farfield_points = {{0.0002, -0.008}};
  CHECK_THROWS_WITH(build_blocks(p), Contains("farfield point 0 (0.0002, -0.008)"));
  p = base();
  p.farfield_points = {{0.02, -0.008}};
  CHECK_THROWS_WITH(build_blocks(p), Contains("outside 0 < x < L"));
  p = base();
  p.farfield_points = {{0.005, -0.02}};
  CHECK_THROWS_WITH(build_blocks(p), Contains("below the lower block"));
}

TEST_CASE("blocks: a caller that already initialized gmsh keeps its session and options",
          "[geometry][blocks]") {
  gmsh::initialize();
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::option::setNumber("Mesh.Algorithm", 1);
  const BlockMesh m = build_blocks(small_scene());
  CHECK(!m.tri.empty());
  std::vector<std::string> models;
  gmsh::model::list(models);
  CHECK(!models.empty()); // still initialized, our model removed
  CHECK(std::find(models.begin(), models.end(), "gouge_blocks") == models.end());
  double alg = 0;
  gmsh::option::getNumber("Mesh.Algorithm", alg);
  CHECK(alg == 1);
  gmsh::finalize();
  // And a build after the caller finalized still works (it initializes again).
  CHECK(build_blocks(small_scene()).x == m.x);
}
