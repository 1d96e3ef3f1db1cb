// The roboplace command line: one CLI11 app whose subcommands each live in their own file
// (options struct, setup, run). The REPL feeds its lines to the same app, so both share one
// grammar. Exit codes scripts can trust: 0 success, 1 an expected negative outcome (no feasible
// placement, a failed check, unreachable pose), 2 bad input or usage.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace roboplace::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitNegative = 1;
inline constexpr int kExitBadInput = 2;

/// Where a command writes: stdout/stderr for the CLI, the REPL's streams in a session.
struct Io {
  std::ostream* out = nullptr;
  std::ostream* err = nullptr;
  bool err_is_terminal = false;  ///< Progress is drawn only on a terminal.
};

/// A subcommand's run step; returns the exit code. Set by each Setup*Command.
using CommandRunner = std::function<int(const Io&)>;

/// Registers every subcommand on `app`; the chosen one stores its runner in *runner.
void SetupCommands(CLI::App& app, CommandRunner* runner);

void SetupRobotCommand(CLI::App& app, CommandRunner* runner);
void SetupPlanCommands(CLI::App& app, CommandRunner* runner);  ///< plan, evaluate, check, report

/// Runs the CLI on argv; prints errors as a chain of nested causes; returns the exit code.
int RunCli(int argc, const char* const* argv, const Io& io);

/// Prints an exception and its nested causes, one "  caused by: ..." line each.
void PrintErrorChain(std::ostream& err, const std::exception& e);

}  // namespace roboplace::app
