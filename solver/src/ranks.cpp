// The ranks' share of a step (solver.hpp, Solver::Share; solver/README.md,
// "Ranks"): which blocks each rank computes, and the exchanges that make
// every rank's State the serial run's, bit for bit.
//
// Every exchange is a bit copy of each rank's own values (an allgather, or
// the halo's point-to-point messages), in an order that every rank can
// derive from the share alone, so nothing is ever summed across ranks: the
// serial code's block sums then run unchanged on the gathered blocks.
#include "gouge/solver/comm.hpp"
#include "gouge/solver/solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

namespace gouge::solver {
namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// Adds the wall time of its scope to `t` (the exchanges' share of a step).
struct Clock {
  double& t;
  double& by; // the same time, by exchange
  double t0 = now();
  ~Clock() {
    const double d = now() - t0;
    t += d;
    by += d;
  }
};
} // namespace

std::size_t Solver::Share::node_lo() const {
  return nb[rank] * kReduceBlock;
}
std::size_t Solver::Share::node_hi(std::size_t nn) const {
  return std::min(nn, nb[rank + 1] * kReduceBlock);
}

double Solver::redundancy() const {
  const std::size_t own = std::min(model_.ne, sh_.eb[sh_.rank + 1] * kReduceBlock) -
                          std::min(model_.ne, sh_.eb[sh_.rank] * kReduceBlock);
  return own ? double(sh_.ecomputed) / double(own) : 1.0;
}

double Solver::law_share() const {
  if (!sh_.local || sh_.pneed.empty()) return 0;
  std::size_t n = 0;
  for (uint8_t v : sh_.pneed)
    n += v;
  return double(n) / double(sh_.pneed.size());
}

std::size_t Solver::ghost_nodes() const {
  std::size_t n = 0;
  for (const auto& r : sh_.hrecv)
    n += r.size();
  return n;
}

// The element blocks' ranges follow the node ranges: a rank computes its
// own element blocks and every block with an element at one of its nodes,
// so a cut between ranks r-1 and r costs one redundant block for each block
// before it that holds a node of rank r or above, and one for each block
// after it that holds a node of rank r-1 or below. Each cut is put where
// that count is least (left to right; a tie takes the cut nearest to the
// node cut's fraction of the blocks). Equal fractions of node and element
// blocks, as before, do not line up where the two numberings hold bodies in
// different proportions (grains against formation blocks): 1.09-1.21
// redundant element blocks on the 4x demo tile at 2 ranks, 1.09-1.14 with
// the cuts drawn so (docs/performance.md, "MPI, round 5"). The shares still
// follow the measured time through the node cuts.
void Solver::draw_element_cuts() {
  const Model& M = model_;
  Share& h = sh_;
  const int K = h.size;
  const std::size_t nbe = reduce_blocks(M.ne);
  h.eb.assign(std::size_t(K) + 1, 0);
  h.eb[K] = nbe;
  if (K == 1) return;
  // the ranks whose step reads a node's force: its owner, and for a
  // periodic slave its master's owner (which gathers the slave's force)
  std::vector<int> bown(reduce_blocks(M.nn)); // each node block's rank
  for (int r = 0; r < K; ++r)
    for (std::size_t b = h.nb[r]; b < h.nb[r + 1]; ++b)
      bown[b] = r;
  auto owner = [&](std::size_t i) { return bown[i / kReduceBlock]; };
  std::vector<int> lo(nbe, K), hi(nbe, -1); // per element block: lowest and highest rank
  for (std::size_t e = 0; e < M.ne; ++e) {
    const std::size_t b = e / kReduceBlock;
    for (int q = 0; q < 3; ++q) {
      const auto i = std::size_t(M.tri[3 * e + q]);
      int r = owner(i);
      lo[b] = std::min(lo[b], r);
      hi[b] = std::max(hi[b], r);
      if (M.slave_of[i] >= 0) {
        r = owner(std::size_t(M.slave_of[i]));
        lo[b] = std::min(lo[b], r);
        hi[b] = std::max(hi[b], r);
      }
    }
  }
  for (int r = 1; r < K; ++r) {
    // cost(c) = #{b in [eb[r-1], c): hi[b] >= r} + #{b in [c, nbe): lo[b] <= r-1}
    const std::size_t c0 = h.eb[r - 1] + 1, c1 = nbe - std::size_t(K - r);
    std::size_t after = 0;
    for (std::size_t b = c0; b < nbe; ++b)
      after += lo[b] <= r - 1;
    std::size_t before = 0;
    for (std::size_t b = h.eb[r - 1]; b < c0; ++b)
      before += hi[b] >= r;
    const double aim = double(h.nb[r]) / double(reduce_blocks(M.nn)) * double(nbe);
    std::size_t best = c0, best_cost = before + after;
    double best_off = std::fabs(double(c0) - aim);
    for (std::size_t c = c0 + 1; c <= c1; ++c) {
      before += hi[c - 1] >= r;
      after -= lo[c - 1] <= r - 1;
      const std::size_t cost = before + after;
      const double off = std::fabs(double(c) - aim);
      if (cost < best_cost || (cost == best_cost && off < best_off)) {
        best = c;
        best_cost = cost;
        best_off = off;
      }
    }
    h.eb[r] = best;
  }
}

void Solver::setup_share() {
  const Model& M = model_;
  const Comm& c = Comm::world();
  Share& h = sh_;
  h.rank = c.rank();
  h.size = c.size();
  const int K = h.size;
  const std::size_t nbn = reduce_blocks(M.nn), nbe = reduce_blocks(M.ne);
  if (std::size_t(K) > nbn || std::size_t(K) > nbe)
    throw std::invalid_argument(
        std::to_string(K) + " ranks for a mesh of " + std::to_string(M.ne) + " elements and " +
        std::to_string(M.nn) + " nodes: each rank owns whole blocks of " +
        std::to_string(kReduceBlock) + " nodes and of " + std::to_string(kReduceBlock) +
        " elements, so this mesh takes at most " + std::to_string(std::min(nbn, nbe)) +
        " ranks; start fewer (mpirun -np N with N <= " + std::to_string(std::min(nbn, nbe)) + ")");
  if (const char* e = std::getenv("GOUGE_TEST_RESHARE")) h.test_reshare = std::atol(e);
  if (const char* e = std::getenv("GOUGE_TEST_REL_TERMS")) h.rel_terms = std::size_t(std::atol(e));
  if (h.cut.size() != std::size_t(K) + 1) { // equal shares until a rebalance
    h.cut.resize(std::size_t(K) + 1);
    for (int r = 0; r <= K; ++r)
      h.cut[r] = double(r) / double(K);
  }
  // contiguous ranges at the cuts, at least one block each
  auto draw = [&](std::vector<std::size_t>& b, std::size_t n) {
    b.assign(std::size_t(K) + 1, 0);
    b[K] = n;
    for (int r = 1; r < K; ++r) {
      const auto at = std::size_t(std::llround(double(n) * h.cut[r]));
      b[r] = std::min(n - std::size_t(K - r), std::max(b[r - 1] + 1, at));
    }
  };
  draw(h.nb, nbn);
  draw_element_cuts();
  h.ncount.resize(K);
  h.ndispl.resize(K);
  for (int r = 0; r < K; ++r) {
    const std::size_t lo = h.nb[r] * kReduceBlock, hi = std::min(M.nn, h.nb[r + 1] * kReduceBlock);
    h.ndispl[r] = int(lo);
    h.ncount[r] = int(hi - lo);
  }
  const std::size_t n0 = h.node_lo(), n1 = h.node_hi(M.nn);
  auto own = [&](int32_t i) { return std::size_t(i) >= n0 && std::size_t(i) < n1; };
  // Periodic slaves of own masters: their forces are added to the master's
  // here, so they are gathered here too.
  h.gextra.clear();
  for (std::size_t i = 0; i < M.nn; ++i)
    if (M.slave_of[i] >= 0 && own(M.slave_of[i]) && !own(int32_t(i)))
      h.gextra.push_back(int32_t(i));
  // Element blocks: the own ones (their block sums and checks), and every
  // block with an element at a node gathered here (that node's force).
  std::vector<uint8_t> mark(nbe, 0);
  for (std::size_t b = h.eb[h.rank]; b < h.eb[h.rank + 1]; ++b)
    mark[b] = 1;
  auto mark_node = [&](std::size_t i) {
    for (int32_t q = M.nadj_start[i]; q < M.nadj_start[i + 1]; ++q)
      mark[std::size_t(M.nadj[q] / 3) / kReduceBlock] = 1;
  };
  for (std::size_t i = n0; i < n1; ++i)
    mark_node(i);
  for (int32_t i : h.gextra)
    mark_node(std::size_t(i));
  h.eblocks.clear();
  for (std::size_t b = 0; b < nbe; ++b)
    if (mark[b]) h.eblocks.push_back(int32_t(b));
  // Of another rank's block only the elements at a node gathered here are
  // read (their forces; its sums and checks come from its owner): the span
  // from the first to the last of them is computed, not the whole block
  // (at 2 ranks of the 4x tile rank 0 computed 11264 elements for its
  // 9856 own; the spans hold 10390).
  std::vector<int32_t> lo(nbe, INT32_MAX), hi(nbe, -1);
  auto span_node = [&](std::size_t i) {
    for (int32_t q = M.nadj_start[i]; q < M.nadj_start[i + 1]; ++q) {
      const int32_t e = M.nadj[q] / 3;
      const std::size_t b = std::size_t(e) / kReduceBlock;
      lo[b] = std::min(lo[b], e);
      hi[b] = std::max(hi[b], e + 1);
    }
  };
  for (std::size_t i = n0; i < n1; ++i)
    span_node(i);
  for (int32_t i : h.gextra)
    span_node(std::size_t(i));
  h.erange.clear();
  h.ecomputed = 0;
  for (int32_t b : h.eblocks) {
    const std::size_t bb = std::size_t(b);
    int32_t e0 = int32_t(bb * kReduceBlock), e1 = int32_t(std::min(M.ne, (bb + 1) * kReduceBlock));
    if (bb < h.eb[h.rank] || bb >= h.eb[h.rank + 1]) {
      e0 = lo[bb];
      e1 = hi[bb];
    }
    h.erange.push_back(e0);
    h.erange.push_back(e1);
    h.ecomputed += std::size_t(e1 - e0);
  }
  h.emark.swap(mark);
  // Nodes whose force every rank's step reads: the load edge's rigid body
  // and the truncated edges are advanced on every rank alike.
  h.glob.clear();
  if (M.gouge_kind && !M.absorbing.on()) h.glob = M.load_nodes;
  for (const AbsorbingEdge& e : M.absorbing.edges)
    h.glob.insert(h.glob.end(), e.nodes.begin(), e.nodes.end());
  std::sort(h.glob.begin(), h.glob.end());
  h.glob.erase(std::unique(h.glob.begin(), h.glob.end()), h.glob.end());
  // where each rank's own glob nodes start in it (the mid-step gather)
  h.glob_at.assign(std::size_t(K) + 1, 0);
  for (std::size_t g = 0, r = 0; r < std::size_t(K); ++r) {
    const std::size_t hi = std::size_t(h.ndispl[r] + h.ncount[r]);
    while (g < h.glob.size() && std::size_t(h.glob[g]) < hi)
      ++g;
    h.glob_at[r + 1] = g;
  }
}

// Pair blocks of the current list, balanced by the pass's cost: a pair that
// touched at the last step costs about kTouchCost pairs that did not (the
// exact overlap and the contact point against a box test). From `touched`
// (the pairs that touched before the list was rebuilt, carried by element
// pair), which every rank holds alike, so every rank draws the same ranges.
// The share then holds until the next rebuild or the next new shares, and
// with it the halo.
void Solver::share_pairs(const std::vector<uint8_t>& touched) {
  constexpr double kTouchCost = 30;
  Share& h = sh_;
  const std::size_t np = st_.contacts.size(), nbp = reduce_blocks(np);
  h.pb.assign(h.size + 1, nbp);
  h.pb[0] = 0;
  if (h.size == 1) return;
  std::vector<double> w(nbp, 0); // cumulative cost at each block's end
  double acc = 0;
  for (std::size_t b = 0; b < nbp; ++b) {
    const std::size_t k1 = std::min(np, (b + 1) * kReduceBlock);
    for (std::size_t k = b * kReduceBlock; k < k1; ++k)
      acc += touched[k] ? kTouchCost : 1.0;
    w[b] = acc;
  }
  // rank r's range ends at the first block whose end reaches r+1 K-ths of
  // the cost
  std::size_t b = 0;
  for (int r = 1; r < h.size; ++r) {
    const double target = acc * h.cut[r];
    while (b < nbp && w[b] < target)
      ++b;
    h.pb[r] = std::min(nbp, std::max(b + 1, h.pb[r - 1]));
  }
}

// The ranks' shares follow their measured time, as the threads' do
// (balance.hpp): every rank's wall time outside the exchanges since the
// shares were last drawn, gathered, gives every rank the same new cuts. A
// rank's share of the blocks is scaled by the ratio of the mean time to its
// own (at most 2x at a time), and not at all while the ranks agree to 5 %.
// The time also holds what every rank does alike, which does not move with
// the share, so the correction falls short and converges from one side. (A
// rank's wait for a slower one is inside the exchanges: not counted.)
// The shares change which rank computes a block, never a block's sum or the
// order of the sums. Returns the new cuts, or nothing where they stay (the
// caller synchronises the nodes on the old shares before it takes them).
// Collective.
std::vector<double> Solver::rebalance() {
  constexpr long kMinSteps = 20;
  Share& h = sh_;
  const int K = h.size;
  const double mine[2] = {h.busy, double(h.busy_steps)};
  std::vector<double> all;
  Comm::world().allgatherv(mine, std::vector<int>(std::size_t(K), 2), all);
  h.busy = 0;
  h.busy_steps = 0;
  if (h.test_reshare > 0) { // the test hook: cuts a third of a share off equal, by turns
    const double skew = (h.test_turn++ % 2 ? -1.0 : 1.0) / 3.0;
    std::vector<double> cut(std::size_t(K) + 1, 1.0);
    for (int r = 0; r < K; ++r)
      cut[r] = (double(r) + (r ? skew : 0.0)) / double(K);
    return cut;
  }
  std::vector<double> t(static_cast<std::size_t>(K));
  double tmin = 1e300, tmax = 0, tmean = 0;
  for (int r = 0; r < K; ++r) {
    const double n = all[2 * std::size_t(r) + 1];
    if (n < double(kMinSteps)) return {};
    t[r] = all[2 * std::size_t(r)] / n;
    if (!(t[r] > 0)) return {};
    tmin = std::min(tmin, t[r]);
    tmax = std::max(tmax, t[r]);
    tmean += t[r] / double(K);
  }
  if (tmax < 1.05 * tmin) return {};
  std::vector<double> f(static_cast<std::size_t>(K));
  double sum = 0;
  for (int r = 0; r < K; ++r) {
    f[r] = (h.cut[r + 1] - h.cut[r]) * std::clamp(tmean / t[r], 0.5, 2.0);
    sum += f[r];
  }
  std::vector<double> cut(std::size_t(K) + 1, 0.0);
  for (int r = 0; r < K; ++r)
    cut[r + 1] = cut[r] + f[r] / sum;
  cut[K] = 1.0;
  return cut;
}

// The halo of this rank's share: every node that its step reads and another
// rank owns, namely the nodes of the elements it computes and of its pairs'
// elements, the nodes every rank advances (load and truncated edges), and
// the masters of any periodic slave among them (a slave's position is its
// master's plus a constant). Each owner learns which of its nodes each rank
// takes (one all-to-all of node lists, at each rebuild).
void Solver::setup_halo() {
  const Model& M = model_;
  const ContactList& C = st_.contacts;
  Share& h = sh_;
  const int K = h.size;
  const std::size_t nn = M.nn;
  std::vector<uint8_t> need(nn, 0);
  auto mark_elem = [&](std::size_t e) {
    for (int q = 0; q < 3; ++q)
      need[std::size_t(M.tri[3 * e + q])] = 1;
  };
  for (std::size_t j = 0; j < h.eblocks.size(); ++j)
    for (int32_t e = h.erange[2 * j]; e < h.erange[2 * j + 1]; ++e)
      mark_elem(std::size_t(e));
  const std::size_t k0 = std::min(C.size(), h.pb[h.rank] * kReduceBlock),
                    k1 = std::min(C.size(), h.pb[h.rank + 1] * kReduceBlock);
  for (std::size_t k = k0; k < k1; ++k) {
    mark_elem(std::size_t(C.a[k]));
    mark_elem(std::size_t(C.b[k]));
  }
  for (int32_t i : h.glob)
    need[std::size_t(i)] = 1;
  for (std::size_t i = 0; i < nn; ++i)
    if (need[i])
      for (int32_t j = M.slave_of[i]; j >= 0; j = M.slave_of[std::size_t(j)])
        need[std::size_t(j)] = 1;
  const std::size_t n0 = h.node_lo(), n1 = h.node_hi(nn);
  std::vector<std::vector<int32_t>> take(static_cast<std::size_t>(K)), give;
  h.ghosts.clear();
  int owner = 0;
  for (std::size_t i = 0; i < nn; ++i) {
    if (!need[i] || (i >= n0 && i < n1)) continue;
    while (i >= std::size_t(h.ndispl[owner] + h.ncount[owner]))
      ++owner;
    // A truncated edge's node (fix bit 8) gets its velocity on every rank
    // alike (advance_edges): it moves here, but is not sent.
    // The others move as their velocity comes in (exchange_nodes_finish),
    // these in the step's loop over Share::ghosts; a periodic slave is
    // placed from its master after the step.
    if (!(M.fix[i] & 8))
      take[std::size_t(owner)].push_back(int32_t(i));
    else if (M.slave_of[i] < 0)
      h.ghosts.push_back(int32_t(i));
  }
  Comm::world().alltoall(take, give);
  h.peers.clear();
  h.hsend.clear();
  h.hrecv.clear();
  for (int r = 0; r < K; ++r) {
    if (r == h.rank || (take[r].empty() && give[r].empty())) continue;
    h.peers.push_back(r);
    h.hrecv.push_back(std::move(take[r]));
    h.hsend.push_back(std::move(give[r]));
  }
  h.hbs.resize(h.peers.size());
  h.hbr.resize(h.peers.size());
  h.hmove.resize(h.peers.size());
  for (std::size_t j = 0; j < h.peers.size(); ++j) {
    h.hbs[j].resize(2 * h.hsend[j].size());
    h.hbr[j].resize(2 * h.hrecv[j].size());
    h.hmove[j].resize(h.hrecv[j].size());
    for (std::size_t q = 0; q < h.hrecv[j].size(); ++q)
      h.hmove[j][q] = M.slave_of[std::size_t(h.hrecv[j][q])] < 0;
  }
  // The blocks whose node pass writes a sent velocity: a sent node's, and
  // its master's where it is a slave (a master moves its images).
  h.bsend.assign(reduce_blocks(nn), 0);
  for (const std::vector<int32_t>& v : h.hsend)
    for (int32_t i : v) {
      h.bsend[std::size_t(i) / kReduceBlock] = 1;
      if (M.slave_of[std::size_t(i)] >= 0)
        h.bsend[std::size_t(M.slave_of[std::size_t(i)]) / kReduceBlock] = 1;
    }
}

namespace {
// The fields of a pair that its pass writes, in the exchange's order.
constexpr int kPairFields = 28;    // index, flags, force 12, 8 scalars, weights 6
constexpr int kCompactFields = 19; // index, force 12, weights 6

// f(k) for each own pair k of [k0, k1) that touches now or touched (or held
// history) before the pass (was[k - k0]), eight flags at a time past the
// others (most).
template <class F>
void each_changed(const uint8_t* touch, const uint8_t* was, std::size_t k0, std::size_t k1, F&& f) {
  for (std::size_t k = k0; k < k1;) {
    if (k + 8 <= k1) {
      uint64_t a, b;
      std::memcpy(&a, touch + k, 8);
      std::memcpy(&b, was + (k - k0), 8);
      if ((a | b) == 0) {
        k += 8;
        continue;
      }
    }
    const std::size_t kend = std::min(k1, k + 8);
    for (; k < kend; ++k)
      if (touch[k] || was[k - k0]) f(k);
  }
}

// A pair's whole record after its index d[0] (kPairFields + H doubles):
// touch and slide flags, force, the law's 8 scalars, weights, history; and
// its copy in.
void pack_whole(const ContactList& C, int H, std::size_t k, double* d) {
  d[1] = double(C.touch[k]) + 2.0 * double(C.slide[k]);
  std::copy(&C.force[12 * k], &C.force[12 * k] + 12, d + 2);
  d[14] = C.fn[k];
  d[15] = C.ft[k];
  d[16] = C.nx[k];
  d[17] = C.ny[k];
  d[18] = C.fd[k];
  d[19] = C.vn[k];
  d[20] = C.vt[k];
  d[21] = C.ds[k];
  std::copy(&C.w[6 * k], &C.w[6 * k] + 6, d + 22);
  std::copy(&C.hist[std::size_t(H) * k], &C.hist[std::size_t(H) * k] + H, d + kPairFields);
}
void unpack_whole(ContactList& C, int H, std::size_t k, const double* d) {
  const int fl = int(d[1]);
  C.touch[k] = uint8_t(fl & 1);
  C.slide[k] = uint8_t(fl >> 1);
  std::copy(d + 2, d + 14, &C.force[12 * k]);
  C.fn[k] = d[14];
  C.ft[k] = d[15];
  C.nx[k] = d[16];
  C.ny[k] = d[17];
  C.fd[k] = d[18];
  C.vn[k] = d[19];
  C.vt[k] = d[20];
  C.ds[k] = d[21];
  std::copy(d + 22, d + 28, &C.w[6 * k]);
  std::copy(d + kPairFields, d + kPairFields + H, &C.hist[std::size_t(H) * k]);
}

// A released pair, as the owner's pass left it (compact_pair_exchange).
void release_pair(ContactList& C, int H, std::size_t k) {
  std::fill(&C.force[12 * k], &C.force[12 * k] + 12, 0.0);
  C.fn[k] = C.ft[k] = C.fd[k] = 0;
  C.touch[k] = C.slide[k] = 0;
  std::fill(&C.hist[std::size_t(H) * k], &C.hist[std::size_t(H) * k] + H, 0.0);
}

// A touching pair's compact record appended to `out`: its code 4 k, then
// force, weights and the law's extras (kCompactFields + E doubles).
void append_compact(std::vector<double>& out, const ContactList& C, const ContactKernel& law, int E,
                    std::size_t k) {
  const std::size_t o = out.size();
  out.resize(o + std::size_t(kCompactFields + E));
  double* d = &out[o];
  d[0] = double(4 * k);
  std::copy(&C.force[12 * k], &C.force[12 * k] + 12, d + 1);
  std::copy(&C.w[6 * k], &C.w[6 * k] + 6, d + 13);
  if (E) law.pack_extra(k, d + kCompactFields);
}
void unpack_compact(ContactList& C, ContactKernel& law, int E, std::size_t k, const double* d) {
  std::copy(d + 1, d + 13, &C.force[12 * k]);
  std::copy(d + 13, d + 19, &C.w[6 * k]);
  if (E) law.unpack_extra(k, d + kCompactFields);
}
} // namespace

// After the pair pass: every pair of this rank's blocks that touches now, or
// touched or held history before the pass, goes to every rank with all that
// its pass wrote (other pairs' fields are what every rank already holds).
// Each rank sends its buffer to every other (point to point, tag 8) and
// goes on with its element forces while the messages travel (the step calls
// exchange_pairs_test() between element blocks); exchange_pairs_finish()
// then takes every rank's pairs in. Every pair belongs to one rank's blocks,
// so the order of the unpacking does not matter.
// Where the law allows it (ContactKernel::compact_pair_exchange) a touching
// pair travels as 4 index, then its force, weights and the law's extras (19
// + E doubles, not 28 + H + E), and a released one as 4 index + 2 alone.
void Solver::exchange_pairs_start() {
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kPairs]};
  Share& h = sh_;
  ContactList& C = st_.contacts;
  const int H = C.history_size, E = law_->pass_extra(), P = kPairFields + H + E;
  const bool compact = law_->compact_pair_exchange();
  const std::size_t k0 = std::min(C.size(), h.pb[h.rank] * kReduceBlock),
                    k1 = std::min(C.size(), h.pb[h.rank + 1] * kReduceBlock);
  const uint8_t* touch = C.touch.data();
  const uint8_t* was = h.was.data();
  if (h.local) { // the grain law per rank (setup_local_law): a buffer per peer
    pack_pairs_local(k0, k1);
    return;
  }
  std::vector<double>& out = pair_send_; // (kept until the finish: MPI reads it)
  out.clear();
  each_changed(touch, was, k0, k1, [&](std::size_t k) {
    if (compact) { // (the codes of pack_pairs_local, every pair whole)
      if (!touch[k]) {
        out.push_back(double(4 * k + 2));
        return;
      }
      append_compact(out, C, *law_, E, k);
      return;
    }
    const std::size_t o = out.size();
    out.resize(o + std::size_t(P));
    double* d = &out[o];
    d[0] = double(k);
    pack_whole(C, H, k, d);
    if (E) law_->pack_extra(k, d + kPairFields + H);
  });
  timing_.comm_bytes += 8.0 * double(out.size());
  timing_.pair_bytes += 8.0 * double(out.size());
  pair_peers_.clear();
  for (int r = 0; r < h.size; ++r)
    if (r != h.rank) pair_peers_.push_back(r);
  pair_x_.start(pair_peers_, out.data(), int(out.size()), pair_recv_, 8);
}

// The grain law per rank: to each peer, each own pair that touches as
// 4 k + 0 and its force, weights and extras where that peer computes its
// contact (Share::pfull), else as 4 k + 1 alone; a released one as 4 k + 2.
// The owner's pass left a released pair as compact_pair_exchange() says.
void Solver::pack_pairs_local(std::size_t k0, std::size_t k1) {
  Share& h = sh_;
  ContactList& C = st_.contacts;
  const int E = law_->pass_extra();
  const std::size_t np = pair_peers_.size();
  pair_sendv_.resize(np);
  for (std::vector<double>& b : pair_sendv_)
    b.clear();
  const uint8_t* touch = C.touch.data();
  const uint8_t* was = h.was.data();
  uint8_t* dirty = h.dirty.data();
  each_changed(touch, was, k0, k1, [&](std::size_t k) {
    if (!touch[k]) {
      for (std::vector<double>& b : pair_sendv_)
        b.push_back(double(4 * k + 2));
      return;
    }
    dirty[k - k0] = 1;
    for (std::size_t j = 0; j < np; ++j) {
      std::vector<double>& out = pair_sendv_[j];
      if (!h.pfull[j][k - k0]) {
        out.push_back(double(4 * k + 1));
        continue;
      }
      append_compact(out, C, *law_, E, k);
    }
  });
  for (const std::vector<double>& b : pair_sendv_) {
    timing_.comm_bytes += 8.0 * double(b.size());
    timing_.pair_bytes += 8.0 * double(b.size());
  }
  pair_x_.start(pair_peers_, pair_sendv_, pair_recv_, 8);
}

void Solver::exchange_pairs_finish() {
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kPairs]};
  pair_x_.wait();
  ContactList& C = st_.contacts;
  const int H = C.history_size, E = law_->pass_extra(), P = kPairFields + H + E;
  if (law_->compact_pair_exchange()) {
    for (const std::vector<double>& buf : pair_recv_)
      for (std::size_t o = 0; o < buf.size();) {
        const double* d = &buf[o];
        const std::size_t code = std::size_t(d[0]), k = code >> 2;
        if ((code & 3) == 2) { // released: as the owner's pass left it
          release_pair(C, H, k);
          o += 1;
          continue;
        }
        C.touch[k] = 1;
        if ((code & 3) == 1) { // touching, its contact computed elsewhere (Share::local)
          o += 1;
          continue;
        }
        unpack_compact(C, *law_, E, k, d);
        o += std::size_t(kCompactFields + E);
      }
    return;
  }
  for (const std::vector<double>& buf : pair_recv_) {
    for (std::size_t o = 0; o + std::size_t(P) <= buf.size(); o += std::size_t(P)) {
      const double* d = &buf[o];
      const std::size_t k = std::size_t(d[0]);
      unpack_whole(C, H, k, d);
      if (E) law_->unpack_extra(k, d + kPairFields + H);
    }
  }
}

// Every rank's send buffer into recv, rank after rank; count(r) is rank r's
// length, which every rank derives from the share alone.
void Solver::gather_send(const std::function<int(int)>& count) {
  Share& h = sh_;
  h.counts.resize(h.size);
  for (int r = 0; r < h.size; ++r)
    h.counts[r] = count(r);
  Comm::world().allgatherv(h.send.data(), h.counts, h.recv);
  timing_.comm_bytes += 8.0 * double(h.send.size());
}

// After the element pass and the nodal sums: the forces of the nodes every
// rank reads (glob), the pair blocks' and the element blocks' sums and the
// element checks (the first inverted element of each block and its J), each
// from the rank that owns it. The gather runs while the rank moves the nodes
// that need none of it (exchange_mid_test() between node blocks);
// exchange_mid_finish() takes it in.
void Solver::exchange_mid_start(const std::vector<double>& part_df,
                                const std::vector<double>& part_v) {
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kMid]};
  Share& h = sh_;
  State& S = st_;
  const int K = h.size;
  const std::vector<std::size_t>& gl = h.glob_at;
  h.counts.resize(std::size_t(K));
  for (int r = 0; r < K; ++r)
    h.counts[std::size_t(r)] =
        int(2 * (gl[r + 1] - gl[r]) + (h.pb[r + 1] - h.pb[r]) + 3 * (h.eb[r + 1] - h.eb[r]) +
            (h.local ? 2 + 2 * h.rel_terms : 0));
  h.send.clear();
  for (std::size_t g = gl[h.rank]; g < gl[h.rank + 1]; ++g) {
    h.send.push_back(S.fx[h.glob[g]]);
    h.send.push_back(S.fy[h.glob[g]]);
  }
  for (std::size_t b = h.pb[h.rank]; b < h.pb[h.rank + 1]; ++b)
    h.send.push_back(part_df[b]);
  for (std::size_t b = h.eb[h.rank]; b < h.eb[h.rank + 1]; ++b) {
    h.send.push_back(part_v[b]);
    h.send.push_back(double(part_bad_[b]));
    h.send.push_back(part_bad_j_[b]);
  }
  if (h.local) {
    // the energy this rank's contacts released (ContactKernel::set_local):
    // the counts of old and new terms, then up to Share::rel_terms (index, term)
    std::size_t n_old = 0;
    const std::vector<double>& t = law_->released_terms(n_old);
    const std::size_t nt = t.size() / 2;
    h.send.push_back(double(n_old));
    h.send.push_back(double(nt - n_old));
    const std::size_t o = h.send.size();
    h.send.resize(o + 2 * h.rel_terms, 0.0);
    std::copy(t.begin(), t.begin() + std::ptrdiff_t(2 * std::min(nt, h.rel_terms)), &h.send[o]);
  }
  timing_.comm_bytes += 8.0 * double(h.send.size());
  mid_x_.start(h.send.data(), h.counts, h.recv);
}

bool Solver::exchange_mid_test() {
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kMid]};
  return mid_x_.test();
}

void Solver::exchange_mid_finish(std::vector<double>& part_df, std::vector<double>& part_v,
                                 double& released) {
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kMid]};
  mid_x_.wait();
  Share& h = sh_;
  State& S = st_;
  const std::vector<std::size_t>& gl = h.glob_at;
  std::size_t o = 0;
  // the released terms, (index, term): every rank's old ones, then new ones
  std::vector<std::pair<double, double>> rel_old, rel_new;
  bool overflow = false;
  for (int r = 0; r < h.size; ++r) {
    for (std::size_t g = gl[r]; g < gl[r + 1]; ++g, o += 2) {
      S.fx[h.glob[g]] = h.recv[o];
      S.fy[h.glob[g]] = h.recv[o + 1];
    }
    for (std::size_t b = h.pb[r]; b < h.pb[r + 1]; ++b)
      part_df[b] = h.recv[o++];
    for (std::size_t b = h.eb[r]; b < h.eb[r + 1]; ++b, o += 3) {
      part_v[b] = h.recv[o];
      part_bad_[b] = int32_t(h.recv[o + 1]);
      part_bad_j_[b] = h.recv[o + 2];
    }
    if (h.local) {
      const std::size_t no = std::size_t(h.recv[o]), nn = std::size_t(h.recv[o + 1]);
      overflow |= no + nn > h.rel_terms;
      const double* d = &h.recv[o + 2];
      for (std::size_t q = 0; q < std::min(no + nn, h.rel_terms); ++q)
        (q < no ? rel_old : rel_new).emplace_back(d[2 * q], d[2 * q + 1]);
      o += 2 + 2 * h.rel_terms;
    }
  }
  if (!h.local) return;
  if (overflow) { // (rare: more than rel_terms on a rank) every rank's whole list
    ++timing_.rel_overflows;
    std::size_t n_old = 0;
    const std::vector<double>& t = law_->released_terms(n_old);
    std::vector<double> lens, all;
    const double mine[2] = {double(n_old), double(t.size() / 2 - n_old)};
    Comm::world().allgatherv(mine, std::vector<int>(std::size_t(h.size), 2), lens);
    std::vector<int> counts(std::size_t(h.size));
    for (int r = 0; r < h.size; ++r)
      counts[std::size_t(r)] = int(2 * (lens[2 * std::size_t(r)] + lens[2 * std::size_t(r) + 1]));
    Comm::world().allgatherv(t.data(), counts, all);
    rel_old.clear();
    rel_new.clear();
    std::size_t q = 0;
    for (int r = 0; r < h.size; ++r) {
      const std::size_t no = std::size_t(lens[2 * std::size_t(r)]),
                        nn = std::size_t(lens[2 * std::size_t(r) + 1]);
      for (std::size_t i = 0; i < no + nn; ++i, q += 2)
        (i < no ? rel_old : rel_new).emplace_back(all[q], all[q + 1]);
    }
  }
  // in the serial order (each contact's term comes from one rank alone),
  // from +0: the serial sum's bits
  std::sort(rel_old.begin(), rel_old.end());
  std::sort(rel_new.begin(), rel_new.end());
  double rel = 0;
  for (const auto& [i, e] : rel_old)
    rel += e;
  for (const auto& [c, e] : rel_new)
    rel += e;
  released = rel;
}

namespace {
// Every rank's own nodes' values of the arrays `v` (one exchange: each costs
// a wait for every rank).
// (rank r's nodes: [displ[r], displ[r] + count[r]))
void gather_nodes(int rank, const std::vector<int>& ncount, const std::vector<int>& ndispl,
                  std::vector<double>* const* v, int nv, std::vector<double>& send,
                  std::vector<double>& recv, std::vector<int>& counts, double& bytes) {
  const int size = int(ncount.size());
  const std::size_t n0 = std::size_t(ndispl[rank]), n1 = n0 + std::size_t(ncount[rank]),
                    m = std::size_t(nv);
  send.resize(m * (n1 - n0));
  for (std::size_t i = n0; i < n1; ++i)
    for (std::size_t q = 0; q < m; ++q)
      send[m * (i - n0) + q] = (*v[q])[i];
  counts.resize(size);
  for (int r = 0; r < size; ++r)
    counts[r] = nv * ncount[r];
  Comm::world().allgatherv(send.data(), counts, recv);
  bytes += 8.0 * double(send.size());
  for (int r = 0; r < size; ++r) {
    if (r == rank) continue;
    const std::size_t lo = std::size_t(ndispl[r]), hi = lo + std::size_t(ncount[r]);
    for (std::size_t i = lo; i < hi; ++i)
      for (std::size_t q = 0; q < m; ++q)
        (*v[q])[i] = recv[m * i + q];
  }
}
} // namespace

// After the velocity update of the node blocks that write them (Share::
// bsend): the new velocities of the nodes each neighbour reads, from their
// owners (the halo; positions then advance on the rank that reads them as
// on the owner). They travel while the node pass does its other blocks.
void Solver::exchange_nodes_start() {
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kHalo]};
  Share& h = sh_;
  const double *vx = st_.vx.data(), *vy = st_.vy.data();
  for (std::size_t j = 0; j < h.peers.size(); ++j) {
    double* b = h.hbs[j].data();
    for (int32_t i : h.hsend[j]) {
      *b++ = vx[i];
      *b++ = vy[i];
    }
    timing_.comm_bytes += 8.0 * double(h.hbs[j].size());
    timing_.halo_bytes += 8.0 * double(h.hbs[j].size());
  }
  halo_x_.start(h.peers, h.hbs, h.hbr, 7);
}

// Each received node's new velocity, and (but a periodic slave's) its new
// position x + dt v, as its owner's node pass moved it: one pass over the
// halo's nodes, not two.
void Solver::exchange_nodes_finish() {
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kHalo]};
  Share& h = sh_;
  halo_x_.wait();
  const double dt = model_.dt;
  double *wx = st_.vx.data(), *wy = st_.vy.data(), *x = st_.x.data(), *y = st_.y.data();
  for (std::size_t j = 0; j < h.peers.size(); ++j) {
    const double* b = h.hbr[j].data();
    const std::vector<int32_t>& r = h.hrecv[j];
    const uint8_t* mv = h.hmove[j].data();
    for (std::size_t q = 0; q < r.size(); ++q, b += 2) {
      const std::size_t i = std::size_t(r[q]);
      wx[i] = b[0];
      wy[i] = b[1];
      if (mv[q]) {
        x[i] += dt * b[0];
        y[i] += dt * b[1];
      }
    }
  }
}

void Solver::sync_nodes(bool forces) {
  sync_contacts();
  if (sh_.size == 1 || sh_.synced == st_.nstep) return;
  const bool moved = sh_.synced_xv == st_.nstep; // positions and velocities whole already
  if (moved && !forces) return;
  {
    const Clock clock{timing_.comm, timing_.comm_by[Timings::kSync]};
    std::vector<double>* v[6] = {&st_.x, &st_.y, &st_.vx, &st_.vy, &st_.fx, &st_.fy};
    const int from = moved ? 4 : 0, to = forces ? 6 : 4;
    gather_nodes(sh_.rank, sh_.ncount, sh_.ndispl, v + from, to - from, sh_.send, sh_.recv,
                 sh_.counts, timing_.comm_bytes);
  }
  if (!forces) {
    sh_.synced_xv = st_.nstep;
  } else {
    sh_.synced = st_.nstep;
    if (moved) return; // (the slaves were placed with the positions)
  }
  // A slave's owner may not hold its master's values: every slave again
  // from its master, as the step sets it (in the order of the step's loop).
  const Model& M = model_;
  State& S = st_;
  for (int32_t i : slaves_) {
    const int32_t m = M.slave_of[i];
    S.vx[i] = S.vx[m];
    S.vy[i] = S.vy[m];
  }
  place_slaves();
}

void Solver::gather_to_root(const std::vector<int32_t>& nodes) {
  if (sh_.size == 1 || sh_.synced_xv == st_.nstep || sh_.synced == st_.nstep) return;
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kSync]};
  const Model& M = model_;
  State& S = st_;
  const int K = sh_.size;
  // A slave's owner may not hold its values: its master's travel, and
  // rank 0 derives the slave from them as sync_nodes() does.
  std::vector<int32_t> src;
  src.reserve(nodes.size());
  for (int32_t i : nodes)
    src.push_back(M.slave_of[i] >= 0 ? M.slave_of[i] : i);
  std::sort(src.begin(), src.end());
  src.erase(std::unique(src.begin(), src.end()), src.end());
  // Rank r's nodes of the list are those of its node range: consecutive.
  std::vector<int> counts(static_cast<std::size_t>(K)), first(static_cast<std::size_t>(K) + 1);
  for (int r = 0; r <= K; ++r)
    first[std::size_t(r)] =
        int(std::lower_bound(src.begin(), src.end(),
                             int32_t(std::min(M.nn, sh_.nb[std::size_t(r)] * kReduceBlock))) -
            src.begin());
  for (int r = 0; r < K; ++r)
    counts[std::size_t(r)] = 4 * (first[std::size_t(r) + 1] - first[std::size_t(r)]);
  sh_.send.clear();
  for (int j = first[std::size_t(sh_.rank)]; j < first[std::size_t(sh_.rank) + 1]; ++j) {
    const int32_t i = src[std::size_t(j)];
    sh_.send.insert(sh_.send.end(), {S.x[i], S.y[i], S.vx[i], S.vy[i]});
  }
  Comm::world().gatherv(sh_.send.data(), counts, sh_.recv);
  timing_.comm_bytes += 8.0 * double(sh_.send.size());
  if (sh_.rank != 0) return;
  const double* b = sh_.recv.data() + counts[0];
  for (int j = first[1]; j < first[std::size_t(K)]; ++j, b += 4) {
    const int32_t i = src[std::size_t(j)];
    S.x[i] = b[0];
    S.y[i] = b[1];
    S.vx[i] = b[2];
    S.vy[i] = b[3];
  }
  for (int32_t i : nodes) {
    const int32_t m = M.slave_of[i];
    if (m < 0) continue;
    S.vx[i] = S.vx[m];
    S.vy[i] = S.vy[m];
    place_slave(i);
  }
}

// At the end of the step: the node blocks' sums (work, |work|, vmax,
// damping), the pair blocks' and element blocks' dissipation, and each
// rank's signal flag.
void Solver::exchange_end(std::vector<double>* const* node_parts, std::vector<double>& s6,
                          std::vector<double>& s7, std::vector<double>& s8) {
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kEnd]};
  Share& h = sh_;
  const int K = h.size;
  const bool visc = !s8.empty();
  auto count = [&](int r) {
    return int(4 * (h.nb[r + 1] - h.nb[r]) + 2 * (h.pb[r + 1] - h.pb[r]) +
               (visc ? h.eb[r + 1] - h.eb[r] : 0) + 1);
  };
  h.send.clear();
  for (std::size_t b = h.nb[h.rank]; b < h.nb[h.rank + 1]; ++b)
    for (int q = 0; q < 4; ++q)
      h.send.push_back((*node_parts[q])[b]);
  for (std::size_t b = h.pb[h.rank]; b < h.pb[h.rank + 1]; ++b) {
    h.send.push_back(s6[b]);
    h.send.push_back(s7[b]);
  }
  if (visc)
    for (std::size_t b = h.eb[h.rank]; b < h.eb[h.rank + 1]; ++b)
      h.send.push_back(s8[b]);
  h.send.push_back(h.signal ? double(*h.signal) : 0.0);
  gather_send(count);
  std::size_t o = 0;
  int sig = 0;
  for (int r = 0; r < K; ++r) {
    for (std::size_t b = h.nb[r]; b < h.nb[r + 1]; ++b)
      for (int q = 0; q < 4; ++q)
        (*node_parts[q])[b] = h.recv[o++];
    for (std::size_t b = h.pb[r]; b < h.pb[r + 1]; ++b, o += 2) {
      s6[b] = h.recv[o];
      s7[b] = h.recv[o + 1];
    }
    if (visc)
      for (std::size_t b = h.eb[r]; b < h.eb[r + 1]; ++b)
        s8[b] = h.recv[o++];
    sig = std::max(sig, int(h.recv[o++]));
  }
  h.agreed_signal = sig;
}

// Every check_interval steps on several ranks (run_step, then the run's
// guards): a rank holds every own node's position and force as the serial
// run does, and its own pairs' corners, so each scans its own part; the
// ranks gather the verdicts in rank order. The deepest penetration is the
// first largest in rank order, which is list order (pair blocks are
// contiguous by rank), as the serial scan takes it. A non-finite value
// found anywhere makes the caller synchronise every node and scan them all,
// so that the error names the node the serial run names.
void Solver::check_ranks() {
  const Model& M = model_;
  const State& S = st_;
  Share& h = sh_;
  if (check_bedges_.empty()) check_bedges_ = boundary_edges(M);
  const std::size_t n0 = h.node_lo(), n1 = h.node_hi(M.nn);
  bool pos = false, force = false;
  for (std::size_t i = n0; i < n1; ++i) {
    pos |= !std::isfinite(S.x[i]) || !std::isfinite(S.y[i]);
    force |= !std::isfinite(S.fx[i]) || !std::isfinite(S.fy[i]);
  }
  const ContactList& C = S.contacts;
  const std::size_t k0 = std::min(C.size(), h.pb[h.rank] * kReduceBlock),
                    k1 = std::min(C.size(), h.pb[h.rank + 1] * kReduceBlock);
  const Penetration P = deepest_penetration(M, S, check_bedges_, k0, k1);
  const double mine[7] = {double(pos),       double(force),  P.depth,       double(P.element),
                          double(P.partner), double(P.node), double(P.pair)};
  std::vector<double> all;
  {
    const Clock clock{timing_.comm, timing_.comm_by[Timings::kSync]};
    Comm::world().allgatherv(mine, std::vector<int>(std::size_t(h.size), 7), all);
  }
  h.check_pos = h.check_force = false;
  h.check_pen = Penetration{};
  for (int r = 0; r < h.size; ++r) {
    const double* d = &all[7 * std::size_t(r)];
    h.check_pos |= d[0] != 0;
    h.check_force |= d[1] != 0;
    if (d[2] > h.check_pen.depth) {
      h.check_pen.depth = d[2];
      h.check_pen.element = int32_t(d[3]);
      h.check_pen.partner = int32_t(d[4]);
      h.check_pen.node = int32_t(d[5]);
      h.check_pen.pair = std::size_t(d[6]);
    }
  }
}

} // namespace gouge::solver

namespace gouge::solver {

// The grain law per rank (Share::local). A rank computes the grain contacts
// of the particle pairs (part a, part b, shift) of its own pairs and of the
// pairs at the elements it computes (whose forces it adds): all the pairs
// of such a particle pair, so that its contacts cluster and carry their
// history here exactly as on one rank (a contact's predecessors are
// contacts of its particle pair). Each such pair comes whole from its
// owner at every step; every other touching pair comes as its index alone,
// so that every rank still clusters every touching pair and numbers the
// contacts as one rank does. A particle pair is owned by the owner of its
// first pair in the list: that rank alone reports the energy its contacts
// release, and gives their results when the contacts are made whole
// (sync_contacts). Called at each new list or share, on a whole State.
void Solver::setup_local_law() {
  const Model& M = model_;
  const ContactList& C = st_.contacts;
  Share& h = sh_;
  const std::size_t n = C.size();
  // (set_local with no flags: the whole law, and whether it can run per rank)
  h.local =
      law_->set_local(nullptr, nullptr, nullptr) && h.size > 1 && law_->compact_pair_exchange();
  if (!h.local) return;
  const std::size_t k0 = std::min(n, h.pb[h.rank] * kReduceBlock),
                    k1 = std::min(n, h.pb[h.rank + 1] * kReduceBlock);
  using Key = std::tuple<int32_t, int32_t, double>;
  auto key = [&](std::size_t k) {
    return Key{M.part[std::size_t(C.a[k])], M.part[std::size_t(C.b[k])], C.shift[k]};
  };
  std::vector<Key> keys;
  for (std::size_t k = 0; k < n; ++k)
    if ((k >= k0 && k < k1) || h.emark[std::size_t(C.a[k]) / kReduceBlock] ||
        h.emark[std::size_t(C.b[k]) / kReduceBlock])
      keys.push_back(key(k));
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  h.pneed.assign(n, 0);
  h.pkown.assign(n, 0);
  std::vector<uint8_t> seen(keys.size(), 0), mine(keys.size(), 0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto it = std::lower_bound(keys.begin(), keys.end(), key(k));
    if (it == keys.end() || *it != key(k)) continue;
    const std::size_t q = std::size_t(it - keys.begin());
    h.pneed[k] = 1;
    if (!seen[q]) { // the particle pair's first pair: its owner owns it
      seen[q] = 1;
      mine[q] = k >= k0 && k < k1;
    }
    h.pkown[k] = mine[q];
  }
  h.owned_keys.clear();
  for (std::size_t q = 0; q < keys.size(); ++q)
    if (mine[q]) h.owned_keys.push_back(keys[q]);
  // which of its own pairs each rank sends whole to which: each rank names
  // the others' pairs it needs to their owners
  const int K = h.size;
  std::vector<std::vector<int32_t>> take(static_cast<std::size_t>(K)), give;
  int owner = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!h.pneed[k] || (k >= k0 && k < k1)) continue;
    while (k >= std::min(n, h.pb[std::size_t(owner) + 1] * kReduceBlock))
      ++owner;
    take[std::size_t(owner)].push_back(int32_t(k));
  }
  Comm::world().alltoall(take, give);
  pair_peers_.clear();
  for (int r = 0; r < K; ++r)
    if (r != h.rank) pair_peers_.push_back(r);
  h.pfull.assign(pair_peers_.size(), std::vector<uint8_t>(k1 - k0, 0));
  for (std::size_t j = 0; j < pair_peers_.size(); ++j)
    for (int32_t k : give[std::size_t(pair_peers_[j])])
      h.pfull[j][std::size_t(k) - k0] = 1;
  h.dirty.assign(k1 - k0, 0);
  h.csynced = st_.nstep; // (called on a whole State)
  bind_local_law();
}

void Solver::bind_local_law() {
  if (!sh_.local) return;
  using Key = std::tuple<int32_t, int32_t, double>;
  const auto* ok = &sh_.owned_keys;
  law_->set_local(sh_.pneed.data(), sh_.pkown.data(), [ok](int32_t a, int32_t b, double sh) {
    return std::binary_search(ok->begin(), ok->end(), Key{a, b, sh});
  });
}

namespace {
constexpr int kContactFields = 13; // ft kt px py fn fd nx ny kn vn vt slide capped
} // namespace

// Every contact's results from the rank that owns its particle pair, and
// every pair's that touched since the last time from its owner: after this
// every rank holds the serial step's ContactList and GrainContacts.
void Solver::sync_contacts() {
  Share& h = sh_;
  if (!h.local || h.csynced == st_.nstep) return;
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kSync]};
  ContactList& C = st_.contacts;
  GrainContacts& G = st_.grains;
  const int H = C.history_size;
  const std::size_t n = C.size();
  const std::size_t k0 = std::min(n, h.pb[h.rank] * kReduceBlock),
                    k1 = std::min(n, h.pb[h.rank + 1] * kReduceBlock);
  std::vector<double>& out = h.send;
  out.clear();
  out.push_back(0); // the count of contacts below
  const std::size_t nc = G.start.empty() ? 0 : G.start.size() - 1;
  for (std::size_t c = 0; c < nc; ++c) {
    if (!h.pkown[std::size_t(G.pairs[std::size_t(G.start[c])])]) continue;
    out[0] += 1;
    const double v[kContactFields + 1] = {double(c),
                                          G.ft[c],
                                          G.kt[c],
                                          G.px[c],
                                          G.py[c],
                                          G.fn[c],
                                          G.fd[c],
                                          G.nx[c],
                                          G.ny[c],
                                          G.kn[c],
                                          G.vn[c],
                                          G.vt[c],
                                          double(G.slide[c]),
                                          double(G.capped[c])};
    out.insert(out.end(), v, v + kContactFields + 1);
  }
  for (std::size_t k = k0; k < k1; ++k) {
    if (!h.dirty[k - k0] && !C.touch[k]) continue;
    h.dirty[k - k0] = 0;
    const std::size_t o = out.size();
    out.resize(o + std::size_t(kPairFields + H));
    out[o] = double(k);
    pack_whole(C, H, k, &out[o]);
  }
  // every rank's length first, then the buffers
  std::vector<double> lens;
  const double len = double(out.size());
  Comm::world().allgatherv(&len, std::vector<int>(std::size_t(h.size), 1), lens);
  h.counts.resize(std::size_t(h.size));
  for (int r = 0; r < h.size; ++r)
    h.counts[std::size_t(r)] = int(lens[std::size_t(r)]);
  Comm::world().allgatherv(out.data(), h.counts, h.recv);
  timing_.comm_bytes += 8.0 * double(out.size());
  std::size_t o = 0;
  for (int r = 0; r < h.size; ++r) {
    const std::size_t end = o + std::size_t(h.counts[std::size_t(r)]);
    const std::size_t ncr = std::size_t(h.recv[o++]);
    for (std::size_t q = 0; q < ncr; ++q, o += kContactFields + 1) {
      const double* d = &h.recv[o];
      const std::size_t c = std::size_t(d[0]);
      G.ft[c] = d[1];
      G.kt[c] = d[2];
      G.px[c] = d[3];
      G.py[c] = d[4];
      G.fn[c] = d[5];
      G.fd[c] = d[6];
      G.nx[c] = d[7];
      G.ny[c] = d[8];
      G.kn[c] = d[9];
      G.vn[c] = d[10];
      G.vt[c] = d[11];
      G.slide[c] = uint8_t(d[12]);
      G.capped[c] = uint8_t(d[13]);
    }
    for (; o < end; o += std::size_t(kPairFields + H))
      unpack_whole(C, H, std::size_t(h.recv[o]), &h.recv[o]);
  }
  h.csynced = st_.nstep;
}

bool Solver::owns_face(int32_t i) const {
  const std::size_t j = std::size_t(i);
  return sh_.size == 1 || (j >= sh_.node_lo() && j < sh_.node_hi(model_.nn));
}

void Solver::gather_face(bool everyone, bool reset) {
  Share& h = sh_;
  State& S = st_;
  if (h.size == 1 || face_nodes_.empty()) return;
  const Clock clock{timing_.comm, timing_.comm_by[Timings::kSync]};
  const int K = h.size;
  std::vector<int> counts(std::size_t(K), 0);
  std::vector<int> at(face_nodes_.size()); // each slot's owner
  for (std::size_t s = 0; s < face_nodes_.size(); ++s) {
    int r = 0;
    while (std::size_t(face_nodes_[s]) >= std::size_t(h.ndispl[r] + h.ncount[r]))
      ++r;
    at[s] = r;
    counts[std::size_t(r)] += 2;
  }
  std::vector<double> mine, all;
  for (std::size_t s = 0; s < face_nodes_.size(); ++s)
    if (at[s] == h.rank) {
      mine.push_back(S.face_fsum[2 * s]);
      mine.push_back(S.face_fsum[2 * s + 1]);
      if (reset && h.rank != 0) S.face_fsum[2 * s] = S.face_fsum[2 * s + 1] = 0;
    }
  if (reset && h.rank != 0) S.face_steps = 0; // (rank 0 resets its own once it has written them)
  if (everyone)
    Comm::world().allgatherv(mine.data(), counts, all);
  else
    Comm::world().gatherv(mine.data(), counts, all);
  if (!everyone && h.rank != 0) return;
  std::vector<std::size_t> o(std::size_t(K), 0);
  for (int r = 1; r < K; ++r)
    o[std::size_t(r)] = o[std::size_t(r) - 1] + std::size_t(counts[std::size_t(r) - 1]);
  for (std::size_t s = 0; s < face_nodes_.size(); ++s) {
    const std::size_t r = std::size_t(at[s]);
    if (int(r) == h.rank) continue;
    S.face_fsum[2 * s] = all[o[r]];
    S.face_fsum[2 * s + 1] = all[o[r] + 1];
    o[r] += 2;
  }
}

} // namespace gouge::solver
