// gouge: the command-line front end. It only parses arguments and maps errors
// to exit codes; every stage lives in its own library (README.md, "Layout").
//   0  success
//   1  a run or I/O failure (message on stderr)
//   2  bad input: scene file, arguments, missing file (nothing is written)
#include "commands.hpp"

#include "gouge/scene/scene.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

namespace {
int run_cli(int argc, char** argv) {
  using namespace gouge::app;
  CLI::App app{"gouge: FDEM laboratory for sheared granular fault gouge "
               "(Gao et al., PRL 2019)\nsee README.md for a tour",
               "gouge"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "gouge 0.1.0");
  Action action;
  add_check(app, action);
  add_mesh(app, action);
  add_run(app, action);
  add_bench(app, action);
  add_analyze(app, action);
  add_export(app, action);
  add_render(app, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return bad_input;
  }
  try {
    return action ? action() : int(ok);
  } catch (const gouge::scene::SceneError& e) {
    std::cerr << "gouge: error: " << e.what() << "\n";
    return bad_input;
  } catch (const std::invalid_argument& e) {
    std::cerr << "gouge: error: " << e.what() << "\n";
    return bad_input;
  } catch (const std::exception& e) {
    std::cerr << "gouge: error: " << e.what() << "\n";
    return failure;
  }
}
} // namespace

// Nothing escapes main: an exception from setting up the command line (or one
// thrown while reporting another) is still a message and exit code 1.
int main(int argc, char** argv) {
  try {
    return run_cli(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "gouge: internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "gouge: internal error: unknown exception\n";
  }
  return int(gouge::app::failure);
}
