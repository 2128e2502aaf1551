// tiled_ecm: the command line.  `tiled_ecm SCENE.pri ...` is `tiled_ecm build
// SCENE.pri ...`; the other commands are named first, git style.
//
// Exit codes: 0 success, 1 the run failed (I/O, internal error), 2 bad usage or
// bad input.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <sys/ioctl.h>
#include <unistd.h>
#include <filesystem>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "tiled_ecm/import/scene_input.h"
#include "tiled_ecm/src/cli/commands.h"
#include "tiled_ecm/src/cli/memory.h"
#include "tiled_ecm/src/memory.h"
#include "tiled_ecm/src/text.h"

namespace {

constexpr const char* kVersion = "tiled_ecm 0.1.0";

constexpr const char* kDescription =
    "tiled_ecm builds the Explicit Corridor Map (ECM) of a 2D scene, the medial axis of free space "
    "annotated with nearest-obstacle points, in parallel tiles, and stores it in HDF5.\n\n"
    "  tiled_ecm SCENE.pri [options]            build (the default command; see 'tiled_ecm build --help')\n"
    "  tiled_ecm gen FAMILY [SIZE] -o FILE.pri  write a generated test scene\n"
    "  tiled_ecm check SCENE.pri FILE.ecm.h5    verify an ECM against its scene\n"
    "  tiled_ecm diff A.ecm.h5 B.ecm.h5         compare two ECMs by their defining sites\n"
    "  tiled_ecm render FILE.ecm.h5 -o OUT.png  draw an ECM (PNG or SVG)\n"
    "  tiled_ecm path FILE.ecm.h5 --from X Y --to X Y [--radius R]  route a disk along the ECM\n"
    "  tiled_ecm import LEVEL.obj|MAP.geojson -o OUT.pri  a mesh or GIS file as a scene\n"
    "  tiled_ecm batch LEVELS/ -o OUTDIR        build many levels, skipping unchanged ones\n\n"
    "SCENE may be a .pri, an OBJ mesh or GIS vector data (docs/IMPORT.md).\n\n"
    "Exit codes: 0 success, 1 the run failed, 2 bad usage or bad input.";

constexpr const char* kCommands[] = {"build", "gen", "check", "diff", "render", "path", "import", "batch"};

bool names_a_command(const std::string& arg) {
  for (const char* c : kCommands)
    if (arg == c) return true;
  return arg == "-h" || arg == "--help" || arg == "--version" || arg == "-V";
}

/// A first word that is no command, no option and no file, and does not look
/// like a path: a mistyped command ("frob"), not a scene.
bool looks_like_a_command(const std::string& arg) {
  return !arg.empty() && arg[0] != '-' && arg.find_first_of("./") == std::string::npos && !std::filesystem::exists(arg);
}

/// A build given a folder or several scenes: what to run instead (batch), or
/// "" when the build is given one scene.
std::string several_scenes(const std::vector<std::string>& args) {
  if (args.size() < 3 || args[1] != "build") return {};
  std::vector<std::string> scenes;
  for (std::size_t i = 2; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a.empty() || a[0] == '-') continue;
    if (args[i - 1].size() > 1 && args[i - 1][0] == '-' && args[i - 1].find('=') == std::string::npos) continue;
    std::error_code ec;
    if (std::filesystem::is_directory(a, ec))
      return fmt::format("{} is a folder; 'tiled_ecm batch {} -o OUTDIR' builds every level in it", a, a);
    if (tecm::is_scene_file(a) && std::filesystem::exists(a, ec)) scenes.push_back(a);
  }
  if (scenes.size() < 2) return {};
  return fmt::format(
      "build takes one scene and was given {} ({}, {}, ...); 'tiled_ecm batch {} {} ... -o OUTDIR' "
      "builds many, skipping unchanged ones",
      scenes.size(), scenes[0], scenes[1], scenes[0], scenes[1]);
}

/// Help with option descriptions wrapped to the terminal (COLUMNS, else the
/// terminal's width, else 100 columns), continued under their column.
class WrappingFormatter : public CLI::Formatter {
 public:
  WrappingFormatter() {
    width_ = 100;
    if (const char* c = std::getenv("COLUMNS"); c && std::atoi(c) >= 40) {
      width_ = static_cast<std::size_t>(std::atoi(c));
    } else if (winsize w{}; ::isatty(STDOUT_FILENO) && ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &w) == 0 && w.ws_col >= 40) {
      width_ = w.ws_col;
    }
    column_width(std::min<std::size_t>(30, width_ / 3));
  }
  /// The command's description, each line longer than the width wrapped: a
  /// table row ("  name   what it does") continues under its second column,
  /// any other line under its own indent.
  std::string make_description(const CLI::App* app) const override {
    const std::string text = CLI::Formatter::make_description(app);
    std::string out;
    std::size_t start = 0;
    while (start < text.size()) {
      const std::size_t end = std::min(text.find('\n', start), text.size());
      out += wrap_line(std::string_view(text).substr(start, end - start));
      if (end < text.size()) out += '\n';
      start = end + 1;
    }
    return out;
  }
  /// A row of the subcommand list, wrapped as a table row.
  std::string make_subcommand(const CLI::App* sub) const override {
    std::string row = CLI::Formatter::make_subcommand(sub);
    const bool newline = !row.empty() && row.back() == '\n';
    if (newline) row.pop_back();
    return wrap_line(row) + (newline ? "\n" : "");
  }
  std::string wrap_line(std::string_view line) const {
    if (line.size() <= width_) return std::string(line);
    const std::size_t indent = std::min(line.find_first_not_of(' '), line.size());
    std::size_t column = indent;
    if (const std::size_t gap = line.find("  ", indent); gap != std::string_view::npos)
      column = std::min(line.find_first_not_of(' ', gap), line.size());
    if (column + 20 > width_) column = indent;  // too narrow for the table: wrap the row as text
    const std::string body = tecm::wrap_words(line.substr(column), std::max<std::size_t>(20, width_ - column));
    std::string out(line.substr(0, column));
    for (const char c : body) out += c == '\n' ? "\n" + std::string(column, ' ') : std::string(1, c);
    return out;
  }
  std::string make_option_desc(const CLI::Option* opt) const override {
    const std::size_t room = std::max<std::size_t>(20, width_ - get_column_width() - 1);
    return tecm::wrap_words(CLI::Formatter::make_option_desc(opt), room);
  }

 private:
  std::size_t width_;
};

/// Edit distance between two short words.
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// "did you mean --tile?" for each option on the command line that the
/// command does not know, where one of its options is a close spelling.
void suggest_options(CLI::App& app, const std::vector<std::string>& args) {
  CLI::App* command = &app;
  for (CLI::App* sub : app.get_subcommands({}))
    if (sub->parsed()) command = sub;
  std::vector<std::string> known;
  for (const CLI::Option* opt : command->get_options({})) {
    for (const std::string& l : opt->get_lnames()) known.push_back("--" + l);
    for (const std::string& sn : opt->get_snames()) known.push_back("-" + sn);
  }
  for (const std::string& arg : args) {
    if (arg.size() < 3 || arg.rfind("--", 0) != 0) continue;
    const std::string word = arg.substr(0, arg.find('='));
    if (std::find(known.begin(), known.end(), word) != known.end()) continue;
    std::string best;
    std::size_t best_d = 3;  // at most two edits
    for (const std::string& k : known)
      if (const std::size_t d = distance(word, k); d < best_d) {
        best_d = d;
        best = k;
      }
    if (!best.empty()) std::cerr << fmt::format("tiled_ecm: {}: did you mean {}?\n", word, best);
  }
}

constexpr const char* kMpiDescription =
    "tiled_ecm_mpi builds the ECM of one scene over the processes of an MPI job (mpirun), writing the same "
    "tile-major file (format 2) as one tiled_ecm process with the same --tile, bit for bit (docs/MPI.md).\n\n"
    "  mpirun -np 2 --bind-to none tiled_ecm_mpi SCENE.pri --tile 4096 --threads 1 -o OUT.ecm.h5\n\n"
    "Every rank reads the scene; the output's directory must be one file system that every rank sees (each "
    "rank keeps its finished tiles in a temporary file there until rank 0 writes the output).  The other "
    "commands are tiled_ecm's.\n\n"
    "Exit codes: 0 success, 1 the run failed, 2 bad usage or bad input.";

}  // namespace

namespace tecm::cli {

int run_main(int argc, char** argv, Comm* comm) {
  tecm::cli::tune_allocator();
  tecm::set_release_hook(&tecm::cli::trim_heap);
  std::vector<std::string> args(argv, argv + argc);
  const char* const program = comm ? "tiled_ecm_mpi" : "tiled_ecm";
  if (comm && args.size() > 1 && args[1] != "build" && names_a_command(args[1]) && args[1][0] != '-') {
    if (comm->rank() == 0)
      std::cerr << fmt::format(
          "tiled_ecm_mpi: error: tiled_ecm_mpi only builds ('tiled_ecm_mpi SCENE.pri ...'); "
          "run 'tiled_ecm {}' for that\n",
          args[1]);
    return 2;
  }
  // `tiled_ecm help [COMMAND]` is `tiled_ecm [COMMAND] --help`.
  if (args.size() > 1 && args[1] == "help") {
    args.erase(args.begin() + 1);
    if (args.size() > 2) args.resize(2);
    args.push_back("--help");
  }
  if (args.size() > 1 && !names_a_command(args[1])) {
    if (looks_like_a_command(args[1])) {
      std::cerr << fmt::format(
          "tiled_ecm: error: '{}' is not a command, and no scene file of that name exists; the commands are "
          "build, gen, check, diff, render, path, import and batch, and 'tiled_ecm SCENE.pri' builds a scene "
          "(tiled_ecm --help)\n",
          args[1]);
      return 2;
    }
    args.insert(args.begin() + 1, "build");
  }
  if (const std::string many = several_scenes(args); !many.empty()) {
    std::cerr << "tiled_ecm: error: " << many << "\n";
    return 2;
  }
  std::vector<char*> argv2;
  for (std::string& a : args) argv2.push_back(a.data());

  CLI::App app(comm ? kMpiDescription : kDescription, program);
  app.formatter(std::make_shared<WrappingFormatter>());  // before the commands, which copy it
  app.set_version_flag("-V,--version", kVersion);
  // A validator's message that names its option already ("--tile -5:
  // expected ...") is printed once, not after "--tile: " again.
  app.failure_message([](const CLI::App* a, const CLI::Error& e) {
    std::string text = CLI::FailureMessage::simple(a, e);
    const std::size_t colon = text.find(": ");
    if (colon != std::string::npos && colon > 0 && text.compare(colon + 2, colon, text, 0, colon) == 0)
      text.erase(0, colon + 2);
    return text;
  });
  app.require_subcommand(0, 1);
  std::function<tecm::Status()> run;
  tecm::cli::add_build_command(app, run, comm);
  if (!comm) {
    tecm::cli::add_gen_command(app, run);
    tecm::cli::add_check_command(app, run);
    tecm::cli::add_diff_command(app, run);
    tecm::cli::add_render_command(app, run);
    tecm::cli::add_path_command(app, run);
    tecm::cli::add_import_command(app, run);
    tecm::cli::add_batch_command(app, run);
  }
  for (CLI::App* sub : app.get_subcommands({})) sub->set_version_flag("-V,--version", kVersion);

  try {
    app.parse(static_cast<int>(argv2.size()), argv2.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    suggest_options(app, args);
    return 2;
  }
  if (!run) {
    std::cerr << app.help() << "\ntiled_ecm: no scene given\n";
    return 2;
  }
  // Out of memory, or an exception a library threw, is an error with its
  // message (exit 1), never an abort; outputs are written to temporaries
  // that unwinding removes.
  tecm::Status status;
  bool thrown = false;
  try {
    status = run();
  } catch (const std::bad_alloc&) {
    thrown = true;
    status =
        tecm::Status::io_error(fmt::format("out of memory (an allocation failed; resident memory peaked at {:.0f} MiB "
                                           "so far): free memory, raise the limit "
                                           "(ulimit -v), or build in smaller tiles (--tile)",
                                           tecm::peak_rss_mib()));
  } catch (const std::exception& e) {
    thrown = true;
    status = tecm::Status::internal(std::string("a bug: an unexpected exception (") + e.what() +
                                    "); please report it with the scene");
  }
  // An exception left this rank out of step with the others: it says why
  // and ends them all, as MPI's own errors do (no rank may wait forever).
  if (thrown && comm) {
    std::cerr << fmt::format("tiled_ecm_mpi: rank {}: error: {}\n", comm->rank(), status.message());
    comm->abort(status.exit_code());
  }
  // Every rank of a distributed build has the same status: rank 0 says it.
  if (!status.ok() && (!comm || comm->rank() == 0)) {
    std::fflush(stdout);
    const std::string where = status.where_string();
    std::cerr << (where.empty() ? std::string(program) : where) << ": error: " << status.message() << "\n";
  }
  return status.exit_code();
}

}  // namespace tecm::cli
