// The leapfrog step (Munjiza 2004, ch. 2 contact, ch. 4 CST, ch. 9 explicit
// integration) on a Model and a State. See solver.hpp for the parts and the
// determinism contract.
#include "gouge/solver/solver.hpp"

#include "simd.hpp"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <thread>
#include <type_traits>

namespace gouge::solver {
namespace {
using simd::abs4;
using simd::load4;
using simd::store4;
using simd::v2d;
using simd::v2m;
using simd::v4d;
using simd::v4m;
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}
template <class T> std::size_t vbytes(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}
// Node kinds of the step's node pass (Solver::nkind_, bits).
constexpr uint8_t kPre = 1;    // force summed before the pass (edges, periodic)
constexpr uint8_t kSlave = 2;  // periodic slave: moved by its master
constexpr uint8_t kImages = 4; // periodic master
constexpr uint8_t kFixed = 8;  // some fix bit
constexpr uint8_t kForce = 16; // a force load acts on it (fext may be non-zero)
} // namespace

Solver::Solver(const mesh::Mesh& m, const scene::Scene& s) : Solver(m, s, SolverParams(s)) {}

Solver::Solver(const mesh::Mesh& m, const scene::Scene& s, const SolverParams& p)
    : mesh_(&m), model_(m, s, p), law_(make_contact_law(s.contact.law)) {
  ef_.assign(6 * model_.ne, 0);
  esv_.assign(3 * model_.ne, 0);
  if (model_.any_viscous) egeo_.assign(4 * model_.ne, 0); // read only by the viscous dissipation
  box_.assign(4 * model_.ne, 0);
  dinv_.resize(4 * model_.ne);
  for (std::size_t e = 0; e < model_.ne; ++e)
    for (int q = 0; q < 4; ++q)
      dinv_[4 * e + q] = model_.ref[e].dinv[q];
  bvisc_.assign(reduce_blocks(model_.ne), 0);
  for (std::size_t e = 0; e < model_.ne; ++e)
    if (model_.eks[e] != 0) bvisc_[e / kReduceBlock] = 1;
  for (std::size_t i = 0; i < model_.nn; ++i)
    if (model_.slave_of[i] >= 0) slaves_.push_back(int32_t(i));
  setup_share(); // before init_state: its rebuild shares the pairs out
  setup_nodes();
  init_state(s);
}

Solver::Solver(const Solver& o)
    : mesh_(o.mesh_), model_(o.model_), st_(o.st_), law_(o.law_->clone()), timing_(o.timing_),
      ef_(o.ef_), esv_(o.esv_), egeo_(o.egeo_), part_bad_(o.part_bad_), part_bad_j_(o.part_bad_j_),
      box_(o.box_), pelems_(o.pelems_), dinv_(o.dinv_), bvisc_(o.bvisc_), slaves_(o.slaves_),
      nkind_(o.nkind_), pre_(o.pre_), bpre_(o.bpre_), img_(o.img_),
      inline_images_(o.inline_images_), bp_(o.bp_), sh_(o.sh_), pair_peers_(o.pair_peers_),
      face_nodes_(o.face_nodes_) {
  for (int i = 0; i < 9; ++i)
    scratch_[i] = o.scratch_[i];
  bind_local_law(); // (the clone's view of the share: this copy's)
}

Solver::~Solver() = default;

// The State at t = 0: reference positions, the scene's initial velocities,
// the contact list of the initial configuration and the energy book.
void Solver::init_state(const scene::Scene& scene) {
  const Model& M = model_;
  State& S = st_;
  const std::size_t nn = M.nn;
  S.x = M.x0;
  S.y = M.y0;
  S.vx.assign(nn, 0);
  S.vy.assign(nn, 0);
  S.fx.assign(nn, 0);
  S.fy.assign(nn, 0);
  S.fext_x.assign(nn, 0);
  S.fext_y.assign(nn, 0);
  S.pvx.assign(nn, 0);
  S.pvy.assign(nn, 0);
  S.contacts.history_size = law_->history_size();
  if (!M.gouge_kind)
    for (const auto& b : scene.bodies) {
      const auto& nodes = mesh_->node_sets.at(b.name + ".all"); // checked by Model
      double cx = 0, cy = 0, mt = 0;
      for (int32_t i : nodes) {
        cx += M.mass[i] * S.x[i];
        cy += M.mass[i] * S.y[i];
        mt += M.mass[i];
      }
      if (mt > 0) {
        cx /= mt;
        cy /= mt;
      }
      for (int32_t i : nodes) {
        S.vx[i] = b.velocity[0] - b.angular_velocity * (S.y[i] - cy);
        S.vy[i] = b.velocity[1] + b.angular_velocity * (S.x[i] - cx);
      }
      if (b.fixed)
        for (int32_t i : nodes)
          S.vx[i] = S.vy[i] = 0;
    }
  // Initial overlaps: the contact list at t = 0 (the first step reuses it).
  // A deep overlap is refused: the penalty would release an energy far beyond
  // the scene's and fling the bodies apart. A shallow one is accepted and its
  // potential energy counted in the initial energy, so that the book closes.
  rebuild_contacts();
  restart_book();
  const ContactList& C = S.contacts;
  double worst = 0;
  std::size_t kw = 0;
  for (std::size_t k = 0; k < C.size(); ++k) {
    const int32_t a = C.a[k], b = C.b[k];
    double cx[3], cy[3], tx[3], ty[3];
    pair_coords(M, S, k, cx, cy, tx, ty);
    const double ov = overlap_area(cx, cy, tx, ty);
    if (!(ov > 0)) continue;
    const double frac = ov / std::min(M.ref[a].area, M.ref[b].area);
    if (frac > worst) {
      worst = frac;
      kw = k;
    }
  }
  if (worst > M.prm.max_initial_overlap) {
    const int32_t a = C.a[kw], b = C.b[kw];
    throw std::invalid_argument(
        "initial overlap: body " + M.body_names[M.body[a]] + " and body " +
        M.body_names[M.body[b]] + " overlap at t = 0 (elements " + std::to_string(a) + " and " +
        std::to_string(b) + " by " + fmt("%.3g", 100 * worst) +
        " % of the smaller one's area; limit " + fmt("%.3g", 100 * M.prm.max_initial_overlap) +
        " %); the penalty contact would release " + fmt("%.3g", S.book.contact0) +
        " J/m (initial kinetic energy " + fmt("%.3g", S.book.initial - S.book.contact0) +
        " J/m); move the bodies apart");
  }
  set_stage(0);
}

// The book starts over at the current state: its initial energy is the
// kinetic energy, the elastic energy of a deformed configuration (a state
// set from outside, e.g. a consolidated pack), the normal-law energy of the
// overlapping pairs and the tangential history's stored energy; work and
// dissipation are 0.
void Solver::restart_book() {
  const Model& M = model_;
  State& S = st_;
  const ContactList& C = S.contacts;
  EnergyAccumulators& B = S.book;
  B = EnergyAccumulators{};
  S.absorbing.radiated = 0;
  B.initial += absorbing_energy(M, S); // edge springs (0 without truncated edges)
  for (std::size_t i = 0; i < M.nn; ++i)
    B.initial += 0.5 * M.mass[i] * (S.vx[i] * S.vx[i] + S.vy[i] * S.vy[i]);
  // At the reference positions (t = 0) the strain energy is zero and is not
  // summed, so that the book of a fresh run keeps its bits.
  if (S.x != M.x0 || S.y != M.y0)
    for (std::size_t e = 0; e < M.ne; ++e) {
      const int32_t* tn = &M.tri[3 * e];
      const double X[3] = {S.x[tn[0]], S.x[tn[1]], S.x[tn[2]]},
                   Y[3] = {S.y[tn[0]], S.y[tn[1]], S.y[tn[2]]};
      B.initial += ElementLaw::energy(X, Y, M.ref[e], {M.emu[e], M.elam[e], M.eks[e]});
    }
  for (std::size_t k = 0; k < C.size(); ++k) {
    double cx[3], cy[3], tx[3], ty[3];
    pair_coords(M, S, k, cx, cy, tx, ty);
    const double h = law_->stored(k, &C.hist[std::size_t(C.history_size) * k]);
    if (!(overlap_area(cx, cy, tx, ty) > 0)) {
      B.contact0 += h;
      continue;
    }
    B.contact0 += law_->potential(k, cx, cy, tx, ty) + h;
  }
  B.contact0 += law_->state_energy(S);
  B.initial += B.contact0;
}

namespace {
void check_node_arrays(const char* what, std::size_t a, std::size_t b, std::size_t nn) {
  if (a != nn || b != nn)
    throw std::invalid_argument(std::string(what) + ": " + std::to_string(a) + " and " +
                                std::to_string(b) + " values for " + std::to_string(nn) + " nodes");
}
} // namespace

void Solver::set_velocities(const std::vector<double>& vx, const std::vector<double>& vy) {
  check_node_arrays("set_velocities", vx.size(), vy.size(), model_.nn);
  st_.vx = vx;
  st_.vy = vy;
  restart_book();
}

void Solver::set_positions(const std::vector<double>& x, const std::vector<double>& y) {
  check_node_arrays("set_positions", x.size(), y.size(), model_.nn);
  st_.x = x;
  st_.y = y;
  rebuild_contacts();
  restart_book();
}

void Solver::set_stage(int s) {
  const Model& M = model_;
  State& S = st_;
  S.stage = s;
  if (s == 0) {
    double c = M.prm.consolidation_damping;
    if (c < 0 && M.gouge_kind && M.consolidation_time > 0) c = 50.0 / M.consolidation_time;
    S.mass_damping = std::max(0.0, c);
    S.local_damping = M.gouge_kind ? M.prm.consolidation_local_damping : 0.0;
  } else {
    S.mass_damping = M.prm.shear_damping;
    S.local_damping = 0;
  }
  S.drive_v = (M.gouge_kind && s == 1) ? M.drive_velocity : 0.0;
  if (s == 1) S.shear_t0 = S.t;
}

void Solver::rebuild_contacts() {
  const Model& M = model_;
  State& S = st_;
  ContactList& C = S.contacts;
  const int H = C.history_size;
  std::vector<int32_t> na, nb;
  std::vector<double> ns;
  bp_.parallel = M.ne > std::size_t(M.prm.parallel_min);
  bp_.find(M.celems, M.group, M.tri.data(), S.x.data(), S.y.data(), M.skin, M.period, na, nb, ns);
  const std::size_t n = na.size();
  std::vector<double> nh(std::size_t(H) * n, 0);
  std::vector<uint8_t> touched(n, 0); // for the ranks' share of the new list
  // carry the tangential history by element pair (both lists sorted); a pair
  // that left the list releases its stored energy as friction
  std::size_t j = 0;
  for (std::size_t k = 0; k < C.size(); ++k) {
    while (j < n && (na[j] < C.a[k] || (na[j] == C.a[k] && nb[j] < C.b[k])))
      ++j;
    const double* h = &C.hist[std::size_t(H) * k];
    if (j < n && na[j] == C.a[k] && nb[j] == C.b[k]) {
      std::copy(h, h + H, &nh[std::size_t(H) * j]);
      touched[j] = C.touch[k];
    } else
      S.book.friction += law_->stored(k, h);
  }
  C.a.swap(na);
  C.b.swap(nb);
  C.shift.swap(ns);
  C.hist.swap(nh);
  C.fn.assign(n, 0);
  C.ft.assign(n, 0);
  C.nx.assign(n, 0);
  C.ny.assign(n, 0);
  C.touch.assign(n, 0);
  C.slide.assign(n, 0);
  C.fd.assign(n, 0);
  C.vn.assign(n, 0);
  C.vt.assign(n, 0);
  C.ds.assign(n, 0);
  C.w.assign(6 * n, 0);
  C.force.assign(12 * n, 0);
  index_contacts(&touched);
  sh_.touch_holds = false; // carried history, no touch flag yet
  S.skin_acc = 0;
  ++S.rebuilds;
}

// The caches derived from the contact list: the law's per-pair constants,
// the ranks' share of the pairs (balanced by the pairs that touched, as
// given, or as the list holds them) and their halo, and the elements that
// need their box each step.
void Solver::index_contacts(const std::vector<uint8_t>* touched) {
  law_->set_params(model_, st_.contacts);
  share_contacts(touched ? *touched : st_.contacts.touch);
}

// The ranks' share of the pairs, the elements whose box this rank needs,
// and its halo.
void Solver::share_contacts(const std::vector<uint8_t>& touched) {
  const Model& M = model_;
  const ContactList& C = st_.contacts;
  const std::size_t n = C.size();
  share_pairs(touched);
  // Only the elements of some candidate pair need their box each step: a
  // far-field block element that no grain can reach before the next rebuild
  // is in no pair, and costs nothing between rebuilds.
  // On several ranks, only the elements of this rank's pairs.
  const std::size_t ne = M.ne;
  std::vector<uint8_t> in(ne, 0);
  const std::size_t k0 = std::min(n, sh_.pb[sh_.rank] * kReduceBlock),
                    k1 = std::min(n, sh_.pb[sh_.rank + 1] * kReduceBlock);
  for (std::size_t k = k0; k < k1; ++k)
    in[C.a[k]] = in[C.b[k]] = 1;
  pelems_.clear();
  for (std::size_t e = 0; e < ne; ++e)
    if (in[e]) pelems_.push_back(int32_t(e));
  if (sh_.size > 1) {
    setup_halo();
    setup_local_law();
  }
}

void Solver::apply_loads() {
  const Model& M = model_;
  State& S = st_;
  if (M.gouge_kind) {
    if (S.stage == 1 && M.ramp_time > 0) {
      // Smooth start, evaluated at the half step the new velocities belong to.
      const double s = (S.t + 0.5 * M.dt - S.shear_t0) / M.ramp_time;
      S.drive_v = s >= 1 ? M.drive_velocity
                         : M.drive_velocity * 0.5 * (1 - std::cos(M_PI * std::max(0.0, s)));
    }
    for (int32_t i : M.drive_nodes) {
      S.pvx[i] = S.drive_v;
      S.pvy[i] = 0;
    }
    for (int32_t i : M.load_nodes)
      S.pvx[i] = 0;
    return;
  }
  if (M.any_force_load) {
    std::fill(S.fext_x.begin(), S.fext_x.end(), 0);
    std::fill(S.fext_y.begin(), S.fext_y.end(), 0);
  }
  for (const LoadSpec& l : M.loads) {
    const double g = time_value(l.fn, l.t0, l.duration, S.t);
    if (l.velocity) {
      for (int32_t m : l.nodes) {
        if (l.components[0]) S.pvx[m] = g * l.value[0];
        if (l.components[1]) S.pvy[m] = g * l.value[1];
      }
    } else {
      const double cnt = double(l.nodes.size());
      for (int32_t i : l.nodes) {
        if (l.components[0]) S.fext_x[i] += g * l.value[0] / cnt;
        if (l.components[1]) S.fext_y[i] += g * l.value[1] / cnt;
      }
    }
  }
}

std::string Solver::cause() const {
  return "likely cause: the time step (dt = " + fmt("%.3g", model_.dt) + " s, stable estimate " +
         fmt("%.3g", model_.dt_stable) + " s) is too large, or the contact penalty (alpha = " +
         fmt("%.3g", model_.contact.penalty_factor) +
         ") is too low so that grains pass through each other; lower run.dt_safety or raise "
         "contact.penalty_factor";
}

void Solver::fail_element(int32_t e, const std::string& what) const {
  throw SolverError("element " + std::to_string(e) + " (body " + model_.body_names[model_.body[e]] +
                    ", particle " + std::to_string(model_.particle[e]) + ") " + what + " at t = " +
                    fmt("%.6g", st_.t) + " s (step " + std::to_string(st_.nstep) + "); " + cause());
}

void Solver::fail_node(int32_t n, const std::string& what) const {
  const Model& M = model_;
  int32_t e = M.nadj_start[n] < M.nadj_start[n + 1] ? M.nadj[M.nadj_start[n]] / 3 : -1;
  std::string where = "node " + std::to_string(n);
  if (e >= 0) where += " (element " + std::to_string(e) + ", body " + M.body_names[M.body[e]] + ")";
  throw SolverError(where + " " + what + " at t = " + fmt("%.6g", st_.t) + " s (step " +
                    std::to_string(st_.nstep) + "); " + cause());
}

// The node caches of the fused step (solver.hpp, Solver::nkind_): which nodes
// need their force summed before the node pass, and each master's periodic
// images.
void Solver::setup_nodes() {
  const Model& M = model_;
  const std::size_t nn = M.nn;
  nkind_.assign(nn, 0);
  // Nodes whose force something reads before their own update: the load
  // edge's rigid body sums its nodes' forces, the truncated edges advance
  // their nodes from theirs, and a master takes its slaves' forces.
  if (M.gouge_kind && !M.absorbing.on())
    for (int32_t i : M.load_nodes)
      nkind_[i] |= kPre;
  for (const AbsorbingEdge& e : M.absorbing.edges)
    for (int32_t i : e.nodes)
      nkind_[i] |= kPre;
  bool chain = false;
  for (int32_t i : slaves_) {
    const int32_t m = M.slave_of[i];
    nkind_[i] |= kPre | kSlave;
    nkind_[m] |= kPre | kImages;
    chain |= M.slave_of[m] >= 0;
  }
  for (std::size_t i = 0; i < nn; ++i)
    if (M.fix[i] != 0) nkind_[i] |= kFixed;
  for (const LoadSpec& l : M.loads)
    if (!l.velocity)
      for (int32_t i : l.nodes)
        nkind_[i] |= kForce;
  // One rank: a master's update writes its images' velocity and position
  // (no other node's update touches them). Several: a slave of another
  // rank's master gets its velocity after the velocity exchange.
  inline_images_ = sh_.size == 1 && !chain;
  img_.clear(); // (master, slave) pairs by master, then slave
  if (inline_images_) {
    std::vector<std::pair<int32_t, int32_t>> im;
    for (int32_t i : slaves_)
      im.emplace_back(M.slave_of[i], i);
    std::sort(im.begin(), im.end());
    for (auto [m, i] : im) {
      img_.push_back(m);
      img_.push_back(i);
    }
  }
  // this rank's nodes of the first kind, and the slaves of its own masters
  const std::size_t n0 = sh_.node_lo(), n1 = sh_.node_hi(nn);
  pre_.clear();
  for (std::size_t i = n0; i < n1; ++i)
    if (nkind_[i] & kPre) pre_.push_back(int32_t(i));
  pre_.insert(pre_.end(), sh_.gextra.begin(), sh_.gextra.end());
  bpre_.assign(reduce_blocks(nn), 0);
  for (std::size_t i = 0; i < nn; ++i)
    if (nkind_[i] & kPre) bpre_[i / kReduceBlock] = 1;
}

// Every periodic slave's position from its master's, in ascending order
// (a master's update does it inline on one rank: the same operations).
void Solver::place_slave(int32_t i) {
  const Model& M = model_;
  State& S = st_;
  const int32_t m = M.slave_of[i];
  S.x[i] = S.x[m] + (M.x0[i] - M.x0[m]);
  S.y[i] = S.y[m] + (M.y0[i] - M.y0[m]);
}

void Solver::place_slaves() {
  for (int32_t i : slaves_)
    place_slave(i);
}

void Solver::step() {
  run_step(true);
}

void Solver::forces() {
  run_step(false);
}

namespace {
// An element's J = det F from its corners, as the inverted element's
// message gives it (recorded where it is found: on several ranks the
// nodes may have moved by the time every rank knows of it).
inline double corner_j(const double X[3], const double Y[3], double area) {
  const double a = X[1] - X[0], bb = X[2] - X[0], c = Y[1] - Y[0], d = Y[2] - Y[0];
  return (a * d - bb * c) / (2 * area);
}
// One turn of a wait on another thread of the step's region: a short spin
// (`limit` turns), then yielding the core, so that a preempted thread gets
// it back. A team larger than the cores yields at once (limit 0): there the
// thread waited on may need this very core (3 threads on 2 cores: 0.71x of
// libgomp's barriers with a 4096-turn spin).
inline int spin_limit(int threads) {
  return threads > omp_get_num_procs() ? 0 : 4096;
}
inline void wait_turn(int spin, int limit) {
  if (spin < limit) {
#if defined(__x86_64__) || defined(__i386__)
    __builtin_ia32_pause();
#endif
  } else {
    std::this_thread::yield();
  }
}
// Until another thread has set `flag`.
void wait_for(const std::atomic<int>& flag, int limit) {
  for (int spin = 0; !flag.load(std::memory_order_acquire); ++spin)
    wait_turn(spin, limit);
}
// The contact law's finish shared by the step's threads (contact_law.hpp,
// WorkShare). The master thread opens a loop: each thread's range of items
// is cut where its pair-pass range of pairs begins, and a flag per thread
// says its range is waiting. The master runs its own range; the others run
// theirs between their element blocks, or while they wait for the finish,
// and clear their flag; the master returns when every flag is clear.
class StepTeam final : public WorkShare {
public:
  // pair_cut[t]: the first pair of thread t's pair-pass range (t = 0..T-1);
  // empty: the master runs everything.
  StepTeam(std::vector<std::size_t> pair_cut, int limit)
      : cut_(std::move(pair_cut)), lo_(cut_.size() + 1, 0), todo_(cut_.size()), limit_(limit) {
    for (auto& f : todo_)
      f.store(0, std::memory_order_relaxed);
  }
  void run(std::size_t n, const std::function<std::size_t(std::size_t)>& pair,
           const std::function<void(std::size_t, std::size_t)>& f) override {
    const std::size_t T = cut_.size();
    // (a team smaller than asked for, OMP_DYNAMIC: the master runs it all)
    if (T < 2 || std::size_t(omp_get_num_threads()) != T) {
      f(0, n);
      return;
    }
    lo_[0] = 0;
    for (std::size_t t = 1; t < T; ++t) { // first item of thread t's pairs
      std::size_t a = lo_[t - 1], b = n;
      while (a < b) {
        const std::size_t mid = a + (b - a) / 2;
        if (pair(mid) < cut_[t])
          a = mid + 1;
        else
          b = mid;
      }
      lo_[t] = a;
    }
    lo_[T] = n;
    f_ = &f;
    for (std::size_t t = 1; t < T; ++t)
      if (lo_[t] < lo_[t + 1]) todo_[t].store(1, std::memory_order_release);
    f(lo_[0], lo_[1]);
    for (std::size_t t = 1; t < T; ++t)
      for (int spin = 0; todo_[t].load(std::memory_order_acquire); ++spin)
        wait_turn(spin, limit_);
  }
  // Thread t's range of the open loop, if it waits; false otherwise.
  bool take(int t) {
    if (std::size_t(t) >= todo_.size() || !todo_[std::size_t(t)].load(std::memory_order_acquire))
      return false;
    (*f_)(lo_[std::size_t(t)], lo_[std::size_t(t) + 1]);
    todo_[std::size_t(t)].store(0, std::memory_order_release);
    return true;
  }

private:
  std::vector<std::size_t> cut_, lo_;
  std::vector<std::atomic<int>> todo_;
  const int limit_;
  const std::function<void(std::size_t, std::size_t)>* f_ = nullptr;
};
// This thread's ranges of `s` (one, unless the team is smaller than the
// split), with its busy time recorded for the split's balance when `timed`.
// `first` runs once on thread 0, before its ranges, inside the timing.
template <class F, class G> void on_ranges(ThreadSplit& s, bool timed, F&& body, G&& first) {
  const int T = omp_get_num_threads(), me = omp_get_thread_num(), R = s.threads();
  const double c0 = R > 1 ? omp_get_wtime() : 0;
  if (me == 0) first();
  for (int r = me; r < R; r += T)
    body(s.lo(r), s.hi(r));
  if (timed && R > 1 && T == R) s.record(me, omp_get_wtime() - c0);
}
template <class F> void on_ranges(ThreadSplit& s, bool timed, F&& body) {
  on_ranges(s, timed, body, [] {});
}
// f = fext + the element forces at the node, in the node's adjacency order.
inline void gather_node(std::size_t i, const int32_t* nadj_start, const int32_t* nadj,
                        const double* ef, const double* fext_x, const double* fext_y, double& sx,
                        double& sy) {
  sx = fext_x[i];
  sy = fext_y[i];
  for (int32_t q = nadj_start[i]; q < nadj_start[i + 1]; ++q) {
    const double* g = ef + 2 * std::ptrdiff_t(nadj[q]);
    sx += g[0];
    sy += g[1];
  }
}
// Block sums of the velocity update (work, |work|, vmax, damping).
struct NodeSums {
  double w = 0, wa = 0, vm = 0, md = 0;
};
// What the node pass reads and writes.
struct NodePass {
  double *x, *y, *vx, *vy, *fx, *fy;
  const double *fext_x, *fext_y, *pvx, *pvy, *mass, *ef, *x0, *y0;
  const uint8_t *fix, *kind;
  const int32_t *nadj_start, *nadj, *img;
  std::size_t nimg;
  double h, gx, gy, cm, al;
  bool inl;
};
// std::max drops a NaN (it compares false), so a non-finite velocity is
// flagged on its own; the scan after the step then names the node.
inline double vmax_with(double vm, double nxv, double nyv) {
  return std::isfinite(nxv) && std::isfinite(nyv)
             ? std::max(vm, std::max(std::fabs(nxv), std::fabs(nyv)))
             : HUGE_VAL;
}
// Every node but the common one (Solver::nkind_ != 0, or damping on): out
// of line, so that the common node's loop keeps its pointers in registers.
// The velocity update of the leapfrog with the constraints' work, then the
// position and a master's periodic images.
[[gnu::noinline]] void node_update(const NodePass& P, std::size_t i, NodeSums& s) {
  const uint8_t k = P.kind[i];
  double sx, sy;
  if (k & kPre) {
    sx = P.fx[i];
    sy = P.fy[i];
  } else {
    gather_node(i, P.nadj_start, P.nadj, P.ef, P.fext_x, P.fext_y, sx, sy);
    P.fx[i] = sx;
    P.fy[i] = sy;
  }
  const double h = P.h, gx = P.gx, gy = P.gy, cm = P.cm, al = P.al;
  const double *fext_x = P.fext_x, *fext_y = P.fext_y;
  double *vx = P.vx, *vy = P.vy, *x = P.x, *y = P.y;
  const double m = P.mass[i];
  const double ox = vx[i], oy = vy[i];
  if (!(P.fix[i] & 8)) { // truncated-edge nodes moved in advance_edges
    double ftx = sx + m * gx - cm * m * ox, fty = sy + m * gy - cm * m * oy;
    double lx = 0, ly = 0; // local damping forces
    if (al != 0) {
      lx = -al * std::fabs(ftx) * (ox > 0 ? 1.0 : ox < 0 ? -1.0 : 0.0);
      ly = -al * std::fabs(fty) * (oy > 0 ? 1.0 : oy < 0 ? -1.0 : 0.0);
      ftx += lx;
      fty += ly;
    }
    double nxv = ox + h * ftx / m, nyv = oy + h * fty / m;
    double w = 0;
    const uint8_t fb = P.fix[i];
    if (fb & 1) {
      nxv = P.pvx[i];
      w += (m * (nxv - ox) - h * (sx - fext_x[i])) * 0.5 * (ox + nxv);
    } else {
      w += h * (fext_x[i] + m * gx) * 0.5 * (ox + nxv);
    }
    if (fb & 2) {
      nyv = P.pvy[i];
      if (!(fb & 4)) w += (m * (nyv - oy) - h * (sy - fext_y[i])) * 0.5 * (oy + nyv);
    } else {
      w += h * (fext_y[i] + m * gy) * 0.5 * (oy + nyv);
    }
    vx[i] = nxv;
    vy[i] = nyv;
    if (cm != 0 || al != 0) {
      if (!(fb & 1)) s.md += (cm * m * ox - lx) * 0.5 * (ox + nxv) * h;
      if (!(fb & 2)) s.md += (cm * m * oy - ly) * 0.5 * (oy + nyv) * h;
    }
    s.w += w;
    s.wa += std::fabs(w);
    s.vm = vmax_with(s.vm, nxv, nyv);
  }
  x[i] += h * vx[i];
  y[i] += h * vy[i];
  if (P.inl && (k & kImages)) {
    // the (master, slave) pairs are sorted: this master's slaves in a row
    std::size_t lo = 0, hi = P.nimg;
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (std::size_t(P.img[2 * mid]) < i)
        lo = mid + 1;
      else
        hi = mid;
    }
    for (std::size_t q = lo; q < P.nimg && std::size_t(P.img[2 * q]) == i; ++q) {
      const std::size_t j = std::size_t(P.img[2 * q + 1]);
      vx[j] = vx[i];
      vy[j] = vy[i];
      x[j] = x[i] + (P.x0[j] - P.x0[i]);
      y[j] = y[i] + (P.y0[j] - P.y0[i]);
    }
  }
}
// The element forces at a free node (its fext is +0), x and y as one pair:
// each lane adds the corners in the node's adjacency order, as gather_node.
inline v2d gather_free(std::size_t i, const int32_t* __restrict nadj_start,
                       const int32_t* __restrict nadj, const double* __restrict ef) {
  v2d s = {0.0, 0.0};
  for (int32_t q = nadj_start[i]; q < nadj_start[i + 1]; ++q) {
    v2d g;
    std::memcpy(&g, ef + 2 * std::ptrdiff_t(nadj[q]), sizeof g);
    s += g;
  }
  return s;
}
// element_box for celems[i0 .. i1), four elements at a time: std::min(a, b)
// is b < a ? b : a and std::max(a, b) is a < b ? b : a, lane by lane, so
// every box has element_box's bits (NaN and +-0 included). GCC 12 warns that
// the zero-initialised lanes of X and Y may be used uninitialised when they
// are written one by one: a false positive (the warning is off here only).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
[[gnu::noinline]] __attribute__((target_clones("avx2", "default"))) void
element_boxes(const int32_t* __restrict celems, std::size_t i0, std::size_t i1,
              const int32_t* __restrict tri, const double* __restrict x, const double* __restrict y,
              double* __restrict box) {
  std::size_t i = i0;
  for (; i + 4 <= i1; i += 4) {
    const int32_t* t[4];
    for (int l = 0; l < 4; ++l)
      t[l] = tri + 3 * std::ptrdiff_t(celems[i + l]);
    v4d X[3] = {}, Y[3] = {};
    for (int c = 0; c < 3; ++c)
      for (int l = 0; l < 4; ++l) {
        X[c][l] = x[t[l][c]];
        Y[c][l] = y[t[l][c]];
      }
    const v4d xm = X[2] < X[1] ? X[2] : X[1], ym = Y[2] < Y[1] ? Y[2] : Y[1]; // min(1, 2)
    const v4d xM = X[1] < X[2] ? X[2] : X[1], yM = Y[1] < Y[2] ? Y[2] : Y[1]; // max(1, 2)
    const v4d x0 = xm < X[0] ? xm : X[0], y0 = ym < Y[0] ? ym : Y[0];
    const v4d x1 = X[0] < xM ? xM : X[0], y1 = Y[0] < yM ? yM : Y[0];
    for (int l = 0; l < 4; ++l)
      store4(box + 4 * std::ptrdiff_t(celems[i + l]), v4d{x0[l], x1[l], y0[l], y1[l]});
  }
  for (; i < i1; ++i) {
    const std::size_t e = std::size_t(celems[i]);
    element_box(&tri[3 * e], x, y, &box[4 * e]);
  }
}
#pragma GCC diagnostic pop
// One block of the node pass: nodes i0 .. i1-1 in order. With `free` (no
// gravity, no damping), four common nodes in a row (kind 0) take their
// velocity and position update in one vector operation each; any other run
// of four goes node by node. Only node_update adds work terms, in node order
// as before, and vmax is a maximum (exact, in any order), so the block's sums
// keep their bits.
[[gnu::noinline]] __attribute__((target_clones("avx2", "default"))) NodeSums
node_block(const NodePass& P, std::size_t i0, std::size_t i1, bool plain, bool free) {
  // the sums in registers (node_update gets a copy)
  double sw = 0, swa = 0, svm = 0, smd = 0;
  const uint8_t* __restrict kind = P.kind;
  const int32_t* __restrict nadj_start = P.nadj_start;
  const int32_t* __restrict nadj = P.nadj;
  const double* __restrict ef = P.ef;
  const double* __restrict fext_x = P.fext_x;
  const double* __restrict fext_y = P.fext_y;
  const double* __restrict mass = P.mass;
  double* __restrict fx = P.fx;
  double* __restrict fy = P.fy;
  double* __restrict vx = P.vx;
  double* __restrict vy = P.vy;
  double* __restrict x = P.x;
  double* __restrict y = P.y;
  const double h = P.h, gx = P.gx, gy = P.gy, cm = P.cm;
  // the vector path's maximum and its non-finite flag
  const v4d hv = {h, h, h, h}, zero = {0.0, 0.0, 0.0, 0.0};
  const v4d big = {DBL_MAX, DBL_MAX, DBL_MAX, DBL_MAX};
  v4d vm4 = zero;
  v4m bad4 = {0, 0, 0, 0};
  const bool vec = plain && free;
  for (std::size_t i = i0; i < i1; ++i) {
    uint32_t k4 = 1;
    if (vec && ((i - i0) & 3) == 0 && i + 4 <= i1) std::memcpy(&k4, kind + i, 4);
    if (k4 == 0) { // four common nodes: i .. i+3
      const v2d s0 = gather_free(i, nadj_start, nadj, ef),
                s1 = gather_free(i + 1, nadj_start, nadj, ef),
                s2 = gather_free(i + 2, nadj_start, nadj, ef),
                s3 = gather_free(i + 3, nadj_start, nadj, ef);
      const v4d sx = {s0[0], s1[0], s2[0], s3[0]}, sy = {s0[1], s1[1], s2[1], s3[1]};
      store4(fx + i, sx);
      store4(fy + i, sy);
      const v4d m = load4(mass + i);
      const v4d nxv = load4(vx + i) + hv * (sx + 0.0) / m,
                nyv = load4(vy + i) + hv * (sy + 0.0) / m;
      store4(vx + i, nxv);
      store4(vy + i, nyv);
      const v4d ax = abs4(nxv), ay = abs4(nyv);
      const v4d mx = ax < ay ? ay : ax; // std::max(ax, ay)
      vm4 = vm4 < mx ? mx : vm4;
      bad4 |= ~((ax <= big) & (ay <= big)); // NaN or infinite
      store4(x + i, load4(x + i) + hv * nxv);
      store4(y + i, load4(y + i) + hv * nyv);
      i += 3;
      continue;
    }
    const uint8_t k = kind[i];
    if (k != 0 || !plain) {
      if (!(k & kSlave)) { // slaves: moved by their masters
        NodeSums t{sw, swa, svm, smd};
        node_update(P, i, t);
        sw = t.w;
        swa = t.wa;
        svm = t.vm;
        smd = t.md;
      }
      continue;
    }
    if (free) {
      // No gravity, no damping, no force load (its fext is +0): the force
      // is the elements' alone, and the work of fext + m g, +-0, leaves the
      // sums as they were. node_update's operations otherwise: sx + 0.0 is
      // sx + m gx - cm m ox for gx = cm = +0, a -0 sum turned +0 as there.
      const v2d s = gather_free(i, nadj_start, nadj, ef);
      const double sx = s[0], sy = s[1];
      fx[i] = sx;
      fy[i] = sy;
      const double m = mass[i];
      const double nxv = vx[i] + h * (sx + 0.0) / m, nyv = vy[i] + h * (sy + 0.0) / m;
      vx[i] = nxv;
      vy[i] = nyv;
      svm = vmax_with(svm, nxv, nyv);
      x[i] += h * nxv;
      y[i] += h * nyv;
      continue;
    }
    // the common node: free, no damping; node_update's operations
    double sx, sy;
    gather_node(i, nadj_start, nadj, ef, fext_x, fext_y, sx, sy);
    fx[i] = sx;
    fy[i] = sy;
    const double m = mass[i];
    const double ox = vx[i], oy = vy[i];
    const double ftx = sx + m * gx - cm * m * ox, fty = sy + m * gy - cm * m * oy;
    const double nxv = ox + h * ftx / m, nyv = oy + h * fty / m;
    double w = 0;
    w += h * (fext_x[i] + m * gx) * 0.5 * (ox + nxv);
    w += h * (fext_y[i] + m * gy) * 0.5 * (oy + nyv);
    vx[i] = nxv;
    vy[i] = nyv;
    sw += w;
    swa += std::fabs(w);
    svm = vmax_with(svm, nxv, nyv);
    x[i] += h * nxv;
    y[i] += h * nyv;
  }
  if (bad4[0] | bad4[1] | bad4[2] | bad4[3])
    svm = HUGE_VAL; // as vmax_with
  else
    for (int l = 0; l < 4; ++l)
      svm = std::max(svm, vm4[l]);
  return {sw, swa, svm, smd};
}
} // namespace

// The touching pairs of the list, ascending (tlist_), once every rank's pass
// is in: the law's finish and the contact gather read it. Eight flags at a
// time: a few per cent of the pairs touch.
void Solver::touching_list() {
  const ContactList& C = st_.contacts;
  const std::size_t np = C.size();
  const uint8_t* t = C.touch.data();
  tlist_.clear();
  std::size_t k = 0;
  for (; k + 8 <= np; k += 8) {
    uint64_t w;
    std::memcpy(&w, t + k, 8);
    if (w == 0) continue;
    for (std::size_t j = k; j < k + 8; ++j)
      if (t[j]) tlist_.push_back(int32_t(j));
  }
  for (; k < np; ++k)
    if (t[k]) tlist_.push_back(int32_t(k));
}

// One step (adv) or only the forces at the current state (!adv), in one
// parallel region:
//   boxes | pair pass | element forces, the master first exchanging the
//   pairs (ranks), listing the touching pairs and running the law's finish;
//   each thread then adds the touching pairs' forces onto its own elements
//   (after the finish's flag) | (master) the forces of the nodes read before
//   their update (kPre), the slaves' forces to their masters, the book's
//   force sums, the load edge and the truncated edges; on one rank the
//   other threads meanwhile start the node pass on the blocks without kPre
//   nodes | one pass over the node blocks: every other node's force, then
//   every node's velocity and position (ranks: the velocity exchange, then
//   the other ranks' nodes' positions) | dissipation.
// The positions move in the node pass: nothing after it reads them at t
// (the element dissipation reads the geometry factors the element pass
// saved, egeo_). Every sum keeps its serial order: a node's force is fext,
// then its adjacency in order, then (a master) its slaves' whole forces in
// ascending order; the blocks' sums are added after the region in order.
// The passes' thread ranges (split_*_) move with the measured times; no sum
// depends on them.
const char* const kPhaseNames[Timings::kPhases] = {
    "start", "boxes", "pair pass", "pairs sent", "elements", "pairs in", "law", "pair forces",
    "sums",  "mid",   "node pass", "halo",       "ghosts",   "dissip.",  "end", "tail"};

void Solver::run_step(bool adv) {
  const Model& M = model_;
  State& S = st_;
  ContactList& C = S.contacts;
  EnergyAccumulators& B = S.book;
  double t0 = now();
  const bool rebuild = S.skin_acc > M.skin;
  // On several ranks: new shares by the ranks' measured time, at a rebuild
  // and every sh_.reshare_every steps (the positions and velocities first
  // made whole on the old shares: no force is read before the step
  // computes it). Each redraw doubles that interval, from 200 steps up to
  // 3200: a redraw costs a sync and a new share (0.3-0.6 ms on the 4x demo
  // tile at 2 ranks), and on a noisy machine a fixed 200 redrew the shares
  // 3-11 times in 3000 steps there, 1.7-8.6 us a step.
  const long reshare = sh_.test_reshare > 0 ? sh_.test_reshare : sh_.reshare_every;
  if (sh_.size > 1 && adv && (rebuild || sh_.busy_steps >= reshare)) {
    std::vector<double> cut = rebalance();
    if (!cut.empty()) {
      sync_nodes(false);
      gather_face(true, false); // (each face sum moves with its node; none: nothing)
      sh_.cut.swap(cut);
      setup_share();
      setup_nodes();
      if (!rebuild) share_contacts(C.touch);
      ++timing_.reshares;
      sh_.reshare_every = std::min(2 * sh_.reshare_every, 3200L);
    }
    timing_.reshare += now() - t0;
  }
  if (rebuild) {
    // the broad phase reads every position, the new halo its nodes' values
    sync_nodes(false);
    rebuild_contacts();
  }
  sh_.synced = sh_.synced_xv = -1; // from here on each rank holds its own nodes and its halo only
  double t1 = now();
  // The phase clock (set_phase_clock): the lead thread's time since its
  // last mark goes to phase p.
  double mark_t = t1;
  const bool clock = phase_clock_;
  auto mark = [&](Timings::Phase p) {
    if (!clock || omp_get_thread_num() != 0) return;
    const double t = now();
    timing_.phase[p] += t - mark_t;
    mark_t = t;
  };
  timing_.detection += t1 - t0;
  const double comm0 = timing_.comm; // (the rank's time outside the exchanges, below)
  apply_loads();
  const std::size_t ne = M.ne, nn = M.nn;
  const std::size_t nbp = reduce_blocks(C.size());
  const std::size_t nbe = reduce_blocks(ne);
  const std::size_t nbn = reduce_blocks(nn);
  std::vector<double>& part_df = scratch_[0];
  std::vector<double>& part_v = scratch_[1];
  part_df.assign(nbp, 0);
  part_v.assign(nbe, 0);
  part_bad_.assign(nbe, -1);
  part_bad_j_.assign(nbe, 0);
  std::vector<double>& part_w = scratch_[2];
  std::vector<double>& part_wa = scratch_[3];
  std::vector<double>& part_vm = scratch_[4];
  std::vector<double>& part_md = scratch_[5];
  if (adv) {
    part_w.assign(nbn, 0);
    part_wa.assign(nbn, 0);
    part_vm.assign(nbn, 0);
    part_md.assign(nbn, 0);
    scratch_[6].assign(nbp, 0);
    scratch_[7].assign(nbp, 0);
    scratch_[8].assign(nbe, 0);
  }
  const bool have_c = C.size() > 0;
  const int32_t* tri = M.tri.data();
  double *x = S.x.data(), *y = S.y.data(), *vx = S.vx.data(), *vy = S.vy.data();
  double *fx = S.fx.data(), *fy = S.fy.data();
  const double *fext_x = S.fext_x.data(), *fext_y = S.fext_y.data(), *pvx = S.pvx.data(),
               *pvy = S.pvy.data();
  const double* mass = M.mass.data();
  const uint8_t* fix = M.fix.data();
  const uint8_t* kind = nkind_.data();
  const int32_t* slave_of = M.slave_of.data();
  const int32_t *nadj_start = M.nadj_start.data(), *nadj = M.nadj.data();
  const double* ef = ef_.data();
  const int32_t* img = img_.data();
  const std::size_t nimg = img_.size() / 2;
  const bool inl = inline_images_;
  const double dt = M.dt, h = dt, gx = M.gx, gy = M.gy;
  double t2 = 0, t3 = 0, released = 0, vmax_edges = 0;
  double tel = 0; // on several ranks: the master's element forces, which come before the law
  int32_t bad_e = -1;
  const std::size_t nce = pelems_.size();
  const int32_t* celems = pelems_.data();
  double* box = box_.data();
  Share& sh = sh_;
  const bool ranks = sh.size > 1;
  const std::size_t pb0 = sh.pb[sh.rank], pb1 = sh.pb[sh.rank + 1];
  if (ranks) { // own pairs that the pass may change without touching now
    const std::size_t k0 = std::min(C.size(), pb0 * kReduceBlock),
                      k1 = std::min(C.size(), pb1 * kReduceBlock);
    const int H = C.history_size;
    sh.was.resize(k1 - k0); // (every entry written below)
    if (sh.touch_holds && law_->history_only_while_touching()) {
      // (a step has run since the list was last carried over or restored)
      if (k1 > k0) std::memcpy(sh.was.data(), C.touch.data() + k0, k1 - k0);
    } else {
      for (std::size_t k = k0; k < k1; ++k) {
        bool held = C.touch[k] != 0;
        for (int q = 0; q < H; ++q)
          held |= C.hist[std::size_t(H) * k + q] != 0;
        sh.was[k - k0] = held;
      }
    }
  }
  const std::size_t neb = sh.eblocks.size();
  const int32_t* eblocks = sh.eblocks.data();
  const int32_t* erange = sh.erange.data();
  const uint8_t* emark = sh.emark.data();
  const std::size_t n0 = sh.node_lo(), n1 = sh.node_hi(nn), ng = (n1 - n0) + sh.gextra.size();
  const int32_t* gextra = sh.gextra.data();
  const std::size_t nb0 = sh.nb[sh.rank], nb1 = sh.nb[sh.rank + 1];
  const std::size_t npre = pre_.size();
  const int32_t* pre = pre_.data();
  const std::size_t nsl = slaves_.size();
  const int32_t* sl = slaves_.data();
  // The threads take contiguous ranges of the fixed blocks, balanced by what
  // each range cost at the last steps (balance.hpp); below
  // solver.parallel_min elements the step runs on one thread.
  const int nth = ne > std::size_t(M.prm.parallel_min) ? omp_get_max_threads() : 1;
  split_pairs_.prepare(pb1 - pb0, nth);
  split_elems_.prepare(neb, nth);
  split_nodes_.prepare(nb1 - nb0, nth);
  // The elastic (or viscous) forces of element blocks [ib0, ib1) of this
  // rank's list, and the block sums of the element checks.
  const double* eks = M.eks.data();
  // (one rank: on several, a rank's list also holds the pairs it received)
  std::vector<std::size_t> pcut;
  if (nth > 1 && !ranks)
    for (int t = 0; t < nth; ++t)
      pcut.push_back((pb0 + split_pairs_.lo(t)) * kReduceBlock);
  const int spins = spin_limit(nth);
  StepTeam team(std::move(pcut), spins);
  auto element_forces = [&](std::size_t ib0, std::size_t ib1) {
    for (std::size_t ib = ib0; ib < ib1; ++ib) {
      if (nth > 1) team.take(omp_get_thread_num()); // its part of the law's finish, if open
      // MPI moves the pairs' messages on only inside its calls (the master's)
      if (ranks && (ib & 7) == 0 && omp_get_thread_num() == 0) exchange_pairs_test();
      const std::size_t blk = std::size_t(eblocks[ib]);
      double sv = 0, bad_j = 0;
      int32_t bad = -1;
      const std::size_t e0 = std::size_t(erange[2 * ib]), e1 = std::size_t(erange[2 * ib + 1]);
      static_assert(std::is_same_v<ElementLaw, laws::NeoHookeanKelvinVoigt>,
                    "cst_elastic_block is the elastic path of this element law");
      // elastic forces of the whole block at once (SIMD), then the viscous
      // and inverted elements again through the law
      double Jb[kReduceBlock];
      cst_elastic_block(e0, e1, tri, x, y, dinv_.data(), M.emu.data(), M.elam.data(), ef_.data(),
                        Jb);
      // most blocks have neither: one scan of J, two lanes at a time (the
      // baseline's width: this loop is not cloned), not a loop of branches
      bool redo = bvisc_[blk] != 0;
      if (!redo) {
        const std::size_t n = e1 - e0;
        const v2d zero2 = {0.0, 0.0};
        v2m bad2 = {0, 0};
        std::size_t j = 0;
        for (; j + 2 <= n; j += 2) {
          v2d J2;
          std::memcpy(&J2, Jb + j, sizeof J2);
          bad2 |= ~(J2 > zero2); // !(J > 0): NaN too
        }
        redo = (bad2[0] | bad2[1]) != 0;
        for (; j < n; ++j)
          redo |= !(Jb[j] > 0);
      }
      for (std::size_t e = e0; redo && e < e1; ++e) {
        const double Je = Jb[e - e0];
        if (eks[e] != 0 || !(Je > 0)) {
          double* g = &ef_[6 * e];
          const int32_t* tn = &tri[3 * e];
          const double X[3] = {x[tn[0]], x[tn[1]], x[tn[2]]}, Y[3] = {y[tn[0]], y[tn[1]], y[tn[2]]};
          if (!(Je > 0) && bad < 0) {
            bad = int32_t(e);
            bad_j = corner_j(X, Y, M.ref[e].area);
          }
          const double VX[3] = {vx[tn[0]], vx[tn[1]], vx[tn[2]]},
                       VY[3] = {vy[tn[0]], vy[tn[1]], vy[tn[2]]};
          CstOut o;
          ElementLaw::eval(X, Y, VX, VY, M.ref[e], {M.emu[e], M.elam[e], M.eks[e]}, o);
          for (int q = 0; q < 6; ++q)
            g[q] = o.f[q];
          sv += o.visc_power; // the elements of the block path add +0
          if (M.eks[e] != 0) {
            // viscous part of the stress, kept for its work over the step,
            // and the edge vectors at t it is taken on (the positions move
            // before the dissipation is summed)
            esv_[3 * e] = o.sv[0];
            esv_[3 * e + 1] = o.sv[1];
            esv_[3 * e + 2] = o.sv[2];
            egeo_[4 * e] = X[1] - X[0];
            egeo_[4 * e + 1] = X[2] - X[0];
            egeo_[4 * e + 2] = Y[1] - Y[0];
            egeo_[4 * e + 3] = Y[2] - Y[0];
          }
        }
      }
      part_v[blk] = 0.5 * sv * dt; // first half of the trapezoid in v
      part_bad_[blk] = bad;
      part_bad_j_[blk] = bad_j;
    }
  };
  // The master thread's part between the element forces and the node pass.
  std::atomic<int> pre_done{0}, law_done{0};
  // On several ranks: the node ranges whose bsend blocks are still to do,
  // and whether thread 0 has posted the halo.
  std::atomic<int> sends_left{int(split_nodes_.threads())};
  bool halo_sent = false;
  // On several ranks it is cut in two: its first part starts the mid-step
  // gather, which travels while the node pass moves the nodes that need
  // none of it (bpre_ 0); the second takes it in, before the rest.
  double bad_j = 0;
  auto pre_first = [&] {
    t3 = now();
    split_elems_.learn();
    if (adv)
      for (std::size_t q = 0; q < npre; ++q) {
        const std::size_t i = std::size_t(pre[q]);
        gather_node(i, nadj_start, nadj, ef, fext_x, fext_y, fx[i], fy[i]);
      }
    // Periodic slaves' forces go to their masters (ascending, as a scan of
    // every node would take them); each master is summed where it is owned.
    for (std::size_t q = 0; q < nsl; ++q) {
      const std::size_t i = std::size_t(sl[q]), m = std::size_t(slave_of[i]);
      if (m >= n0 && m < n1) {
        fx[m] += fx[i];
        fy[m] += fy[i];
      }
      fx[i] = 0;
      fy[i] = 0;
    }
    mark(Timings::kNodeSums);
    if (ranks) exchange_mid_start(part_df, part_v);
  };
  auto pre_second = [&] {
    if (ranks) exchange_mid_finish(part_df, part_v, released);
    for (std::size_t b = 0; b < nbp; ++b)
      B.friction += part_df[b];
    B.friction += released;
    for (std::size_t b = 0; b < nbe; ++b) {
      B.damping += part_v[b];
      if (part_bad_[b] >= 0) {
        bad_e = part_bad_[b]; // the book's element sums stop here, as the throw did
        bad_j = part_bad_j_[b];
        break;
      }
    }
    if (adv && bad_e < 0) vmax_edges = advance_edges();
    mark(Timings::kMidSums);
    pre_done.store(1, std::memory_order_release);
  };
  auto pre_pass = [&] {
    pre_first();
    pre_second();
  };
  mark(Timings::kStart);
#pragma omp parallel if (nth > 1)
  {
    // ---- paired elements' boxes, once per step (the pair loops' quick reject) ---
#pragma omp for schedule(static)
    for (std::size_t c = 0; c < (nce + kReduceBlock - 1) / kReduceBlock; ++c)
      element_boxes(celems, c * kReduceBlock, std::min(nce, (c + 1) * kReduceBlock), tri, x, y,
                    box);
    // ---- contact forces: one pair at a time, this thread's blocks ---------------
    mark(Timings::kBoxes);
    on_ranges(split_pairs_, true, [&](std::size_t lo, std::size_t hi) {
      law_->pair_pass(M, S, box, dt, part_df.data(), pb0 + lo, pb0 + hi);
    });
#pragma omp barrier
    // ---- element forces; the master first takes every rank's pairs and runs --
    // what the law does with all of them at once (its range is the shorter
    // for it: the split balances the whole phase)
    // ---- and the touching pairs' forces onto their elements' corners: each
    // thread adds those of the elements of its range (their forces are in
    // its cache) once the law is done, walking the touching pairs in list
    // order, so that every element takes its pairs in ascending order, as a
    // per-element walk of its pairs would. A pair that does not touch holds
    // +0 forces (the laws zero them when it stops touching): leaving it out
    // leaves the sums' bits as they were.
    auto add_pairs = [&](std::size_t lo, std::size_t hi) {
      if (!have_c || lo == hi) return;
      const int32_t* __restrict ta = C.a.data();
      const int32_t* __restrict tb = C.b.data();
      const double* __restrict cforce = C.force.data();
      double* __restrict efp = ef_.data();
      const int32_t* tl = tlist_.data();
      const std::size_t ntl = tlist_.size();
      const int32_t e0 = eblocks[lo] * int32_t(kReduceBlock),
                    e1 = hi < neb ? eblocks[hi] * int32_t(kReduceBlock) : int32_t(ne);
      for (std::size_t q = 0; q < ntl; ++q) {
        const std::size_t k = std::size_t(tl[q]);
        const int32_t ends[2] = {ta[k], tb[k]};
        for (int side = 0; side < 2; ++side) {
          const int32_t e = ends[side];
          if (e < e0 || e >= e1) continue;
          if (ranks && !emark[std::size_t(e) / kReduceBlock]) continue; // not computed here
          double* g = efp + 6 * std::size_t(e);
          const double* cf = cforce + 12 * k + 6 * std::size_t(side);
          for (int c = 0; c < 6; ++c)
            g[c] += cf[c];
        }
      }
    };
    auto run_law = [&] {
      touching_list();
      law_->finish_shared(M, S, tlist_, dt, &released, team);
      sh.touch_holds = true;
      t2 = now();
      law_done.store(1, std::memory_order_release);
    };
    bool law_started = false; // (on several ranks: read and written by the master alone)
    on_ranges(
        split_elems_, true,
        [&](std::size_t lo, std::size_t hi) {
          const bool lead = ranks && omp_get_thread_num() == 0; // runs the law after it
          const double te = lead ? now() : 0;
          element_forces(lo, hi);
          mark(Timings::kElements);
          if (lead) tel += now() - te;
          if (lead && !law_started) {
            // the other ranks' pairs have travelled while this rank
            // computed its elements
            law_started = true;
            exchange_pairs_finish();
            mark(Timings::kPairWait);
            run_law();
            mark(Timings::kLaw);
          }
          for (int spin = 0; !law_done.load(std::memory_order_acquire); ++spin)
            if (!team.take(omp_get_thread_num())) wait_turn(spin, spins);
          add_pairs(lo, hi);
          mark(Timings::kPairForces);
        },
        [&] {
          mark(Timings::kPairPass);
          split_pairs_.learn();
          if (ranks) {
            exchange_pairs_start(); // finished after the master's element forces
            mark(Timings::kPairSend);
          } else {
            run_law();
            mark(Timings::kLaw);
          }
        });
#pragma omp barrier
    if (!adv) { // forces only: every node's sum
#pragma omp for schedule(static)
      for (std::size_t q = 0; q < ng; ++q) {
        const std::size_t i = q < n1 - n0 ? n0 + q : std::size_t(gextra[q - (n1 - n0)]);
        gather_node(i, nadj_start, nadj, ef, fext_x, fext_y, fx[i], fy[i]);
      }
    }
    // ---- the forces read before the node pass, the book, the edges ---------------
    // On one rank with no inverted element the node pass does not wait for
    // this master-thread part: every block that holds no kPre node (bpre_)
    // neither reads nor writes what it does, so the other threads start on
    // those and take their kPre blocks once it is done (pre_done).
    // On several ranks the mid-step gather travels while the node pass moves
    // the nodes that need none of it (pre_first, then pre_second between
    // the two halves), whatever any element says: an inverted element is
    // known on every rank only once it is in, and then the rest of the pass
    // is left out and the step stops (the nodes moved by then are not the
    // serial run's, but nothing is written after a failed step).
    const bool split = adv && ranks;
    bool overlap = adv && !ranks;
    for (std::size_t b = 0; overlap && b < nbe; ++b)
      overlap = part_bad_[b] < 0; // (the same answer on every thread)
    if (!overlap && !split) {
#pragma omp master
      pre_pass();
#pragma omp barrier
    }
    if (adv && !overlap && !split && bad_e >= 0) {
      // the step stops at an inverted element (thrown after the region):
      // every own node's force, as the forces alone leave them
#pragma omp for schedule(static)
      for (std::size_t i = n0; i < n1; ++i)
        if (!(kind[i] & kPre)) gather_node(i, nadj_start, nadj, ef, fext_x, fext_y, fx[i], fy[i]);
    } else if (adv) {
      // ---- the node pass: force, velocity, position ------------------------------
      const double cm = S.mass_damping, al = S.local_damping;
      const bool plain = cm == 0 && al == 0; // no mass or local damping now
      // and no gravity (+0: m gx then adds +0, as the short path's + 0.0)
      const bool free = plain && gx == 0 && gy == 0 && !std::signbit(gx) && !std::signbit(gy);
      const NodePass P{x,   y,    vx, vy,          fx,          fy,  fext_x, fext_y,     pvx,
                       pvy, mass, ef, M.x0.data(), M.y0.data(), fix, kind,   nadj_start, nadj,
                       img, nimg, h,  gx,          gy,          cm,  al,     inl};
      bool mid_taken = false; // (split: read and written by thread 0 alone)
      const bool early_halo = split && split_nodes_.threads() == omp_get_num_threads();
      // The blocks of [lo, hi) whose bpre_ is `pre` and Share::bsend is
      // `send` (-1: any); with `stop`, thread 0 stops at the first block
      // after the mid-step gather is in and returns where it stopped.
      auto node_blocks = [&](std::size_t lo, std::size_t hi, int pre, int send, bool stop = false) {
        for (std::size_t blk = nb0 + lo; blk < nb0 + hi; ++blk) {
          // MPI moves the gather on only inside its calls (thread 0's)
          if (split && (blk & 7) == 0 && !mid_taken && omp_get_thread_num() == 0 &&
              exchange_mid_test() && stop)
            return blk - nb0;
          if (pre >= 0 && bpre_[blk] != pre) continue;
          if (send >= 0 && sh.bsend[blk] != send) continue;
          const NodeSums s = node_block(P, blk * kReduceBlock,
                                        std::min(nn, (blk + 1) * kReduceBlock), plain, free);
          part_w[blk] = s.w;
          part_wa[blk] = s.wa;
          part_vm[blk] = s.vm;
          part_md[blk] = s.md;
        }
        return hi;
      };
      if (overlap)
        on_ranges(
            split_nodes_, true,
            [&](std::size_t lo, std::size_t hi) {
              node_blocks(lo, hi, 0, -1);
              wait_for(pre_done, spins);
              node_blocks(lo, hi, 1, -1);
            },
            pre_pass);
      else if (split)
        // The blocks that write a velocity the halo sends (bsend) first;
        // thread 0 leaves the others that need no gathered value once the
        // gather is in, takes it in, and posts the halo as soon as every
        // range has done its bsend blocks, so that the halo travels while
        // the rest of the pass runs. (Where a thread has several ranges, the
        // halo leaves after the pass.) Each block's sums are its own:
        // the order of the blocks changes no bit.
        on_ranges(
            split_nodes_, true,
            [&](std::size_t lo, std::size_t hi) {
              const bool t0 = omp_get_thread_num() == 0;
              node_blocks(lo, hi, 0, early_halo ? 1 : -1);
              const std::size_t rest = early_halo ? node_blocks(lo, hi, 0, 0, t0) : hi;
              if (t0 && !mid_taken) {
                mid_taken = true;
                pre_second();
              }
              wait_for(pre_done, spins);
              if (bad_e >= 0) return;
              if (!early_halo) {
                node_blocks(lo, hi, 1, -1);
                return;
              }
              node_blocks(lo, hi, 1, 1);
              sends_left.fetch_sub(1, std::memory_order_acq_rel);
              if (t0) {
                for (int spin = 0; sends_left.load(std::memory_order_acquire) > 0; ++spin)
                  wait_turn(spin, spins);
                exchange_nodes_start();
                halo_sent = true;
              }
              node_blocks(rest, hi, 0, 0);
              node_blocks(lo, hi, 1, 0);
            },
            pre_first);
      else
        on_ranges(split_nodes_, true,
                  [&](std::size_t lo, std::size_t hi) { node_blocks(lo, hi, -1, -1); });
#pragma omp barrier
      mark(Timings::kNodePass);
    }
    if (adv && bad_e < 0) { // (a failed step stops after the region)
      if (ranks) {          // every rank's new velocities before anything reads a neighbour's
#pragma omp master
        {
          if (!halo_sent) exchange_nodes_start();
          exchange_nodes_finish();
        }
        mark(Timings::kHaloIn);
#pragma omp barrier
        // the halo's nodes move as they come in (exchange_nodes_finish),
        // but those that every rank computes alike (slaves: after the region)
        const std::size_t ngh = sh.ghosts.size();
        const int32_t* gh = sh.ghosts.data();
#pragma omp for schedule(static) nowait
        for (std::size_t q = 0; q < ngh; ++q) {
          const std::size_t i = std::size_t(gh[q]);
          x[i] += h * vx[i];
          y[i] += h * vy[i];
        }
      }
      if (!inl && nsl) {
#pragma omp for schedule(static)
        for (std::size_t q = 0; q < nsl; ++q) {
          const int32_t i = sl[q];
          vx[i] = vx[slave_of[i]];
          vy[i] = vy[slave_of[i]];
        }
      }
      mark(Timings::kGhosts);
      dissipation_work(); // its loops share this region's threads
      mark(Timings::kDissipation);
    }
  } // omp parallel
  if (adv) split_nodes_.learn();
  timing_.contact += t2 - t1 - tel;
  timing_.elements += t3 - t2 + tel;
  if (bad_e >= 0) {
    const double J = bad_j; // (its corners where the element pass found it)
    fail_element(bad_e, std::isfinite(J) ? "inverted (J = " + fmt("%.3g", J) + ")"
                                         : "has a non-finite position");
  }
  if (!adv) {
    timing_.update += now() - t3;
    return;
  }
  if (ranks) {
    std::vector<double>* parts[4] = {&part_w, &part_wa, &part_vm, &part_md};
    exchange_end(parts, scratch_[6], scratch_[7], scratch_[8]);
  }
  double vmax = vmax_edges;
  for (std::size_t b = 0; b < nbn; ++b) {
    B.boundary += part_w[b];
    B.boundary_abs += part_wa[b];
    B.damping += part_md[b];
    vmax = std::max(vmax, part_vm[b]);
  }
  for (std::size_t b = 0; b < nbp; ++b) {
    B.damping += scratch_[6][b];
    B.friction += scratch_[7][b];
  }
  for (std::size_t b = 0; b < scratch_[8].size(); ++b)
    B.damping += scratch_[8][b];
  mark(Timings::kEndSums);
  if (!inl) place_slaves();
  S.t += dt;
  ++S.nstep;
  if (sh_.size > 1) {
    sh_.busy += (now() - t1) - (timing_.comm - comm0);
    ++sh_.busy_steps;
  }
  S.skin_acc += 2 * std::sqrt(2.0) * vmax * dt;
  if (!(vmax < 1e300)) {
    sync_nodes(); // (every rank sees the same vmax) the first bad node is every rank's
    for (std::size_t i = 0; i < nn; ++i)
      if (!std::isfinite(vx[i]) || !std::isfinite(vy[i]))
        fail_node(int32_t(i), "has a non-finite velocity");
  }
#ifndef NDEBUG
  // A step that returns leaves finite velocities: the scan above caught any other.
  for (std::size_t i = 0; i < nn; ++i)
    assert(std::isfinite(vx[i]) && std::isfinite(vy[i]));
#endif
  if (M.prm.check_interval > 0 && S.nstep % M.prm.check_interval == 0) {
    // on several ranks every node is made whole only where a rank found a
    // non-finite one: the first of them is then the serial run's
    if (ranks) check_ranks();
    if (!ranks || sh.check_pos) {
      sync_nodes();
      for (std::size_t i = 0; i < nn; ++i)
        if (!std::isfinite(x[i]) || !std::isfinite(y[i]))
          fail_node(int32_t(i), "has a non-finite position");
    }
  }
  mark(Timings::kTail);
  timing_.update += now() - t3;
}

// The load edge's rigid body and the truncated edges, from their nodes'
// forces at t (before the node pass); returns the edges' vmax.
double Solver::advance_edges() {
  const Model& M = model_;
  State& S = st_;
  EnergyAccumulators& B = S.book;
  const double gy = M.gy, dt = M.dt;
  // load edge: one rigid body in y (Newton with N L and the block reaction);
  // with truncated edges it is the load anchor, advanced with them below
  if (M.gouge_kind && !M.absorbing.on()) {
    double F = M.load_force, Mt = M.load_mass_extra;
    for (int32_t i : M.load_nodes) {
      F += S.fy[i] + M.mass[i] * gy;
      Mt += M.mass[i];
    }
    const double vold = S.load_v;
    F -= S.mass_damping * Mt * vold;
    const double Fl = -S.local_damping * std::fabs(F) * (vold > 0 ? 1.0 : vold < 0 ? -1.0 : 0.0);
    F += Fl;
    S.load_v = vold + dt * F / Mt;
    for (int32_t i : M.load_nodes)
      S.pvy[i] = S.load_v;
    B.boundary += M.load_force * 0.5 * (vold + S.load_v) * dt;
    B.boundary_abs += std::fabs(M.load_force * 0.5 * (vold + S.load_v) * dt);
    B.damping += (S.mass_damping * Mt * vold - Fl) * 0.5 * (vold + S.load_v) * dt;
    if (gy != 0) B.boundary += M.load_mass_extra * gy * 0.5 * (vold + S.load_v) * dt;
  }
  // truncated-block edge nodes (fix bit 8) and their anchors, before the rest
  return M.absorbing.on() ? advance_absorbing(M, S, B, S.mass_damping, S.local_damping) : 0.0;
}

// Work of the damping and friction forces over the step, with the trapezoid
// (v(t - dt/2) + v(t + dt/2)) / 2 of the leapfrog energy identity, on the
// geometry at t (the element pass's edge vectors: the positions have moved
// by then). Contact damping and the viscous stress go to scratch_[6] and
// scratch_[8] (block sums), the friction force's work less the change of its
// stored energy to scratch_[7]. Generic over the contact law: it reads only
// the law's outputs (fd, ft, vn, vt, ds, the contact-point weights). Called
// inside the step's parallel region, after the node pass.
void Solver::dissipation_work() {
  const Model& M = model_;
  const State& S = st_;
  const ContactList& C = S.contacts;
  const double dt = M.dt;
  const std::size_t np = C.size(), ne = M.ne;
  const int32_t* tri = M.tri.data();
  const double *vx = S.vx.data(), *vy = S.vy.data();
  std::vector<double>& pd = scratch_[6];
  std::vector<double>& pf = scratch_[7];
  const std::size_t pb0 = sh_.pb[sh_.rank];
  // Only touching pairs hold law outputs: the step's list of them (tlist_,
  // ascending) gives each block's pairs in the order the flags would.
  const int32_t* tl = tlist_.data();
  const std::size_t ntl = tlist_.size();
  // the pair pass's ranges: the same pairs, still in this thread's cache
  on_ranges(split_pairs_, false, [&](std::size_t lo, std::size_t hi) {
    std::size_t t =
        std::size_t(std::lower_bound(tl, tl + ntl, int32_t((pb0 + lo) * kReduceBlock)) - tl);
    for (std::size_t blk = pb0 + lo; blk < pb0 + hi; ++blk) {
      double sd = 0, sf = 0;
      const std::size_t k1 = std::min(np, (blk + 1) * kReduceBlock);
      for (; t < ntl && std::size_t(tl[t]) < k1; ++t) {
        const std::size_t k = std::size_t(tl[t]);
        const int32_t* ta = &tri[3 * C.a[k]];
        const int32_t* tb = &tri[3 * C.b[k]];
        const double* w = &C.w[6 * k];
        double rx = 0, ry = 0;
        for (int q = 0; q < 3; ++q) {
          rx += w[q] * vx[ta[q]] - w[3 + q] * vx[tb[q]];
          ry += w[q] * vy[ta[q]] - w[3 + q] * vy[tb[q]];
        }
        const double vn = rx * C.nx[k] + ry * C.ny[k], vt = -rx * C.ny[k] + ry * C.nx[k];
        sd -= C.fd[k] * 0.5 * (C.vn[k] + vn) * dt;
        sf -= C.ft[k] * 0.5 * (C.vt[k] + vt) * dt + C.ds[k];
      }
      pd[blk] = sd;
      pf[blk] = sf;
    }
  });
  const std::size_t eb0 = M.any_viscous ? sh_.eb[sh_.rank] : 0,
                    eb1 = M.any_viscous ? sh_.eb[sh_.rank + 1] : 0;
  std::vector<double>& pe = scratch_[8];
#pragma omp for schedule(static) nowait
  for (std::size_t blk = eb0; blk < eb1; ++blk) {
    double s = 0;
    const std::size_t e1 = std::min(ne, (blk + 1) * kReduceBlock);
    for (std::size_t e = blk * kReduceBlock; e < e1; ++e) {
      if (M.eks[e] == 0) continue;
      const int32_t* tn = &tri[3 * e];
      const double* gq = &egeo_[4 * e]; // the edge vectors at t (the element pass's)
      const double a = gq[0], b = gq[1], c = gq[2], d = gq[3];
      const double det = a * d - b * c;
      if (!(det > 0)) continue;
      const double id = 1.0 / det;
      const double ua = vx[tn[1]] - vx[tn[0]], ub = vx[tn[2]] - vx[tn[0]],
                   va = vy[tn[1]] - vy[tn[0]], vb = vy[tn[2]] - vy[tn[0]];
      const double L00 = (ua * d - ub * c) * id, L01 = (-ua * b + ub * a) * id;
      const double L10 = (va * d - vb * c) * id, L11 = (-va * b + vb * a) * id;
      const double* sv = &esv_[3 * e];
      s += 0.5 * det * (sv[0] * L00 + sv[1] * L11 + sv[2] * (L01 + L10));
    }
    pe[blk] = 0.5 * s * dt;
  }
}

std::size_t Solver::bytes() const {
  const Model& M = model_;
  const State& S = st_;
  const ContactList& C = S.contacts;
  std::size_t b = 0;
  b += vbytes(S.x) + vbytes(S.y) + vbytes(S.vx) + vbytes(S.vy) + vbytes(S.fx) + vbytes(S.fy) +
       vbytes(S.fext_x) + vbytes(S.fext_y) + vbytes(S.pvx) + vbytes(S.pvy);
  b += vbytes(M.mass) + vbytes(M.fix) + vbytes(M.slave_of) + vbytes(M.tri) + vbytes(M.x0) +
       vbytes(M.y0) + vbytes(M.ref) + vbytes(M.emu) + vbytes(M.elam) + vbytes(M.eks) +
       vbytes(M.erho) + vbytes(M.eE) + vbytes(M.exi) + vbytes(M.eh) + vbytes(M.hbnd) +
       vbytes(M.group) + vbytes(M.role) + vbytes(M.celems) + vbytes(M.nadj_start) + vbytes(M.nadj) +
       vbytes(M.body) + vbytes(M.particle);
  b += vbytes(C.a) + vbytes(C.b) + vbytes(C.shift) + vbytes(C.hist) + vbytes(C.fn) + vbytes(C.ft) +
       vbytes(C.nx) + vbytes(C.ny) + vbytes(C.fd) + vbytes(C.vn) + vbytes(C.vt) + vbytes(C.ds) +
       vbytes(C.w) + vbytes(C.touch) + vbytes(C.slide) + vbytes(C.force);
  const GrainContacts& G = S.grains;
  b += vbytes(G.part_a) + vbytes(G.part_b) + vbytes(G.shift) + vbytes(G.ft) + vbytes(G.kt) +
       vbytes(G.px) + vbytes(G.py) + vbytes(G.start) + vbytes(G.pairs) + vbytes(G.fn) +
       vbytes(G.fd) + vbytes(G.nx) + vbytes(G.ny) + vbytes(G.kn) + vbytes(G.vn) + vbytes(G.vt) +
       vbytes(G.slide) + vbytes(G.capped);
  b += vbytes(M.lump_scale) + vbytes(M.bnode) + vbytes(M.part) + vbytes(M.part_body) +
       vbytes(M.part_particle) + vbytes(M.part_mass);
  b += vbytes(box_) + vbytes(pelems_) + vbytes(dinv_) + vbytes(bvisc_) + vbytes(slaves_) +
       vbytes(egeo_) + vbytes(nkind_) + vbytes(pre_) + vbytes(img_);
  b += vbytes(tlist_) + vbytes(ef_) + vbytes(esv_) + vbytes(bp_.cell_start) +
       vbytes(bp_.cell_items) + vbytes(bp_.bx0) + vbytes(bp_.by0) + vbytes(bp_.bx1) +
       vbytes(bp_.by1);
  return b;
}

Energies Solver::energies() const {
  const Model& M = model_;
  const State& S = st_;
  Energies E;
  // On several ranks each takes the nodes, element blocks and pairs it
  // owns, which are consecutive ranges of the serial order, and the three
  // sums run on through the ranks in rank order (Comm::ordered_sums): the
  // serial sums' bits, with no node made whole and no term sent. A
  // slave's velocity may be stale on its owner, but it carries no mass.
  const Share& sh = sh_;
  const bool ranks = sh.size > 1;
  const std::size_t n0 = ranks ? sh.node_lo() : 0, n1 = ranks ? sh.node_hi(M.nn) : M.nn;
  // Each element's energy on the step's threads, then their sum in element
  // order on one: the same bits on any thread count (a sample costs about
  // an element pass, which one thread alone made a few per cent of a step).
  std::vector<double>& we = energy_scratch_;
  we.resize(M.ne);
  const std::size_t e0 = ranks ? std::min(M.ne, sh.eb[sh.rank] * kReduceBlock) : 0,
                    e1 = ranks ? std::min(M.ne, sh.eb[sh.rank + 1] * kReduceBlock) : M.ne;
  // (in blocks of 64 through the SIMD loop, ElementLaw::energy's bits)
  static_assert(std::is_same_v<ElementLaw, laws::NeoHookeanKelvinVoigt>,
                "cst_energy_block is this element law's energy");
  const int nth = e1 - e0 > std::size_t(M.prm.parallel_min) ? omp_get_max_threads() : 1;
  const std::size_t neb = (e1 - e0 + kReduceBlock - 1) / kReduceBlock;
#pragma omp parallel for schedule(static) if (nth > 1)
  for (std::size_t q = 0; q < neb; ++q)
    cst_energy_block(e0 + q * kReduceBlock, std::min(e1, e0 + (q + 1) * kReduceBlock), M.tri.data(),
                     S.x.data(), S.y.data(), dinv_.data(), M.ref.data(), M.emu.data(),
                     M.elam.data(), we.data());
  // On several ranks (where the law gives its energy by pair) each rank
  // takes its own pairs' terms, in list order, as energy() adds them.
  const int nt = law_->energy_terms();
  const ContactList& C = S.contacts;
  const bool by_pair = ranks && nt > 0;
  std::vector<double> mine;
  if (by_pair) {
    const std::size_t k0 = std::min(C.size(), sh.pb[sh.rank] * kReduceBlock),
                      k1 = std::min(C.size(), sh.pb[sh.rank + 1] * kReduceBlock);
    std::vector<double> t(static_cast<std::size_t>(nt));
    for (std::size_t k = k0; k < k1; ++k) {
      if (!C.touch[k]) continue;
      law_->pair_energy(M, S, k, t.data());
      mine.insert(mine.end(), t.begin(), t.end());
    }
  }
  double sums[3] = {0, 0, 0};
  auto add = [&](double* v) {
    for (std::size_t i = n0; i < n1; ++i)
      v[0] += 0.5 * M.mass[i] * (S.vx[i] * S.vx[i] + S.vy[i] * S.vy[i]);
    for (std::size_t e = e0; e < e1; ++e)
      v[1] += we[e];
    for (double t : mine)
      v[2] += t;
  };
  if (ranks)
    Comm::world().ordered_sums(sums, by_pair ? 3 : 2, add);
  else
    add(sums);
  E.kinetic = sums[0];
  if (M.gouge_kind) E.kinetic += 0.5 * M.load_mass_extra * S.load_v * S.load_v;
  E.elastic = sums[1];
  E.contact = by_pair ? sums[2] + law_->state_energy(S) : law_->energy(M, S);
  E.boundary_work = S.book.boundary;
  E.initial = S.book.initial;
  E.damping = S.book.damping;
  E.friction = S.book.friction;
  E.edge_springs = absorbing_energy(M, S);
  E.radiated = S.absorbing.radiated;
  return E;
}

} // namespace gouge::solver
