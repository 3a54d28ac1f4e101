// Output of the ranks of an mpirun (commands.hpp): rank 0 speaks for all.
#include "commands.hpp"
#include "gouge/solver/comm.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>

namespace gouge::app {
namespace {
int g_stderr = 2; // this rank's own stderr
} // namespace

void quiet_other_ranks() {
  const solver::Comm& c = solver::Comm::world();
  if (c.rank() == 0) return;
  std::fflush(stdout);
  std::fflush(stderr);
  g_stderr = dup(2);
  const int null = open("/dev/null", O_WRONLY);
  if (null >= 0) {
    dup2(null, 1);
    dup2(null, 2);
    close(null);
  }
}

void rank_error(const std::string& msg) {
  const std::string line =
      "gouge (rank " + std::to_string(solver::Comm::world().rank()) + "): error: " + msg + "\n";
  if (write(g_stderr, line.data(), line.size()) < 0) return;
}

} // namespace gouge::app
