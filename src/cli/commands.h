// The subcommands of the tiled_ecm binary.  Each registers its options on a
// CLI11 subcommand and runs from a plain options struct; main() only parses
// and turns the returned Status into a message and an exit code.
#pragma once

#include <CLI/CLI.hpp>

#include "tiled_ecm/src/pipeline/distributed.h"
#include "tiled_ecm/src/status.h"

namespace tecm::cli {

/// Adds the subcommand to `app`; `run` is set to the function that runs it
/// once parsing succeeded.
/// With `comm`, the build of one rank of a distributed build (tiled_ecm_mpi):
/// format 2 by default, and only rank 0 prints and writes.
void add_build_command(CLI::App& app, std::function<Status()>& run, Comm* comm = nullptr);
void add_gen_command(CLI::App& app, std::function<Status()>& run);
void add_check_command(CLI::App& app, std::function<Status()>& run);
void add_diff_command(CLI::App& app, std::function<Status()>& run);
void add_render_command(CLI::App& app, std::function<Status()>& run);
void add_path_command(CLI::App& app, std::function<Status()>& run);
void add_import_command(CLI::App& app, std::function<Status()>& run);
void add_batch_command(CLI::App& app, std::function<Status()>& run);

/// The command line of tiled_ecm (comm null) or tiled_ecm_mpi (one rank's):
/// parses, runs, prints the error, returns the exit code.
int run_main(int argc, char** argv, Comm* comm);

}  // namespace tecm::cli
