// The REPL's help: the command list and one command's usage.
#include <fmt/format.h>

#include <string>
#include <utility>
#include <vector>

#include "repl/session.h"

namespace roboplace::app {

void ReplSession::Impl::PrintCommandList() const {
  std::ostream& o = out();
  o << "commands (help COMMAND for details; Tab completes; Ctrl-D quits):\n";
  const std::vector<std::pair<std::string, std::string>> lines = {
      {"load FILE", "load a scene"},
      {"save FILE", "write the scene as YAML"},
      {"show [scene|plan|robot NAME|trajectory NAME]", "print the state"},
      {"set weights K1 K2 K3", "weights of Q"},
      {"set patient X Y Z ROLL PITCH YAW", "patient pose in the world (m, deg)"},
      {"set robot NAME base|start|posture|tool|bounds|role ...", "change a robot"},
      {"traj add NAME EX EY EZ TX TY TZ", "add a trajectory (patient frame, m)"},
      {"traj remove NAME", "remove a trajectory"},
      {"traj edit NAME [--entry X Y Z] [--target X Y Z] [--name NEW]", "change a trajectory"},
      {"plan [--solver S] [--starts N] [--seed N] [--weights K1,K2,K3] [--threads N|auto]",
       "plan the placement"},
      {"evaluate X1 Y1 X2 Y2 A1 A2", "Q of a placement of your own, verified"},
      {"check", "verify the plan (full-link clearance)"},
      {"report FILE", "write the HTML report of the plan"},
      {"export [--urdf FILE] [--joints DIR] [--floor FILE]", "cell URDF, joint paths, floor sheet"},
      {"undo, redo", "step through scene changes"},
      {"help [COMMAND]", "this list, or one command"},
      {"quit, exit", "end the session"},
  };
  for (const auto& [usage, description] : lines) {
    if (usage.size() <= 40) {
      o << fmt::format("  {:<40} {}\n", usage, description);
    } else {
      o << fmt::format("  {}\n  {:<40} {}\n", usage, "", description);
    }
  }
}

int ReplSession::Impl::RunHelp() {
  if (args_.words.empty()) {
    PrintCommandList();
    return kExitOk;
  }
  const CLI::App* command = &app_;
  for (const std::string& word : args_.words) {
    const CLI::App* child = FindChild(command, word);
    if (child == nullptr) {
      const std::string where = command == &app_ ? "" : CommandPath(command) + ": ";
      throw BadInput(fmt::format("help: {}unknown command '{}'{}", where, word,
                                 DidYouMean(word, ChildNames(command, true))));
    }
    command = child;
  }
  const CLI::App* parent = command->get_parent();
  out() << command->help(parent == &app_ || parent == nullptr ? "" : CommandPath(parent));
  return kExitOk;
}

}  // namespace roboplace::app
