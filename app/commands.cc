#include "cli.h"
#include "commands/cmd_export.h"
#include "commands/cmd_sweep.h"
#include "repl/repl.h"

namespace roboplace::app {

void SetupCommands(CLI::App& app, CommandRunner* runner) {
  SetupRobotCommand(app, runner);
  SetupPlanCommands(app, runner);
  SetupReplCommand(app, runner);
  SetupSweepCommands(app, runner);
  SetupExportCommand(app, runner);
}

}  // namespace roboplace::app
