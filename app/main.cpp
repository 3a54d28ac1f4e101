// gouge: the command-line front end. It only parses arguments and maps errors
// to exit codes; every stage lives in its own library (README.md, "Layout").
//   0  success
//   1  a failure while running: the solver stopped, a signal, a write failed
//      (a full disk, a path that cannot be written). The message names the
//      file. Files left behind are valid: sensors.h5 and frames.h5 carry the
//      root attribute complete = 0, and every other output is either absent
//      or the previous complete one (written to a temporary name, renamed).
//   2  bad input: scene file, arguments, a missing, truncated or malformed
//      input file (mesh.msh, sensors.h5, frames.h5, including one of another
//      layout_version). Caught before anything is written.
#include "commands.hpp"

#include "gouge/layout/h5.hpp"
#include "gouge/mesh/io.hpp"
#include "gouge/scene/scene.hpp"
#include "gouge/solver/comm.hpp"

#include <CLI/CLI.hpp>
#include <cstdio>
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
  add_status(app, action);
  add_bench(app, action);
  add_analyze(app, action);
  add_green(app, action);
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
  // Only the solver's commands share their work among mpirun's ranks; any
  // other would run K times over the same files.
  const gouge::solver::Comm& comm = gouge::solver::Comm::world();
  if (comm.parallel() && !app.got_subcommand("run") && !app.got_subcommand("bench")) {
    std::cerr << "gouge: error: " << comm.size()
              << " MPI ranks: only `gouge run` and `gouge bench` run on several ranks; start "
                 "this command without mpirun\n";
    return bad_input;
  }
  try {
    return action ? action() : int(ok);
  } catch (const std::exception& e) {
    std::cerr << "gouge: error: " << e.what() << "\n";
    return exit_code_of(std::current_exception());
  }
}
} // namespace

namespace gouge::app {
int exit_code_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const scene::SceneError&) {
    return bad_input;
  } catch (const mesh::MeshFileError&) {
    return bad_input;
  } catch (const std::invalid_argument&) { // incl. a checkpoint of another run
    return bad_input;
  } catch (...) {
    return failure;
  }
}
} // namespace gouge::app

// Nothing escapes main: an exception from setting up the command line (or one
// thrown while reporting another) is still a message and exit code 1.
int main(int argc, char** argv) {
  // HDF5's process-wide settings are the executable's to choose, not the
  // libraries': no exit handler (a file whose close failed on a full disk
  // would crash it at exit) and no automatic error stacks (every failure
  // becomes gouge's own message). First, before any HDF5 call.
  gouge::layout::h5_process_policy();
  // Under mpirun (comm.hpp) every rank runs the same command; rank 0 alone
  // speaks. The others' stdout and stderr go to /dev/null, and a failure
  // only one of them sees is written to its saved stderr (rank_error()).
  gouge::solver::comm_init(&argc, &argv);
  gouge::app::quiet_other_ranks();
  int rc = int(gouge::app::failure);
  try {
    rc = run_cli(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "gouge: internal error: " << e.what() << "\n";
  } catch (...) {
    std::cerr << "gouge: internal error: unknown exception\n";
  }
  std::fflush(stdout);
  std::fflush(stderr);
  gouge::solver::comm_finalize();
  return rc;
}
