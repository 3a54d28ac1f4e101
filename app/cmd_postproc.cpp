// `gouge analyze`, `gouge export`, `gouge render`: not built yet (postproc/README.md).
#include "commands.hpp"

namespace gouge::app {
void add_analyze(CLI::App&, Action&) {}
void add_export(CLI::App&, Action&) {}
void add_render(CLI::App&, Action&) {}
} // namespace gouge::app
