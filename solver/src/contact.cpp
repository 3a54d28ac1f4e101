// Munjiza potential contact, friction and the cell-grid broad phase
// (see contact.hpp for the equations).
#include "gouge/solver/contact.hpp"

#include "simd.hpp"

#include <omp.h>

#include <algorithm>
#include <cassert>
#include <cmath>

namespace gouge::solver {
namespace {

// i + 1 and i + 2 modulo 3, by table (the loops over a triangle's three
// edges are not unrolled, and a % 3 costs a multiply and shifts each time)
constexpr int kNext[3] = {1, 2, 0}, kPrev[3] = {2, 0, 1};

// Barycentric coordinates of (px, py) in triangle (x, y); a2 = twice its area.
inline void bary(const double x[3], const double y[3], double a2, double px, double py,
                 double l[3]) {
  l[0] = ((x[1] - px) * (y[2] - py) - (x[2] - px) * (y[1] - py)) / a2;
  l[1] = ((x[2] - px) * (y[0] - py) - (x[0] - px) * (y[2] - py)) / a2;
  l[2] = 1.0 - l[0] - l[1];
}

inline double min3(double a, double b, double c) {
  return std::min(a, std::min(b, c));
}

// Integrals over the part of the segment s in [0,1] (barycentric coordinates la
// at s=0, lb at s=1 with respect to the target) that lies inside the target:
// I = Int phi ds, Is = Int phi s ds, Ik[k] = Int phi lambda_k ds. Returns false
// when the segment misses the target. [s0, s1] receives the part inside.
bool seg_integrals(const double la[3], const double lb[3], double& I, double& Is, double Ik[3],
                   double& s0_out, double& s1_out) {
  double s0 = 0, s1 = 1;
  for (int i = 0; i < 3; ++i) {
    const double a = la[i], b = lb[i];
    if (a >= 0 && b >= 0) continue;
    if (a < 0 && b < 0) return false;
    const double s = a / (a - b);
    if (a < 0)
      s0 = std::max(s0, s);
    else
      s1 = std::min(s1, s);
  }
  if (!(s1 > s0)) return false;
  s0_out = s0;
  s1_out = s1;
  double pts[5];
  int np = 0;
  pts[np++] = s0;
  for (int i = 0; i < 3; ++i) {
    const int j = kNext[i];
    const double da = la[i] - la[j], db = lb[i] - lb[j];
    const double den = da - db;
    if (den == 0) continue;
    const double s = da / den;
    if (s > s0 && s < s1) pts[np++] = s;
  }
  pts[np++] = s1;
  for (int a = 2; a < np - 1; ++a) // insertion sort of the <= 3 interior points
    for (int b = a; b > 1 && pts[b] < pts[b - 1]; --b)
      std::swap(pts[b], pts[b - 1]);
  I = Is = Ik[0] = Ik[1] = Ik[2] = 0;
  auto phi_l = [&](double s, double l[3]) {
    for (int k = 0; k < 3; ++k)
      l[k] = la[k] + s * (lb[k] - la[k]);
    return 3.0 * std::max(0.0, min3(l[0], l[1], l[2]));
  };
  // a piece's end is the next piece's start: phi there is taken once
  double l0[3];
  double p0 = phi_l(pts[0], l0);
  for (int q = 0; q + 1 < np; ++q) {
    const double sa = pts[q], sb = pts[q + 1], sm = 0.5 * (sa + sb), h = (sb - sa) / 6.0;
    double l1[3], l2[3];
    const double p1 = phi_l(sm, l1), p2 = phi_l(sb, l2);
    I += h * (p0 + 4 * p1 + p2);
    Is += h * (p0 * sa + 4 * p1 * sm + p2 * sb);
    Ik[0] += h * (p0 * l0[0] + 4 * p1 * l1[0] + p2 * l2[0]);
    Ik[1] += h * (p0 * l0[1] + 4 * p1 * l1[1] + p2 * l2[1]);
    p0 = p2;
    for (int k = 0; k < 3; ++k)
      l0[k] = l2[k];
  }
  Ik[2] = I - Ik[0] - Ik[1];
  return I > 0;
}

// Edges of triangle `e` (owner) against the potential of triangle `o`. Forces go
// to fe (owner's 3 nodes, 6 doubles) and fo (other's). l[v][k]: barycentric
// coordinate k of owner vertex v in `o`. K (when not null, 4 doubles, row
// major) receives the segments' tangent stiffness tensor: moving `o` by u
// relative to the owner changes phi_o along the part inside o by
// 3 grad lambda_k . u (lambda_k the smallest coordinate there), so the
// segment's force -p n Int phi changes by 3 p (s1 - s0) n (grad lambda_k . u)
// (Leibniz: phi_o is 0 where the edge enters o, so the moving ends add
// nothing). K = sum 3 p (s1 - s0) n (x) grad lambda_k; the contact's normal
// stiffness is n_hat . K n_hat. Signed, so that the two sides of an interior
// edge (each triangle's edge inside the same target, opposite normals)
// cancel as their forces do.
void edges_against(const double ex[3], const double ey[3], const double l[3][3], double p,
                   double* fe, double* fo, double& wsum, double& pxs, double& pys, double* K) {
  const double a2o = (ex[1] - ex[0]) * (ey[2] - ey[0]) - (ex[2] - ex[0]) * (ey[1] - ey[0]);
  for (int i = 0; i < 3; ++i) {
    const int a = kNext[i], b = kPrev[i];
    double I, Is, Ik[3], s0, s1;
    if (!seg_integrals(l[a], l[b], I, Is, Ik, s0, s1)) continue;
    const double nx = ey[b] - ey[a], ny = -(ex[b] - ex[a]);
    if (K) {
      // lambda_k of `o` is affine: its gradient from its values at the owner's
      // vertices and the owner's shape-function gradients.
      const double sm = 0.5 * (s0 + s1);
      int km = 0;
      double lm = 1e300;
      for (int k = 0; k < 3; ++k) {
        const double v = l[a][k] + sm * (l[b][k] - l[a][k]);
        if (v < lm) {
          lm = v;
          km = k;
        }
      }
      double gx = 0, gy = 0;
      for (int v = 0; v < 3; ++v) {
        const int v1 = kNext[v], v2 = kPrev[v];
        gx += l[v][km] * (ey[v1] - ey[v2]) / a2o;
        gy += l[v][km] * (ex[v2] - ex[v1]) / a2o;
      }
      const double c = 3 * p * (s1 - s0); // n = (nx, ny) has the edge's length
      K[0] += c * nx * gx;
      K[1] += c * nx * gy;
      K[2] += c * ny * gx;
      K[3] += c * ny * gy;
    }
    const double gx = p * nx, gy = p * ny;
    fe[2 * a] -= gx * (I - Is);
    fe[2 * a + 1] -= gy * (I - Is);
    fe[2 * b] -= gx * Is;
    fe[2 * b + 1] -= gy * Is;
    for (int k = 0; k < 3; ++k) {
      fo[2 * k] += gx * Ik[k];
      fo[2 * k + 1] += gy * Ik[k];
    }
    const double len = std::sqrt(nx * nx + ny * ny), w = I * len;
    wsum += w;
    pxs += len * (ex[a] * (I - Is) + ex[b] * Is);
    pys += len * (ey[a] * (I - Is) + ey[b] * Is);
  }
}

inline double area2(const double x[3], const double y[3]) {
  return (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
}

// Whether all three points (px, py) lie beyond edge 0 of triangle (x, y), or
// all beyond its edge 1: bary's coordinate 0, or 1, negative at each. True
// only where bary's own test finds it; otherwise l receives bary's
// coordinates of the points, bit for bit (the same numerators, divided).
// The sign of n / a2 is that of n times that of a2 without the division:
// for 0 < |a2| <= 1 a finite non-zero n gives |n / a2| >= |n|, which does not
// round to zero; n = +-0 gives +-0 and a NaN gives a NaN, neither of which is
// negative, as neither n < 0 nor n > 0 holds for them. Other a2 (a triangle
// of 0.5 m^2 or more, or degenerate) go the way of the divisions.
// The three points are the lanes 0-2 of a v4d (lane 3 repeats lane 2, so
// that "every lane" reads "all three points").
inline bool beyond_01(const double x[3], const double y[3], double a2, const double px[3],
                      const double py[3], double l[3][3]) {
  using simd::all4;
  using simd::v4d;
  const v4d X = {px[0], px[1], px[2], px[2]}, Y = {py[0], py[1], py[2], py[2]};
  const v4d n0 = (x[1] - X) * (y[2] - Y) - (x[2] - X) * (y[1] - Y);
  const v4d n1 = (x[2] - X) * (y[0] - Y) - (x[0] - X) * (y[2] - Y);
  if (a2 > 0 && a2 <= 1) {
    if (all4(n0 < 0.0) || all4(n1 < 0.0)) return true;
  } else if (a2 < 0 && a2 >= -1) {
    if (all4(n0 > 0.0) || all4(n1 > 0.0)) return true;
  }
  const v4d l0 = n0 / a2, l1 = n1 / a2, l2 = 1.0 - l0 - l1;
  for (int v = 0; v < 3; ++v) {
    l[v][0] = l0[v];
    l[v][1] = l1[v];
    l[v][2] = l2[v];
  }
  return false;
}

// Sutherland-Hodgman clip of a convex polygon by the half-plane left of (a->b).
int clip(const double* px, const double* py, int n, double ax, double ay, double bx, double by,
         double* qx, double* qy) {
  int m = 0;
  const double ex = bx - ax, ey = by - ay;
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    const double si = ex * (py[i] - ay) - ey * (px[i] - ax);
    const double sj = ex * (py[j] - ay) - ey * (px[j] - ax);
    if (si >= 0) {
      qx[m] = px[i];
      qy[m] = py[i];
      ++m;
    }
    if ((si >= 0) != (sj >= 0)) {
      const double t = si / (si - sj);
      qx[m] = px[i] + t * (px[j] - px[i]);
      qy[m] = py[i] + t * (py[j] - py[i]);
      ++m;
    }
  }
  return m;
}

int clip_tri(const double* px, const double* py, int n, const double x[3], const double y[3],
             double* ox, double* oy) {
  double ax[12], ay[12], bx[12], by[12];
  int m = clip(px, py, n, x[0], y[0], x[1], y[1], ax, ay);
  if (m < 3) return 0;
  m = clip(ax, ay, m, x[1], y[1], x[2], y[2], bx, by);
  if (m < 3) return 0;
  m = clip(bx, by, m, x[2], y[2], x[0], y[0], ox, oy);
  return m < 3 ? 0 : m;
}

// Int over polygon of phi of triangle (x, y).
double poly_phi(const double* px, const double* py, int n, const double x[3], const double y[3]) {
  const double gx = (x[0] + x[1] + x[2]) / 3, gy = (y[0] + y[1] + y[2]) / 3, a2 = area2(x, y);
  double total = 0;
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    const double sx[3] = {gx, x[a], x[b]}, sy[3] = {gy, y[a], y[b]};
    double qx[12], qy[12];
    const int m = clip_tri(px, py, n, sx, sy, qx, qy);
    if (!m) continue;
    double A = 0, cx = 0, cy = 0;
    for (int k = 0; k < m; ++k) {
      const int j = (k + 1) % m;
      const double cr = qx[k] * qy[j] - qx[j] * qy[k];
      A += cr;
      cx += (qx[k] + qx[j]) * cr;
      cy += (qy[k] + qy[j]) * cr;
    }
    if (A <= 0) continue;
    cx /= 3 * A;
    cy /= 3 * A;
    double l[3];
    bary(x, y, a2, cx, cy, l);
    total += 0.5 * A * 3.0 * std::max(0.0, l[i]);
  }
  return total;
}

} // namespace

// Clones as the element kernel's: the same bits in each (simd.hpp).
__attribute__((target_clones("avx2", "default"))) bool
potential_force(const double cx[3], const double cy[3], const double tx[3], const double ty[3],
                double p, double f[12], double* px, double* py, double* K) {
  const double ac = area2(cx, cy), at = area2(tx, ty);
  double lc[3][3], lt[3][3]; // lc[v]: vertex v of c in t; lt[v]: vertex v of t in c
  // Most pairs that reach here do not touch; their first test would reject
  // them after six divisions. beyond_01 decides most of them from bary's
  // numerators alone, and bary's coordinates follow from the same numbers.
  if (beyond_01(tx, ty, at, cx, cy, lc)) return false;
  for (int k = 0; k < 3; ++k)
    if (lc[0][k] < 0 && lc[1][k] < 0 && lc[2][k] < 0) return false;
  if (beyond_01(cx, cy, ac, tx, ty, lt)) return false;
  for (int k = 0; k < 3; ++k)
    if (lt[0][k] < 0 && lt[1][k] < 0 && lt[2][k] < 0) return false;
  for (int i = 0; i < 12; ++i)
    f[i] = 0;
  double w = 0, sx = 0, sy = 0;
  if (K)
    for (int i = 0; i < 4; ++i)
      K[i] = 0;
  edges_against(cx, cy, lc, p, f, f + 6, w, sx, sy, K);
  edges_against(tx, ty, lt, p, f + 6, f, w, sx, sy, K);
  if (!(w > 0)) return false;
#ifndef NDEBUG
  {
    // Each segment's force goes to both triangles with weights summing to the
    // same integral, so the 6 forces cancel to round-off (momentum conserved).
    // A segment's force is at most p times its length: the scale of round-off.
    double mx = 0, my = 0, scale = 0;
    for (int i = 0; i < 6; ++i) {
      mx += f[2 * i];
      my += f[2 * i + 1];
    }
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      scale += std::hypot(cx[j] - cx[i], cy[j] - cy[i]) + std::hypot(tx[j] - tx[i], ty[j] - ty[i]);
    }
    scale *= std::fabs(p);
    // (non-finite coordinates: a blow-up the solver reports after its element pass)
    assert(!std::isfinite(scale) ||
           (std::fabs(mx) <= 1e-12 * scale && std::fabs(my) <= 1e-12 * scale));
  }
#endif
  if (px) {
    *px = sx / w;
    *py = sy / w;
  }
  return true;
}

double potential_energy(const double cx[3], const double cy[3], const double tx[3],
                        const double ty[3], double p) {
  double ox[12], oy[12];
  const int m = clip_tri(cx, cy, 3, tx, ty, ox, oy);
  if (!m) return 0;
  return p * (poly_phi(ox, oy, m, cx, cy) + poly_phi(ox, oy, m, tx, ty));
}

double overlap_area(const double cx[3], const double cy[3], const double tx[3],
                    const double ty[3]) {
  double ox[12], oy[12];
  const int m = clip_tri(cx, cy, 3, tx, ty, ox, oy);
  double a = 0;
  for (int k = 0; k < m; ++k) {
    const int j = (k + 1) % m;
    a += ox[k] * oy[j] - ox[j] * oy[k];
  }
  return 0.5 * std::fabs(a);
}

void BroadPhase::find(const std::vector<int32_t>& elems, const std::vector<int32_t>& group,
                      const int32_t* tri, const double* x, const double* y, double skin,
                      double period, std::vector<int32_t>& pa, std::vector<int32_t>& pb,
                      std::vector<double>& shift) {
  pa.clear();
  pb.clear();
  shift.clear();
  found_.clear();
  levels = 0;
  const std::size_t n = elems.size();
  if (n < 2) return;
  bx0.resize(n);
  by0.resize(n);
  bx1.resize(n);
  by1.resize(n);
  const double h = 0.5 * skin;
  for (std::size_t i = 0; i < n; ++i) {
    // elems ascending and each an element index (group is per element)
    assert(elems[i] >= 0 && std::size_t(elems[i]) < group.size());
    assert(i == 0 || elems[i - 1] < elems[i]);
    const int32_t* t = tri + 3 * elems[i];
    double a0 = x[t[0]], a1 = x[t[0]], b0 = y[t[0]], b1 = y[t[0]];
    for (int k = 1; k < 3; ++k) {
      a0 = std::min(a0, x[t[k]]);
      a1 = std::max(a1, x[t[k]]);
      b0 = std::min(b0, y[t[k]]);
      b1 = std::max(b1, y[t[k]]);
    }
    bx0[i] = a0 - h;
    bx1[i] = a1 + h;
    by0[i] = b0 - h;
    by1[i] = b1 + h;
  }
  std::vector<int32_t> all(n);
  for (std::size_t i = 0; i < n; ++i)
    all[i] = int32_t(i);
  level(all, elems, group, period);
  std::sort(found_.begin(), found_.end(),
            [](const Found& p, const Found& q) { return p.a < q.a || (p.a == q.a && p.b < q.b); });
  pa.reserve(found_.size());
  pb.reserve(found_.size());
  shift.reserve(found_.size());
  for (const Found& f : found_) {
    pa.push_back(f.a);
    pb.push_back(f.b);
    shift.push_back(f.s);
  }
#ifndef NDEBUG
  // The solver carries friction history by merging two of these lists, which
  // needs them strictly sorted by (a, b) with a < b, and never one group.
  for (std::size_t k = 0; k < pa.size(); ++k) {
    assert(pa[k] < pb[k] && group[pa[k]] != group[pb[k]]);
    assert(k == 0 || pa[k - 1] < pa[k] || (pa[k - 1] == pa[k] && pb[k - 1] < pb[k]));
    assert(std::isfinite(shift[k]) && (period > 0 || shift[k] == 0));
  }
#endif
}

// The pair (i, j) of items with elems[i] < elems[j]: b's shift is the minimum
// image of the boxes' centres seen from a's, and the pair is kept when the
// grown boxes overlap with it. Every path of find() decides a pair here, so
// the list does not depend on which grid level found the pair.
void BroadPhase::test(std::size_t i, std::size_t j, const std::vector<int32_t>& elems,
                      double period, std::vector<Found>& out) const {
  double s = 0;
  if (period > 0)
    s = -period * std::round((0.5 * (bx0[j] + bx1[j]) - 0.5 * (bx0[i] + bx1[i])) / period);
  if (bx0[j] + s > bx1[i] || bx1[j] + s < bx0[i] || by0[j] > by1[i] || by1[j] < by0[i]) return;
  out.push_back({elems[i], elems[j], s});
}

// One level of the broad phase over the items `set` (indices into elems). A
// grid's cells must be at least as wide as its widest box, so a few coarse
// elements (a formation block's far field, 10 mm against 1 mm grains) would
// put thousands of grains in each cell. The items wider than 1.5 times the
// median width are therefore taken out: the rest go into a grid of their own
// width and find their pairs among themselves in its 3 x 3 neighbourhoods;
// each wide item scans the cells its box can meet (its box grown by half a
// cell) for the narrow items; the wide items then find their pairs among
// themselves at the next level, the same way. At least half of the items are
// narrow at each level, so there are at most log2(n) levels, and every pair
// of items is found exactly once: narrow-narrow here, wide-narrow by the
// scan, wide-wide below. The pairs are those of a single grid as wide as the
// widest box (the same test on the same boxes), which the unit test checks
// against the all-pairs enumeration.
void BroadPhase::level(const std::vector<int32_t>& set, const std::vector<int32_t>& elems,
                       const std::vector<int32_t>& group, double period) {
  const std::size_t m = set.size();
  if (m < 2) return;
  ++levels;
  std::vector<double> wd(m);
  for (std::size_t k = 0; k < m; ++k) {
    const int32_t i = set[k];
    wd[k] = std::max(bx1[i] - bx0[i], by1[i] - by0[i]);
  }
  std::vector<double> ws(wd);
  std::nth_element(ws.begin(), ws.begin() + std::ptrdiff_t(m / 2), ws.end());
  const double wcut = (max_levels > 0 && levels >= max_levels) ? HUGE_VAL : 1.5 * ws[m / 2];
  std::vector<int32_t> narrow, wide;
  for (std::size_t k = 0; k < m; ++k)
    (wd[k] <= wcut ? narrow : wide).push_back(set[k]);
  const std::size_t n = narrow.size();
  double wmax = 0, ymin = 1e300, ymax = -1e300, xmin = 1e300, xmax = -1e300;
  for (int32_t i : narrow) {
    wmax = std::max(wmax, std::max(bx1[i] - bx0[i], by1[i] - by0[i]));
    const double cxm = 0.5 * (bx0[i] + bx1[i]), cym = 0.5 * (by0[i] + by1[i]);
    ymin = std::min(ymin, cym);
    ymax = std::max(ymax, cym);
    xmin = std::min(xmin, cxm);
    xmax = std::max(xmax, cxm);
  }
  const bool per = period > 0;
  // Any cell at least as wide as the widest box finds the same pairs. One
  // element far from the rest (a grain flung off) would make a grid of that
  // width arbitrarily large, and its cell counts overflow int: widen the cells
  // until the grid holds at most about 4 cells per element.
  double cell = wmax * 1.0000001;
  {
    const double span_x = per ? period : xmax - xmin, span_y = ymax - ymin,
                 max_cells = 4.0 * double(n) + 64;
    while (cell > 0 && (span_x / cell + 1) * (span_y / cell + 1) > max_cells)
      cell *= 2;
  }
  if (!(cell > 0)) cell = 1; // all boxes points (skin 0, collapsed elements): any cell works
  int nx, ny;
  double x0 = xmin;
  if (per) {
    nx = std::max(1, int(std::floor(period / cell)));
    x0 = 0;
  } else {
    nx = std::max(1, int((xmax - xmin) / cell) + 1);
  }
  ny = std::max(1, int((ymax - ymin) / cell) + 1);
  const double cwx = per ? period / nx : cell;
  std::vector<int32_t> cix(n), ciy(n);
  std::vector<int32_t>& cs = cell_start;
  cs.assign(std::size_t(nx) * ny + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    const int32_t i = narrow[k];
    double cxm = 0.5 * (bx0[i] + bx1[i]);
    if (per) cxm -= period * std::floor(cxm / period);
    int ix = int((cxm - x0) / cwx), iy = int((0.5 * (by0[i] + by1[i]) - ymin) / cell);
    ix = std::min(std::max(ix, 0), nx - 1);
    iy = std::min(std::max(iy, 0), ny - 1);
    cix[k] = ix;
    ciy[k] = iy;
    ++cs[std::size_t(iy) * nx + ix + 1];
  }
  for (std::size_t c = 0; c + 1 < cs.size(); ++c)
    cs[c + 1] += cs[c];
  cell_items.resize(n);
  {
    std::vector<int32_t> fill(cs.begin(), cs.end() - 1);
    for (std::size_t k = 0; k < n; ++k)
      cell_items[fill[std::size_t(ciy[k]) * nx + cix[k]]++] = int32_t(k);
  }
  // The searches below only read the grid; each thread keeps its pairs, and
  // find() sorts them all by (a, b) at the end: every pair is found once, so
  // the list does not depend on the thread count or the schedule.
  const int nth = parallel ? omp_get_max_threads() : 1;
  std::vector<std::vector<Found>> part(std::size_t(std::max(1, nth)));
#pragma omp parallel num_threads(nth) if (nth > 1)
  {
    std::vector<Found>& out = part[std::size_t(omp_get_thread_num())];
    // narrow-narrow: the 3 x 3 neighbourhood of each item's cell
    const int rx = (per && nx < 3) ? 0 : 1; // with < 3 columns every column is a neighbour
#pragma omp for schedule(dynamic, 256) nowait
    for (std::size_t k = 0; k < n; ++k) {
      const int32_t i = narrow[k];
      const int32_t gi = group[elems[i]];
      for (int dy = -1; dy <= 1; ++dy) {
        const int jy = ciy[k] + dy;
        if (jy < 0 || jy >= ny) continue;
        const int xa = rx ? -1 : 0, xb = rx ? 1 : nx - 1;
        for (int dxx = xa; dxx <= xb; ++dxx) {
          int jx = rx ? cix[k] + dxx : dxx;
          if (per)
            jx = (jx % nx + nx) % nx;
          else if (jx < 0 || jx >= nx)
            continue;
          const std::size_t c = std::size_t(jy) * nx + jx;
          for (int32_t q = cs[c]; q < cs[c + 1]; ++q) {
            const int32_t j = narrow[cell_items[q]];
            if (elems[j] <= elems[i] || group[elems[j]] == gi) continue;
            test(std::size_t(i), std::size_t(j), elems, period, out);
          }
        }
      }
    }
    // wide-narrow: a narrow box meeting a wide one has its centre within half a
    // cell of it, so the wide item scans the cells of the centres in its box
    // grown by half a cell. The cell index of a centre, clamp(int((c - c0) /
    // cell)), is monotone in c, so the index range of the grown box's ends holds
    // every such centre exactly; across the periodic wrap the columns get one
    // more on each side for the rounding of the wrap.
    auto index = [](double c, double c0, double width, int count) {
      const double v = std::min(std::max((c - c0) / width, -1.0), double(count));
      return std::min(std::max(int(v), 0), count - 1);
    };
#pragma omp for schedule(dynamic, 16)
    for (std::size_t w = 0; w < wide.size(); ++w) {
      const int32_t i = wide[w];
      const int32_t gi = group[elems[i]];
      const double half = 0.5 * cell;
      if (by1[i] + half < ymin || by0[i] - half > ymax) continue;
      const int iy0 = index(by0[i] - half, ymin, cell, ny),
                iy1 = index(by1[i] + half, ymin, cell, ny);
      int u0, u1;
      bool wrap = false;
      if (per) {
        const double span = bx1[i] - bx0[i] + cell;
        double xs = bx0[i] - half;
        xs -= period * std::floor(xs / period);
        u0 = int(std::floor(xs / cwx)) - 1;
        u1 = int(std::floor((xs + span) / cwx)) + 1;
        if (span + 2 * cwx >= period || u1 - u0 + 1 >= nx) {
          u0 = 0;
          u1 = nx - 1;
        } else {
          wrap = true;
        }
      } else {
        if (bx1[i] + half < xmin || bx0[i] - half > xmax) continue;
        u0 = index(bx0[i] - half, x0, cell, nx);
        u1 = index(bx1[i] + half, x0, cell, nx);
      }
      for (int jy = iy0; jy <= iy1; ++jy)
        for (int u = u0; u <= u1; ++u) {
          const int jx = wrap ? (u % nx + nx) % nx : u;
          const std::size_t c = std::size_t(jy) * nx + jx;
          for (int32_t q = cs[c]; q < cs[c + 1]; ++q) {
            const int32_t j = narrow[cell_items[q]];
            if (group[elems[j]] == gi) continue;
            if (elems[i] < elems[j])
              test(std::size_t(i), std::size_t(j), elems, period, out);
            else
              test(std::size_t(j), std::size_t(i), elems, period, out);
          }
        }
    }
  } // omp parallel
  for (const auto& v : part)
    found_.insert(found_.end(), v.begin(), v.end());
  level(wide, elems, group, period);
}

} // namespace gouge::solver
