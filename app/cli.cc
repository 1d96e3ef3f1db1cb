#include "cli.h"

#include <exception>
#include <iostream>
#include <string>

#include "repl/repl.h"

namespace roboplace::app {

namespace {

// The causes nested in e, one "caused by" line each; a cause whose text the lines above already
// hold (a message that quotes its cause) is not repeated.
void PrintCauses(std::ostream& err, const std::exception& e, std::string* printed) {
  try {
    std::rethrow_if_nested(e);
  } catch (const std::exception& cause) {
    const std::string what = cause.what();
    if (printed->find(what) == std::string::npos) {
      err << "  caused by: " << what << "\n";
      *printed += "\n" + what;
    }
    PrintCauses(err, cause, printed);
  } catch (...) {
    err << "  caused by: unknown error\n";
  }
}

}  // namespace

void PrintErrorChain(std::ostream& err, const std::exception& e) {
  std::string printed = e.what();
  err << "roboplace: error: " << printed << "\n";
  PrintCauses(err, e, &printed);
}

int RunCli(int argc, const char* const* argv, const Io& io) {
  CLI::App app{"roboplace: plans where to place collaborating robot arms around a patient",
               "roboplace"};
  app.set_version_flag("--version", std::string("roboplace ") + ROBOPLACE_VERSION);
  app.require_subcommand(0, 1);
  CommandRunner runner;
  SetupCommands(app, &runner);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    *io.out << app.help();
    return kExitOk;
  } catch (const CLI::CallForAllHelp& e) {
    *io.out << app.help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::CallForVersion& e) {
    *io.out << e.what() << "\n";
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    // Subcommand help is raised from the subcommand; CLI11 formats it through exit().
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) {
      app.exit(e, *io.out, *io.err);
      return kExitOk;
    }
    *io.err << "roboplace: " << e.what() << "\n";
    *io.err << "Run with --help for more information.\n";
    return kExitBadInput;
  }
  if (!runner) return RunRepl(ReplOptions{}, io);  // No subcommand: the interactive planner.
  try {
    return runner(io);
  } catch (const std::exception& e) {
    PrintErrorChain(*io.err, e);
    return kExitBadInput;
  }
}

}  // namespace roboplace::app
