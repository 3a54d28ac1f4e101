// Unit tests: disk triangulation (disk.cpp) and the jammed disk packing
// (packing.cpp). Packings are checked here by brute force, independently of the
// packer's own neighbour search and its reported min_clearance.
#include "gouge/geometry/disk.hpp"
#include "gouge/geometry/packing.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

using namespace gouge::geometry;

namespace {

constexpr double kPi = 3.14159265358979323846;

double tri_area(const DiskMesh& m, size_t t) {
  const int a = m.tri[3 * t], b = m.tri[3 * t + 1], c = m.tri[3 * t + 2];
  return 0.5 * ((m.x[b] - m.x[a]) * (m.y[c] - m.y[a]) - (m.y[b] - m.y[a]) * (m.x[c] - m.x[a]));
}

// Shoelace about the first node: absolute coordinates would cancel digits.
double polygon_area(const DiskMesh& m) {
  double a = 0;
  const size_t n = m.boundary.size();
  const double ox = m.x[0], oy = m.y[0];
  for (size_t i = 0; i < n; ++i) {
    const int p = m.boundary[i], q = m.boundary[(i + 1) % n];
    a += 0.5 * ((m.x[p] - ox) * (m.y[q] - oy) - (m.x[q] - ox) * (m.y[p] - oy));
  }
  return a;
}

double min_angle_deg(const DiskMesh& m) {
  double best = 180;
  for (size_t t = 0; t < m.tri.size() / 3; ++t)
    for (int k = 0; k < 3; ++k) {
      const int a = m.tri[3 * t + k], b = m.tri[3 * t + (k + 1) % 3],
                c = m.tri[3 * t + (k + 2) % 3];
      const double ux = m.x[b] - m.x[a], uy = m.y[b] - m.y[a], vx = m.x[c] - m.x[a],
                   vy = m.y[c] - m.y[a];
      const double cosang = (ux * vx + uy * vy) / std::hypot(ux, uy) / std::hypot(vx, vy);
      best = std::min(best, std::acos(std::clamp(cosang, -1.0, 1.0)) * 180 / kPi);
    }
  return best;
}

// Checks a mesh: n CCW triangles that tile the boundary polygon, boundary CCW
// on the circle.
void check_mesh(const DiskMesh& m, int n, double cx, double cy, double r) {
  REQUIRE(m.tri.size() == 3 * static_cast<size_t>(n));
  double sum = 0;
  for (size_t t = 0; t < m.tri.size() / 3; ++t) {
    const double a = tri_area(m, t);
    REQUIRE(a > 0);
    sum += a;
  }
  const double poly = polygon_area(m);
  REQUIRE(poly > 0); // boundary listed CCW
  CHECK(sum == Approx(poly).epsilon(1e-12));
  // Each triangle edge is either shared by exactly two triangles or a boundary
  // edge, so the triangles neither overlap nor leave holes.
  std::vector<std::pair<int, int>> edges;
  for (size_t t = 0; t < m.tri.size() / 3; ++t)
    for (int k = 0; k < 3; ++k)
      edges.emplace_back(m.tri[3 * t + k], m.tri[3 * t + (k + 1) % 3]);
  for (auto [a, b] : edges) {
    const bool twin = std::count(edges.begin(), edges.end(), std::make_pair(b, a)) == 1;
    const auto it = std::find(m.boundary.begin(), m.boundary.end(), a);
    const bool on_boundary = it != m.boundary.end() &&
                             m.boundary[(it - m.boundary.begin() + 1) % m.boundary.size()] == b;
    CHECK((twin != on_boundary));
  }
  for (int b : m.boundary)
    CHECK(std::hypot(m.x[b] - cx, m.y[b] - cy) == Approx(r).epsilon(1e-12));
}

// Flat faces at y = -H/2 and +H/2, sampled at `samples` points.
PackingParams flat_layer(double L, double H, bool periodic, uint64_t seed) {
  PackingParams p;
  p.length = L;
  p.periodic = periodic;
  p.seed = seed;
  p.nominal_area = L * H;
  const int m = 20;
  for (int i = 0; i <= m; ++i) {
    p.lower_x.push_back(L * i / m);
    p.upper_x.push_back(L * i / m);
    p.lower_y.push_back(-H / 2);
    p.upper_y.push_back(H / 2);
  }
  return p;
}

// Faces with a profile h(x) into the gap: y = -H/2 + h, y = H/2 - h(x + shift).
template <class F>
PackingParams rough_layer(double L, double H, bool periodic, uint64_t seed, int samples, F h) {
  PackingParams p = flat_layer(L, H, periodic, seed);
  p.lower_x.clear();
  p.lower_y.clear();
  p.upper_x.clear();
  p.upper_y.clear();
  for (int i = 0; i <= samples; ++i) {
    const double x = L * i / samples;
    p.lower_x.push_back(x);
    p.lower_y.push_back(-H / 2 + h(x));
    p.upper_x.push_back(x);
    p.upper_y.push_back(H / 2 - h(std::fmod(x + 0.3 * L, L)));
  }
  return p;
}

double seg_dist(double px, double py, double ax, double ay, double bx, double by) {
  const double ex = bx - ax, ey = by - ay;
  const double t = std::clamp(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0);
  return std::hypot(px - ax - t * ex, py - ay - t * ey);
}

double interp(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  const size_t i = std::min<size_t>(
      std::max<size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin(), 1), xs.size() - 1);
  return ys[i - 1] + (x - xs[i - 1]) / (xs[i] - xs[i - 1]) * (ys[i] - ys[i - 1]);
}

// O(N^2) check of every requirement on a pack; returns the smallest clearance.
double brute_force_clearance(const PackingParams& p, const PackingResult& res) {
  double minc = std::numeric_limits<double>::infinity();
  const auto& d = res.disks;
  const double L = p.length;
  for (size_t i = 0; i < d.size(); ++i) {
    if (p.periodic) {
      CHECK(d[i].x >= 0);
      CHECK(d[i].x < L);
    } else {
      minc = std::min({minc, d[i].x - d[i].r, L - d[i].x - d[i].r});
    }
    for (size_t j = i + 1; j < d.size(); ++j) {
      double dx = d[j].x - d[i].x;
      if (p.periodic) dx -= L * std::round(dx / L); // minimum image
      minc = std::min(minc, std::hypot(dx, d[j].y - d[i].y) - d[i].r - d[j].r);
    }
    // Centre on the gap side of both faces, and clear of every segment (and of
    // its periodic images).
    CHECK(d[i].y > interp(p.lower_x, p.lower_y, d[i].x));
    CHECK(d[i].y < interp(p.upper_x, p.upper_y, d[i].x));
    for (const auto* f : {&p.lower_x, &p.upper_x}) {
      const auto& fy = (f == &p.lower_x) ? p.lower_y : p.upper_y;
      for (size_t s = 0; s + 1 < f->size(); ++s)
        for (double sh : p.periodic ? std::vector<double>{-L, 0.0, L} : std::vector<double>{0.0})
          minc = std::min(
              minc,
              seg_dist(d[i].x, d[i].y, (*f)[s] + sh, fy[s], (*f)[s + 1] + sh, fy[s + 1]) - d[i].r);
    }
  }
  return minc;
}

} // namespace

TEST_CASE("fan disks: exactly N CCW triangles that tile the N-gon", "[disk]") {
  for (int n : {12, 24, 48}) {
    CAPTURE(n);
    REQUIRE(check_disk_pattern(DiskPattern::fan, n).empty());
    const DiskMesh m = mesh_disk(0.3, -0.2, 0.7e-3, n, DiskPattern::fan, 0.1);
    check_mesh(m, n, 0.3, -0.2, 0.7e-3);
    CHECK(m.boundary.size() == static_cast<size_t>(n));
    CHECK(m.x.size() == static_cast<size_t>(n + 1));
    CHECK(m.center == 0);
    CHECK(disk_boundary_nodes(DiskPattern::fan, n) == n);
  }
}

TEST_CASE("ring disks: exactly 6K^2 CCW triangles, tiled, min angle above 20 deg", "[disk]") {
  for (int n : {24, 54, 96, 384}) {
    CAPTURE(n);
    REQUIRE(check_disk_pattern(DiskPattern::ring, n).empty());
    const DiskMesh m = mesh_disk(1.0, 2.0, 0.8e-3, n, DiskPattern::ring, 0.37);
    check_mesh(m, n, 1.0, 2.0, 0.8e-3);
    const int K = static_cast<int>(std::lround(std::sqrt(n / 6.0)));
    CHECK(m.boundary.size() == static_cast<size_t>(6 * K));
    CHECK(m.x.size() == static_cast<size_t>(1 + 3 * K * (K + 1)));
    const double ang = min_angle_deg(m);
    WARN("ring " << n << " triangles: minimum angle " << ang << " deg");
    CHECK(ang > 20.0);
  }
}

TEST_CASE("check_disk_pattern rejects ring 25 and small fans with a sentence", "[disk]") {
  const std::string why = check_disk_pattern(DiskPattern::ring, 25);
  CHECK_FALSE(why.empty());
  CHECK(why.find("24, 54, 96") != std::string::npos);
  CHECK(why.find("25") != std::string::npos);
  CHECK_FALSE(check_disk_pattern(DiskPattern::fan, 5).empty());
  CHECK_THROWS_AS(mesh_disk(0, 0, 1, 25, DiskPattern::ring), std::invalid_argument);
  CHECK_THROWS_AS(mesh_disk(0, 0, 1, 4, DiskPattern::fan), std::invalid_argument);
}

TEST_CASE("polygon area ratio is (m/2pi) sin(2pi/m) and matches the mesh", "[disk]") {
  CHECK(disk_polygon_area_ratio(DiskPattern::fan, 24) ==
        Approx(24 / (2 * kPi) * std::sin(2 * kPi / 24)));
  CHECK(disk_polygon_area_ratio(DiskPattern::ring, 96) ==
        Approx(24 / (2 * kPi) * std::sin(2 * kPi / 24)));
  for (auto [pat, n] : {std::pair{DiskPattern::fan, 24}, {DiskPattern::ring, 150}}) {
    const DiskMesh m = mesh_disk(0, 0, 2.0, n, pat);
    CHECK(polygon_area(m) / (kPi * 4.0) == Approx(disk_polygon_area_ratio(pat, n)).epsilon(1e-12));
  }
}

TEST_CASE("rotation turns the disk pattern about its centre", "[disk]") {
  const double rot = 0.2;
  const DiskMesh a = mesh_disk(1, 1, 1, 24, DiskPattern::fan, 0.0);
  const DiskMesh b = mesh_disk(1, 1, 1, 24, DiskPattern::fan, rot);
  CHECK(std::atan2(b.y[b.boundary[0]] - 1, b.x[b.boundary[0]] - 1) -
            std::atan2(a.y[a.boundary[0]] - 1, a.x[a.boundary[0]] - 1) ==
        Approx(rot));
  const DiskMesh c = mesh_disk(0, 0, 1, 54, DiskPattern::ring, 0.0);
  const DiskMesh d = mesh_disk(0, 0, 1, 54, DiskPattern::ring, rot);
  for (size_t i = 0; i < c.x.size(); ++i) {
    CHECK(d.x[i] == Approx(c.x[i] * std::cos(rot) - c.y[i] * std::sin(rot)).margin(1e-12));
    CHECK(d.y[i] == Approx(c.x[i] * std::sin(rot) + c.y[i] * std::cos(rot)).margin(1e-12));
  }
}

TEST_CASE("packing on flat periodic faces: no overlaps, inside, fraction >= 0.80 for 24-gons",
          "[packing]") {
  const PackingParams p = flat_layer(0.02, 0.01, true, 1);
  const PackingResult res = pack_disks(p);
  REQUIRE(res.disks.size() > 50);
  const double minc = brute_force_clearance(p, res);
  CHECK(minc >= p.gap * (1 - 1e-9));
  CHECK(res.min_clearance >= p.gap * (1 - 1e-9));
  CHECK(res.min_clearance == Approx(minc).epsilon(1e-9)); // the packer's O(N) measure agrees
  double area = 0;
  for (const auto& d : res.disks)
    area += kPi * d.r * d.r;
  CHECK(res.disk_fraction == Approx(area / p.nominal_area));
  CHECK(res.polygon_fraction ==
        Approx(res.disk_fraction * disk_polygon_area_ratio(DiskPattern::fan, 24)));
  WARN("L = 0.02 m, H = 0.01 m periodic: " << res.disks.size() << " disks, disk fraction "
                                           << res.disk_fraction << ", 24-gon fraction "
                                           << res.polygon_fraction);
  CHECK(res.polygon_fraction >= 0.80);
  // Sorted by x, then y.
  CHECK(std::is_sorted(res.disks.begin(), res.disks.end(), [](const Disk& a, const Disk& b) {
    return a.x != b.x ? a.x < b.x : a.y < b.y;
  }));
}

TEST_CASE("packing between sinusoidal periodic faces respects faces and minimum image",
          "[packing]") {
  const double L = 0.02, H = 0.01;
  // Four 5 mm wavelengths, amplitude 0.4 mm, upper face out of phase.
  const PackingParams p = rough_layer(
      L, H, true, 3, 200, [&](double x) { return 0.4e-3 * std::sin(2 * kPi * x / (L / 4)); });
  const PackingResult res = pack_disks(p);
  REQUIRE(res.disks.size() > 50);
  const double minc = brute_force_clearance(p, res);
  CHECK(minc >= p.gap * (1 - 1e-9));
  CHECK(res.min_clearance >= p.gap * (1 - 1e-9));
  // Some disks sit across the periodic seam: the minimum image was needed.
  bool seam = false;
  for (const auto& d : res.disks)
    seam |= (d.x < d.r || d.x > L - d.r);
  CHECK(seam);
}

TEST_CASE("packing between sawtooth faces with walls stays inside the walls", "[packing]") {
  // Asymmetric teeth: rise over 80 % of each 2.5 mm period, fall over 20 %.
  const double L = 0.02, H = 0.01, lambda = 2.5e-3, amp = 0.5e-3;
  PackingParams p = flat_layer(L, H, false, 4);
  p.lower_x.clear();
  p.lower_y.clear();
  p.upper_x.clear();
  p.upper_y.clear();
  for (int k = 0; k < 8; ++k) {
    for (double u : {0.0, 0.8}) {
      const double x = (k + u) * lambda, h = u == 0.0 ? -amp : amp;
      p.lower_x.push_back(x);
      p.lower_y.push_back(-H / 2 + h);
      p.upper_x.push_back(x);
      p.upper_y.push_back(H / 2 + h); // same teeth: the gap thickness stays H
    }
  }
  for (auto* v : {&p.lower_x, &p.upper_x})
    v->push_back(L);
  p.lower_y.push_back(-H / 2 - amp);
  p.upper_y.push_back(H / 2 - amp);
  const PackingResult res = pack_disks(p);
  REQUIRE(res.disks.size() > 50);
  const double minc = brute_force_clearance(p, res); // includes x - r and L - x - r
  CHECK(minc >= p.gap * (1 - 1e-9));
  for (const auto& d : res.disks) {
    CHECK(d.x - d.r >= p.gap * (1 - 1e-9));
    CHECK(d.x + d.r <= L - p.gap * (1 - 1e-9));
  }
}

TEST_CASE("packing is bitwise deterministic for a seed and differs for another seed", "[packing]") {
  const PackingParams p = flat_layer(0.015, 0.008, true, 7);
  const PackingResult a = pack_disks(p), b = pack_disks(p);
  REQUIRE(a.disks.size() == b.disks.size());
  // The object representation is the point here: bitwise identity, not equal values.
  // NOLINTBEGIN(bugprone-suspicious-memory-comparison)
  CHECK(std::memcmp(a.disks.data(), b.disks.data(), a.disks.size() * sizeof(Disk)) == 0);
  CHECK(std::memcmp(&a.disk_fraction, &b.disk_fraction, sizeof(double)) == 0);
  CHECK(std::memcmp(&a.min_clearance, &b.min_clearance, sizeof(double)) == 0);
  // NOLINTEND(bugprone-suspicious-memory-comparison)
  PackingParams q = p;
  q.seed = 8;
  const PackingResult c = pack_disks(q);
  const bool same = c.disks.size() == a.disks.size() &&
                    std::memcmp(a.disks.data(), c.disks.data(), a.disks.size() * sizeof(Disk)) == 0;
  CHECK_FALSE(same);
}

TEST_CASE("packing respects the small:large number ratio", "[packing]") {
  for (double ratio : {1.0, 2.0, 0.5}) {
    CAPTURE(ratio);
    PackingParams p = flat_layer(0.02, 0.008, true, 11);
    p.number_ratio = ratio;
    const PackingResult res = pack_disks(p);
    int ns = 0, nl = 0;
    for (const auto& d : res.disks)
      (std::abs(d.r - 0.6e-3) < 1e-12 ? ns : nl)++;
    REQUIRE(ns + nl == static_cast<int>(res.disks.size()));
    CHECK(std::abs(ns - ratio * nl) <= ratio + 1.0); // within one disk of each size
    CHECK(brute_force_clearance(p, res) >= p.gap * (1 - 1e-9));
  }
}

TEST_CASE("packing rejects bad input with a message", "[packing]") {
  // A gap thinner than the largest grain.
  PackingParams thin = flat_layer(0.02, 1.5e-3, true, 1);
  try {
    pack_disks(thin);
    FAIL("no exception for a 1.5 mm gap");
  } catch (const std::runtime_error& e) {
    CHECK(std::string(e.what()).find("thinner than the largest grain") != std::string::npos);
  }
  PackingParams p = flat_layer(0.02, 0.01, true, 1);
  std::swap(p.lower_x[3], p.lower_x[4]); // not ascending
  CHECK_THROWS_WITH(pack_disks(p), Catch::Contains("ascending"));
  p = flat_layer(0.02, 0.01, true, 1);
  p.upper_x.back() = 0.0195; // does not cover [0, L]
  CHECK_THROWS_WITH(pack_disks(p), Catch::Contains("cover"));
  p = flat_layer(0.02, 0.01, true, 1);
  p.d_large = 1.0e-3; // smaller than d_small
  CHECK_THROWS_AS(pack_disks(p), std::invalid_argument);
  p = flat_layer(0.02, 0.01, true, 1);
  p.number_ratio = -1;
  CHECK_THROWS_AS(pack_disks(p), std::invalid_argument);
}
