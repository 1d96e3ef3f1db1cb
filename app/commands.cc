#include "cli.h"
#include "cmd_export.h"
#include "cmd_sweep.h"
#include "repl.h"

namespace roboplace::app {

void SetupCommands(CLI::App& app, CommandRunner* runner) {
  SetupRobotCommand(app, runner);
  SetupPlanCommands(app, runner);
  SetupReplCommand(app, runner);
  SetupSweepCommands(app, runner);
  SetupExportCommand(app, runner);
}

}  // namespace roboplace::app
