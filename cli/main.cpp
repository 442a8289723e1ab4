// The geotrace command-line program: one subcommand per file of cli/ (info, eval, trace, expmap,
// render), dispatched here.
//
// Exit codes: 0 success; 1 bad input (unreadable or malformed mesh, non-manifold topology, bad
// seed or value); 2 usage error, whatever CLI11 rejects while parsing (unknown command or option,
// missing argument, a value of the wrong type or outside the option's set or range, such as
// --threads 0). Every error is one line on stderr.
#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "command.h"
#include "geotrace/mesh/errors.h"
#include "geotrace/mesh/format.h"
#include "mpi_job.h"
#include "options.h"

namespace {

using namespace geotrace::cli;

// An error found while parsing: every rank parses the same arguments, so under MPI rank 0
// alone reports it.
int report_parse(const char* kind, const std::string& message, int code) {
  return mpi::is_root() ? report(kind, message, code) : code;
}

// A parse error's report. CLI11 reports an unknown command as a missing one: name it.
int report_parse_error(const CLI::App& app, const CLI::ParseError& e, int argc, char** argv) {
  if (argc > 1 && argv[1][0] != '-') {
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known |= sub->get_name() == argv[1];
    }
    if (!known)
      return report_parse("usage error",
                          "unknown command " + geotrace::quoted(argv[1]) + " (expected " + names + ")",
                          exit_usage_error);
  }
  return report_parse("usage error", std::string(e.what()) + " (see geotrace --help)", exit_usage_error);
}

// Runs the command; every error becomes its one-line report and exit code (under MPI, agreed on
// by every rank: mpi_job.h).
int run(const Command& command) {
  try {
    command.run();
    std::cout.flush();
    if (!std::cout) return mpi::exit_after_error("error", "cannot write to standard output", exit_input_error);
  } catch (const mpi::StartRefused& e) {
    return e.code;
  } catch (const geotrace::OptionError& e) {
    return mpi::exit_after_error(
        "error", with_flags(e, [&](const std::string& option) { return command.flag(option); }), exit_input_error);
  } catch (const geotrace::Error& e) {
    return mpi::exit_after_error("error", e.what(), exit_input_error);
  } catch (const std::exception& e) {
    return mpi::exit_after_error("internal error", e.what(), exit_input_error);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const mpi::Session mpi_session(argc, argv);
  CLI::App app{"geotrace: geodesics from a point in any direction on triangle meshes"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all", "Help for every command");
  std::vector<std::pair<CLI::App*, std::unique_ptr<Command>>> commands;
  for (auto make : {make_info_command, make_eval_command, make_trace_command, make_expmap_command, make_render_command}) {
    std::unique_ptr<Command> command = make();
    CLI::App* sub = &command->add_to(app);
    commands.emplace_back(sub, std::move(command));
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return mpi::is_root() ? app.exit(e) : 0;
  } catch (const CLI::CallForAllHelp& e) {
    return mpi::is_root() ? app.exit(e) : 0;
  } catch (const CLI::ParseError& e) {
    return report_parse_error(app, e, argc, argv);
  }
  for (const auto& [sub, command] : commands) {
    if (!sub->parsed()) continue;
    if (const std::string problem = command->usage_problem(); !problem.empty())
      return report_parse("usage error", problem + " (see geotrace " + sub->get_name() + " --help)", exit_usage_error);
    // Under MPI, trace shares its batch among the ranks; every other command runs on rank 0.
    mpi::set_sharing(sub->get_name() == "trace");
    if (!mpi::sharing() && !mpi::is_root()) return 0;
    return run(*command);
  }
  return 0;
}
