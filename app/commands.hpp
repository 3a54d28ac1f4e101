// Sub-commands of the `gouge` front end. Each registers itself on the CLI11 app
// and returns the exit code through the callback set by main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <exception>
#include <functional>
#include <string>

namespace gouge::app {

/// Exit codes shared by every command.
enum Exit : int { ok = 0, failure = 1, bad_input = 2 };

/// A command's body; main.cpp runs the chosen one and maps exceptions to codes.
using Action = std::function<int()>;

/// The exit code of a command that threw `e` (the table at the top of
/// main.cpp): 2 for bad input, 1 otherwise.
int exit_code_of(const std::exception_ptr& e);

/// On ranks other than 0 of an mpirun (comm.hpp): stdout and stderr to
/// /dev/null, the real stderr kept for rank_error(). Nothing on one rank.
void quiet_other_ranks();
/// A failure that this rank alone saw, on its own stderr, as "gouge (rank R):
/// error: MSG" (every rank's message reaches the terminal).
void rank_error(const std::string& msg);

/// Refuses nan and inf for a numeric option: CLI11 reads them as numbers, and
/// its PositiveNumber or Range lets nan through (every comparison is false).
/// `min_exclusive`: the value must also be > lo (else >= lo).
inline CLI::Validator finite_number(double lo = -HUGE_VAL, bool min_exclusive = false) {
  return CLI::Validator(
      [lo, min_exclusive](std::string& in) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(in, v) || !std::isfinite(v))
          return "must be a finite number, got '" + in + "'";
        if (min_exclusive ? !(v > lo) : !(v >= lo))
          return std::string("must be ") + (min_exclusive ? "> " : ">= ") +
                 CLI::detail::to_string(lo) + ", got '" + in + "'";
        return "";
      },
      min_exclusive ? "> " + CLI::detail::to_string(lo) : "FINITE");
}
/// A finite number > 0.
inline CLI::Validator positive_number() {
  return finite_number(0, true);
}

void add_check(CLI::App& app, Action& action);
void add_mesh(CLI::App& app, Action& action);
void add_run(CLI::App& app, Action& action);     // solver/ (cmd_run.cpp)
void add_bench(CLI::App& app, Action& action);   // solver/ (cmd_bench.cpp)
void add_analyze(CLI::App& app, Action& action); // postproc/ (cmd_postproc.cpp)
void add_export(CLI::App& app, Action& action);  // postproc/ (cmd_postproc.cpp)
void add_render(CLI::App& app, Action& action);  // postproc/ (cmd_postproc.cpp)
void add_status(CLI::App& app, Action& action);  // run directory (cmd_status.cpp)
void add_green(CLI::App& app, Action& action);   // far-field Green's function (cmd_green.cpp)

} // namespace gouge::app
