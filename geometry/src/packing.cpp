// Dense bidisperse disk packing between two rough faces.
//
// Method: soft-disk jamming. Random sequential addition saturates near 0.55 in
// 2-D, far below the ~0.84 of random close packing of bidisperse disks
// (O'Hern, Silbert, Liu & Nagel, PRE 68, 011306 (2003)), so it cannot reach
// the 0.80 the FDEM scene needs. Here, in units of d_small with unit stiffness
// and mass and a harmonic overlap energy (disk-disk, disk-face, disk-wall):
//   1. N is chosen from the gap area at a fraction just below bulk jamming;
//      sizes are shuffled by the seed; centres are placed uniformly in the gap
//      with radii s r, s = 0.65;
//   2. thermal growth: molecular dynamics at a small temperature while s grows
//      to 1, growth pausing at the pack's pressure limit and the most
//      compressed disk removed when it stays stuck; then cooling (anneal);
//   3. athermal quench with FIRE (Bitzek et al., PRL 97, 170201 (2006), in the
//      semi-implicit form of Guenole et al., Comput. Mater. Sci. 175, 109584
//      (2020)); while it stays jammed the most compressed disks are removed,
//      keeping the small:large ratio;
//   4. an exact check against the true radii plus `gap`, with CGAL's
//      point-segment distance for the faces; any disk still violating it is
//      removed, so the returned pack always satisfies the clearance.
// CGAL's Kd_tree with a Fuzzy_sphere query builds the Verlet neighbour lists
// (with periodic images in x), so a sweep costs O(N) and a rebuild O(N log N).
// The faces' segments are binned along x for the same reason.
// Measured fractions and timings: geometry/README-packing.md.
#include "gouge/geometry/packing.hpp"

#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_2.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>
#include <boost/iterator/counting_iterator.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

namespace gouge::geometry {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Plain double arithmetic is enough: the tree only proposes candidates and every
// decision is a distance compared with a margin, never an orientation predicate.
using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_2;
using Segment = Kernel::Segment_2;
using PointMap = CGAL::Pointer_property_map<Point>::const_type;
using TreeTraits =
    CGAL::Search_traits_adapter<std::size_t, PointMap, CGAL::Search_traits_2<Kernel>>;
using Tree = CGAL::Kd_tree<TreeTraits>;
using Circle = CGAL::Fuzzy_sphere<TreeTraits>;

// xoshiro256** seeded by splitmix64 (Blackman & Vigna 2018): the same stream
// on every platform, unlike std:: distributions.
class Rng {
public:
  explicit Rng(uint64_t seed) {
    for (auto& w : s_) {
      seed += 0x9e3779b97f4a7c15ULL;
      uint64_t z = seed;
      z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
      z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
      w = z ^ (z >> 31);
    }
  }
  uint64_t next() {
    const uint64_t out = rotl(s_[1] * 5, 7) * 9, t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return out;
  }
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; } // [0, 1)
  uint64_t below(uint64_t n) { return next() % n; } // bias ~ n / 2^64: irrelevant here

private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

// A face polyline clipped to [0, L], with its segments binned along x so that a
// disk finds the few segments near it in O(1).
struct Face {
  std::vector<double> x, y;
  double bin_w = 1;
  int nbins = 1;
  std::vector<int> bin_start, bin_seg; // CSR: segments overlapping each bin

  int segments() const { return static_cast<int>(x.size()) - 1; }

  double y_at(double xq) const {
    xq = std::min(std::max(xq, x.front()), x.back());
    size_t i = std::upper_bound(x.begin(), x.end(), xq) - x.begin();
    i = std::min(std::max<size_t>(i, 1), x.size() - 1);
    const double t = (x[i] == x[i - 1]) ? 0.0 : (xq - x[i - 1]) / (x[i] - x[i - 1]);
    return y[i - 1] + t * (y[i] - y[i - 1]);
  }

  void build_bins(double length, double width) {
    nbins = std::max(1, static_cast<int>(length / width));
    bin_w = length / nbins;
    std::vector<std::vector<int>> lists(nbins);
    for (int s = 0; s < segments(); ++s) {
      const int b0 = std::clamp(static_cast<int>(std::floor(x[s] / bin_w)), 0, nbins - 1);
      const int b1 = std::clamp(static_cast<int>(std::floor(x[s + 1] / bin_w)), 0, nbins - 1);
      for (int b = b0; b <= b1; ++b)
        lists[b].push_back(s);
    }
    bin_start.assign(1, 0);
    bin_seg.clear();
    for (auto& l : lists) {
      bin_seg.insert(bin_seg.end(), l.begin(), l.end());
      bin_start.push_back(static_cast<int>(bin_seg.size()));
    }
  }

  // Segments whose x-range meets [xc - R, xc + R], each with the x shift of
  // the periodic image it is seen through (0 in wall mode). A segment outside
  // that range is farther than R from (xc, .), so the search is exact.
  void near(double xc, double R, bool periodic, double length,
            std::vector<std::pair<int, double>>& out) const {
    out.clear();
    const double shifts[3] = {0.0, -length, length};
    for (int k = 0; k < (periodic ? 3 : 1); ++k) {
      const double sh = shifts[k];
      const double lo = std::max(xc - R - sh, 0.0), hi = std::min(xc + R - sh, length);
      if (lo > hi) continue;
      const int b0 = std::clamp(static_cast<int>(std::floor(lo / bin_w)), 0, nbins - 1);
      const int b1 = std::clamp(static_cast<int>(std::floor(hi / bin_w)), 0, nbins - 1);
      for (int b = b0; b <= b1; ++b)
        for (int q = bin_start[b]; q < bin_start[b + 1]; ++q) {
          const int s = bin_seg[q];
          if (x[s + 1] >= lo && x[s] <= hi) out.emplace_back(s, sh);
        }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }
};

// Polyline (x ascending, covering [0, L]) clipped to [0, L], scaled by 1/unit.
Face make_face(const std::vector<double>& px, const std::vector<double>& py, double length,
               double unit, const char* name) {
  const std::string who = std::string("pack_disks: ") + name + " face ";
  if (px.size() != py.size() || px.size() < 2)
    throw std::invalid_argument(who + "needs matching x and y arrays with at least 2 points");
  for (size_t i = 0; i < px.size(); ++i) {
    if (!std::isfinite(px[i]) || !std::isfinite(py[i]))
      throw std::invalid_argument(who + "has a non-finite coordinate");
    if (i > 0 && !(px[i] > px[i - 1]))
      throw std::invalid_argument(who + "x must be strictly ascending (index " + std::to_string(i) +
                                  ")");
  }
  const double tol = 1e-9 * length;
  if (px.front() > tol || px.back() < length - tol)
    throw std::invalid_argument(who + "must cover [0, L]: it spans [" + std::to_string(px.front()) +
                                ", " + std::to_string(px.back()) + "] m");
  Face raw;
  raw.x = px;
  raw.y = py;
  Face f;
  f.x.push_back(0.0);
  f.y.push_back(raw.y_at(0.0) / unit);
  for (size_t i = 0; i < px.size(); ++i)
    if (px[i] > tol && px[i] < length - tol) {
      f.x.push_back(px[i] / unit);
      f.y.push_back(py[i] / unit);
    }
  f.x.push_back(length / unit);
  f.y.push_back(raw.y_at(length) / unit);
  return f;
}

double face_integral(const Face& f) {
  double a = 0;
  for (int s = 0; s < f.segments(); ++s)
    a += 0.5 * (f.y[s] + f.y[s + 1]) * (f.x[s + 1] - f.x[s]);
  return a;
}

class Packer {
public:
  Packer(const PackingParams& p, int attempt) : p_(p), attempt_(attempt) { setup(); }
  PackingResult run();

private:
  // ---- set-up ------------------------------------------------------------
  void setup();
  void place(Rng& rng, double s);
  void set_scale(double s);
  // ---- neighbour lists ---------------------------------------------------
  void build_lists(double s);
  bool lists_stale(double s) const;
  // ---- relaxation --------------------------------------------------------
  struct Sweep {
    double energy = 0, max_overlap = 0, fmax = 0;
  };
  Sweep forces(bool per_disk);
  enum class Relax { converged, stalled, capped };
  Relax relax(double s, int max_steps, double tol, int& steps);
  void remove_compressed(int k, double s = 1.0);
  void anneal(Rng& rng, double s_from, double temperature, long max_steps);
  void erase(const std::vector<char>& drop);
  int fill(int max_trials, double tol);
  double empty_radius(const Tree& tree, const std::vector<Point>& pts,
                      const std::vector<int32_t>& owner, double qx, double qy) const;
  // ---- exact check ------------------------------------------------------
  std::vector<double> clearances(double& min_c) const;
  void wrap();

  PackingParams p_;
  int attempt_ = 0;
  double unit_ = 1, L_ = 1, g_ = 0, margin_ = 0, skin_ = 0.3, rmax_ = 0;
  double rs_ = 0, rl_ = 0; // scaled radii
  bool periodic_ = true;
  Face face_[2];        // 0 lower, 1 upper
  double gap_area_ = 0; // scaled
  int target_small_ = 0, target_large_ = 0;

  // Per-disk state, one array per property (scaled units).
  // re_ is the radius the relaxation sees, s r while the disks grow.
  std::vector<double> x_, y_, r_, re_, vx_, vy_, fx_, fy_, ov_, xb_, yb_;
  std::vector<int8_t> large_;
  double sb_ = 0, sb_scale_ = 1; // scale at the last list build; current scale
  bool have_lists_ = false;

  // Verlet lists: pairs (i < j) with the x shift of j's image; face candidates
  // per disk in CSR (fc_start), encoded as segment + face * (1 << 30).
  std::vector<int32_t> pi_, pj_;
  std::vector<double> pshift_;
  std::vector<int32_t> fc_start_, fc_seg_;
  std::vector<double> fc_shift_;
  long rebuilds_ = 0, steps_total_ = 0;
};

void Packer::setup() {
  const auto bad = [](const std::string& m) { throw std::invalid_argument("pack_disks: " + m); };
  if (!(p_.length > 0) || !std::isfinite(p_.length)) bad("length must be positive");
  if (!(p_.d_small > 0) || !(p_.d_large >= p_.d_small) || !std::isfinite(p_.d_large))
    bad("need 0 < d_small <= d_large");
  if (!(p_.number_ratio >= 0) || !std::isfinite(p_.number_ratio)) bad("number_ratio must be >= 0");
  if (!(p_.gap >= 0) || !(p_.gap < 0.1 * p_.d_small)) bad("gap must be in [0, 0.1 d_small)");
  if (p_.polygon_sides < 3) bad("polygon_sides must be at least 3");
  if (!(p_.nominal_area >= 0)) bad("nominal_area must be >= 0 (0 = use the gap area)");

  unit_ = p_.d_small;
  L_ = p_.length / unit_;
  periodic_ = p_.periodic;
  rs_ = 0.5;
  rl_ = 0.5 * p_.d_large / unit_;
  rmax_ = rl_;
  g_ = p_.gap / unit_;
  // The relaxation works with gap + margin so that a pack it calls converged
  // clears the true gap with room for round-off (0.2 micron at d = 1.2 mm).
  margin_ = 2e-4;
  if (periodic_ && L_ < 2 * (2 * rmax_ + g_ + margin_ + skin_))
    bad("a periodic layer must be longer than two large-disk diameters");

  face_[0] = make_face(p_.lower_x, p_.lower_y, p_.length, unit_, "lower");
  face_[1] = make_face(p_.upper_x, p_.upper_y, p_.length, unit_, "upper");

  // The difference of two piecewise-linear functions is smallest at a vertex.
  double thin = std::numeric_limits<double>::infinity(), thin_x = 0;
  for (int f = 0; f < 2; ++f)
    for (double xv : face_[f].x) {
      const double h = face_[1].y_at(xv) - face_[0].y_at(xv);
      if (h < thin) {
        thin = h;
        thin_x = xv;
      }
    }
  if (thin < 2 * rmax_ + 2 * g_)
    throw std::runtime_error("pack_disks: the gap between the faces is " +
                             std::to_string(thin * unit_ * 1e3) +
                             " mm at x = " + std::to_string(thin_x * unit_) +
                             " m, thinner than the largest grain (d_large + 2 gap = " +
                             std::to_string((p_.d_large + 2 * p_.gap) * 1e3) + " mm)");
  for (auto& f : face_)
    f.build_bins(L_, 2 * rmax_);
  gap_area_ = face_integral(face_[1]) - face_integral(face_[0]);
}

void Packer::set_scale(double s) {
  sb_scale_ = s;
  re_.resize(r_.size());
  for (size_t i = 0; i < r_.size(); ++i)
    re_[i] = s * r_[i];
}

// Centres uniformly at random in the gap at the starting scale s (overlaps are
// allowed: the relaxation removes them).
void Packer::place(Rng& rng, double s) {
  const int n = static_cast<int>(r_.size());
  x_.assign(n, 0);
  y_.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    const double c = s * r_[i] + g_ + margin_;
    for (int tries = 0;; ++tries) {
      const double xi = periodic_ ? L_ * rng.uniform() : c + (L_ - 2 * c) * rng.uniform();
      const double lo = face_[0].y_at(xi) + c, hi = face_[1].y_at(xi) - c;
      const double u = rng.uniform();
      if (hi > lo || tries > 1000) {
        x_[i] = xi;
        y_[i] = lo + u * std::max(hi - lo, 0.0);
        break;
      }
    }
  }
  set_scale(s);
}

void Packer::wrap() {
  if (!periodic_) return;
  for (auto& xi : x_) {
    xi -= L_ * std::floor(xi / L_);
    if (xi >= L_) xi = 0; // floor round-off at xi = -tiny
  }
}

void Packer::build_lists(double s) {
  wrap();
  const int n = static_cast<int>(x_.size());
  const double reach = 2 * rmax_ + g_ + margin_ + skin_;
  std::vector<Point> pts;
  std::vector<int32_t> owner;
  std::vector<double> shift;
  pts.reserve(n + n / 4);
  for (int i = 0; i < n; ++i) {
    pts.emplace_back(x_[i], y_[i]);
    owner.push_back(i);
    shift.push_back(0);
  }
  if (periodic_)
    for (int i = 0; i < n; ++i) {
      if (x_[i] < reach) {
        pts.emplace_back(x_[i] + L_, y_[i]);
        owner.push_back(i);
        shift.push_back(L_);
      }
      if (x_[i] > L_ - reach) {
        pts.emplace_back(x_[i] - L_, y_[i]);
        owner.push_back(i);
        shift.push_back(-L_);
      }
    }
  Tree tree(boost::counting_iterator<std::size_t>(0),
            boost::counting_iterator<std::size_t>(pts.size()), Tree::Splitter(),
            TreeTraits(PointMap(pts.data())));
  tree.build();

  pi_.clear();
  pj_.clear();
  pshift_.clear();
  std::vector<std::size_t> hits;
  std::vector<std::pair<int32_t, double>> mine;
  for (int i = 0; i < n; ++i) {
    hits.clear();
    tree.search(
        std::back_inserter(hits),
        Circle(Point(x_[i], y_[i]), re_[i] + rmax_ + g_ + margin_ + skin_, 0.0, tree.traits()));
    mine.clear();
    for (std::size_t h : hits)
      if (owner[h] > i) mine.emplace_back(owner[h], shift[h]);
    std::sort(mine.begin(), mine.end()); // fixed order, whatever the tree returns
    for (auto& m : mine) {
      pi_.push_back(i);
      pj_.push_back(m.first);
      pshift_.push_back(m.second);
    }
  }

  fc_start_.assign(1, 0);
  fc_seg_.clear();
  fc_shift_.clear();
  std::vector<std::pair<int, double>> segs;
  for (int i = 0; i < n; ++i) {
    const double R = re_[i] + g_ + margin_ + skin_;
    const Point c(x_[i], y_[i]);
    for (int f = 0; f < 2; ++f) {
      const Face& F = face_[f];
      F.near(x_[i], R, periodic_, L_, segs);
      for (auto& [sg, sh] : segs) {
        const Segment seg(Point(F.x[sg] + sh, F.y[sg]), Point(F.x[sg + 1] + sh, F.y[sg + 1]));
        if (CGAL::squared_distance(c, seg) < R * R) {
          fc_seg_.push_back(sg + (f << 30));
          fc_shift_.push_back(sh);
        }
      }
    }
    fc_start_.push_back(static_cast<int32_t>(fc_seg_.size()));
  }
  xb_ = x_;
  yb_ = y_;
  sb_ = s;
  have_lists_ = true;
  ++rebuilds_;
}

bool Packer::lists_stale(double s) const {
  if (!have_lists_) return true;
  double d2 = 0;
  for (size_t i = 0; i < x_.size(); ++i) {
    const double dx = x_[i] - xb_[i], dy = y_[i] - yb_[i];
    d2 = std::max(d2, dx * dx + dy * dy);
  }
  return 2 * std::sqrt(d2) + 2 * rmax_ * (s - sb_) > skin_;
}

// Harmonic overlap forces f = delta along the contact normal (energy delta^2/2)
// for disk pairs, disk-face segments and, in wall mode, the walls x = 0, L.
Packer::Sweep Packer::forces(bool per_disk) {
  const int n = static_cast<int>(x_.size());
  std::fill(fx_.begin(), fx_.end(), 0.0);
  std::fill(fy_.begin(), fy_.end(), 0.0);
  if (per_disk) std::fill(ov_.begin(), ov_.end(), 0.0);
  Sweep sw;
  const double gg = g_ + margin_;
  for (size_t q = 0; q < pi_.size(); ++q) {
    const int i = pi_[q], j = pj_[q];
    const double dx = x_[j] + pshift_[q] - x_[i], dy = y_[j] - y_[i];
    const double sig = re_[i] + re_[j] + gg;
    const double d2 = dx * dx + dy * dy;
    if (d2 >= sig * sig) continue;
    const double d = std::sqrt(d2), del = sig - d;
    const double nx = d > 0 ? dx / d : 1.0, ny = d > 0 ? dy / d : 0.0;
    fx_[i] -= del * nx;
    fy_[i] -= del * ny;
    fx_[j] += del * nx;
    fy_[j] += del * ny;
    sw.energy += 0.5 * del * del;
    sw.max_overlap = std::max(sw.max_overlap, del);
    if (per_disk) {
      ov_[i] += del / sig;
      ov_[j] += del / sig;
    }
  }
  for (int i = 0; i < n; ++i) {
    const double sig = re_[i] + gg;
    double fxi = 0, fyi = 0, e = 0, mo = 0;
    const auto push = [&](double del, double nx, double ny) {
      fxi += del * nx;
      fyi += del * ny;
      e += 0.5 * del * del;
      mo = std::max(mo, del);
    };
    int q = fc_start_[i];
    for (int f = 0; f < 2; ++f) {
      const int q_end = [&] {
        int e2 = q;
        while (e2 < fc_start_[i + 1] && (fc_seg_[e2] >> 30) == f)
          ++e2;
        return e2;
      }();
      if (q == q_end) continue;
      const Face& F = face_[f];
      // A centre pushed through the face is sent straight back across it;
      // the segment forces would push it further out.
      const double yf = F.y_at(periodic_ ? x_[i] - L_ * std::floor(x_[i] / L_) : x_[i]);
      const double side = f == 0 ? y_[i] - yf : yf - y_[i];
      if (side <= 0) {
        push(sig - side, 0.0, f == 0 ? 1.0 : -1.0);
        q = q_end;
        continue;
      }
      for (; q < q_end; ++q) {
        const int sg = fc_seg_[q] & ((1 << 30) - 1);
        const double ax = F.x[sg] + fc_shift_[q], ay = F.y[sg];
        const double bx = F.x[sg + 1] + fc_shift_[q], by = F.y[sg + 1];
        const double ex = bx - ax, ey = by - ay;
        double t = ((x_[i] - ax) * ex + (y_[i] - ay) * ey) / (ex * ex + ey * ey);
        t = std::min(std::max(t, 0.0), 1.0);
        const double dx = x_[i] - (ax + t * ex), dy = y_[i] - (ay + t * ey);
        const double d2 = dx * dx + dy * dy;
        if (d2 >= sig * sig) continue;
        const double d = std::sqrt(d2);
        if (d > 0)
          push(sig - d, dx / d, dy / d);
        else
          push(sig, 0.0, f == 0 ? 1.0 : -1.0);
      }
    }
    if (!periodic_) {
      if (x_[i] < sig) push(sig - x_[i], 1.0, 0.0);
      if (x_[i] > L_ - sig) push(x_[i] - (L_ - sig), -1.0, 0.0);
    }
    fx_[i] += fxi;
    fy_[i] += fyi;
    sw.energy += e;
    sw.max_overlap = std::max(sw.max_overlap, mo);
    if (per_disk) ov_[i] += 2 * mo / sig; // a face presses like a disk pair does
  }
  for (int i = 0; i < n; ++i)
    sw.fmax = std::max(sw.fmax, std::abs(fx_[i]) + std::abs(fy_[i]));
  return sw;
}

// FIRE 2.0 (Guenole 2020, Alg. 2) with standard parameters. Returns when the
// largest overlap is below `tol`, when the energy stalls (a jammed pack), or
// after max_steps.
Packer::Relax Packer::relax(double s, int max_steps, double tol, int& steps) {
  const int n = static_cast<int>(x_.size());
  const double dt_max = 0.3, dt_min = 0.002, f_inc = 1.1, f_dec = 0.5, a0 = 0.1, f_a = 0.99;
  const double step_cap = 0.02; // per-step displacement cap: no tunnelling
  const int n_delay = 5, check_every = 2000;
  double dt = 0.05, alpha = a0;
  int n_pos = 0;
  std::fill(vx_.begin(), vx_.end(), 0.0);
  std::fill(vy_.begin(), vy_.end(), 0.0);
  set_scale(s);
  if (lists_stale(s)) build_lists(s);
  Sweep sw = forces(false);
  double e_check = sw.energy;
  for (steps = 0; steps < max_steps; ++steps) {
    if (sw.max_overlap <= tol) return Relax::converged;
    if (steps > 0 && steps % check_every == 0) {
      if (sw.energy > 0.99 * e_check) return Relax::stalled;
      e_check = sw.energy;
    }
    double P = 0, vv = 0, ff = 0;
    for (int i = 0; i < n; ++i) {
      P += fx_[i] * vx_[i] + fy_[i] * vy_[i];
      vv += vx_[i] * vx_[i] + vy_[i] * vy_[i];
      ff += fx_[i] * fx_[i] + fy_[i] * fy_[i];
    }
    if (P > 0) {
      if (++n_pos > n_delay) {
        dt = std::min(dt * f_inc, dt_max);
        alpha *= f_a;
      }
    } else {
      n_pos = 0;
      dt = std::max(dt * f_dec, dt_min);
      alpha = a0;
      for (int i = 0; i < n; ++i) {
        x_[i] -= 0.5 * dt * vx_[i];
        y_[i] -= 0.5 * dt * vy_[i];
        vx_[i] = vy_[i] = 0;
      }
      vv = 0;
    }
    // Semi-implicit Euler with the FIRE velocity mixing.
    double vv2 = 0;
    for (int i = 0; i < n; ++i) {
      vx_[i] += dt * fx_[i];
      vy_[i] += dt * fy_[i];
      vv2 += vx_[i] * vx_[i] + vy_[i] * vy_[i];
    }
    (void)vv;
    const double mix = ff > 0 ? alpha * std::sqrt(vv2 / ff) : 0.0;
    for (int i = 0; i < n; ++i) {
      vx_[i] = (1 - alpha) * vx_[i] + mix * fx_[i];
      vy_[i] = (1 - alpha) * vy_[i] + mix * fy_[i];
      double ux = dt * vx_[i], uy = dt * vy_[i];
      const double u = std::sqrt(ux * ux + uy * uy);
      if (u > step_cap) {
        ux *= step_cap / u;
        uy *= step_cap / u;
      }
      x_[i] += ux;
      y_[i] += uy;
    }
    if (lists_stale(s)) build_lists(s);
    sw = forces(false);
    ++steps_total_;
  }
  return sw.max_overlap <= tol ? Relax::converged : Relax::capped;
}

// Thermal growth: molecular dynamics of the soft disks at temperature T
// (velocity rescaling every 10 steps) while the radii grow from s0 to 1. Growth
// pauses while the overlap energy exceeds kT per disk, i.e. while the pack is
// at its pressure limit; stuck for long, it sheds its most compressed disk.
// Thermal motion lets the pack rearrange as it densifies, as the
// Lubachevsky-Stillinger algorithm does for hard disks (J. Stat. Phys. 60, 561
// (1990)); the pack is then cooled at full size so the thermal overlaps
// (~sqrt(T)) shrink before the final athermal quench.
void Packer::anneal(Rng& rng, double s, double temperature, long max_steps) {
  const double dt = 0.1, step_cap = 0.02, t_end = 1e-3 * temperature;
  const long grow_steps = max_steps / 2, stuck_max = 2000;
  const double ds = (1.0 - s) / (0.8 * grow_steps);
  const double decay =
      std::pow(t_end / temperature, 1.0 / static_cast<double>(max_steps - grow_steps));
  int n = static_cast<int>(x_.size());
  const double v0 = std::sqrt(3 * temperature);
  for (int i = 0; i < n; ++i) {
    vx_[i] = v0 * (2 * rng.uniform() - 1);
    vy_[i] = v0 * (2 * rng.uniform() - 1);
  }
  set_scale(s);
  if (lists_stale(s)) build_lists(s);
  Sweep sw = forces(false);
  long stuck = 0;
  for (long step = 0; step < max_steps; ++step) {
    if (s >= 1.0) {
      if (sw.energy == 0) break;
      temperature = std::max(temperature * decay, t_end);
    }
    for (int i = 0; i < n; ++i) {
      vx_[i] += dt * fx_[i];
      vy_[i] += dt * fy_[i];
      double ux = dt * vx_[i], uy = dt * vy_[i];
      const double u = std::sqrt(ux * ux + uy * uy);
      if (u > step_cap) {
        ux *= step_cap / u;
        uy *= step_cap / u;
      }
      x_[i] += ux;
      y_[i] += uy;
    }
    if (step % 10 == 0) {
      double ke = 0;
      for (int i = 0; i < n; ++i)
        ke += 0.5 * (vx_[i] * vx_[i] + vy_[i] * vy_[i]);
      const double f = ke > 0 ? std::sqrt(n * temperature / ke) : 1.0;
      for (int i = 0; i < n; ++i) {
        vx_[i] *= f;
        vy_[i] *= f;
      }
    }
    if (sw.energy < temperature * n) {
      if (s < 1.0) set_scale(s = std::min(1.0, s + ds));
      stuck = 0;
    } else if (++stuck > stuck_max) {
      remove_compressed(1, s);
      n = static_cast<int>(x_.size());
      stuck = 0;
    }
    if (lists_stale(s)) build_lists(s);
    sw = forces(false);
    ++steps_total_;
    if (p_.verbose && step % 10000 == 0)
      std::fprintf(stderr, "pack_disks: anneal step %ld s=%.4f n=%d E/(N kT)=%.3f\n", step, s, n,
                   sw.energy / n / temperature);
  }
  if (s < 1.0) set_scale(1.0);
}

void Packer::erase(const std::vector<char>& drop) {
  size_t w = 0;
  for (size_t i = 0; i < x_.size(); ++i) {
    if (drop[i]) continue;
    x_[w] = x_[i];
    y_[w] = y_[i];
    r_[w] = r_[i];
    vx_[w] = vx_[i];
    vy_[w] = vy_[i];
    large_[w] = large_[i];
    ++w;
  }
  for (auto* v : {&x_, &y_, &r_, &vx_, &vy_, &fx_, &fy_, &ov_})
    v->resize(w);
  large_.resize(w);
  re_.resize(w);
  set_scale(sb_scale_);
  have_lists_ = false;
}

// Removes the k most compressed disks (sum of relative overlaps), choosing each
// time the size whose removal keeps n_small/n_large nearest number_ratio.
void Packer::remove_compressed(int k, double s) {
  if (lists_stale(s)) build_lists(s);
  forces(true);
  const int n = static_cast<int>(x_.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return ov_[a] > ov_[b]; });
  int ns = 0, nl = 0;
  for (int i = 0; i < n; ++i)
    (large_[i] ? nl : ns)++;
  std::vector<char> drop(n, 0);
  size_t cs = 0, cl = 0; // cursors into `order` for each size
  for (int m = 0; m < k; ++m) {
    // Keep ns : nl = ratio : 1, i.e. ns - ratio nl near 0.
    const double ex_s = std::abs((ns - 1) - p_.number_ratio * nl);
    const double ex_l = std::abs(ns - p_.number_ratio * (nl - 1));
    const bool take_large = (ex_l < ex_s && nl > 0) || ns == 0;
    size_t& c = take_large ? cl : cs;
    while (c < order.size() && (large_[order[c]] != (take_large ? 1 : 0) || drop[order[c]]))
      ++c;
    if (c >= order.size()) break;
    drop[order[c]] = 1;
    (take_large ? nl : ns)--;
  }
  erase(drop);
}

// Exact clearance of each disk against its neighbours, the faces (CGAL point
// segment distance) and the walls, with the true radii in scaled units.
std::vector<double> Packer::clearances(double& min_c) const {
  const int n = static_cast<int>(x_.size());
  std::vector<double> c(n, std::numeric_limits<double>::infinity());
  const double reach = 2 * rmax_ + g_ + skin_;
  std::vector<Point> pts;
  std::vector<int32_t> owner;
  std::vector<double> shift;
  for (int i = 0; i < n; ++i) {
    pts.emplace_back(x_[i], y_[i]);
    owner.push_back(i);
    shift.push_back(0);
  }
  if (periodic_)
    for (int i = 0; i < n; ++i) {
      if (x_[i] < reach) {
        pts.emplace_back(x_[i] + L_, y_[i]);
        owner.push_back(i);
        shift.push_back(L_);
      }
      if (x_[i] > L_ - reach) {
        pts.emplace_back(x_[i] - L_, y_[i]);
        owner.push_back(i);
        shift.push_back(-L_);
      }
    }
  Tree tree(boost::counting_iterator<std::size_t>(0),
            boost::counting_iterator<std::size_t>(pts.size()), Tree::Splitter(),
            TreeTraits(PointMap(pts.data())));
  std::vector<std::size_t> hits;
  std::vector<std::pair<int, double>> segs;
  for (int i = 0; i < n; ++i) {
    hits.clear();
    tree.search(std::back_inserter(hits),
                Circle(Point(x_[i], y_[i]), r_[i] + rmax_ + g_ + skin_, 0.0, tree.traits()));
    for (std::size_t h : hits) {
      const int j = owner[h];
      if (j == i) continue;
      const double dx = x_[j] + shift[h] - x_[i], dy = y_[j] - y_[i];
      c[i] = std::min(c[i], std::sqrt(dx * dx + dy * dy) - r_[i] - r_[j]);
    }
    const Point p(x_[i], y_[i]);
    for (int f = 0; f < 2; ++f) {
      const Face& F = face_[f];
      const double yf = F.y_at(x_[i]);
      const double side = f == 0 ? y_[i] - yf : yf - y_[i];
      F.near(x_[i], r_[i] + g_ + skin_, periodic_, L_, segs);
      double d2 = std::numeric_limits<double>::infinity();
      for (auto& [sg, sh] : segs)
        d2 = std::min(d2, CGAL::squared_distance(p, Segment(Point(F.x[sg] + sh, F.y[sg]),
                                                            Point(F.x[sg + 1] + sh, F.y[sg + 1]))));
      const double d = std::sqrt(d2);
      c[i] = std::min(c[i], side > 0 ? d - r_[i] : -d - r_[i]);
    }
    if (!periodic_) c[i] = std::min({c[i], x_[i] - r_[i], L_ - x_[i] - r_[i]});
  }
  min_c = std::numeric_limits<double>::infinity();
  for (double v : c)
    min_c = std::min(min_c, v);
  return c;
}

// Largest circle centred at (qx, qy) that touches no disk, face or wall
// (scaled units; negative inside a disk). `tree` holds the disk centres with
// their periodic images.
double Packer::empty_radius(const Tree& tree, const std::vector<Point>& pts,
                            const std::vector<int32_t>& owner, double qx, double qy) const {
  double e = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> hits;
  tree.search(std::back_inserter(hits),
              Circle(Point(qx, qy), 2 * rmax_ + skin_, 0.0, tree.traits()));
  for (std::size_t h : hits) {
    const double dx = pts[h].x() - qx, dy = pts[h].y() - qy;
    e = std::min(e, std::sqrt(dx * dx + dy * dy) - r_[owner[h]]);
  }
  std::vector<std::pair<int, double>> segs;
  const Point p(qx, qy);
  for (int f = 0; f < 2; ++f) {
    const Face& F = face_[f];
    const double yf = F.y_at(qx);
    const double side = f == 0 ? qy - yf : yf - qy;
    if (side <= 0) return -1;
    F.near(qx, 2 * rmax_ + skin_, periodic_, L_, segs);
    double d2 = std::numeric_limits<double>::infinity();
    for (auto& [sg, sh] : segs)
      d2 = std::min(d2, CGAL::squared_distance(p, Segment(Point(F.x[sg] + sh, F.y[sg]),
                                                          Point(F.x[sg + 1] + sh, F.y[sg + 1]))));
    e = std::min(e, std::sqrt(d2));
  }
  if (!periodic_) e = std::min({e, qx, L_ - qx});
  return e;
}

// Void filling. A pack left by the removal rounds is just unjammed, and the
// removals can leave holes almost a disk wide. Scan the empty-circle field on
// a grid, refine its local maxima by pattern search, and insert a disk of the
// size the number ratio asks for where one nearly fits; keep it only when an
// athermal relaxation then converges (the pack stays unjammed), otherwise
// restore the pack exactly. Returns the number of disks added.
int Packer::fill(int max_trials, double tol) {
  int added = 0, trials = 0;
  std::vector<std::pair<double, double>> failed; // candidate sites that did not take a disk
  while (trials < max_trials) {
    wrap();
    const int n = static_cast<int>(x_.size());
    std::vector<Point> pts;
    std::vector<int32_t> owner;
    const double reach = 2 * rmax_ + skin_ + 1.0;
    for (int i = 0; i < n; ++i) {
      pts.emplace_back(x_[i], y_[i]);
      owner.push_back(i);
    }
    if (periodic_)
      for (int i = 0; i < n; ++i) {
        if (x_[i] < reach) {
          pts.emplace_back(x_[i] + L_, y_[i]);
          owner.push_back(i);
        }
        if (x_[i] > L_ - reach) {
          pts.emplace_back(x_[i] - L_, y_[i]);
          owner.push_back(i);
        }
      }
    Tree tree(boost::counting_iterator<std::size_t>(0),
              boost::counting_iterator<std::size_t>(pts.size()), Tree::Splitter(),
              TreeTraits(PointMap(pts.data())));
    tree.build();
    int ns = 0, nl = 0;
    for (int i = 0; i < n; ++i)
      (large_[i] ? nl : ns)++;
    const bool want_large =
        std::abs(ns - p_.number_ratio * (nl + 1)) < std::abs(ns + 1 - p_.number_ratio * nl);
    const double r_new = want_large ? rl_ : rs_;
    // Grid scan of the empty-circle field.
    const double h = 0.1;
    double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
    for (double v : face_[0].y)
      ymin = std::min(ymin, v);
    for (double v : face_[1].y)
      ymax = std::max(ymax, v);
    struct Site {
      double e, x, y;
    };
    std::vector<Site> sites;
    for (double qx = 0.5 * h; qx < L_; qx += h)
      for (double qy = ymin + 0.5 * h; qy < ymax; qy += h) {
        const double e = empty_radius(tree, pts, owner, qx, qy);
        if (e > 0.55 * r_new) sites.push_back({e, qx, qy});
      }
    std::stable_sort(sites.begin(), sites.end(),
                     [](const Site& a, const Site& b) { return a.e > b.e; });
    bool placed = false;
    for (std::size_t k = 0; k < sites.size() && !placed && trials < max_trials; ++k) {
      Site st = sites[k];
      bool seen = false;
      for (auto& [fx, fy] : failed)
        if (std::hypot(fx - st.x, fy - st.y) < 0.5) seen = true;
      if (seen) continue;
      // Pattern search for the local maximum of the empty radius.
      for (double step = 0.05; step > 1e-3; step *= 0.5)
        for (bool moved = true; moved;) {
          moved = false;
          const double dirs[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
          for (auto& d : dirs) {
            const double e = empty_radius(tree, pts, owner, st.x + step * d[0], st.y + step * d[1]);
            if (e > st.e) {
              st = {e, st.x + step * d[0], st.y + step * d[1]};
              moved = true;
            }
          }
        }
      failed.emplace_back(st.x, st.y);
      if (st.e < 0.6 * r_new) continue;
      ++trials;
      const std::vector<double> x0 = x_, y0 = y_;
      x_.push_back(st.x);
      y_.push_back(st.y);
      r_.push_back(r_new);
      large_.push_back(want_large ? 1 : 0);
      for (auto* v : {&vx_, &vy_, &fx_, &fy_, &ov_})
        v->push_back(0.0);
      set_scale(1.0);
      have_lists_ = false;
      int steps = 0;
      if (st.e >= r_new + g_ + margin_ || relax(1.0, 20000, tol, steps) == Relax::converged) {
        placed = true;
        ++added;
        failed.clear();
      } else {
        std::vector<char> drop(x_.size(), 0);
        drop.back() = 1;
        erase(drop);
        x_ = x0;
        y_ = y0;
        have_lists_ = false;
      }
    }
    if (!placed) break;
  }
  return added;
}

PackingResult Packer::run() {
  Rng rng(p_.seed + 0x632be59bd9b4e019ULL * static_cast<uint64_t>(attempt_));
  const double ratio = p_.number_ratio;
  const double a_mean = kPi * (ratio * rs_ * rs_ + rl_ * rl_) / (ratio + 1);
  // Just below bulk jamming (~0.84, O'Hern 2003) but above what a layer a few
  // grains thick jams at (its faces cost ~0.03): the removal of compressed
  // disks, not this guess, sets the final density (README-packing.md).
  const double phi_start = 0.835;
  const int n0 = std::max(1, static_cast<int>(std::lround(phi_start * gap_area_ / a_mean)));
  target_large_ = static_cast<int>(std::lround(n0 / (ratio + 1)));
  target_small_ = n0 - target_large_;
  large_.assign(n0, 0);
  for (int i = target_small_; i < n0; ++i)
    large_[i] = 1;
  for (int i = n0 - 1; i > 0; --i)
    std::swap(large_[i], large_[rng.below(i + 1)]); // Fisher-Yates
  r_.resize(n0);
  for (int i = 0; i < n0; ++i)
    r_[i] = large_[i] ? rl_ : rs_;
  for (auto* v : {&vx_, &vy_, &fx_, &fy_, &ov_})
    v->assign(n0, 0.0);

  const double s0 = std::sqrt(0.35 / phi_start);
  place(rng, s0);
  if (p_.verbose)
    std::fprintf(
        stderr,
        "pack_disks: %d disks (%d small, %d large) in gap area %.4g m^2, growing from s = %.3f\n",
        n0, target_small_, target_large_, gap_area_ * unit_ * unit_, s0);

  // Thermal growth with a budget of ~6e6 disk-steps (~0.5 s), 20000 to 60000
  // steps: longer anneals gained little in the measurements (README).
  const double temperature = 1e-5; // thermal overlaps ~ sqrt(T) = 0.3 % of d_small
  const long budget = std::max(20000L, std::min(60000L, static_cast<long>(6e6 / n0)));
  anneal(rng, s0, temperature, budget);

  // Athermal quench; while it stays jammed remove the most compressed disks.
  const double tol = 0.25 * margin_;
  int steps = 0;
  for (int round = 0; round < 400; ++round) {
    const Relax st = relax(1.0, 20000, tol, steps);
    if (st == Relax::converged) break;
    // Mean relative overlap ~ 1 - s_J of the jammed pack; N (1 - s_J^2) disks
    // would be in excess. Remove a fraction of that per round: overshooting
    // leaves holes.
    forces(true);
    double rel = 0;
    for (double v : ov_)
      rel += v;
    const int n = static_cast<int>(x_.size());
    rel /= std::max(1, n);
    const int k = std::clamp(static_cast<int>(n * rel / 3), 1, std::max(1, n / 50));
    if (p_.verbose)
      std::fprintf(stderr,
                   "pack_disks: round %d, %d disks jammed (mean rel. overlap %.2e), removing %d\n",
                   round, n, rel, k);
    remove_compressed(k);
  }

  // Each trial is one relaxation of the whole pack: bounded so that the paper
  // scene (2600 disks) stays well under a minute.
  const int added = fill(x_.size() <= 1000 ? 16 : 8, tol);
  if (p_.verbose) std::fprintf(stderr, "pack_disks: void filling added %d disks\n", added);

  // Exact check against the true clearance; drop violators (none expected).
  wrap();
  double min_c = 0;
  std::vector<double> c = clearances(min_c);
  if (min_c < g_) {
    std::vector<char> drop(c.size(), 0);
    int dropped = 0;
    for (size_t i = 0; i < c.size(); ++i)
      if (c[i] < g_) {
        drop[i] = 1;
        ++dropped;
      }
    if (p_.verbose)
      std::fprintf(stderr, "pack_disks: removing %d disks closer than gap\n", dropped);
    erase(drop);
    c = clearances(min_c);
  }

  PackingResult res;
  const int n = static_cast<int>(x_.size());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return x_[a] != x_[b] ? x_[a] < x_[b] : y_[a] < y_[b]; });
  double area = 0;
  for (int i : order) {
    res.disks.push_back({x_[i] * unit_, y_[i] * unit_, r_[i] * unit_});
    area += kPi * r_[i] * r_[i] * unit_ * unit_;
  }
  const double nominal = p_.nominal_area > 0 ? p_.nominal_area : gap_area_ * unit_ * unit_;
  const double m = p_.polygon_sides;
  res.disk_fraction = area / nominal;
  res.polygon_fraction = res.disk_fraction * m / (2 * kPi) * std::sin(2 * kPi / m);
  res.min_clearance = n > 0 ? min_c * unit_ : 0.0;
  if (p_.verbose) {
    int nl = 0;
    for (int i = 0; i < n; ++i)
      nl += large_[i];
    std::fprintf(
        stderr,
        "pack_disks: %d disks (%d small, %d large), disk fraction %.4f, polygon fraction %.4f, "
        "min clearance %.3g m, %ld FIRE steps, %ld list rebuilds\n",
        n, n - nl, nl, res.disk_fraction, res.polygon_fraction, res.min_clearance, steps_total_,
        rebuilds_);
  }
  return res;
}

} // namespace

// A small pack is a few hundred disks, where one disk more or less moves the
// fraction by ~1 %: take the densest of a few independent attempts (each a
// fixed sub-seed, so the choice is deterministic). Large packs average out.
PackingResult pack_disks(const PackingParams& p) {
  PackingResult best = Packer(p, 0).run();
  const size_t n = best.disks.size();
  const int attempts = n <= 300 ? 4 : n <= 1000 ? 2 : 1;
  for (int a = 1; a < attempts; ++a) {
    PackingResult r = Packer(p, a).run();
    if (p.verbose) std::fprintf(stderr, "pack_disks: attempt %d: %zu disks\n", a, r.disks.size());
    if (r.disks.size() > best.disks.size()) best = std::move(r);
  }
  return best;
}

} // namespace gouge::geometry
