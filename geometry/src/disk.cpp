// Disk triangulation into constant-strain triangles.
//
// Gao et al. (PRL 2019) mesh every grain as a 24-triangle fan around a centre
// node; that is the "fan" pattern. The "ring" pattern refines a disk with
// concentric rings of 6k nodes (k = 1..K), the usual structured disk mesh of
// hexagonal type: it keeps triangles near-equilateral for any K, where a fan of
// many wedges degenerates into slivers (min angle 180/N deg).
#include "gouge/geometry/disk.hpp"

#include <cmath>
#include <stdexcept>

namespace gouge::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Number of rings K with 6 K^2 == n, or 0 when n is not of that form.
int ring_count(int n) {
  if (n < 6 || n % 6 != 0) return 0;
  const int k = static_cast<int>(std::lround(std::sqrt(n / 6.0)));
  return (6 * k * k == n) ? k : 0;
}

double orient(const DiskMesh& m, int32_t a, int32_t b, int32_t c) {
  return (m.x[b] - m.x[a]) * (m.y[c] - m.y[a]) - (m.y[b] - m.y[a]) * (m.x[c] - m.x[a]);
}

void push_ccw(DiskMesh& m, int32_t a, int32_t b, int32_t c) {
  // Every triangle is built CCW by construction; the check guards the
  // convention against future edits rather than fixing anything.
  if (orient(m, a, b, c) < 0) std::swap(b, c);
  m.tri.push_back(a);
  m.tri.push_back(b);
  m.tri.push_back(c);
}

} // namespace

std::string check_disk_pattern(DiskPattern pattern, int n) {
  if (pattern == DiskPattern::fan) {
    if (n >= 6) return "";
    return "a fan disk needs at least 6 triangles (got " + std::to_string(n) + ")";
  }
  if (ring_count(n) > 0) return "";
  return "a ring disk needs 6 K^2 triangles for K = 1, 2, 3, ...: 6, 24, 54, 96, "
         "150, 216, 294, 384, 486, 600, ... (got " +
         std::to_string(n) + ")";
}

int disk_boundary_nodes(DiskPattern pattern, int n) {
  const std::string why = check_disk_pattern(pattern, n);
  if (!why.empty()) throw std::invalid_argument(why);
  return pattern == DiskPattern::fan ? n : 6 * ring_count(n);
}

double disk_polygon_area_ratio(DiskPattern pattern, int n) {
  // Regular m-gon inscribed in a unit circle: (m/2) sin(2 pi/m), over pi.
  const double m = disk_boundary_nodes(pattern, n);
  return m / (2 * kPi) * std::sin(2 * kPi / m);
}

DiskMesh mesh_disk(double cx, double cy, double r, int n, DiskPattern pattern, double rotation) {
  const std::string why = check_disk_pattern(pattern, n);
  if (!why.empty()) throw std::invalid_argument(why);
  if (!(r > 0)) throw std::invalid_argument("disk radius must be positive");

  DiskMesh m;
  m.center = 0;
  m.x.push_back(cx);
  m.y.push_back(cy);

  if (pattern == DiskPattern::fan) {
    for (int i = 0; i < n; ++i) {
      const double a = rotation + 2 * kPi * i / n;
      m.x.push_back(cx + r * std::cos(a));
      m.y.push_back(cy + r * std::sin(a));
      m.boundary.push_back(1 + i);
    }
    m.tri.reserve(3 * static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
      push_ccw(m, 0, 1 + i, 1 + (i + 1) % n);
    return m;
  }

  // Ring k holds 6k nodes at radius k r / K. Odd rings are turned by half a
  // node spacing so that no spokes line up radially: the triangles between
  // rings then alternate in orientation like a hexagonal lattice, which keeps
  // the minimum angle above 30 deg for small K (measured in test_packing).
  const int K = ring_count(n);
  std::vector<int32_t> first(K + 1, 0);
  std::vector<double> start(K + 1, 0.0);
  for (int k = 1; k <= K; ++k) {
    first[k] = static_cast<int32_t>(m.x.size());
    const int nk = 6 * k;
    start[k] = rotation + (k % 2 ? 0.5 : 0.0) * 2 * kPi / nk;
    for (int j = 0; j < nk; ++j) {
      const double a = start[k] + 2 * kPi * j / nk;
      m.x.push_back(cx + r * k / K * std::cos(a));
      m.y.push_back(cy + r * k / K * std::sin(a));
    }
  }
  m.tri.reserve(3 * static_cast<size_t>(n));
  for (int j = 0; j < 6; ++j)
    push_ccw(m, 0, first[1] + j, first[1] + (j + 1) % 6);

  // Band between rings k-1 and k: merge the two sorted angle lists. Walking
  // CCW, each step advances whichever ring has the nearer next node, adding
  // one triangle; 6(k-1) + 6k steps close the band exactly.
  for (int k = 2; k <= K; ++k) {
    const int ni = 6 * (k - 1), no = 6 * k;
    const double si = start[k - 1], so = start[k];
    int i = 0, o = 0;
    while (i < ni || o < no) {
      const double ai = si + 2 * kPi * (i + 1) / ni; // angle of next inner node
      const double ao = so + 2 * kPi * (o + 1) / no; // angle of next outer node
      const int32_t in0 = first[k - 1] + i % ni, on0 = first[k] + o % no;
      if (o < no && (i >= ni || ao <= ai)) {
        push_ccw(m, in0, on0, first[k] + (o + 1) % no);
        ++o;
      } else {
        push_ccw(m, in0, on0, first[k - 1] + (i + 1) % ni);
        ++i;
      }
    }
  }
  for (int j = 0; j < 6 * K; ++j)
    m.boundary.push_back(first[K] + j);
  return m;
}

} // namespace gouge::geometry
