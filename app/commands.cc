#include "cli.h"

namespace roboplace::app {

void SetupCommands(CLI::App& app, CommandRunner* runner) {
  SetupRobotCommand(app, runner);
  SetupPlanCommands(app, runner);
}

}  // namespace roboplace::app
