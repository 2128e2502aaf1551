// The subcommands of the tiled_ecm binary.  Each registers its options on a
// CLI11 subcommand and runs from a plain options struct; main() only parses
// and turns the returned Status into a message and an exit code.
#pragma once

#include <CLI/CLI.hpp>

#include "tiled_ecm/src/status.h"

namespace tecm::cli {

/// Adds the subcommand to `app`; `run` is set to the function that runs it
/// once parsing succeeded.
void add_build_command(CLI::App& app, std::function<Status()>& run);
void add_gen_command(CLI::App& app, std::function<Status()>& run);
void add_check_command(CLI::App& app, std::function<Status()>& run);
void add_diff_command(CLI::App& app, std::function<Status()>& run);
void add_render_command(CLI::App& app, std::function<Status()>& run);
void add_path_command(CLI::App& app, std::function<Status()>& run);
void add_import_command(CLI::App& app, std::function<Status()>& run);
void add_batch_command(CLI::App& app, std::function<Status()>& run);

/// Peak resident memory of this process so far, in MiB.
double peak_rss_mib();
/// Resident memory now, MiB.
double current_rss_mib();

}  // namespace tecm::cli
