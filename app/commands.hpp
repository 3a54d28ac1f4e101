// Sub-commands of the `gouge` front end. Each registers itself on the CLI11 app
// and returns the exit code through the callback set by main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace gouge::app {

/// Exit codes shared by every command.
enum Exit : int { ok = 0, failure = 1, bad_input = 2 };

/// A command's body; main.cpp runs the chosen one and maps exceptions to codes.
using Action = std::function<int()>;

void add_check(CLI::App& app, Action& action);
void add_mesh(CLI::App& app, Action& action);
void add_run(CLI::App& app, Action& action);     // solver/ issue (cmd_run.cpp)
void add_bench(CLI::App& app, Action& action);   // solver/ issue (cmd_bench.cpp)
void add_analyze(CLI::App& app, Action& action); // postproc/ (cmd_postproc.cpp)
void add_export(CLI::App& app, Action& action);  // postproc/ (cmd_postproc.cpp)
void add_render(CLI::App& app, Action& action);  // postproc/ (cmd_postproc.cpp)

} // namespace gouge::app
