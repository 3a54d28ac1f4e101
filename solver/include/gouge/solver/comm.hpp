// The ranks of a run: MPI when gouge is built with GOUGE_MPI and started by
// mpirun, one rank otherwise. The solver only ever exchanges bit copies
// (each rank's own values; MPI reduces nothing, and a sum that runs across
// ranks is continued rank after rank in the serial order, ordered_sums),
// so that a run on K ranks gives the bits of a run on one
// (solver/README.md, "Ranks").
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace gouge::solver {

class Comm {
public:
  /// The process's communicator: every rank of mpirun, or one rank.
  static Comm& world();
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool parallel() const { return size_ > 1; }

  /// Each rank's `n` doubles from `mine`, concatenated in rank order into
  /// `all` (resized); counts[r] must be rank r's n on every rank.
  void allgatherv(const double* mine, const std::vector<int>& counts,
                  std::vector<double>& all) const;
  /// Each rank's `counts[rank]` doubles from `mine`, concatenated in rank
  /// order into `all` on rank 0 only (resized there; untouched elsewhere).
  void gatherv(const double* mine, const std::vector<int>& counts, std::vector<double>& all) const;
  /// Sums continued rank after rank: rank r takes the `n` running values
  /// from rank r - 1 (zeros on rank 0), lets `add` continue each over its
  /// own terms in their order, and hands them to rank r + 1; the last
  /// rank's values then reach every rank, in `v`. Where the ranks' terms
  /// are consecutive ranges of one ordered list, each sum is the serial
  /// one bit for bit, with no term ever sent.
  template <class Add> void ordered_sums(double* v, int n, Add&& add) const {
    take_running(v, n);
    add(v);
    pass_running(v, n);
  }
  /// Every rank's int, in rank order.
  std::vector<int> allgather(int v) const;
  /// Point to point with a few peers: send[j] goes to rank peers[j] and
  /// recv[j] comes from it, whose size both sides know beforehand (the halo
  /// of a step). Returns once every buffer is in.
  void exchange(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
                std::vector<std::vector<double>>& recv) const;
  /// Every rank's lists for every other: to[r] goes to rank r, and from[r]
  /// is what rank r sent to this one (to[rank] and from[rank] unused).
  void alltoall(const std::vector<std::vector<int32_t>>& to,
                std::vector<std::vector<int32_t>>& from) const;
  /// Rank 0's string on every rank.
  void bcast(std::string& s) const;
  /// Stops every rank with `code` (a rank's failure the others cannot see).
  [[noreturn]] void abort(int code) const;

private:
  // allgatherv (everyone) or gatherv (rank 0 alone)
  void collect(const double* mine, const std::vector<int>& counts, std::vector<double>& all,
               bool everyone) const;
  void take_running(double* v, int n) const; // zeros on rank 0, else rank - 1's
  void pass_running(double* v, int n) const; // to rank + 1, then the last rank's to all
  int rank_ = 0, size_ = 1;
  friend void comm_init(int* argc, char*** argv);
};

/// One buffer to each of a few peers and one from each, of sizes the
/// receiver does not know, while the caller computes: start() posts the
/// sends, test() lets MPI move the messages on (call it now and then: MPI
/// progresses only inside its calls), wait() returns once every message is
/// in, each in recv[j] (resized to what rank peers[j] sent). One exchange
/// at a time per object; the send buffer must stay until wait().
class PendingExchange {
public:
  PendingExchange();
  ~PendingExchange();
  PendingExchange(const PendingExchange&) = delete;
  PendingExchange& operator=(const PendingExchange&) = delete;
  void start(const std::vector<int>& peers, const double* send, int n,
             std::vector<std::vector<double>>& recv, int tag);
  /// The same with a buffer of its own for each peer (send[j] to peers[j]).
  void start(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
             std::vector<std::vector<double>>& recv, int tag);
  void test();
  void wait();

private:
  void start_each(const std::vector<int>& peers,
                  const std::function<std::pair<const double*, int>(std::size_t)>& send,
                  std::vector<std::vector<double>>& recv, int tag);
  struct Impl;
  std::unique_ptr<Impl> p_;
};

/// Comm::exchange() split in two, so that the caller computes while the
/// buffers travel: start() posts every receive and send (sizes both sides
/// know), wait() returns once all are done. The buffers must stay until
/// wait(). One exchange at a time per object.
class PendingSwap {
public:
  PendingSwap();
  ~PendingSwap();
  PendingSwap(const PendingSwap&) = delete;
  PendingSwap& operator=(const PendingSwap&) = delete;
  void start(const std::vector<int>& peers, const std::vector<std::vector<double>>& send,
             std::vector<std::vector<double>>& recv, int tag);
  void wait();

private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

/// An allgatherv that runs while the caller computes (point-to-point
/// messages up to 8 ranks, MPI_Iallgatherv beyond):
/// start() takes each rank's `counts[rank]` doubles from `mine` (which must
/// stay until wait()) into `all`, rank after rank; test() lets MPI move it
/// on; wait() returns once `all` is whole. Every rank must start it where
/// the others do (it is a collective). One at a time per object.
class PendingGather {
public:
  PendingGather();
  ~PendingGather();
  PendingGather(const PendingGather&) = delete;
  PendingGather& operator=(const PendingGather&) = delete;
  void start(const double* mine, const std::vector<int>& counts, std::vector<double>& all);
  /// true once `all` is whole (also when nothing was started)
  bool test();
  void wait();

private:
  struct Impl;
  std::unique_ptr<Impl> p_;
};

/// Starts MPI when the process was launched by mpirun (OpenMPI's or PMIx's
/// environment variables are set) and the build has MPI; otherwise the run
/// has one rank and MPI is never touched. Call once, first thing in main.
void comm_init(int* argc, char*** argv);
/// Ends MPI if comm_init started it.
void comm_finalize();

} // namespace gouge::solver
