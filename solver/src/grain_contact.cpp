// Contact law "grain" (grain_contact.hpp): the pair pass, the clustering of
// touching pairs into grain contacts, their damping and Coulomb springs, and
// the spreading of the contact forces back to the pairs.
#include "gouge/solver/grain_contact.hpp"

#include "gouge/solver/laws/normal_munjiza.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <functional>

namespace gouge::solver {
namespace {

using Normal = laws::MunjizaPotential;

inline int32_t master(const Model& m, int32_t n) {
  return m.slave_of[n] >= 0 ? m.slave_of[n] : n;
}

// Elements e1 and e2 of one body are neighbours on its surface: the same
// element, or sharing a boundary node (a fan's centre node does not count).
bool surface_neighbours(const Model& m, int32_t e1, int32_t e2) {
  if (e1 == e2) return true;
  const int32_t* t1 = &m.tri[3 * e1];
  const int32_t* t2 = &m.tri[3 * e2];
  for (int i = 0; i < 3; ++i) {
    const int32_t a = master(m, t1[i]);
    if (!m.bnode[a]) continue;
    for (int j = 0; j < 3; ++j)
      if (master(m, t2[j]) == a) return true;
  }
  return false;
}

class GrainKernel final : public ContactKernel {
public:
  std::unique_ptr<ContactKernel> clone() const override {
    return std::make_unique<GrainKernel>(*this);
  }
  int history_size() const override { return 1; }
  // The pass clears the history of a pair that does not touch, and the
  // finish writes it (its contact's position) for every touching pair alone.
  bool history_only_while_touching() const override { return true; }
  // release() below zeroes force, fn, ft, fd, the flags and the history
  // alone; contacts() writes every touching pair's fn, ft, nx, ny, fd, vn,
  // vt, ds, slide and history.
  bool compact_pair_exchange() const override { return true; }
  bool set_local(const uint8_t* need, const uint8_t* kown,
                 std::function<bool(int32_t, int32_t, double)> owned) override {
    need_ = need;
    kown_ = kown;
    owned_ = std::move(owned);
    return true;
  }
  const std::vector<double>& released_terms(std::size_t& n_old) const override {
    n_old = n_old_;
    return rel_terms_;
  }
  void set_params(const Model& m, const ContactList& c) override {
    cached_ = false; // a new pair list: its indices mean other pairs
    const std::size_t n = c.size();
    prm_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      laws::PairProps q;
      q.E_a = m.eE[c.a[k]];
      q.E_b = m.eE[c.b[k]];
      q.m_a = m.erho[c.a[k]] * m.ref[c.a[k]].area;
      q.m_b = m.erho[c.b[k]] * m.ref[c.b[k]].area;
      q.formation = false;
      q.settings = &m.contact;
      prm_[k] = Normal::params(q);
    }
    ex_.assign(n, Extra{});
  }
  // The pairs hold no energy of their own: the springs are the contacts'.
  double stored(std::size_t, const double*) const override { return 0; }
  double potential(std::size_t k, const double cx[3], const double cy[3], const double tx[3],
                   const double ty[3]) const override {
    return Normal::energy(cx, cy, tx, ty, prm_[k]);
  }
  double state_energy(const State& s) const override {
    const GrainContacts& G = s.grains;
    double e = 0;
    for (std::size_t c = 0; c < G.size(); ++c)
      if (G.kt[c] > 0) e += 0.5 * G.ft[c] * G.ft[c] / G.kt[c];
    return e;
  }
  double energy(const Model& m, const State& s) const override {
    const ContactList& C = s.contacts;
    double e = 0;
    for (std::size_t k = 0; k < C.size(); ++k) {
      if (!C.touch[k]) continue;
      double t;
      pair_energy(m, s, k, &t);
      e += t;
    }
    return e + state_energy(s);
  }
  int energy_terms() const override { return 1; }
  void pair_energy(const Model& m, const State& s, std::size_t k, double* t) const override {
    double cx[3], cy[3], tx[3], ty[3];
    pair_coords(m, s, k, cx, cy, tx, ty);
    t[0] = Normal::energy(cx, cy, tx, ty, prm_[k]);
  }
  void pair_pass(const Model& m, State& s, const double* box, double, double* part_fric,
                 std::size_t blk0, std::size_t blk1) override;
  void finish(const Model& m, State& s, const std::vector<int32_t>& touching, double dt,
              double* released) override {
    contacts(m, s, touching, dt, released, nullptr);
  }
  void finish_shared(const Model& m, State& s, const std::vector<int32_t>& touching, double dt,
                     double* released, WorkShare& share) override {
    contacts(m, s, touching, dt, released, &share);
  }
  // F (2), P (2), V (2), K (4), mob (1) of Extra: what contacts() reads of a
  // touching pair beyond its ContactList fields
  int pass_extra() const override { return 11; }
  void pack_extra(std::size_t k, double* o) const override {
    o[0] = ex_[k].F[0];
    o[1] = ex_[k].F[1];
    o[2] = ex_[k].P[0];
    o[3] = ex_[k].P[1];
    o[4] = ex_[k].V[0];
    o[5] = ex_[k].V[1];
    for (int q = 0; q < 4; ++q)
      o[6 + q] = ex_[k].K[q];
    o[10] = ex_[k].mob;
  }
  void unpack_extra(std::size_t k, const double* o) override {
    ex_[k].F[0] = o[0];
    ex_[k].F[1] = o[1];
    ex_[k].P[0] = o[2];
    ex_[k].P[1] = o[3];
    ex_[k].V[0] = o[4];
    ex_[k].V[1] = o[5];
    for (int q = 0; q < 4; ++q)
      ex_[k].K[q] = o[6 + q];
    ex_[k].mob = o[10];
  }

private:
  void contacts(const Model& m, State& s, const std::vector<int32_t>& touching, double dt,
                double* released, WorkShare* share);
  void cluster(const Model& m, const ContactList& C, const std::vector<int32_t>& touching,
               GrainContacts& G);

  std::vector<Normal::Params> prm_; // per pair, derived at each rebuild
  // What the pass finds of a touching pair and the finish reads, this step,
  // in one record per pair: the finish visits the few touching pairs of a
  // long list in contact order, and one record is two cache lines where six
  // arrays were six (the law 3-5 % faster on one rank on the 16x demo tile:
  // docs/performance.md, "MPI, round 8").
  struct Extra {
    double F[2]{};    // potential force on a [N]
    double P[2]{};    // contact point [m]
    double V[2]{};    // relative velocity there [m/s]
    double K[4]{};    // tangent normal stiffness [N/m]
    double mob = 0;   // mobility of the contact point, Sum_i w_i^2 / m_i over both
                      // triangles' nodes (0 for a node held by kinematic constraints) [1/kg]
    double share = 0; // its share of its contact's force
  };
  std::vector<Extra> ex_;
  // Ranks (set_local): the pairs whose contacts this rank computes, and
  // those whose particle pair it owns; the released terms of its owned
  // contacts, (index, term): n_old_ of the last step's, then this step's.
  const uint8_t* need_ = nullptr;
  const uint8_t* kown_ = nullptr;
  std::function<bool(int32_t, int32_t, double)> owned_;
  std::vector<double> rel_terms_;
  std::size_t n_old_ = 0;
  // clustering scratch
  struct Key {
    int32_t pa, pb;
    double sh;
    int32_t k;
  };
  std::vector<Key> keys_;
  std::vector<int32_t> touching_, parent_, low_;
  std::vector<std::pair<int32_t, int32_t>> mem_, links_;
  GrainContacts old_;
  // The clustering is a function of the touching pairs alone (their
  // elements, particles and shifts, and the static mesh): the last one's
  // input and result, reused while the same pairs touch (most steps).
  bool cached_ = false;
  std::vector<int32_t> cached_touching_, cached_start_, cached_pairs_;
  std::vector<double> fsum_, ft_in_, e_in_;
  std::vector<int32_t> nsucc_, npred_, claimed_;
  std::vector<uint8_t> active_;
};

void GrainKernel::pair_pass(const Model& m, State& s, const double* box, double, double* part_fric,
                            std::size_t blk0, std::size_t blk1) {
  ContactList& C = s.contacts;
  const std::size_t np = C.size();
  const int32_t* tri = m.tri.data();
  const double *x = s.x.data(), *y = s.y.data(), *vx = s.vx.data(), *vy = s.vy.data();
  for (std::size_t blk = blk0; blk < blk1; ++blk) {
    const std::size_t k1 = std::min(np, (blk + 1) * kReduceBlock);
    // A pair that stops touching (or never did) holds +0 forces, and no
    // flag or history.
    auto release = [&](std::size_t k) {
      if (C.touch[k] || C.hist[k] != 0) {
        double* f = &C.force[12 * k];
        for (int q = 0; q < 12; ++q)
          f[q] = 0;
        C.fn[k] = C.ft[k] = C.fd[k] = 0;
        C.touch[k] = C.slide[k] = 0;
        C.hist[k] = 0;
      }
    };
    for (std::size_t k = blk * kReduceBlock; k < k1; ++k) {
      const int32_t a = C.a[k], b = C.b[k];
      const double sh = C.shift[k];
      // quick reject from the boxes before anything else is read (most pairs)
      if (!element_boxes_overlap(box, a, b, sh)) {
        release(k);
        continue;
      }
      const int32_t* ta = &tri[3 * a];
      const int32_t* tb = &tri[3 * b];
      double cx[3], cy[3], tx[3], ty[3];
      double* f = &C.force[12 * k];
      double px = 0, py = 0, K[4] = {0, 0, 0, 0};
      for (int q = 0; q < 3; ++q) {
        cx[q] = x[ta[q]];
        cy[q] = y[ta[q]];
        tx[q] = x[tb[q]] + sh;
        ty[q] = y[tb[q]];
      }
      bool touch = Normal::force_k(cx, cy, tx, ty, prm_[k], f, px, py, K);
      double Fx = 0, Fy = 0;
      if (touch) {
        Fx = f[0] + f[2] + f[4];
        Fy = f[1] + f[3] + f[5];
        touch = hypot_positive(Fx, Fy);
      }
      if (!touch) {
        release(k);
        continue;
      }
      double lc[3], lt[3];
      barycentric(cx, cy, px, py, lc);
      barycentric(tx, ty, px, py, lt);
      double rx = 0, ry = 0, mob = 0;
      for (int q = 0; q < 3; ++q) {
        rx += lc[q] * vx[ta[q]] - lt[q] * vx[tb[q]];
        ry += lc[q] * vy[ta[q]] - lt[q] * vy[tb[q]];
        const int32_t na = master(m, ta[q]), nb = master(m, tb[q]);
        if ((m.fix[na] & 3) != 3) mob += lc[q] * lc[q] / m.mass[na];
        if ((m.fix[nb] & 3) != 3) mob += lt[q] * lt[q] / m.mass[nb];
        C.w[6 * k + q] = lc[q];
        C.w[6 * k + 3 + q] = lt[q];
      }
      ex_[k].F[0] = Fx;
      ex_[k].F[1] = Fy;
      ex_[k].P[0] = px;
      ex_[k].P[1] = py;
      ex_[k].V[0] = rx;
      ex_[k].V[1] = ry;
      for (int q = 0; q < 4; ++q)
        ex_[k].K[q] = K[q];
      ex_[k].mob = mob;
      C.touch[k] = 1;
    }
    part_fric[blk] = 0; // the springs are the contacts': see contacts()
  }
}

// The touching pairs clustered into grain contacts: G.start and G.pairs,
// contacts by their lowest pair index, pairs ascending.
void GrainKernel::cluster(const Model& m, const ContactList& C,
                          const std::vector<int32_t>& touching, GrainContacts& G) {
  touching_.assign(touching.begin(), touching.end()); // sorted below by contact
  std::vector<int32_t>& T = touching_;
  // by (particle of a, particle of b, shift, pair): the keys gathered once,
  // so that the sort compares them in place
  std::vector<Key>& keys = keys_;
  keys.resize(T.size());
  for (std::size_t i = 0; i < T.size(); ++i) {
    const int32_t k = T[i];
    keys[i] = {m.part[C.a[k]], m.part[C.b[k]], C.shift[k], k};
  }
  auto same_group = [&](int32_t p, int32_t q) {
    return m.part[C.a[p]] == m.part[C.a[q]] && m.part[C.b[p]] == m.part[C.b[q]] &&
           C.shift[p] == C.shift[q];
  };
  std::sort(keys.begin(), keys.end(), [](const Key& p, const Key& q) {
    if (p.pa != q.pa) return p.pa < q.pa;
    if (p.pb != q.pb) return p.pb < q.pb;
    if (p.sh != q.sh) return p.sh < q.sh;
    return p.k < q.k;
  });
  for (std::size_t i = 0; i < T.size(); ++i)
    T[i] = keys[i].k;
  const std::size_t nt = T.size();
  parent_.resize(nt);
  for (std::size_t i = 0; i < nt; ++i)
    parent_[i] = int32_t(i);
  auto find = [&](int32_t i) {
    while (parent_[i] != i) {
      parent_[i] = parent_[parent_[i]];
      i = parent_[i];
    }
    return i;
  };
  for (std::size_t g0 = 0; g0 < nt;) {
    std::size_t g1 = g0 + 1;
    while (g1 < nt && same_group(T[g0], T[g1]))
      ++g1;
    for (std::size_t i = g0; i < g1; ++i)
      for (std::size_t j = i + 1; j < g1; ++j) {
        const int32_t p = T[i], q = T[j];
        if (surface_neighbours(m, C.a[p], C.a[q]) && surface_neighbours(m, C.b[p], C.b[q])) {
          const int32_t ri = find(int32_t(i)), rj = find(int32_t(j));
          if (ri != rj) parent_[std::max(ri, rj)] = std::min(ri, rj);
        }
      }
    g0 = g1;
  }
  // canonical order: contacts by their lowest pair index, pairs ascending
  std::vector<int32_t>& low = low_;
  low.assign(nt, INT32_MAX);
  for (std::size_t i = 0; i < nt; ++i) {
    const int32_t r = find(int32_t(i));
    low[r] = std::min(low[r], T[i]);
  }
  std::vector<std::pair<int32_t, int32_t>>& mem = mem_;
  mem.resize(nt);
  for (std::size_t i = 0; i < nt; ++i)
    mem[i] = {low[find(int32_t(i))], T[i]};
  std::sort(mem.begin(), mem.end());
  G.start.clear();
  G.pairs.clear();
  for (std::size_t i = 0; i < nt; ++i) {
    if (i == 0 || mem[i].first != mem[i - 1].first) G.start.push_back(int32_t(i));
    G.pairs.push_back(mem[i].second);
  }
  G.start.push_back(int32_t(nt));
}

// Serial: runs over the touching pairs only (a few per cent of the list).
void GrainKernel::contacts(const Model& m, State& s, const std::vector<int32_t>& touching,
                           double dt, double* released, WorkShare* share) {
  // The two loops over contacts are independent contact by contact (each
  // writes its own contact's and its own pairs' values): with `share` each
  // of the step's threads takes the contacts of its own pairs; the rest runs
  // here, in order.
  GrainContacts& G0 = s.grains; // (after the swap below: this step's contacts)
  auto each = [&](std::size_t n, const std::function<void(std::size_t, std::size_t)>& f) {
    if (share) // contact c by its lowest pair (contacts are in that order)
      share->run(
          n, [&](std::size_t c) { return std::size_t(G0.pairs[std::size_t(G0.start[c])]); }, f);
    else
      f(0, n);
  };
  ContactList& C = s.contacts;
  const ContactSettings& cs = m.contact;
  std::swap(old_, s.grains);
  GrainContacts& G = s.grains;
  const std::size_t no = old_.size();
  // ---- cluster the touching pairs (or take the last step's clusters) ----------
  if (cached_ && touching == cached_touching_) {
    G.start = cached_start_;
    G.pairs = cached_pairs_;
  } else {
    cluster(m, C, touching, G);
    cached_touching_ = touching;
    cached_start_ = G.start;
    cached_pairs_ = G.pairs;
    cached_ = true;
  }
  const std::size_t nc = G.start.size() - 1;
  for (auto* v :
       {&G.shift, &G.ft, &G.kt, &G.px, &G.py, &G.fn, &G.fd, &G.nx, &G.ny, &G.kn, &G.vn, &G.vt})
    v->assign(nc, 0);
  G.part_a.assign(nc, 0);
  G.part_b.assign(nc, 0);
  G.slide.assign(nc, 0);
  G.capped.assign(nc, 0);
  active_.assign(nc, 0);
  // ---- normal, damping, point, velocity per contact ------------------------------
  each(nc, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c) {
      const int32_t* pk = &G.pairs[G.start[c]];
      const int32_t np = G.start[c + 1] - G.start[c];
      const int32_t k0 = pk[0];
      G.part_a[c] = m.part[C.a[k0]];
      G.part_b[c] = m.part[C.b[k0]];
      G.shift[c] = C.shift[k0];
      G.kn[c] = 0;
      if (need_ && !need_[k0]) continue; // another rank's particle pair (set_local)
      double Fx = 0, Fy = 0, K[4] = {0, 0, 0, 0};
      for (int32_t q = 0; q < np; ++q) {
        Fx += ex_[pk[q]].F[0];
        Fy += ex_[pk[q]].F[1];
        for (int i = 0; i < 4; ++i)
          K[i] += ex_[pk[q]].K[i];
      }
      const double F = std::hypot(Fx, Fy);
      for (int32_t q = 0; q < np; ++q)
        ex_[pk[q]].share = 0;
      if (!(F > 0)) continue; // pair forces that cancel: no normal, no damping, no friction
      active_[c] = 1;
      const double nx = Fx / F, ny = Fy / F;
      // The contact's normal stiffness n . K n from the pairs' tangent tensors
      // (contact.hpp): interior edges inside the partner cancel, as their forces
      // do; >= 0 (a negative value, from a partner's force reversing past its
      // centroid, gives no dashpot and no spring).
      const double kn = std::max(0.0, nx * (K[0] * nx + K[1] * ny) + ny * (K[2] * nx + K[3] * ny));
      G.kn[c] = kn;
      double ssum = 0;
      for (int32_t q = 0; q < np; ++q)
        ssum += std::max(0.0, ex_[pk[q]].F[0] * nx + ex_[pk[q]].F[1] * ny);
      double vx = 0, vy = 0, px = 0, py = 0, mob = 0;
      for (int32_t q = 0; q < np; ++q) {
        const int32_t k = pk[q];
        const double sk = std::max(0.0, ex_[k].F[0] * nx + ex_[k].F[1] * ny) / ssum;
        ex_[k].share = sk;
        vx += sk * ex_[k].V[0];
        vy += sk * ex_[k].V[1];
        px += sk * ex_[k].P[0];
        py += sk * ex_[k].P[1];
        mob += sk * ex_[k].mob; // >= the spread force's true mobility (Jensen)
      }
      const double ma = m.part_mass[G.part_a[c]], mb = m.part_mass[G.part_b[c]];
      const double mr = std::isinf(ma) ? (std::isinf(mb) ? 0.0 : mb)
                                       : (std::isinf(mb) ? ma : ma * mb / (ma + mb));
      double cn = 2 * cs.normal_damping * std::sqrt(kn * mr);
      // The dashpot acts on the few nodes at the contact, explicitly (velocities
      // of the last half step): it is stable for c dt mob < 2. Where a stiff
      // contact between heavy bodies asks for more, it is held at c dt mob = 1
      // and the contact is damped below xi (counted in GrainContacts::capped).
      if (cn * dt * mob > 1) {
        cn = 1 / (dt * mob);
        G.capped[c] = 1;
      }
      const double vn = vx * nx + vy * ny;
      double fd = -cn * vn;
      if (F + fd < 0) fd = -F;
      G.nx[c] = nx;
      G.ny[c] = ny;
      G.px[c] = px;
      G.py[c] = py;
      G.vn[c] = vn;
      G.vt[c] = -vx * ny + vy * nx;
      G.fd[c] = fd;
      G.fn[c] = F + fd;
    }
  });
  // ---- history: predecessors, successors, take-overs ------------------------------
  fsum_.assign(no, 0);
  nsucc_.assign(no, 0);
  ft_in_.assign(nc, 0);
  e_in_.assign(nc, 0);
  npred_.assign(nc, 0);
  // links (old i -> new c), each once: the pairs of c name their old contacts
  std::vector<std::pair<int32_t, int32_t>>& links = links_;
  links.clear();
  for (std::size_t c = 0; c < nc; ++c) {
    if (need_ && !need_[G.pairs[G.start[c]]]) continue; // (set_local)
    const std::size_t l0 = links.size();
    for (int32_t q = G.start[c]; q < G.start[c + 1]; ++q) {
      const double h = C.hist[G.pairs[q]];
      if (!(h >= 1) || h > double(no)) continue;
      const int32_t i = int32_t(h) - 1;
      bool seen = false;
      for (std::size_t l = l0; l < links.size(); ++l)
        seen |= links[l].first == i;
      if (!seen) links.push_back({i, int32_t(c)});
    }
  }
  for (const auto& [i, c] : links) {
    fsum_[i] += G.fn[c];
    ++nsucc_[i];
    ++npred_[c];
  }
  for (const auto& [i, c] : links) {
    const double share = fsum_[i] > 0 ? G.fn[c] / fsum_[i] : 1.0 / nsucc_[i];
    ft_in_[c] += share * old_.ft[i];
    if (old_.kt[i] > 0) e_in_[c] += share * 0.5 * old_.ft[i] * old_.ft[i] / old_.kt[i];
  }
  claimed_.assign(no, 0);
  for (std::size_t c = 0; c < nc; ++c) {
    if (npred_[c] || !active_[c]) continue;
    // a contact that hopped to the next triangle pair in one step
    double reach = 0;
    for (int32_t q = G.start[c]; q < G.start[c + 1]; ++q)
      reach = std::max(reach, m.eh[C.a[G.pairs[q]]] + m.eh[C.b[G.pairs[q]]]);
    int32_t best = -1;
    double bd = reach;
    for (std::size_t i = 0; i < no; ++i) {
      if (nsucc_[i] || claimed_[i] || old_.part_a[i] != G.part_a[c] ||
          old_.part_b[i] != G.part_b[c] || old_.shift[i] != G.shift[c])
        continue;
      const double d = std::hypot(old_.px[i] - G.px[c], old_.py[i] - G.py[c]);
      if (d < bd) {
        bd = d;
        best = int32_t(i);
      }
    }
    if (best >= 0) {
      claimed_[best] = 1;
      ft_in_[c] = old_.ft[best];
      if (old_.kt[best] > 0) e_in_[c] = 0.5 * old_.ft[best] * old_.ft[best] / old_.kt[best];
    }
  }
  double rel = 0;
  rel_terms_.clear();
  for (std::size_t i = 0; i < no; ++i)
    if (!nsucc_[i] && !claimed_[i] && old_.kt[i] > 0) {
      const double e = 0.5 * old_.ft[i] * old_.ft[i] / old_.kt[i];
      if (!need_) {
        rel += e;
      } else if (owned_(old_.part_a[i], old_.part_b[i], old_.shift[i])) {
        rel_terms_.push_back(double(i));
        rel_terms_.push_back(e);
      }
    }
  n_old_ = rel_terms_.size() / 2;
  // ---- Coulomb springs and the forces on the pairs ----------------------------------
  each(nc, [&](std::size_t c0, std::size_t c1) {
    for (std::size_t c = c0; c < c1; ++c) {
      const int32_t* pk = &G.pairs[G.start[c]];
      const int32_t np = G.start[c + 1] - G.start[c];
      if (need_ && !need_[pk[0]]) continue; // (set_local)
      double ft = 0, kt = 0, ds = -e_in_[c];
      bool sliding = false;
      if (active_[c]) {
        const bool formation = m.body_roles[m.part_body[G.part_a[c]]] == Role::upper_block ||
                               m.body_roles[m.part_body[G.part_a[c]]] == Role::lower_block ||
                               m.body_roles[m.part_body[G.part_b[c]]] == Role::upper_block ||
                               m.body_roles[m.part_body[G.part_b[c]]] == Role::lower_block;
        const double mu = formation ? cs.friction_block : cs.friction_grain;
        kt = cs.tangential_ratio * G.kn[c];
        if (kt > 0) {
          const double trial = ft_in_[c] - kt * G.vt[c] * dt;
          const double cap = mu * G.fn[c];
          ft = trial;
          if (std::fabs(trial) > cap) {
            ft = trial > 0 ? cap : -cap;
            sliding = true;
          }
          ds += 0.5 * ft * ft / kt;
        }
      } else {
        ds = 0; // an inactive contact holds no spring: its e_in_ is released below
      }
      G.ft[c] = ft;
      G.kt[c] = kt;
      G.slide[c] = sliding;
      const double nx = G.nx[c], ny = G.ny[c];
      for (int32_t q = 0; q < np; ++q) {
        const int32_t k = pk[q];
        const double fk = ex_[k].F[0] * nx + ex_[k].F[1] * ny;
        const double sk = ex_[k].share; // 0 in an inactive contact
        const double fdk = sk * G.fd[c], ftk = sk * ft;
        C.nx[k] = nx;
        C.ny[k] = ny;
        C.fd[k] = fdk;
        C.ft[k] = ftk;
        C.fn[k] = fk + fdk;
        C.vn[k] = ex_[k].V[0] * nx + ex_[k].V[1] * ny;
        C.vt[k] = -ex_[k].V[0] * ny + ex_[k].V[1] * nx;
        C.ds[k] = sk * ds;
        C.slide[k] = sliding;
        C.hist[k] = double(c + 1);
        const double gx = fdk * nx - ftk * ny, gy = fdk * ny + ftk * nx;
        double* f = &C.force[12 * k];
        const double* w = &C.w[6 * k];
        for (int v = 0; v < 3; ++v) {
          f[2 * v] += w[v] * gx;
          f[2 * v + 1] += w[v] * gy;
          f[6 + 2 * v] -= w[3 + v] * gx;
          f[6 + 2 * v + 1] -= w[3 + v] * gy;
        }
      }
    }
  });
  for (std::size_t c = 0; c < nc; ++c) // in contact order, as the loop above added them
    if (!active_[c]) {
      if (!need_) {
        rel += e_in_[c];
      } else if (kown_[G.pairs[G.start[c]]] && e_in_[c] != 0) {
        rel_terms_.push_back(double(c));
        rel_terms_.push_back(e_in_[c]);
      }
    }
  *released = rel;
}

} // namespace

std::unique_ptr<ContactKernel> make_grain_kernel() {
  return std::make_unique<GrainKernel>();
}

} // namespace gouge::solver
