// Contact laws as composable, named pieces, and the pair loop that runs them.
//
// A contact law is three pieces (laws/): a normal law (geometry of the
// overlap, conservative force, stored energy, stiffness), a normal damping
// law and a tangential law with its history. ContactLaw<N, D, T> composes
// them; ContactKernelT<Law> is the flat-array pair loop for one composition,
// compiled once per law (no virtual call, no allocation inside the loop).
// A kernel is chosen once, by name (scene key contact.law), from a registry:
// a new law is a header with its pieces and one register_contact_law() call
// (tests/solver/test_contact_law.cpp adds a linear spring law that way).
//
// The kernel owns the per-pair constants (derived from Model and the pair
// list at each rebuild); the history it updates is State (ContactList::hist),
// so the pair-list merge, the energy book and checkpoints are generic.
#pragma once

#include "gouge/solver/contact.hpp"
#include "gouge/solver/laws/pair_props.hpp"
#include "gouge/solver/model.hpp"
#include "gouge/solver/state.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace gouge::solver {

/// Barycentric coordinates of (px, py) in triangle (x, y).
inline void barycentric(const double x[3], const double y[3], double px, double py, double l[3]) {
  const double a2 = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
  l[0] = ((x[1] - px) * (y[2] - py) - (x[2] - px) * (y[1] - py)) / a2;
  l[1] = ((x[2] - px) * (y[0] - py) - (x[0] - px) * (y[2] - py)) / a2;
  l[2] = 1.0 - l[0] - l[1];
}

/// Whether the bounding boxes of two triangles overlap (the pair loops'
/// quick reject before the exact test).
inline bool boxes_overlap(const double cx[3], const double cy[3], const double tx[3],
                          const double ty[3]) {
  const double ax0 = std::min(cx[0], std::min(cx[1], cx[2])),
               ax1 = std::max(cx[0], std::max(cx[1], cx[2]));
  const double bx0 = std::min(tx[0], std::min(tx[1], tx[2])),
               bx1 = std::max(tx[0], std::max(tx[1], tx[2]));
  const double ay0 = std::min(cy[0], std::min(cy[1], cy[2])),
               ay1 = std::max(cy[0], std::max(cy[1], cy[2]));
  const double by0 = std::min(ty[0], std::min(ty[1], ty[2])),
               by1 = std::max(ty[0], std::max(ty[1], ty[2]));
  return !(ax0 > bx1 || bx0 > ax1 || ay0 > by1 || by0 > ay1);
}

/// The quick reject of the pair loops from per-element boxes (box: 4 per
/// element, x0 x1 y0 y1 of its current nodes, filled once per step for the
/// contact elements): the same answer as boxes_overlap() on the gathered
/// coordinates, bit for bit, because rounding is monotone
/// (min_i(x_i + s) = min_i(x_i) + s in floating point), but 8 loads instead
/// of 12 gathered coordinates and 16 comparisons.
inline bool element_boxes_overlap(const double* box, int32_t a, int32_t b, double shift) {
  const double* A = box + 4 * std::size_t(a);
  const double* B = box + 4 * std::size_t(b);
  return !(A[0] > B[1] + shift || B[0] + shift > A[1] || A[2] > B[3] || B[2] > A[3]);
}

/// Box of element e's current nodes (x0 x1 y0 y1) as boxes_overlap() forms it.
inline void element_box(const int32_t* tn, const double* x, const double* y, double* b) {
  b[0] = std::min(x[tn[0]], std::min(x[tn[1]], x[tn[2]]));
  b[1] = std::max(x[tn[0]], std::max(x[tn[1]], x[tn[2]]));
  b[2] = std::min(y[tn[0]], std::min(y[tn[1]], y[tn[2]]));
  b[3] = std::max(y[tn[0]], std::max(y[tn[1]], y[tn[2]]));
}

/// Coordinates of pair k's two triangles, b's shifted into a's periodic image.
inline void pair_coords(const Model& m, const State& s, std::size_t k, double cx[3], double cy[3],
                        double tx[3], double ty[3]) {
  const ContactList& C = s.contacts;
  const int32_t* ta = &m.tri[3 * C.a[k]];
  const int32_t* tb = &m.tri[3 * C.b[k]];
  for (int q = 0; q < 3; ++q) {
    cx[q] = s.x[ta[q]];
    cy[q] = s.y[ta[q]];
    tx[q] = s.x[tb[q]] + C.shift[k];
    ty[q] = s.y[tb[q]];
  }
}

/// Normal law N + damping D + tangential T. The normal law's force fixes the
/// normal n (its direction) and the contact point P; damping and friction act
/// at P, spread on both triangles by P's barycentric weights, so that linear
/// and angular momentum stay conserved.
template <class N, class D, class T> struct ContactLaw {
  using Normal = N;
  using Damping = D;
  using Tangential = T;
  static constexpr int history = T::history;
  struct Params {
    typename N::Params n;
    typename D::Params d;
    typename T::Params t;
  };
  static Params params(const laws::PairProps& q) {
    Params P;
    P.n = N::params(q);
    const double s = N::stiffness(P.n);
    P.d = D::params(q, s);
    P.t = T::params(q, s);
    return P;
  }
  /// One pair: h_old is the history carried in, h_new receives the new one
  /// (zeros when the pair does not touch).
  static void eval(const double cx[3], const double cy[3], const double cvx[3], const double cvy[3],
                   const double tx[3], const double ty[3], const double tvx[3], const double tvy[3],
                   const Params& P, const double* h_old, double* h_new, double dt, PairOut& o) {
    o.fd = o.vn = o.vt = 0;
    o.sliding = false;
    double Px = 0, Py = 0;
    double fx = 0, fy = 0, fnp = 0;
    o.touching = N::force(cx, cy, tx, ty, P.n, o.f, Px, Py);
    if (o.touching) {
      fx = o.f[0] + o.f[2] + o.f[4];
      fy = o.f[1] + o.f[3] + o.f[5];
      fnp = std::sqrt(fx * fx + fy * fy);
      o.touching = fnp > 0;
    }
    if (!o.touching) {
      for (int i = 0; i < 12; ++i)
        o.f[i] = 0;
      o.fn = 0;
      o.nx = o.ny = 0;
      o.ft = 0;
      for (int k = 0; k < 3; ++k)
        o.lc[k] = o.lt[k] = 0;
      for (int k = 0; k < history; ++k)
        h_new[k] = 0;
      return;
    }
    const double nx = fx / fnp, ny = fy / fnp, tax = -ny, tay = nx;
    double* lc = o.lc;
    double* lt = o.lt;
    barycentric(cx, cy, Px, Py, lc);
    barycentric(tx, ty, Px, Py, lt);
    const double vrx = (lc[0] * cvx[0] + lc[1] * cvx[1] + lc[2] * cvx[2]) -
                       (lt[0] * tvx[0] + lt[1] * tvx[1] + lt[2] * tvx[2]);
    const double vry = (lc[0] * cvy[0] + lc[1] * cvy[1] + lc[2] * cvy[2]) -
                       (lt[0] * tvy[0] + lt[1] * tvy[1] + lt[2] * tvy[2]);
    const double vn = vrx * nx + vry * ny, vt = vrx * tax + vry * tay;
    const double fd = D::force(vn, fnp, P.d);
    const double fn = fnp + fd;
    o.fd = fd;
    o.vn = vn;
    o.vt = vt;
    bool sliding = false;
    const double ft = T::update(h_old, h_new, vt, fn, dt, P.t, sliding);
    o.sliding = sliding;
#ifndef NDEBUG
    // A non-finite state is a blow-up that the solver reports after its element
    // pass; the invariants are stated for finite states. The contact point's
    // weights interpolate velocities and spread the damping and friction forces,
    // so each set is a partition of unity; damping never pulls.
    if (std::isfinite(fnp) && std::isfinite(vrx) && std::isfinite(vry)) {
      assert(std::fabs(lc[0] + lc[1] + lc[2] - 1) <=
             1e-12 * (1 + std::fabs(lc[0]) + std::fabs(lc[1]) + std::fabs(lc[2])));
      assert(std::fabs(lt[0] + lt[1] + lt[2] - 1) <=
             1e-12 * (1 + std::fabs(lt[0]) + std::fabs(lt[1]) + std::fabs(lt[2])));
      assert(std::fabs(nx * nx + ny * ny - 1) <= 1e-12);
      assert(fn >= 0);
    }
#endif
    o.fn = fn;
    o.nx = nx;
    o.ny = ny;
    o.ft = ft;
    const double gx = fd * nx + ft * tax, gy = fd * ny + ft * tay;
    for (int k = 0; k < 3; ++k) {
      o.f[2 * k] += lc[k] * gx;
      o.f[2 * k + 1] += lc[k] * gy;
      o.f[6 + 2 * k] -= lt[k] * gx;
      o.f[6 + 2 * k + 1] -= lt[k] * gy;
    }
  }
};

/// The contact law of a run, behind one virtual call per step.
/// Independent pieces of a law's finish that the step's other threads take
/// while they compute the element forces (the solver's region). run(n, pair,
/// f) calls f(i0, i1) on ranges that cover [0, n) once: item i goes to the
/// thread whose pair-pass range holds pair(i) (ascending in i), which finds
/// those pairs' data in its own cache; it returns when every range is done.
/// f must write only what belongs to its own items, so that the result does
/// not depend on who ran it.
class WorkShare {
public:
  virtual void run(std::size_t n, const std::function<std::size_t(std::size_t)>& pair,
                   const std::function<void(std::size_t, std::size_t)>& f) = 0;

protected:
  ~WorkShare() = default;
};

class ContactKernel {
public:
  virtual ~ContactKernel() = default;
  virtual std::unique_ptr<ContactKernel> clone() const = 0;
  /// Doubles of tangential history per pair.
  virtual int history_size() const = 0;
  /// Per-pair constants for the list `c` (after each rebuild).
  virtual void set_params(const Model& m, const ContactList& c) = 0;
  /// Energy held in the history `h` of pair k of the current list [J/m].
  virtual double stored(std::size_t k, const double* h) const = 0;
  /// Normal-law energy of pair k at the given coordinates [J/m].
  virtual double potential(std::size_t k, const double cx[3], const double cy[3],
                           const double tx[3], const double ty[3]) const = 0;
  /// Pair forces of the pairs in blocks [blk0, blk1) of the list (fixed
  /// blocks of kReduceBlock pairs) into s.contacts (force, fn, ft, ...) with
  /// their history updated; part_fric[blk] receives the friction energy
  /// released by pairs that parted in block blk. box: the contact elements'
  /// boxes this step (element_box(), 4 per element). Runs on the calling
  /// thread: the solver gives each thread of its region its own range.
  virtual void pair_pass(const Model& m, State& s, const double* box, double dt, double* part_fric,
                         std::size_t blk0, std::size_t blk1) = 0;
  /// What the law does with every pair's pass result at once (grain
  /// contacts: the clustering of pairs), on one thread, once every pair's
  /// pass is in s; *released receives the energy released by state beyond
  /// the pairs (grain contacts that ended). `touching`: the pairs that
  /// touch after the pass, ascending (the solver's list, which it also uses
  /// to put their forces on the elements: finish leaves s.contacts.touch as
  /// it is). The other threads compute the element forces meanwhile: it
  /// reads the nodes and writes only the contact state (s.contacts,
  /// s.grains, the law's own arrays).
  virtual void finish(const Model&, State&, const std::vector<int32_t>& /*touching*/, double,
                      double* released) {
    *released = 0;
  }
  /// finish with its independent parts handed to `share` (the same bits as
  /// finish; the default is finish on the calling thread).
  virtual void finish_shared(const Model& m, State& s, const std::vector<int32_t>& touching,
                             double dt, double* released, WorkShare& /*share*/) {
    finish(m, s, touching, dt, released);
  }
  /// True where a pair holds history only while it touches, after every
  /// step's pass and finish (the ranks then know which pairs a pass can
  /// change without touching from the touch flags alone, not from a scan of
  /// the history). A list carried over a rebuild breaks it until the next
  /// step; the solver tracks that.
  virtual bool history_only_while_touching() const { return false; }
  /// True where the pass leaves a pair that stops touching with +0 forces
  /// (force, fn, ft, fd), no flags and no history and changes nothing else
  /// of it, and finish() writes every touching pair's fn, ft, nx, ny, fd,
  /// vn, vt, ds, slide and history: of a touching pair the other ranks then
  /// need only its force, its weights and the extras, and of a released one
  /// only its index (the ranks' compact pair exchange).
  virtual bool compact_pair_exchange() const { return false; }
  /// Ranks, where the law is compact: finish() computes only the contacts
  /// of the particle pairs this rank needs (need[k] for each pair k of the
  /// list), so that the other ranks' touching pairs need travel as their
  /// index alone, and leaves the others' results as they were (the solver
  /// makes them whole from their owners, Solver::sync_contacts). It then
  /// writes 0 to *released and gives the terms it would have added of the
  /// contacts whose particle pair this rank owns (kown[k] for the pairs of
  /// the list; `owned(part_a, part_b, shift)` for the contacts of the last
  /// step) in released_terms(): (index, term) of the last step's contacts,
  /// then of this step's, each in ascending index, which every rank then
  /// adds in that order from +0: the serial sum's bits. Null `need`: every
  /// contact, one sum (one rank). Returns false where the law cannot.
  virtual bool set_local(const uint8_t* /*need*/, const uint8_t* /*kown*/,
                         std::function<bool(int32_t, int32_t, double)> /*owned*/) {
    return false;
  }
  /// The terms of the last finish() with set_local: n_old (index, term)
  /// pairs of the last step's contacts, then this step's.
  virtual const std::vector<double>& released_terms(std::size_t& n_old) const {
    static const std::vector<double> none;
    n_old = 0;
    return none;
  }
  /// Doubles per pair of the pass's results that the law keeps outside
  /// s.contacts and finish() reads (ranks exchange them with the pair's
  /// ContactList fields), and their copy out and in.
  virtual int pass_extra() const { return 0; }
  virtual void pack_extra(std::size_t, double*) const {}
  virtual void unpack_extra(std::size_t, const double*) {}
  /// Contact stored energy (normal law + history) of the touching pairs [J/m].
  virtual double energy(const Model& m, const State& s) const = 0;
  /// Energy held in contact state beyond the pairs' history (grain-level
  /// springs) [J/m]; part of energy().
  virtual double state_energy(const State&) const { return 0; }
  /// Where energy() is the sum, from +0 in list order, of energy_terms()
  /// terms per touching pair, added one at a time, plus state_energy():
  /// pair_energy() writes a touching pair k's terms into t, in that order.
  /// Several ranks then each take their own pairs' terms and add every
  /// rank's in list order (the same bits). 0 (the default): every rank
  /// computes energy() whole.
  virtual int energy_terms() const { return 0; }
  virtual void pair_energy(const Model&, const State&, std::size_t, double*) const {}
};

template <class Law> class ContactKernelT final : public ContactKernel {
public:
  std::unique_ptr<ContactKernel> clone() const override {
    return std::make_unique<ContactKernelT>(*this);
  }
  int history_size() const override { return Law::history; }
  void set_params(const Model& m, const ContactList& c) override {
    const std::size_t n = c.size();
    prm_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const int32_t a = c.a[k], b = c.b[k];
      laws::PairProps q;
      q.E_a = m.eE[a];
      q.E_b = m.eE[b];
      q.m_a = m.erho[a] * m.ref[a].area;
      q.m_b = m.erho[b] * m.ref[b].area;
      q.formation = m.role[a] == Role::upper_block || m.role[a] == Role::lower_block ||
                    m.role[b] == Role::upper_block || m.role[b] == Role::lower_block;
      q.settings = &m.contact;
      prm_[k] = Law::params(q);
    }
  }
  double stored(std::size_t k, const double* h) const override {
    return Law::Tangential::stored(h, prm_[k].t);
  }
  double potential(std::size_t k, const double cx[3], const double cy[3], const double tx[3],
                   const double ty[3]) const override {
    return Law::Normal::energy(cx, cy, tx, ty, prm_[k].n);
  }
  void pair_pass(const Model& m, State& s, const double* box, double dt, double* part_fric,
                 std::size_t blk0, std::size_t blk1) override {
    ContactList& C = s.contacts;
    constexpr int H = Law::history;
    const std::size_t np = C.size();
    const int32_t* tri = m.tri.data();
    const double *x = s.x.data(), *y = s.y.data(), *vx = s.vx.data(), *vy = s.vy.data();
    for (std::size_t blk = blk0; blk < blk1; ++blk) {
      double sdf = 0;
      const std::size_t k1 = std::min(np, (blk + 1) * kReduceBlock);
      for (std::size_t k = blk * kReduceBlock; k < k1; ++k) {
        const double sh = C.shift[k];
        double* f = &C.force[12 * k];
        double* h = &C.hist[std::size_t(H) * k];
        const typename Law::Params& P = prm_[k];
        // quick reject before the nodes are gathered and the exact test
        if (!element_boxes_overlap(box, C.a[k], C.b[k], sh)) {
          bool held = C.touch[k] != 0;
          for (int q = 0; q < H; ++q)
            held |= h[q] != 0;
          if (held) {
            for (int q = 0; q < 12; ++q)
              f[q] = 0;
            sdf += Law::Tangential::stored(h, P.t); // the spring's energy is released
            for (int q = 0; q < H; ++q)
              h[q] = 0;
            C.fn[k] = 0;
            C.ft[k] = 0;
            C.touch[k] = 0;
            C.slide[k] = 0;
            C.fd[k] = 0;
          }
          continue;
        }
        const int32_t* ta = &tri[3 * C.a[k]];
        const int32_t* tb = &tri[3 * C.b[k]];
        double cx[3], cy[3], cvx[3], cvy[3], tx[3], ty[3], tvx[3], tvy[3];
        for (int q = 0; q < 3; ++q) {
          cx[q] = x[ta[q]];
          cy[q] = y[ta[q]];
          cvx[q] = vx[ta[q]];
          cvy[q] = vy[ta[q]];
          tx[q] = x[tb[q]] + sh;
          ty[q] = y[tb[q]];
          tvx[q] = vx[tb[q]];
          tvy[q] = vy[tb[q]];
        }
        double h_old[H > 0 ? H : 1];
        for (int q = 0; q < H; ++q)
          h_old[q] = h[q];
        PairOut o;
        Law::eval(cx, cy, cvx, cvy, tx, ty, tvx, tvy, P, h_old, h, dt, o);
        for (int q = 0; q < 12; ++q)
          f[q] = o.f[q];
        C.ft[k] = o.ft;
        C.fn[k] = o.fn;
        C.nx[k] = o.nx;
        C.ny[k] = o.ny;
        C.touch[k] = o.touching;
        C.slide[k] = o.sliding;
        C.fd[k] = o.fd;
        C.vn[k] = o.vn;
        C.vt[k] = o.vt;
        for (int q = 0; q < 3; ++q) {
          C.w[6 * k + q] = o.lc[q];
          C.w[6 * k + 3 + q] = o.lt[q];
        }
        if (!o.touching) {
          sdf += Law::Tangential::stored(h_old, P.t);
          C.ds[k] = 0;
        } else {
          C.ds[k] = Law::Tangential::stored_change(h, h_old, P.t);
        }
      }
      part_fric[blk] = sdf;
    }
  }
  double energy(const Model& m, const State& s) const override {
    const ContactList& C = s.contacts;
    double e = 0;
    for (std::size_t k = 0; k < C.size(); ++k) {
      if (!C.touch[k]) continue;
      double t[2];
      pair_energy(m, s, k, t);
      e += t[0];
      e += t[1];
    }
    return e;
  }
  int energy_terms() const override { return 2; }
  void pair_energy(const Model& m, const State& s, std::size_t k, double* t) const override {
    const ContactList& C = s.contacts;
    double cx[3], cy[3], tx[3], ty[3];
    pair_coords(m, s, k, cx, cy, tx, ty);
    t[0] = Law::Normal::energy(cx, cy, tx, ty, prm_[k].n);
    t[1] = Law::Tangential::stored(&C.hist[std::size_t(Law::history) * k], prm_[k].t);
  }

private:
  std::vector<typename Law::Params> prm_; // per pair, derived at each rebuild
};

template <class Law> std::unique_ptr<ContactKernel> make_contact_kernel() {
  return std::make_unique<ContactKernelT<Law>>();
}
using ContactKernelFactory = std::unique_ptr<ContactKernel> (*)();

/// Adds a law to the registry under `name` (replacing one of that name);
/// `help` is the one line `contact.law` errors list it with.
void register_contact_law(const std::string& name, ContactKernelFactory f, const std::string& help);
/// The kernel registered as `name`; std::invalid_argument naming the known
/// laws when there is none.
std::unique_ptr<ContactKernel> make_contact_law(const std::string& name);
/// Registered names, sorted.
std::vector<std::string> contact_law_names();

} // namespace gouge::solver
