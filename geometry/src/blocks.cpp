// Meshes the two formation blocks with gmsh (see blocks.hpp).
//
// Each rough face is a polyline whose vertices lie on a grid aligned with the
// sensor grid; every polyline segment is one gmsh line meshed with exactly one
// element, so the mesh face IS that polyline and the sensors ARE face nodes.
// Away from the faces a Distance + Threshold size field grows the element
// size linearly, h(d) = min(h_face + g d, h_far), to the outer edges.
#include "gouge/geometry/blocks.hpp"

#include <gmsh.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>

namespace gouge::geometry {
namespace {

std::string fmt(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

// gmsh holds process-global state. This guard initializes it when nobody has,
// and on every exit path either finalizes it (we own it) or removes our model
// and restores the global options we touched (someone else owns it).
class GmshSession {
public:
  explicit GmshSession(bool verbose) {
    bool initialized = false;
    try {
      std::vector<std::string> models;
      gmsh::model::list(models); // throws after finalize, empty before initialize
      initialized = !models.empty();
    } catch (...) {
      initialized = false;
    }
    if (!initialized) {
      gmsh::initialize();
      owner_ = true;
    }
    set("General.Terminal", verbose ? 1 : 0);
    // Determinism: one thread, a fixed seed and a fixed algorithm.
    set("General.NumThreads", 1);
    set("Mesh.RandomSeed", 1);
    set("Mesh.Algorithm", 6); // Frontal-Delaunay
    set("Mesh.ElementOrder", 1);
    set("Mesh.RecombineAll", 0);
    // Only the background field sets sizes.
    set("Mesh.MeshSizeExtendFromBoundary", 0);
    set("Mesh.MeshSizeFromPoints", 0);
    set("Mesh.MeshSizeFromCurvature", 0);
    gmsh::model::add("gouge_blocks");
  }
  ~GmshSession() {
    try {
      if (owner_) {
        gmsh::clear();
        gmsh::finalize();
      } else {
        gmsh::model::remove();
        for (auto it = saved_.rbegin(); it != saved_.rend(); ++it)
          gmsh::option::setNumber(it->first, it->second);
      }
    } catch (...) {
      // Destructors must not throw; gmsh state is best effort here.
    }
  }
  GmshSession(const GmshSession&) = delete;
  GmshSession& operator=(const GmshSession&) = delete;

private:
  void set(const std::string& name, double v) {
    if (!owner_) {
      double old = 0;
      gmsh::option::getNumber(name, old);
      saved_.emplace_back(name, old);
    }
    gmsh::option::setNumber(name, v);
  }
  bool owner_ = false;
  std::vector<std::pair<std::string, double>> saved_;
};

void require_positive(double v, const char* name) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string("build_blocks: ") + name + " must be > 0 (got " +
                                fmt(v) + ")");
}

// Vertex x positions of the face polylines: the sensors, x = 0 and x = L are
// vertices; each gap between them is split into round(gap / h) equal pieces.
std::vector<double> face_grid(const BlockParams& p, std::vector<int>& sensor_vertex) {
  const double L = p.length, h = p.interface_size;
  const double tol = 1e-12 * L;
  std::vector<double> breaks{0.0};
  std::vector<int> sensor_break(p.sensor_count, -1);
  for (int n = 0; n < p.sensor_count; ++n) {
    double xs = p.sensor_center + (n - 0.5 * (p.sensor_count - 1)) * p.sensor_spacing;
    xs = std::min(std::max(xs, 0.0), L); // window was checked to lie in [0, L] within tol
    if (xs - breaks.back() <= tol) {
      breaks.back() = xs; // a sensor at x = 0 (or closer than tol) keeps its exact x
    } else {
      breaks.push_back(xs);
    }
    sensor_break[n] = int(breaks.size()) - 1;
  }
  if (L - breaks.back() > tol)
    breaks.push_back(L);
  else
    breaks.back() = L;

  std::vector<double> xs{breaks[0]};
  std::vector<int> break_vertex{0};
  for (size_t b = 1; b < breaks.size(); ++b) {
    const double a = breaks[b - 1], c = breaks[b];
    const int m = std::max(1, int(std::lround((c - a) / h)));
    for (int i = 1; i < m; ++i)
      xs.push_back(a + (c - a) * i / m);
    xs.push_back(c);
    break_vertex.push_back(int(xs.size()) - 1);
  }
  sensor_vertex.resize(p.sensor_count);
  for (int n = 0; n < p.sensor_count; ++n)
    sensor_vertex[n] = break_vertex[sensor_break[n]];
  return xs;
}

// Linear interpolation of a polyline (xs ascending) at x.
double polyline_y(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  auto it = std::upper_bound(xs.begin(), xs.end(), x);
  size_t i = it == xs.begin() ? 0 : size_t(it - xs.begin()) - 1;
  if (i + 1 >= xs.size()) return ys.back();
  double t = (x - xs[i]) / (xs[i + 1] - xs[i]);
  return ys[i] + t * (ys[i + 1] - ys[i]);
}

double polyline_distance(const std::vector<double>& xs, const std::vector<double>& ys, double px,
                         double py) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < xs.size(); ++i) {
    double ex = xs[i + 1] - xs[i], ey = ys[i + 1] - ys[i];
    double t = ((px - xs[i]) * ex + (py - ys[i]) * ey) / (ex * ex + ey * ey);
    t = std::min(1.0, std::max(0.0, t));
    best = std::min(best, std::hypot(px - xs[i] - t * ex, py - ys[i] - t * ey));
  }
  return best;
}

struct BlockEntities {
  std::vector<int> face_points; // ascending x
  std::vector<int> face_lines;
  int outer = 0, side_left = 0, side_right = 0, surface = 0;
};

// Adds one block to the built-in geo kernel. Side lines both run from the face
// to the outer edge, so x = L is x = 0 translated by L (setPeriodic needs that).
BlockEntities add_block(bool upper, const std::vector<double>& xs, const std::vector<double>& ys,
                        double y_outer, double L) {
  namespace geo = gmsh::model::geo;
  BlockEntities e;
  for (size_t i = 0; i < xs.size(); ++i)
    e.face_points.push_back(geo::addPoint(xs[i], ys[i], 0.0));
  for (size_t i = 0; i + 1 < xs.size(); ++i)
    e.face_lines.push_back(geo::addLine(e.face_points[i], e.face_points[i + 1]));
  const int o0 = geo::addPoint(0.0, y_outer, 0.0), o1 = geo::addPoint(L, y_outer, 0.0);
  e.outer = geo::addLine(o0, o1);
  e.side_left = geo::addLine(e.face_points.front(), o0);
  e.side_right = geo::addLine(e.face_points.back(), o1);
  // Counter-clockwise loop.
  std::vector<int> loop;
  if (!upper) { // o0 -> o1 -> face(L) -> ... -> face(0) -> o0
    loop.push_back(e.outer);
    loop.push_back(-e.side_right);
    for (auto it = e.face_lines.rbegin(); it != e.face_lines.rend(); ++it)
      loop.push_back(-*it);
    loop.push_back(e.side_left);
  } else { // face(0) -> ... -> face(L) -> o1 -> o0 -> face(0)
    for (int l : e.face_lines)
      loop.push_back(l);
    loop.push_back(e.side_right);
    loop.push_back(-e.outer);
    loop.push_back(-e.side_left);
  }
  e.surface = geo::addPlaneSurface({geo::addCurveLoop(loop)});
  return e;
}

} // namespace

BlockMesh build_blocks(const BlockParams& p) {
  // 1. Validate the input before touching gmsh.
  require_positive(p.length, "length");
  require_positive(p.layer_thickness, "layer_thickness");
  require_positive(p.block_thickness, "block_thickness");
  require_positive(p.interface_size, "interface_size");
  require_positive(p.farfield_size, "farfield_size");
  require_positive(p.grading, "grading");
  if (p.farfield_size < p.interface_size)
    throw std::invalid_argument("build_blocks: farfield_size (" + fmt(p.farfield_size) +
                                ") must be >= interface_size (" + fmt(p.interface_size) + ")");
  if (p.sensor_count < 0) throw std::invalid_argument("build_blocks: sensor_count must be >= 0");
  if (p.sensor_count > 1) require_positive(p.sensor_spacing, "sensor_spacing");
  const double L = p.length, H = p.layer_thickness, T = p.block_thickness;
  const double hface = p.interface_size, hfar = p.farfield_size, g = p.grading;
  if (L / hface > 2e6)
    throw std::invalid_argument("build_blocks: length / interface_size = " + fmt(L / hface) +
                                " face segments is too many");
  if (p.sensor_count > 0) {
    double x0 = p.sensor_center - 0.5 * (p.sensor_count - 1) * p.sensor_spacing;
    double x1 = p.sensor_center + 0.5 * (p.sensor_count - 1) * p.sensor_spacing;
    if (x0 < -1e-12 * L || x1 > L * (1 + 1e-12))
      throw std::invalid_argument("build_blocks: sensor window [" + fmt(x0) + ", " + fmt(x1) +
                                  "] m lies outside [0, L] = [0, " + fmt(L) + "] m");
  }
  const Profile prof_lower(p.rough_lower, L, p.periodic), prof_upper(p.rough_upper, L, p.periodic);
  for (int b = 0; b < 2; ++b) {
    const Profile& pr = b ? prof_upper : prof_lower;
    const char* name = b ? "upper" : "lower";
    if (!pr.flat() && pr.wavelength() < 2.0 * hface)
      throw std::invalid_argument(std::string("build_blocks: ") + name + " roughness wavelength " +
                                  fmt(pr.wavelength()) + " m is shorter than 2 * interface_size (" +
                                  fmt(2.0 * hface) + " m); the face polyline cannot resolve it");
    if (T < 2.0 * pr.peak())
      throw std::runtime_error(std::string("build_blocks: ") + name + " block thickness " + fmt(T) +
                               " m is less than 2x its profile peak " + fmt(pr.peak()) + " m");
  }

  // 2. Face polylines on a common x grid; check that the faces do not touch.
  std::vector<int> sensor_vertex;
  const std::vector<double> xs = face_grid(p, sensor_vertex);
  std::vector<double> yl(xs.size()), yu(xs.size());
  double min_gap = std::numeric_limits<double>::infinity(), x_min_gap = 0;
  for (size_t i = 0; i < xs.size(); ++i) {
    yl[i] = -0.5 * H + prof_lower(xs[i]);
    yu[i] = 0.5 * H - prof_upper(xs[i]);
    if (yu[i] - yl[i] < min_gap) min_gap = yu[i] - yl[i], x_min_gap = xs[i];
  }
  // Both polylines share the vertex x's, so a positive gap at every vertex
  // means a positive gap everywhere.
  if (!(min_gap > 0.0))
    throw std::runtime_error("build_blocks: the rough faces touch or overlap (gap " + fmt(min_gap) +
                             " m at x = " + fmt(x_min_gap) +
                             " m); reduce the roughness amplitude or widen the layer");
  const double y_bottom = -0.5 * H - T, y_top = 0.5 * H + T;

  // 3. Check the far-field points: inside a block, one local element size from
  // every edge, so embedding them does not squeeze elements against an edge.
  std::vector<int> ff_block(p.farfield_points.size());
  for (size_t k = 0; k < p.farfield_points.size(); ++k) {
    const double px = p.farfield_points[k][0], py = p.farfield_points[k][1];
    const std::string where =
        "farfield point " + std::to_string(k) + " (" + fmt(px) + ", " + fmt(py) + ") m";
    if (!(px > 0.0 && px < L) || !std::isfinite(py))
      throw std::runtime_error("build_blocks: " + where + " is outside 0 < x < L = " + fmt(L));
    const double fl = polyline_y(xs, yl, px), fu = polyline_y(xs, yu, px);
    int b;
    if (py < fl)
      b = 0;
    else if (py > fu)
      b = 1;
    else
      throw std::runtime_error("build_blocks: " + where +
                               " lies in the gouge layer, not in a block (lower block y < " +
                               fmt(fl) + ", upper block y > " + fmt(fu) + " at this x)");
    if (b == 0 && py <= y_bottom)
      throw std::runtime_error("build_blocks: " + where + " is below the lower block (y > " +
                               fmt(y_bottom) + ")");
    if (b == 1 && py >= y_top)
      throw std::runtime_error("build_blocks: " + where + " is above the upper block (y < " +
                               fmt(y_top) + ")");
    const double dface = b ? polyline_distance(xs, yu, px, py) : polyline_distance(xs, yl, px, py);
    const double m = std::min(hfar, hface + g * dface);
    const double dout = b ? y_top - py : py - y_bottom;
    if (dface < m || dout < m || px < m || L - px < m) {
      std::string region =
          b ? "y in [" + fmt(fu + m) + ", " + fmt(y_top - m) + "] (upper block)"
            : "y in [" + fmt(y_bottom + m) + ", " + fmt(fl - m) + "] (lower block)";
      throw std::runtime_error("build_blocks: " + where +
                               " is too close to a block edge; it must be at least the local "
                               "element size " +
                               fmt(m) + " m from every edge: x in [" + fmt(m) + ", " + fmt(L - m) +
                               "], " + region + " (approximately, at this x)");
    }
    for (size_t j = 0; j < k; ++j)
      if (std::hypot(px - p.farfield_points[j][0], py - p.farfield_points[j][1]) < m)
        throw std::runtime_error("build_blocks: " + where + " is closer than " + fmt(m) +
                                 " m to farfield point " + std::to_string(j));
    ff_block[k] = b;
  }

  // 4. Geometry, periodicity, size field, mesh.
  GmshSession session(p.verbose);
  BlockMesh out;
  try {
    namespace mesh = gmsh::model::mesh;
    BlockEntities blk[2] = {add_block(false, xs, yl, y_bottom, L),
                            add_block(true, xs, yu, y_top, L)};
    std::vector<int> ff_points;
    for (const auto& q : p.farfield_points)
      ff_points.push_back(gmsh::model::geo::addPoint(q[0], q[1], 0.0));
    gmsh::model::geo::synchronize();

    std::vector<double> face_curves;
    for (const auto& e : blk) {
      for (int l : e.face_lines) {
        mesh::setTransfiniteCurve(l, 2); // one element per polyline segment
        face_curves.push_back(l);
      }
    }
    for (size_t k = 0; k < ff_points.size(); ++k)
      mesh::embed(0, {ff_points[k]}, 2, blk[ff_block[k]].surface);
    if (p.periodic) {
      const std::vector<double> shift{1, 0, 0, L, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
      for (const auto& e : blk)
        mesh::setPeriodic(1, {e.side_right}, {e.side_left}, shift);
    }
    // h(d) = h_face + g d up to h_far: Threshold's linear ramp over [0, DistMax].
    const int f_dist = mesh::field::add("Distance");
    mesh::field::setNumbers(f_dist, "CurvesList", face_curves);
    mesh::field::setNumber(f_dist, "NumPointsPerCurve", 4);
    const int f_size = mesh::field::add("Threshold");
    mesh::field::setNumber(f_size, "InField", f_dist);
    mesh::field::setNumber(f_size, "SizeMin", hface);
    mesh::field::setNumber(f_size, "SizeMax", hfar);
    mesh::field::setNumber(f_size, "DistMin", 0.0);
    mesh::field::setNumber(f_size, "DistMax", (hfar - hface) / g);
    mesh::field::setAsBackgroundMesh(f_size);
    mesh::generate(2);

    // 5. Compact, deterministic renumbering: ascending gmsh node tag.
    std::vector<std::size_t> tags;
    std::vector<double> coord, param;
    mesh::getNodes(tags, coord, param, -1, -1, false, false);
    std::vector<std::size_t> order(tags.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::sort(order.begin(), order.end(),
              [&](std::size_t a, std::size_t b) { return tags[a] < tags[b]; });
    std::map<std::size_t, int32_t> id;
    out.x.resize(tags.size());
    out.y.resize(tags.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
      const std::size_t j = order[i];
      if (!id.emplace(tags[j], int32_t(i)).second)
        throw std::runtime_error("build_blocks: gmsh returned duplicate node tag");
      out.x[i] = coord[3 * j];
      out.y[i] = coord[3 * j + 1];
    }
    auto node = [&](std::size_t tag) {
      auto it = id.find(tag);
      if (it == id.end()) throw std::runtime_error("build_blocks: unknown gmsh node tag");
      return it->second;
    };
    auto nodes_of = [&](int dim, int tag, bool with_boundary) {
      std::vector<std::size_t> t;
      std::vector<double> c, pc;
      mesh::getNodes(t, c, pc, dim, tag, with_boundary, false);
      std::vector<int32_t> r;
      r.reserve(t.size());
      for (std::size_t v : t)
        r.push_back(node(v));
      return r;
    };

    // 6. Triangles, counter-clockwise.
    for (int b = 0; b < 2; ++b) {
      std::vector<int> types;
      std::vector<std::vector<std::size_t>> etags, enodes;
      mesh::getElements(types, etags, enodes, 2, blk[b].surface);
      for (std::size_t t = 0; t < types.size(); ++t) {
        if (types[t] != 2)
          throw std::runtime_error("build_blocks: gmsh produced non-triangle elements (type " +
                                   std::to_string(types[t]) + ")");
        for (std::size_t e = 0; e + 2 < enodes[t].size(); e += 3) {
          int32_t a = node(enodes[t][e]), c = node(enodes[t][e + 1]), d = node(enodes[t][e + 2]);
          double area2 = (out.x[c] - out.x[a]) * (out.y[d] - out.y[a]) -
                         (out.x[d] - out.x[a]) * (out.y[c] - out.y[a]);
          if (area2 < 0) std::swap(c, d);
          out.tri.insert(out.tri.end(), {a, c, d});
          out.tri_block.push_back(int8_t(b));
        }
      }
    }

    // 7. Named node sets.
    auto sort_by = [&](std::vector<int32_t>& v, const std::vector<double>& key) {
      std::sort(v.begin(), v.end(), [&](int32_t a, int32_t b) { return key[a] < key[b]; });
    };
    out.load_edge = nodes_of(1, blk[0].outer, true);
    out.drive_edge = nodes_of(1, blk[1].outer, true);
    sort_by(out.load_edge, out.x);
    sort_by(out.drive_edge, out.x);
    for (int b = 0; b < 2; ++b) {
      auto& face = b ? out.upper_face : out.lower_face;
      for (int pt : blk[b].face_points) {
        auto v = nodes_of(0, pt, false);
        if (v.size() != 1) throw std::runtime_error("build_blocks: face vertex has no mesh node");
        face.push_back(v[0]);
      }
      for (int l : blk[b].face_lines)
        if (!nodes_of(1, l, false).empty())
          throw std::runtime_error("build_blocks: a face segment got interior nodes");
    }
    for (int v : sensor_vertex) {
      out.sensors_bottom.push_back(out.lower_face[v]);
      out.sensors_top.push_back(out.upper_face[v]);
    }
    for (int pt : ff_points) {
      auto v = nodes_of(0, pt, false);
      if (v.size() != 1) throw std::runtime_error("build_blocks: farfield point was not embedded");
      out.farfield.push_back(v[0]);
    }
    if (!out.farfield.empty()) {
      std::vector<double> sum(out.x.size(), 0.0);
      std::vector<int> cnt(out.x.size(), 0);
      for (std::size_t t = 0; t < out.tri.size(); t += 3) {
        for (int k = 0; k < 3; ++k) {
          int32_t a = out.tri[t + k], b = out.tri[t + (k + 1) % 3];
          double len = std::hypot(out.x[b] - out.x[a], out.y[b] - out.y[a]);
          sum[a] += len, cnt[a] += 1, sum[b] += len, cnt[b] += 1;
        }
      }
      for (int32_t v : out.farfield)
        out.farfield_h.push_back(cnt[v] ? sum[v] / cnt[v] : 0.0);
    }

    // 8. Periodic pairs (node at x = L, node at x = 0), per block in ascending y.
    // (Done last: the snap below moves nodes by round-off only, far below
    // anything that could flip a triangle.)
    if (p.periodic) {
      for (const auto& e : blk) {
        auto left = nodes_of(1, e.side_left, true), right = nodes_of(1, e.side_right, true);
        sort_by(left, out.y);
        sort_by(right, out.y);
        if (left.size() != right.size())
          throw std::runtime_error("build_blocks: periodic sides have " +
                                   std::to_string(left.size()) + " and " +
                                   std::to_string(right.size()) + " nodes");
        for (std::size_t i = 0; i < left.size(); ++i) {
          if (std::abs(out.y[left[i]] - out.y[right[i]]) > 1e-12 * (H + T))
            throw std::runtime_error("build_blocks: periodic side nodes do not match at y = " +
                                     fmt(out.y[left[i]]));
          // gmsh places the copied nodes by re-projection onto the x = L line,
          // which leaves round-off in y; snap them so a pair is an exact shift.
          out.y[right[i]] = out.y[left[i]];
          out.x[right[i]] = L;
          out.x[left[i]] = 0.0;
          out.periodic.emplace_back(right[i], left[i]);
        }
      }
    }
  } catch (const std::exception&) {
    throw;
  } catch (...) {
    // gmsh 4.8 throws non-std values; surface its last logged error instead.
    std::string err;
    try {
      gmsh::logger::getLastError(err);
    } catch (...) {
    }
    throw std::runtime_error("build_blocks: gmsh failed" +
                             (err.empty() ? std::string() : ": " + err));
  }
  return out;
}

} // namespace gouge::geometry
