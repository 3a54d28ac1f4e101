// The contact network of one frame as line cells between particle centroids
// (layout::frames::net_* datasets, docs/output-format.md "Contact network").
// One definition for the solver, which stores it in frames.h5, and postproc,
// which builds the same lines for files written before the network existed
// (`gouge export --xdmf`), for the VTU export and for `gouge render`.
//
// Geometry is in the frame's own (unwrapped) coordinates, the ones of
// /frames/NNNNNN/position, so that the network lies on the deformed mesh that
// an XDMF reader draws from reference_position + displacement3. A periodic
// cell lets a grain drift by whole periods from its neighbours: a line whose
// two centroids are not nearest images of each other (it would cross the
// cell) is split in two, each half drawn from its own grain towards the
// other grain's nearest image and ending half way.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gouge::layout {

struct Network {
  std::size_t particles = 0; ///< points 0 .. particles-1 are the centroids
  std::vector<double> point; ///< 3 per point (x, y, 0) [m]
  std::vector<int32_t> line; ///< 2 point indices per line
  std::vector<int32_t> contact;
  std::vector<double> fn, ft;
  std::vector<uint8_t> sliding;
  std::size_t points() const { return point.size() / 3; }
  std::size_t lines() const { return contact.size(); }
};

/// Builds the network of one frame. Nodes x, y (nn), triangles tri (3 ne),
/// particle per triangle (-1: none); period L > 0 for a periodic cell in x;
/// per grain contact (gc of them): particles (2 each, -1 for a body not split
/// into particles), contact point (2 each), normal and tangential force and
/// sliding. A contact of two particles is one line (two when split); a
/// contact of a particle and a block a line from the centroid to the contact
/// point; a contact of two blocks no line. A particle's centroid is the
/// area-weighted mean of its triangles' centroids, each triangle taken at the
/// image nearest the particle's first one.
inline Network build_network(std::size_t nn, const double* x, const double* y, std::size_t ne,
                             const int32_t* tri, const int32_t* particle, double L, std::size_t gc,
                             const int32_t* g_particles, const double* g_point, const double* g_fn,
                             const double* g_ft, const uint8_t* g_sliding) {
  auto image = [L](double d) { return L > 0 ? d - L * std::nearbyint(d / L) : d; };
  Network n;
  int32_t np = 0;
  for (std::size_t e = 0; e < ne; ++e)
    if (particle[e] + 1 > np) np = particle[e] + 1;
  for (std::size_t c = 0; c < 2 * gc; ++c)
    if (g_particles[c] + 1 > np) np = g_particles[c] + 1;
  n.particles = std::size_t(np);
  std::vector<double> area(n.particles, 0.0), cx(n.particles, 0.0), cy(n.particles, 0.0),
      ref(n.particles, 0.0);
  std::vector<uint8_t> seen(n.particles, 0);
  for (std::size_t e = 0; e < ne; ++e) {
    const int32_t p = particle[e];
    if (p < 0) continue;
    const int32_t* t = &tri[3 * e];
    if (std::size_t(t[0]) >= nn || std::size_t(t[1]) >= nn || std::size_t(t[2]) >= nn) continue;
    const double x0 = x[t[0]];
    const double X[3] = {x0, x0 + image(x[t[1]] - x0), x0 + image(x[t[2]] - x0)};
    const double Y[3] = {y[t[0]], y[t[1]], y[t[2]]};
    double ex = (X[0] + X[1] + X[2]) / 3;
    const double ey = (Y[0] + Y[1] + Y[2]) / 3;
    if (!seen[p]) {
      seen[p] = 1;
      ref[p] = ex;
    }
    ex = ref[p] + image(ex - ref[p]);
    const double a = 0.5 * std::fabs((X[1] - X[0]) * (Y[2] - Y[0]) - (X[2] - X[0]) * (Y[1] - Y[0]));
    area[p] += a;
    cx[p] += a * ex;
    cy[p] += a * ey;
  }
  n.point.resize(3 * n.particles, 0.0);
  for (std::size_t p = 0; p < n.particles; ++p)
    if (area[p] > 0) {
      n.point[3 * p] = cx[p] / area[p];
      n.point[3 * p + 1] = cy[p] / area[p];
    }
  auto add_point = [&](double px, double py) {
    n.point.insert(n.point.end(), {px, py, 0.0});
    return int32_t(n.points() - 1);
  };
  auto add_line = [&](int32_t a, int32_t b, std::size_t c) {
    n.line.push_back(a);
    n.line.push_back(b);
    n.contact.push_back(int32_t(c));
    n.fn.push_back(g_fn[c]);
    n.ft.push_back(g_ft[c]);
    n.sliding.push_back(g_sliding[c]);
  };
  for (std::size_t c = 0; c < gc; ++c) {
    const int32_t pa = g_particles[2 * c], pb = g_particles[2 * c + 1];
    if (pa < 0 && pb < 0) continue;
    if (pa >= 0 && pb >= 0) {
      const double ax = n.point[3 * pa], ay = n.point[3 * pa + 1];
      const double bx = n.point[3 * pb], by = n.point[3 * pb + 1];
      const double dx = image(bx - ax), dy = by - ay;
      // Nearest images already: one line. Else two halves, each from its grain.
      if (std::fabs(ax + dx - bx) <= 1e-9 * (std::fabs(L) + std::fabs(dx))) {
        add_line(pa, pb, c);
      } else {
        add_line(pa, add_point(ax + 0.5 * dx, ay + 0.5 * dy), c);
        add_line(pb, add_point(bx - 0.5 * dx, by - 0.5 * dy), c);
      }
      continue;
    }
    const int32_t p = pa >= 0 ? pa : pb;
    const double px = n.point[3 * p];
    add_line(p, add_point(px + image(g_point[2 * c] - px), g_point[2 * c + 1]), c);
  }
  return n;
}

} // namespace gouge::layout
