// Munjiza's potential contact between two triangles, with normal damping and
// Coulomb friction, and the O(N) cell-grid broad phase with a Verlet skin.
//
// Potential of a triangle: phi = 3 min(lambda_0, lambda_1, lambda_2) with
// lambda_i its barycentric coordinates (1 at the centroid, 0 on the edges).
// Force on the contactor c (Munjiza 2004, sec. 2.4-2.6, eq. 2.45 in boundary form):
//   f_c = p Int_{c cap t} (grad phi_c - grad phi_t) dA
//       = -p Int_{edges of c inside t} phi_t n_c ds + p Int_{edges of t inside c} phi_c n_t ds,
// each segment force applied at the material points of both triangles (edge
// shape functions on the side that owns the edge, barycentric weights on the
// other), so that linear and angular momentum are conserved to round-off.
// phi is linear on each of the three sub-triangles (centroid, edge), so every
// clipped piece is integrated exactly by Simpson's rule.
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

namespace gouge::solver {

/// std::hypot(x, y) > 0, bit for bit, without the call (5 % of a mature
/// demo step when it was called for every touching pair): hypot is +inf when
/// either argument is infinite (even with the other NaN), NaN when either is
/// NaN otherwise, and else at least max(|x|, |y|), so positive exactly when
/// one of them is non-zero (C11 Annex F.10.4.3).
inline bool hypot_positive(double x, double y) {
  const double ax = std::fabs(x), ay = std::fabs(y);
  return ax == HUGE_VAL || ay == HUGE_VAL || (ax > 0 && ay == ay) || (ay > 0 && ax == ax);
}

/// Per-pair constants of the contact law.
struct PairLaw {
  double p;  ///< normal penalty [Pa]
  double kt; ///< tangential spring [Pa] (force per length per slip)
  double cn; ///< normal damping coefficient [Pa s] (force per length per m/s)
  double mu; ///< Coulomb friction [-]
};

/// Output of one pair evaluation. Forces on the 6 nodes: c0, c1, c2, t0, t1, t2.
struct PairOut {
  double f[12];
  double fn;           ///< normal force magnitude on c (potential + damping, >= 0) [N/m]
  double nx, ny;       ///< unit normal, pointing from t towards c
  double ft;           ///< updated tangential spring force along (-ny, nx) [N/m]
  double fd;           ///< normal damping force on c along n (<= 0 pulls) [N/m]
  double vn, vt;       ///< relative velocity of c w.r.t. t at the contact point [m/s]
  double lc[3], lt[3]; ///< barycentric weights of the contact point in c and t
  bool touching;
  bool sliding;
};

/// Potential force only (no damping, no friction): fills f[12]; returns false
/// when the triangles do not overlap. Coordinates of t must already be shifted
/// into c's periodic image. (px, py): the contact point (force-weighted mean
/// of the segments' points). K (4 doubles, row major): the pair's tangent
/// stiffness tensor [Pa], Sum_segments 3 p (length inside) n (x) grad phi_other
/// / 3 with n the edge's unit outward normal; n_hat . K n_hat is the pair's
/// normal stiffness along the contact normal n_hat (flat edge on flat edge:
/// 3 p L (1/h_c + 1/h_t)). Signed: the two sides of an interior edge cancel.
bool potential_force(const double cx[3], const double cy[3], const double tx[3], const double ty[3],
                     double p, double f[12], double* px = nullptr, double* py = nullptr,
                     double* K = nullptr);

/// The shipped contact law "munjiza" (laws::Munjiza: potential force, normal
/// damping and the friction spring) on one pair, with its constants given
/// directly; the solver runs the same code through its pair loop
/// (contact_law.hpp). ft_old: tangential spring force carried from the
/// previous step. dt [s].
void pair_eval(const double cx[3], const double cy[3], const double cvx[3], const double cvy[3],
               const double tx[3], const double ty[3], const double tvx[3], const double tvy[3],
               const PairLaw& law, double ft_old, double dt, PairOut& o);

/// Contact potential energy p Int_{c cap t} (phi_c + phi_t) dA [J/m]; its
/// negative gradient under rigid motions of either triangle is the force above.
double potential_energy(const double cx[3], const double cy[3], const double tx[3],
                        const double ty[3], double p);

/// Area of the intersection of triangles c and t [m^2] (0 when they are apart).
double overlap_area(const double cx[3], const double cy[3], const double tx[3], const double ty[3]);

/// Cell-grid broad phase over the contact-capable elements. Finds all pairs
/// (a < b, different contact groups) whose bounding boxes, each grown by
/// skin/2, overlap, using the minimum periodic image (of the boxes' centres)
/// along x when period > 0. Output is sorted by (a, b); shift[k] is the x
/// offset to add to b's nodes. Grids by width class (contact.cpp, level()):
/// the elements of a coarse far field do not set the cell of the grains'.
struct BroadPhase {
  std::vector<int32_t> cell_start, cell_items; // CSR of the last level's cells
  std::vector<double> bx0, by0, bx1, by1;      // element boxes, indexed like elems
  int levels = 0;                              // width classes of the last call
  /// At most this many width classes (0: as many as the widths ask for; 1: a
  /// single grid as wide as the widest box, the reference of the tests and
  /// of bench_broadphase). The pairs do not depend on it, only the time.
  int max_levels = 0;
  /// Search each level on the OpenMP threads (the list is the same).
  bool parallel = false;
  void find(const std::vector<int32_t>& elems, const std::vector<int32_t>& group,
            const int32_t* tri, const double* x, const double* y, double skin, double period,
            std::vector<int32_t>& pa, std::vector<int32_t>& pb, std::vector<double>& shift);

private:
  struct Found {
    int32_t a, b;
    double s;
  };
  std::vector<Found> found_;
  void level(const std::vector<int32_t>& set, const std::vector<int32_t>& elems,
             const std::vector<int32_t>& group, double period);
  void test(std::size_t i, std::size_t j, const std::vector<int32_t>& elems, double period,
            std::vector<Found>& out) const;
};

} // namespace gouge::solver
