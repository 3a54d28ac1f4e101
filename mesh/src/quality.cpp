#include "gouge/mesh/quality.hpp"

#include <algorithm>
#include <cmath>

namespace gouge::mesh {

Quality quality(const Mesh& m) {
  Quality q;
  q.min_area = m.num_triangles() ? HUGE_VAL : 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const int32_t* v = &m.tri[3 * t];
    double px[3] = {m.x[v[0]], m.x[v[1]], m.x[v[2]]}, py[3] = {m.y[v[0]], m.y[v[1]], m.y[v[2]]};
    double area = 0.5 * ((px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]));
    q.min_area = std::min(q.min_area, area);
    if (!(area > 0)) {
      if (q.inverted++ == 0) q.first_inverted = t;
      continue;
    }
    int kind = int(m.bodies[m.body[t]].kind);
    for (int k = 0; k < 3; ++k) {
      double ax = px[(k + 1) % 3] - px[k], ay = py[(k + 1) % 3] - py[k];
      double bx = px[(k + 2) % 3] - px[k], by = py[(k + 2) % 3] - py[k];
      double ang = std::atan2(std::fabs(ax * by - ay * bx), ax * bx + ay * by) * 180 / M_PI;
      q.min_angle_deg = std::min(q.min_angle_deg, ang);
      q.max_angle_deg = std::max(q.max_angle_deg, ang);
      q.min_angle_by_kind[kind] = std::min(q.min_angle_by_kind[kind], ang);
    }
  }
  return q;
}

} // namespace gouge::mesh
