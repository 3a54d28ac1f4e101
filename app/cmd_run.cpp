// `gouge run`: placeholder until the solver lands (solver/README.md).
#include "commands.hpp"

#include <iostream>

namespace gouge::app {
void add_run(CLI::App& app, Action& action) {
  auto* cmd = app.add_subcommand("run", "run the FDEM solver on a scene (not yet available)");
  cmd->callback([&action] {
    action = [] {
      std::cerr << "gouge run: the solver is not built yet\n";
      return int(failure);
    };
  });
}
void add_bench(CLI::App&, Action&) {}
} // namespace gouge::app
