// Comm (comm.hpp): a thin layer over MPI, or one rank without it.
#include "gouge/solver/comm.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numeric>
#include <stdexcept>

#ifdef GOUGE_HAVE_MPI
#include <mpi.h>
#endif

namespace gouge::solver {
namespace {
#ifdef GOUGE_HAVE_MPI
bool g_started = false;
#endif
// Launched by mpirun (OpenMPI sets OMPI_COMM_WORLD_SIZE, PMIx launchers
// PMIX_RANK, MPICH's Hydra PMI_SIZE). A plain `gouge run` never starts MPI:
// a singleton MPI_Init costs time and may need a network that a laptop or
// a container lacks.
bool launched_by_mpirun() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMIX_RANK") || std::getenv("PMI_SIZE");
}
} // namespace

Comm& Comm::world() {
  static Comm c;
  return c;
}

void comm_init(int* argc, char*** argv) {
  (void)argc;
  (void)argv;
#ifndef GOUGE_HAVE_MPI
  // Without MPI every rank of an mpirun would run the whole command alone,
  // over the same files.
  const char* k = std::getenv("OMPI_COMM_WORLD_SIZE");
  if (launched_by_mpirun() && !(k && std::string(k) == "1")) {
    std::fprintf(stderr, "gouge: error: started by mpirun, but this gouge was built without MPI "
                         "(GOUGE_MPI=OFF): run it without mpirun, or rebuild with GOUGE_MPI=ON\n");
    std::exit(2);
  }
#else
  if (!launched_by_mpirun() || g_started) return;
  // OpenMPI's shared-memory transport (vader) sends a message of up to its
  // eager limit, 4 kB by default, in one copy; a larger one waits for the
  // receiver to post a match, then travels in 32 kB fragments. A step's
  // messages are 5-50 kB (the touching pairs, the halo, the block sums), so
  // both limits are raised to 64 kB here, unless the user set them (an
  // environment variable or `mpirun --mca`: setenv does not overwrite). On
  // 2 ranks of this machine an allgather of 16 kB each then takes 1.5-1.6
  // us in place of 2.4-3.0, one of 32 kB 2.5-2.6 in place of 3.6 (5.6-6.3
  // against 8.9-9.2 and 6.5-7.8 against 11.0 under mpi_yield_when_idle); a
  // 256 kB limit made every message slower, 19 us for 8 bytes under it
  // (bench_exchange; docs/performance.md, "MPI, round 5" and "round 6").
  // Other MPI libraries ignore these names.
  setenv("OMPI_MCA_btl_vader_eager_limit", "65536", 0);
  setenv("OMPI_MCA_btl_vader_max_send_size", "65536", 0);
  int provided = 0;
  // FUNNELED: only the thread that called MPI_Init makes MPI calls (the
  // solver calls MPI from `omp master` or outside its parallel regions).
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  g_started = true;
  Comm& c = Comm::world();
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  if (provided < MPI_THREAD_FUNNELED && c.size_ > 1) {
    if (c.rank_ == 0)
      std::fprintf(stderr, "gouge: error: this MPI library gives no MPI_THREAD_FUNNELED support, "
                           "which threads inside ranks need\n");
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
#endif
}

void comm_finalize() {
#ifdef GOUGE_HAVE_MPI
  if (g_started) {
    MPI_Finalize();
    g_started = false;
  }
#endif
}

void Comm::allgatherv(const double* mine, const std::vector<int>& counts,
                      std::vector<double>& all) const {
  collect(mine, counts, all, true);
}

void Comm::gatherv(const double* mine, const std::vector<int>& counts,
                   std::vector<double>& all) const {
  collect(mine, counts, all, false);
}

void Comm::collect(const double* mine, const std::vector<int>& counts, std::vector<double>& all,
                   bool everyone) const {
  if (everyone || rank_ == 0)
    all.resize(std::accumulate(counts.begin(), counts.end(), std::size_t(0)));
  if (size_ == 1) {
    std::copy(mine, mine + counts[0], all.begin());
    return;
  }
#ifdef GOUGE_HAVE_MPI
  std::vector<int> displs(size_, 0);
  for (int r = 1; r < size_; ++r)
    displs[r] = displs[r - 1] + counts[r - 1];
  if (everyone)
    MPI_Allgatherv(mine, counts[rank_], MPI_DOUBLE, all.data(), counts.data(), displs.data(),
                   MPI_DOUBLE, MPI_COMM_WORLD);
  else
    MPI_Gatherv(mine, counts[rank_], MPI_DOUBLE, rank_ == 0 ? all.data() : nullptr, counts.data(),
                displs.data(), MPI_DOUBLE, 0, MPI_COMM_WORLD);
#endif
}

void Comm::take_running(double* v, int n) const {
  std::fill(v, v + n, 0.0);
#ifdef GOUGE_HAVE_MPI
  if (rank_ > 0) MPI_Recv(v, n, MPI_DOUBLE, rank_ - 1, 11, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
#endif
}

void Comm::pass_running(double* v, int n) const {
#ifdef GOUGE_HAVE_MPI
  if (size_ == 1) return;
  if (rank_ + 1 < size_) MPI_Send(v, n, MPI_DOUBLE, rank_ + 1, 11, MPI_COMM_WORLD);
  MPI_Bcast(v, n, MPI_DOUBLE, size_ - 1, MPI_COMM_WORLD);
#else
  (void)v;
  (void)n;
#endif
}

std::vector<int> Comm::allgather(int v) const {
  std::vector<int> out(size_, v);
#ifdef GOUGE_HAVE_MPI
  if (size_ > 1) MPI_Allgather(&v, 1, MPI_INT, out.data(), 1, MPI_INT, MPI_COMM_WORLD);
#endif
  return out;
}

void Comm::exchange(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                    std::vector<std::vector<double>>& recv) const {
  if (size_ == 1) return;
  // (one tag: MPI keeps the order of messages between two ranks, so each
  // step's halo meets the same step's on the other side)
  PendingSwap x;
  x.start(peers, send, recv, 7);
  x.wait();
}

#ifdef GOUGE_HAVE_MPI
struct PendingExchange::Impl {
  std::vector<int> peers;
  std::vector<std::vector<double>>* recv = nullptr;
  std::vector<MPI_Request> sends, recvs; // recvs[j]: MPI_REQUEST_NULL until matched
  std::vector<uint8_t> matched;
  int tag = 0;
  bool on = false;
  // A peer's message, once MPI has seen its envelope: its size, then its receive.
  void match(std::size_t j, MPI_Message& m, MPI_Status& st) {
    int n = 0;
    MPI_Get_count(&st, MPI_DOUBLE, &n);
    (*recv)[j].resize(std::size_t(n));
    MPI_Imrecv((*recv)[j].data(), n, MPI_DOUBLE, &m, &recvs[j]);
    matched[j] = 1;
  }
  // Every peer's message whose envelope has come (with `block`: all of
  // them, waiting for each).
  void match_all(bool block) {
    for (std::size_t j = 0; j < peers.size(); ++j) {
      if (matched[j]) continue;
      int flag = 1;
      MPI_Message m;
      MPI_Status st;
      if (block)
        MPI_Mprobe(peers[j], tag, MPI_COMM_WORLD, &m, &st);
      else
        MPI_Improbe(peers[j], tag, MPI_COMM_WORLD, &flag, &m, &st);
      if (flag) match(j, m, st);
    }
  }
  // Lets MPI move the messages on; with `block`, until every one is in.
  void progress(bool block) {
    if (!on) return;
    match_all(block);
    if (!block) {
      int done = 0;
      MPI_Testall(int(recvs.size()), recvs.data(), &done, MPI_STATUSES_IGNORE);
      return;
    }
    MPI_Waitall(int(recvs.size()), recvs.data(), MPI_STATUSES_IGNORE);
    MPI_Waitall(int(sends.size()), sends.data(), MPI_STATUSES_IGNORE);
    on = false;
  }
};
#else
struct PendingExchange::Impl {};
#endif

PendingExchange::PendingExchange() : p_(std::make_unique<Impl>()) {}
PendingExchange::~PendingExchange() {
  wait(); // (a run that throws between start and wait: the messages still land)
}

void PendingExchange::start(const std::vector<int>& peers, const double* send, int n,
                            std::vector<std::vector<double>>& recv, int tag) {
  start_each(
      peers, [&](std::size_t) { return std::pair<const double*, int>(send, n); }, recv, tag);
}

void PendingExchange::start(const std::vector<int>& peers,
                            const std::vector<std::vector<double>>& send,
                            std::vector<std::vector<double>>& recv, int tag) {
  start_each(
      peers,
      [&](std::size_t j) {
        return std::pair<const double*, int>(send[j].data(), int(send[j].size()));
      },
      recv, tag);
}

void PendingExchange::start_each(
    const std::vector<int>& peers,
    const std::function<std::pair<const double*, int>(std::size_t)>& send,
    std::vector<std::vector<double>>& recv, int tag) {
#ifdef GOUGE_HAVE_MPI
  Impl& q = *p_;
  wait();
  q.peers = peers;
  q.recv = &recv;
  q.tag = tag;
  recv.resize(peers.size());
  q.sends.assign(peers.size(), MPI_REQUEST_NULL);
  q.recvs.assign(peers.size(), MPI_REQUEST_NULL);
  q.matched.assign(peers.size(), 0);
  for (std::size_t j = 0; j < peers.size(); ++j) {
    const auto [buf, n] = send(j);
    MPI_Isend(buf, n, MPI_DOUBLE, peers[j], tag, MPI_COMM_WORLD, &q.sends[j]);
  }
  q.on = true;
#else
  (void)peers;
  (void)send;
  (void)recv;
  (void)tag;
#endif
}

void PendingExchange::test() {
#ifdef GOUGE_HAVE_MPI
  p_->progress(false);
#endif
}

void PendingExchange::wait() {
#ifdef GOUGE_HAVE_MPI
  p_->progress(true);
#endif
}

#ifdef GOUGE_HAVE_MPI
struct PendingSwap::Impl {
  std::vector<MPI_Request> req;
};
#else
struct PendingSwap::Impl {};
#endif

PendingSwap::PendingSwap() : p_(std::make_unique<Impl>()) {}
PendingSwap::~PendingSwap() {
  wait(); // (a run that throws between start and wait: the messages still land)
}

void PendingSwap::start(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                        std::vector<std::vector<double>>& recv, int tag) {
#ifdef GOUGE_HAVE_MPI
  wait();
  std::vector<MPI_Request>& req = p_->req;
  req.resize(2 * peers.size());
  for (std::size_t j = 0; j < peers.size(); ++j)
    MPI_Irecv(recv[j].data(), int(recv[j].size()), MPI_DOUBLE, peers[j], tag, MPI_COMM_WORLD,
              &req[j]);
  for (std::size_t j = 0; j < peers.size(); ++j)
    MPI_Isend(send[j].data(), int(send[j].size()), MPI_DOUBLE, peers[j], tag, MPI_COMM_WORLD,
              &req[peers.size() + j]);
#else
  (void)peers;
  (void)send;
  (void)recv;
  (void)tag;
#endif
}

void PendingSwap::wait() {
#ifdef GOUGE_HAVE_MPI
  std::vector<MPI_Request>& req = p_->req;
  if (!req.empty()) MPI_Waitall(int(req.size()), req.data(), MPI_STATUSES_IGNORE);
  req.clear();
#endif
}

#ifdef GOUGE_HAVE_MPI
namespace {
// PendingGather as point-to-point messages up to this many ranks (beyond,
// MPI_Iallgatherv, whose latency grows as log K), on a tag of its own.
constexpr int kGatherP2P = 8, kGatherTag = 11;
} // namespace
struct PendingGather::Impl {
  std::vector<int> counts, displs; // (MPI reads them until the gather completes)
  MPI_Request req = MPI_REQUEST_NULL;
  std::vector<MPI_Request> p2p; // a few ranks: one message to and from each other
};
#else
struct PendingGather::Impl {};
#endif

PendingGather::PendingGather() : p_(std::make_unique<Impl>()) {}
PendingGather::~PendingGather() {
  wait();
}

void PendingGather::start(const double* mine, const std::vector<int>& counts,
                          std::vector<double>& all) {
  const Comm& c = Comm::world();
  const std::size_t total = std::accumulate(counts.begin(), counts.end(), std::size_t(0));
  all.resize(total);
  if (c.size() == 1) {
    std::copy(mine, mine + counts[0], all.begin());
    return;
  }
#ifdef GOUGE_HAVE_MPI
  Impl& q = *p_;
  wait();
  q.counts = counts;
  q.displs.assign(counts.size(), 0);
  for (std::size_t r = 1; r < counts.size(); ++r)
    q.displs[r] = q.displs[r - 1] + counts[r - 1];
  const int K = c.size(), me = c.rank();
  if (K <= kGatherP2P) {
    // A few ranks: a message to and from each other rank. Testing these
    // costs about a tenth of testing a non-blocking collective (whose
    // schedule each test runs: about 0.2 us a test at 2 ranks), and the
    // step tests the gather every 8 node blocks.
    q.p2p.assign(2 * std::size_t(K - 1), MPI_REQUEST_NULL);
    std::size_t j = 0;
    for (int r = 0; r < K; ++r)
      if (r != me)
        MPI_Irecv(all.data() + q.displs[r], q.counts[r], MPI_DOUBLE, r, kGatherTag, MPI_COMM_WORLD,
                  &q.p2p[j++]);
    for (int r = 0; r < K; ++r)
      if (r != me)
        MPI_Isend(mine, q.counts[me], MPI_DOUBLE, r, kGatherTag, MPI_COMM_WORLD, &q.p2p[j++]);
    std::copy(mine, mine + q.counts[me], all.begin() + q.displs[me]);
    return;
  }
  MPI_Iallgatherv(mine, counts[std::size_t(c.rank())], MPI_DOUBLE, all.data(), q.counts.data(),
                  q.displs.data(), MPI_DOUBLE, MPI_COMM_WORLD, &q.req);
#endif
}

bool PendingGather::test() {
#ifdef GOUGE_HAVE_MPI
  if (!p_->p2p.empty()) {
    int done = 0;
    MPI_Testall(int(p_->p2p.size()), p_->p2p.data(), &done, MPI_STATUSES_IGNORE);
    if (done) p_->p2p.clear();
    return done != 0;
  }
  if (p_->req != MPI_REQUEST_NULL) {
    int done = 0;
    MPI_Test(&p_->req, &done, MPI_STATUS_IGNORE); // (sets req to MPI_REQUEST_NULL when done)
    return done != 0;
  }
#endif
  return true;
}

void PendingGather::wait() {
#ifdef GOUGE_HAVE_MPI
  if (!p_->p2p.empty()) {
    MPI_Waitall(int(p_->p2p.size()), p_->p2p.data(), MPI_STATUSES_IGNORE);
    p_->p2p.clear();
  }
  if (p_->req != MPI_REQUEST_NULL) MPI_Wait(&p_->req, MPI_STATUS_IGNORE);
#endif
}

void Comm::alltoall(const std::vector<std::vector<int32_t>>& to,
                    std::vector<std::vector<int32_t>>& from) const {
  from.assign(std::size_t(size_), {});
#ifdef GOUGE_HAVE_MPI
  if (size_ == 1) return;
  std::vector<int> sc(size_), rc(size_), sd(size_, 0), rd(size_, 0);
  for (int r = 0; r < size_; ++r)
    sc[r] = r == rank_ ? 0 : int(to[r].size());
  MPI_Alltoall(sc.data(), 1, MPI_INT, rc.data(), 1, MPI_INT, MPI_COMM_WORLD);
  std::vector<int32_t> sb, rb;
  for (int r = 0; r < size_; ++r) {
    sd[r] = int(sb.size());
    if (r != rank_) sb.insert(sb.end(), to[r].begin(), to[r].end());
  }
  int total = 0;
  for (int r = 0; r < size_; ++r) {
    rd[r] = total;
    total += rc[r];
  }
  rb.resize(std::size_t(total));
  MPI_Alltoallv(sb.data(), sc.data(), sd.data(), MPI_INT32_T, rb.data(), rc.data(), rd.data(),
                MPI_INT32_T, MPI_COMM_WORLD);
  for (int r = 0; r < size_; ++r)
    from[r].assign(rb.begin() + rd[r], rb.begin() + rd[r] + rc[r]);
#else
  (void)to;
#endif
}

void Comm::bcast(std::string& s) const {
#ifdef GOUGE_HAVE_MPI
  if (size_ == 1) return;
  int n = int(s.size());
  MPI_Bcast(&n, 1, MPI_INT, 0, MPI_COMM_WORLD);
  s.resize(std::size_t(n));
  if (n) MPI_Bcast(s.data(), n, MPI_CHAR, 0, MPI_COMM_WORLD);
#else
  (void)s;
#endif
}

void Comm::abort(int code) const {
#ifdef GOUGE_HAVE_MPI
  if (size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

} // namespace gouge::solver
