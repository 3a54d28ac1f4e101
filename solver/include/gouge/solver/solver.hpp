// The FDEM solver: deformable CST bodies, Munjiza potential contact with
// friction, kinematic boundary conditions, explicit leapfrog (Munjiza 2004).
//
// The parts (solver/README.md): a Model (the scene resolved once, model.hpp),
// a State (everything that changes in time, state.hpp), the laws (cst.hpp for
// the elements; contact_law.hpp and laws/ for contact, chosen by name), the
// energy book (Energies, EnergyAccumulators) and the run driver (run()).
// Solver owns one of each and walks the flat arrays in fixed-order,
// thread-count-independent loops: every reduction is a per-element / per-pair
// value gathered in index order, or a sum over fixed blocks, so runs are
// bitwise identical at any OpenMP thread count.
#pragma once

#include "gouge/mesh/mesh.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/balance.hpp"
#include "gouge/solver/comm.hpp"
#include "gouge/solver/contact_law.hpp"
#include "gouge/solver/guards.hpp"
#include "gouge/solver/model.hpp"
#include "gouge/solver/state.hpp"

#include <csignal>
#include <cstdint>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

namespace gouge::solver {

/// A failed run: the message names the element or node, the time and a cause.
struct SolverError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Energy book [J/m]. boundary_work is the work of all constraints and
/// external forces from t = 0; the dissipated terms are cumulative.
struct Energies {
  double kinetic = 0, elastic = 0, contact = 0, boundary_work = 0, damping = 0, friction = 0;
  double initial = 0; ///< mechanical energy at t = 0 (initial velocities)
  /// Truncated-block edges (boundary.hpp): stored in their springs now, and
  /// taken out by their dashpots (radiated into the removed block) so far.
  double edge_springs = 0, radiated = 0;
  /// Every term finite (the sample's guard scans the state where one is not).
  bool finite() const {
    return std::isfinite(kinetic) && std::isfinite(elastic) && std::isfinite(contact) &&
           std::isfinite(boundary_work) && std::isfinite(damping) && std::isfinite(friction) &&
           std::isfinite(initial) && std::isfinite(edge_springs) && std::isfinite(radiated);
  }
  /// initial + work - (stored + dissipated); 0 for an exact balance.
  double residual() const {
    return initial + boundary_work -
           (kinetic + elastic + contact + edge_springs + damping + friction + radiated);
  }
};

struct OutputMark; // output.hpp

struct RunOptions {
  std::string out_dir;        ///< where sensors.h5 / frames.h5 go; empty = no files
  long max_steps = -1;        ///< stop after this many steps (-1 = no limit)
  double until = -1;          ///< stop at this simulated time [s] (-1 = scene end)
  bool progress = true;       ///< progress bar on stderr
  bool stop_at_shear = false; ///< return as soon as consolidation has settled (benchmarks)
  /// Called after every sensor sample (tests, front-end hooks).
  std::function<void(const class Solver&)> on_sample;
  /// Polled before every step: nonzero (a signal number) stops the run with
  /// a SolverError after flushing and closing the files. The library installs
  /// no signal handler; the application sets this from its own.
  const volatile std::sig_atomic_t* interrupt = nullptr;
  /// Write out_dir/checkpoint.h5 (checkpoint.hpp) at a signal, when the run
  /// ends, and every checkpoint_interval steps (0: only those two).
  bool checkpoint = false;
  long checkpoint_interval = 0;
  /// Continue the files of out_dir from this mark (a checkpoint's) instead
  /// of starting them anew; the State must already be restored.
  const OutputMark* resume = nullptr;
  /// Test-only fault hook: SIGKILL this process just before step
  /// `kill_at_step` (absolute step count; -1 = never).
  long kill_at_step = -1;
};

struct Timings {
  double elements = 0, detection = 0, contact = 0, update = 0, io = 0;
  /// On several ranks: wall time in the exchanges (part of contact and
  /// update) and the bytes this rank sent in them, of which the touching
  /// pairs' and the halo's (the velocities of the nodes its neighbours read).
  double comm = 0, comm_bytes = 0, pair_bytes = 0, halo_bytes = 0;
  /// On several ranks: how often the shares were redrawn (part of
  /// `detection`) and the wall time that took, the nodes' sync included.
  long reshares = 0;
  double reshare = 0;
  /// On several ranks with the grain law per rank: the steps whose released
  /// energy terms overflowed a rank's slot in the mid-step gather (and were
  /// gathered once more)
  long rel_overflows = 0;
  /// `comm` by exchange: the touching pairs, the mid-step sums, the halo,
  /// the end-of-step sums, the synchronisations (every node's values).
  enum Exchange { kPairs, kMid, kHalo, kEnd, kSync, kExchanges };
  double comm_by[kExchanges] = {0, 0, 0, 0, 0};
  /// run()'s sensor samples and their wall time (energies, guards, files,
  /// and on several ranks the nodes made whole or sent to rank 0).
  long samples = 0;
  double sample = 0;
  /// With Solver::set_phase_clock(true): the step's wall time by phase, as
  /// the rank's lead thread (OpenMP thread 0) sees it, waits included, in
  /// the step's order (kPhaseNames). On one rank the exchange phases stay 0
  /// and the law is timed where the pairs would be sent.
  enum Phase {
    kStart,       ///< loads, the block sums' arrays, the pairs' before-flags
    kBoxes,       ///< the paired elements' boxes
    kPairPass,    ///< this rank's pair blocks (to the end of the pass, waits included)
    kPairSend,    ///< the touching pairs packed and sent (ranks)
    kElements,    ///< the element forces of this thread's first range
    kPairWait,    ///< the other ranks' pairs waited for and taken in (ranks)
    kLaw,         ///< the contact law's finish (clustering, springs)
    kPairForces,  ///< the touching pairs' forces on the elements
    kNodeSums,    ///< the forces every rank reads, the periodic slaves'
    kMidSums,     ///< the mid-step exchange, the book's pair and element sums, the edges
                  ///< (on ranks also the node pass's first part, which the exchange overlaps)
    kNodePass,    ///< force, velocity, position of the own nodes
    kHaloIn,      ///< the halo's velocities (ranks)
    kGhosts,      ///< the halo's and the slaves' positions and velocities
    kDissipation, ///< the dissipation of the own pair and element blocks
    kEndSums,     ///< the end-of-step exchange and the book's node sums
    kTail,        ///< the slaves' positions, the time, the scans
    kPhases
  };
  double phase[kPhases] = {};
};
/// Short names of Timings::Phase, in order (gouge bench --phases).
extern const char* const kPhaseNames[Timings::kPhases];

struct RunSummary {
  long steps = 0;
  double t_end = 0, t_shear_start = -1, wall_s = 0;
  Energies energy;
  Timings time;
  double mean_pairs = 0, mean_touching = 0; ///< candidate / touching pairs per step
  long rebuilds = 0;
  long checkpoints = 0;    ///< checkpoints written
  double checkpoint_s = 0; ///< wall time spent writing them (incl. the files' fsync) [s]
  GuardReport guards;      ///< the largest figure each run guard saw (guards.hpp)
};

class Solver {
public:
  /// With the scene's [solver] settings.
  Solver(const mesh::Mesh& m, const scene::Scene& s);
  Solver(const mesh::Mesh& m, const scene::Scene& s, const SolverParams& p);
  Solver(const Solver& o);
  Solver& operator=(const Solver&) = delete;
  ~Solver();

  // ---- one step and its parts -------------------------------------------
  /// One leapfrog step: the forces at t into fx, fy, then velocities to
  /// t+dt/2, positions to t+dt, constraints (one parallel region).
  void step();
  void forces(); ///< contact + element forces at the current state into fx, fy (no step)
  /// The run driver: stages, sampling, outputs (files under o.out_dir).
  RunSummary run(const RunOptions& o);
  /// The book at the current state. On several ranks: collective; each
  /// rank takes its own nodes', element blocks' and pairs' terms and the
  /// sums run on through the ranks (no sync needed where the contact law
  /// gives its energy by pair; otherwise after sync_nodes()).
  Energies energies() const;
  void set_stage(int stage); ///< 0 consolidation (V0 = 0), 1 shear

  // ---- the parts, read-only -------------------------------------------------
  const Model& model() const { return model_; }
  const State& state() const { return st_; }
  const mesh::Mesh& mesh() const { return *mesh_; }
  const ContactKernel& contact_law() const { return *law_; }
  const Timings& timings() const { return timing_; }
  /// Ranks this solver's step is shared by (comm.hpp), and this one's index.
  int ranks() const { return sh_.size; }
  int rank() const { return sh_.rank; }
  /// Element blocks computed on this rank over those it owns (1 on one rank).
  double redundancy() const;
  /// On several ranks with the grain law per rank: the fraction of the
  /// list's pairs whose contacts this rank computes (0 where it runs whole).
  double law_share() const;
  /// The nodes this rank reads but does not own, and the ranks they come
  /// from (0 and 0 on one rank; set at each rebuild of the contact list).
  std::size_t ghost_nodes() const;
  std::size_t halo_peers() const { return sh_.peers.size(); }
  /// Where each rank's share of the blocks starts, as a fraction of all, and
  /// 1 (equal shares at first, then moved by the ranks' measured times).
  const std::vector<double>& rank_cuts() const { return sh_.cut; }
  /// On several ranks a step leaves each rank with the values of its own
  /// nodes and of the nodes it reads (its halo) only: the forces of its own
  /// nodes, the positions and velocities of both. This gives every rank
  /// every node's position, velocity and force, as the serial step leaves
  /// them (`forces` false: the positions and velocities alone, a third
  /// fewer bytes). run() calls it before each frame and checkpoint, before
  /// a sample that reads every node (a bodies scene's), and at its end,
  /// and the step before a
  /// rebuild of the contact list. Collective; a second call at the same
  /// step costs nothing.
  void sync_nodes(bool forces = true);
  /// On several ranks with the grain law per rank: every contact's and
  /// every pair's law results, from the rank that owns them, as the serial
  /// step leaves them (a rank computes only the contacts of its own
  /// particle pairs, Share::local). sync_nodes() calls it; so does a
  /// sample, which reads the pairs' forces and the contacts' springs.
  /// Collective; a second call at the same step costs nothing.
  void sync_contacts();
  /// On several ranks: the face sums (State::face_fsum) of the face nodes
  /// other ranks own, from them to rank 0 (`everyone`: to every rank), and
  /// with `reset` each rank's own ones back to 0 once sent. Collective.
  void gather_face(bool everyone, bool reset);
  /// On several ranks: whether this rank owns node i's face sum (its master's
  /// owner; every face node on one rank).
  bool owns_face(int32_t i) const;
  /// On several ranks: the positions and velocities of `nodes` (ascending)
  /// from their owners to rank 0, which is all a gouge scene's sample
  /// writes (collective; rank 0 takes nothing from itself).
  void gather_to_root(const std::vector<int32_t>& nodes);
  /// On several ranks, every solver.check_interval steps: each rank scans
  /// its own nodes and its own pairs, and the ranks gather the verdicts
  /// into sh_.check_* (collective; one small exchange, not a sync_nodes).
  void check_ranks();
  double t() const { return st_.t; }
  double dt() const { return model_.dt; }
  long nstep() const { return st_.nstep; }

  // ---- changing the state from outside, consistently --------------------------
  /// New velocities (t - dt/2) for every node; the energy book restarts from
  /// this state (initial energy = its kinetic + contact energy, work and
  /// dissipation 0). Sizes must be the node count.
  void set_velocities(const std::vector<double>& vx, const std::vector<double>& vy);
  /// New positions for every node: the contact list is rebuilt at them, its
  /// tangential history carried by element pair; the energy book restarts.
  void set_positions(const std::vector<double>& x, const std::vector<double>& y);
  /// Replaces the whole State by `s` (a checkpoint's, checkpoint.hpp) and
  /// rebuilds the caches derived from Model + State, so that the run goes on
  /// to the same bits as the one that saved it. Throws std::invalid_argument
  /// when its array sizes do not fit this Model.
  void restore_state(const State& s);
  /// Time each phase of the step (Timings::phase; a clock read per phase).
  void set_phase_clock(bool on) { phase_clock_ = on; }
  /// Parallel threshold (benchmarks time every size on the threads they ask for).
  void set_parallel_min(long n) { model_.prm.parallel_min = n; }
  void reset_timings() {
    timing_ = Timings{};
    for (ThreadSplit* s : {&split_pairs_, &split_elems_, &split_nodes_})
      s->reset_busy();
  }
  /// Each thread's busy time [s] since reset_timings() in the step's three
  /// balanced passes (0 pair pass, 1 element forces with the law's serial
  /// part on thread 0, 2 node pass); empty on one thread.
  const std::vector<double>& thread_busy(int pass) const {
    return (pass == 0 ? split_pairs_ : pass == 1 ? split_elems_ : split_nodes_).busy();
  }

  /// Bytes of every array the solver holds (model, state, caches).
  std::size_t bytes() const;

private:
  const mesh::Mesh* mesh_;
  Model model_;
  State st_;
  std::unique_ptr<ContactKernel> law_;
  Timings timing_;
  bool phase_clock_ = false;
  // ---- caches derived from Model + State (not state) ------------------------
  std::vector<int32_t> tlist_;     // the touching pairs this step, ascending
  std::vector<double> ef_;         // element forces, 6 per element
  std::vector<double> esv_;        // viscous stress per element (3)
  std::vector<double> egeo_;       // viscous elements' edge vectors at t (4)
  std::vector<double> scratch_[9]; // per-block partial sums (fixed blocks)
  std::vector<int32_t> part_bad_;  // per element block: its first inverted element, or -1
  std::vector<double> part_bad_j_; // and that element's J, as its message gives it
  std::vector<double> box_;        // contact elements' boxes this step, 4 per element
  std::vector<int32_t> pelems_;    // the elements of the contact list's pairs, ascending
  std::vector<double> dinv_;       // Model::ref's Dm^-1, 4 per element (the SIMD kernel's stride)
  std::vector<uint8_t> bvisc_;     // per element block: it holds a viscous element
  std::vector<int32_t> slaves_;    // periodic slave nodes, ascending
  // The step's node pass (setup_nodes, solver.cpp): per node, whether its
  // force is summed before the pass (edges, periodic), it is a periodic
  // slave or master, or has a fix bit; kind 0 takes the pass's short path.
  std::vector<uint8_t> nkind_;
  std::vector<int32_t> pre_;                   // this rank's kPre nodes and its gextra
  std::vector<uint8_t> bpre_;                  // per node block: it holds a kPre node
  mutable std::vector<double> energy_scratch_; // energies(): each element's
  std::vector<uint8_t> check_bedges_; // check_ranks(): boundary_edges(), drawn at its first call
  std::vector<int32_t> img_;          // (master, slave) pairs, ascending (one rank)
  bool inline_images_ = false;        // a master's update moves its slaves
  BroadPhase bp_;
  // The threads' contiguous ranges of the step's passes (balance.hpp), each
  // balanced by its own measured cost: the pair pass, the element forces
  // (with the contact law's serial part on the master thread; the touching
  // pairs' forces go to the elements of the same ranges), and the node pass.
  ThreadSplit split_pairs_, split_elems_, split_nodes_;
  // ---- this rank's share of the work (comm.hpp; one rank owns everything) --
  // Ranks own contiguous ranges of fixed blocks (kReduceBlock) of nodes,
  // elements and pairs, and every rank holds the whole State: each step a
  // rank computes its own blocks (and the elements at its own nodes), then
  // the ranks exchange bit copies of what they computed, so that every sum is
  // formed in the serial order on every rank (solver/README.md, "Ranks").
  struct Share {
    int rank = 0, size = 1;
    std::vector<std::size_t> nb, eb, pb; ///< first node / element / pair block of each rank, + end
    std::vector<int32_t> eblocks;        ///< element blocks computed here, ascending
    std::vector<uint8_t> emark;          ///< per element block: computed here
    /// per entry of eblocks: the elements [lo, hi) computed here (a whole
    /// own block; of another's, the span of the elements at nodes read here)
    std::vector<int32_t> erange;
    std::size_t ecomputed = 0;        ///< elements computed here in all
    std::vector<int32_t> gextra;      ///< nodes outside the own range gathered here
    std::vector<int32_t> glob;        ///< nodes whose force every rank needs, ascending
    std::vector<std::size_t> glob_at; ///< where each rank's glob nodes start (the mid gather)
    std::vector<int> ncount, ndispl;  ///< node index range of each rank
    std::vector<uint8_t> was;         ///< own pairs that touched or held history before the pass
    /// A step's pass and finish ran since the list was carried over a
    /// rebuild or restored: a pair then holds history only if it touches,
    /// where the law says so (ContactKernel::history_only_while_touching).
    bool touch_holds = false;
    std::vector<double> send, recv; ///< exchange buffers
    std::vector<int> counts;
    // The halo (setup_halo, after each rebuild of the contact list): the
    // nodes this rank reads but does not own, which it takes from their
    // owners after each velocity update and moves itself.
    /// the halo's nodes that the step moves but does not receive (truncated
    /// edges), ascending, periodic slaves left out
    std::vector<int32_t> ghosts;
    std::vector<std::vector<uint8_t>> hmove; ///< per peer, per node taken: it moves (no slave)
    std::vector<int> peers;                  ///< the ranks it exchanges with, ascending
    std::vector<std::vector<int32_t>> hsend,
        hrecv;                                 ///< per peer: own nodes it sends, nodes it takes
    std::vector<std::vector<double>> hbs, hbr; ///< per peer: the buffers
    /// per node block: it writes the velocity of a node some rank takes
    /// (a node of hsend, or a master of one); the node pass does these first
    std::vector<uint8_t> bsend;
    // The grain law per rank (setup_local_law, where the law is compact):
    // the contacts this rank computes are those of the particle pairs
    // (part a, part b, shift) of its own pairs and of the pairs at the
    // elements it computes; their pairs come in whole from their owners,
    // every other touching pair as its index alone.
    bool local = false;
    std::vector<uint8_t> pneed; ///< per pair: its contact is computed here
    std::vector<uint8_t> pkown; ///< per pair: its particle pair is this rank's
    /// this rank's particle pairs (part a, part b, shift), ascending
    std::vector<std::tuple<int32_t, int32_t, double>> owned_keys;
    /// per pair peer (pair_peers_): 1 for each own pair (from the first
    /// own) whose contact that peer computes, which travels to it whole
    std::vector<std::vector<uint8_t>> pfull;
    /// own pairs that touched since the contacts were last made whole
    std::vector<uint8_t> dirty;
    long csynced = -1; ///< the step at which the contacts were last made whole
    /// released terms (index, term) a rank's slot in the mid-step gather
    /// holds; a step with more on some rank gathers them all once more
    /// (test hook GOUGE_TEST_REL_TERMS=N, tests/mpi/identity.sh)
    std::size_t rel_terms = 16;
    long synced = -1;    ///< the step at which every rank last held every node's values
    long synced_xv = -1; ///< the same for the positions and velocities alone
    // The ranks' shares by measured time (rebalance): where each rank's
    // share of the blocks starts, as a fraction of all (+ 1 at the end),
    // and this rank's wall time outside the exchanges since it was drawn.
    std::vector<double> cut;
    double busy = 0;
    long busy_steps = 0;
    // Test hook (GOUGE_TEST_RESHARE=N, tests/mpi/identity.sh): new shares
    // every N steps, skewed by turns, whatever the times say.
    long test_reshare = 0, test_turn = 0;
    long reshare_every = 200; ///< steps between redraws (run_step: doubles at each, to 3200)
    int agreed_signal = 0;    ///< the largest signal any rank saw
    // The last check's verdict (check_ranks, every solver.check_interval
    // steps): whether any rank holds a non-finite position or force among
    // its own nodes, and the deepest penetration among all ranks' pairs.
    bool check_pos = false, check_force = false;
    Penetration check_pen;
    const volatile std::sig_atomic_t* signal = nullptr; ///< this rank's flag
    std::size_t node_lo() const;
    std::size_t node_hi(std::size_t nn) const;
  } sh_;
  // The touching pairs' exchange, which runs while the rank computes its
  // element forces (a new one for a copy of the solver).
  PendingExchange pair_x_;
  PendingGather mid_x_; // the mid-step gather, which runs during the node pass
  PendingSwap halo_x_;  // the halo, which runs during the node pass's last part
  std::vector<int> pair_peers_;
  std::vector<double> pair_send_;
  std::vector<std::vector<double>> pair_sendv_; // (local law: one buffer per peer)
  // The face sums' nodes (State::face_fsum's slots), set by run() where each
  // rank sums its own ones (the grain law per rank); else empty.
  std::vector<int32_t> face_nodes_;
  std::vector<std::vector<double>> pair_recv_;

  void init_state(const scene::Scene& s);
  void setup_share();
  void draw_element_cuts();
  void share_pairs(const std::vector<uint8_t>& touched);
  void share_contacts(const std::vector<uint8_t>& touched);
  void setup_halo();
  void setup_local_law();
  void bind_local_law(); ///< the law's view of this share (ContactKernel::set_local)
  std::vector<double> rebalance();
  void place_slaves();
  void place_slave(int32_t i); ///< one slave's position from its master's
  void exchange_pairs_start();
  void pack_pairs_local(std::size_t k0, std::size_t k1);
  void exchange_pairs_test() { pair_x_.test(); }
  void exchange_pairs_finish();
  void gather_send(const std::function<int(int)>& count);
  void exchange_mid_start(const std::vector<double>& part_df, const std::vector<double>& part_v);
  bool exchange_mid_test(); ///< true once the gather is in
  void exchange_mid_finish(std::vector<double>& part_df, std::vector<double>& part_v,
                           double& released);
  void exchange_nodes_start();
  void exchange_nodes_finish();
  void exchange_end(std::vector<double>* const* node_parts, std::vector<double>& s6,
                    std::vector<double>& s7, std::vector<double>& s8);
  void restart_book();
  void dissipation_work();
  void setup_nodes();
  void run_step(bool advance);
  double advance_edges();
  void rebuild_contacts();
  void index_contacts(const std::vector<uint8_t>* touched = nullptr);
  void touching_list();
  void apply_loads();
  [[noreturn]] void fail_element(int32_t e, const std::string& what) const;
  [[noreturn]] void fail_node(int32_t n, const std::string& what) const;
  std::string cause() const;
};

} // namespace gouge::solver
