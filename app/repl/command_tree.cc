// The REPL's command tree (one CLI11 app built once) and running a line through it: the
// command words walked first for "did you mean", then CLI11's parse, the handler, and errors
// printed as a chain.
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <exception>
#include <string>
#include <vector>

#include "repl/session.h"

namespace roboplace::app {

CLI::App* ReplSession::Impl::Add(CLI::App* parent, const std::string& name,
                                 const std::string& description, std::function<int()> handler,
                                 std::vector<ArgKind> args) {
  CLI::App* command = parent->add_subcommand(name, description);
  // One (sub)command per line: a sibling's name later on the line is a value, not a command.
  command->require_subcommand(0, 1);
  children_[parent].push_back(command);
  if (handler) handlers_[command] = std::move(handler);
  arg_kinds_[command] = std::move(args);
  return command;
}

void ReplSession::Impl::BuildCommands() {
  app_.require_subcommand(1, 1);
  app_.allow_extras();  // Inherited by the commands added below.
  CLI::App* root = &app_;

  CLI::App* load = Add(root, "load", "Load a scene file (undo restores the previous scene)",
                       [this] { return RunLoad(); }, {ArgKind::kFile});
  load->add_option("scene", args_.path, "Scene YAML file")->required()->type_name("FILE");

  CLI::App* save = Add(root, "save", "Write the scene as YAML (atomically: never a half file)",
                       [this] { return RunSave(); }, {ArgKind::kFile});
  save->add_option("file", args_.path, "Output YAML file")->required()->type_name("FILE");

  CLI::App* show = Add(root, "show", "Show the scene (default), the plan, a robot or a trajectory",
                       [this] { return RunShowScene(); });
  Add(show, "scene", "Robots, patient pose, trajectories, weights and options",
      [this] { return RunShowScene(); });
  Add(show, "plan", "The current plan, and whether the scene changed since (stale)",
      [this] { return RunShowPlan(); });
  CLI::App* show_robot = Add(show, "robot", "One robot: files, base, start, posture, bounds, L",
                             [this] { return RunShowRobot(); }, {ArgKind::kRobot});
  show_robot->add_option("name", args_.name, "Robot name")->required()->type_name("NAME");
  CLI::App* show_trajectory =
      Add(show, "trajectory", "One trajectory: entry, target (patient and world frame), results",
          [this] { return RunShowTrajectory(); }, {ArgKind::kTrajectory});
  show_trajectory->alias("traj");
  show_trajectory->add_option("name", args_.name, "Trajectory name")->required()->type_name("NAME");

  CLI::App* set = Add(root, "set", "Change the weights, the patient pose or a robot", nullptr);
  set->require_subcommand(1, 1);
  CLI::App* weights = Add(set, "weights", "Weights of Q = k1 sum(c) + k2 sum(phi) + k3 e",
                          [this] { return RunSetWeights(); });
  weights->add_option("k", args_.values, "K1 K2 K3 (or K1,K2,K3): finite, >= 0, not all zero")
      ->required()
      ->type_name("K1 K2 K3");
  CLI::App* patient =
      Add(set, "patient", "Patient frame in the world: X Y Z (m) ROLL PITCH YAW (deg, URDF rpy)",
          [this] { return RunSetPatient(); });
  patient->add_option("pose", args_.values, "X Y Z ROLL PITCH YAW")
      ->required()
      ->type_name("X Y Z ROLL PITCH YAW");
  CLI::App* robot =
      Add(set, "robot", "A robot's base, start, posture, tool, bounds or role",
          [this] { return RunSetRobot(); }, {ArgKind::kRobot, ArgKind::kRobotProperty});
  robot->add_option("name", args_.name, "Robot name")->required()->type_name("NAME");
  robot->add_option("property", args_.property, "base | start | posture | tool | bounds | role")
      ->required()
      ->type_name("PROPERTY");
  robot->add_option("values", args_.values, "The new value(s), as below")->type_name("VALUE...");
  robot->footer(
      "  set robot NAME base Z YAW         base height (m) and yaw (deg)\n"
      "  set robot NAME start X Y | none   initial guess of the base position (m)\n"
      "  set robot NAME posture auto | front/up/noflip   IK branch (any order of the words)\n"
      "  set robot NAME tool FILE | none   tool YAML (reloads the robot)\n"
      "  set robot NAME bounds XMIN XMAX YMIN YMAX | none   floor region of this base (m)\n"
      "  set robot NAME role guide | insert");

  CLI::App* traj =
      Add(root, "traj", "Add, remove or edit a trajectory (patient frame, metres)", nullptr);
  traj->require_subcommand(1, 1);
  CLI::App* traj_add =
      Add(traj, "add", "Add a trajectory: NAME EX EY EZ TX TY TZ", [this] { return RunTrajAdd(); });
  traj_add->add_option("name", args_.name, "New trajectory name")->required()->type_name("NAME");
  traj_add->add_option("points", args_.values, "Entry x y z, then target x y z (m, patient frame)")
      ->required()
      ->type_name("ENTRY3 TARGET3");
  CLI::App* traj_remove = Add(traj, "remove", "Remove a trajectory",
                              [this] { return RunTrajRemove(); }, {ArgKind::kTrajectory});
  traj_remove->add_option("name", args_.name, "Trajectory name")->required()->type_name("NAME");
  CLI::App* traj_edit = Add(traj, "edit", "Move a trajectory's entry or target, or rename it",
                            [this] { return RunTrajEdit(); }, {ArgKind::kTrajectory});
  traj_edit->add_option("name", args_.name, "Trajectory name")->required()->type_name("NAME");
  traj_edit->add_option("--entry", args_.entry, "New entry point X Y Z (m, patient frame)")
      ->expected(1, 3)
      ->type_name("X Y Z");
  traj_edit->add_option("--target", args_.target, "New target point X Y Z (m, patient frame)")
      ->expected(1, 3)
      ->type_name("X Y Z");
  traj_edit->add_option("--name", args_.new_name, "New name")->type_name("NEW");

  CLI::App* plan = Add(root, "plan", "Plan the placement (same options as `roboplace plan`)",
                       [this] { return RunPlan(); });
  AddPlanOptions(plan, &args_.plan);
  plan->footer(
      "  The options apply to this plan only; `set weights` changes the scene's weights.\n"
      "  Ctrl-C cancels a running plan and keeps the previous one.");

  CLI::App* evaluate =
      Add(root, "evaluate",
          "Q and its terms for a placement of your own, verified as a plan is: X1 Y1 X2 Y2 A1 A2",
          [this] { return RunEvaluate(); });
  evaluate
      ->add_option("placement", args_.values,
                   "Base x, y of each robot (m), then one roll per robot (deg)")
      ->required()
      ->type_name("X1 Y1 X2 Y2 A1 A2");
  evaluate->add_flag("--no-verify", args_.no_verify,
                     "Q and the poses only: skip the execution check and the robustness check");

  Add(root, "check", "Verify the plan: every trajectory executed with full-link clearance",
      [this] { return RunCheck(); });

  CLI::App* report = Add(root, "report", "Write the HTML report of the plan",
                         [this] { return RunReport(); }, {ArgKind::kFile});
  report->add_option("file", args_.path, "Output HTML file")->required()->type_name("FILE");

  AddExportOptions(Add(root, "export", "Write the plan's cell URDF, joint paths or floor sheet",
                       [this] { return RunExport(); }),
                   &args_.export_targets);

  Add(root, "undo", "Undo the last scene change", [this] { return RunUndo(); });
  Add(root, "redo", "Redo the last undone change", [this] { return RunRedo(); });
  CLI::App* help = Add(root, "help", "List the commands, or explain one: help COMMAND",
                       [this] { return RunHelp(); }, {ArgKind::kCommand});
  help->add_option("command", args_.words, "Command (and subcommand)")->type_name("COMMAND");
  Add(root, "quit", "End the session (also exit, Ctrl-D)", [this] {
    quit_requested_ = true;
    return kExitOk;
  });
  Add(root, "exit", "End the session", [this] {
    quit_requested_ = true;
    return kExitOk;
  });
}

CLI::App* ReplSession::Impl::FindChild(const CLI::App* parent, const std::string& name) const {
  const auto it = children_.find(parent);
  if (it == children_.end()) return nullptr;
  for (CLI::App* child : it->second) {
    if (child->check_name(name)) return child;
  }
  return nullptr;
}

std::vector<std::string> ReplSession::Impl::ChildNames(const CLI::App* parent,
                                                       bool with_aliases) const {
  std::vector<std::string> names;
  const auto it = children_.find(parent);
  if (it == children_.end()) return names;
  for (const CLI::App* child : it->second) {
    names.push_back(child->get_name());
    if (with_aliases) {
      for (const std::string& alias : child->get_aliases()) names.push_back(alias);
    }
  }
  return names;
}

std::string ReplSession::Impl::CommandPath(const CLI::App* command) const {
  std::vector<std::string> names;
  for (const CLI::App* c = command; c != nullptr && c != &app_; c = c->get_parent()) {
    names.insert(names.begin(), c->get_name());
  }
  return Join(names);
}

void ReplSession::Impl::PrintError(const std::exception& e, int line_number, int depth) {
  std::ostream& err = *io_.err;
  if (depth == 0) {
    io_.out->flush();
    const char* no_colour = std::getenv("NO_COLOR");
    const bool colour =
        interactive_ && io_.err_is_terminal && (no_colour == nullptr || *no_colour == '\0');
    const std::string label = colour ? "\033[1;31merror:\033[0m " : "error: ";
    err << (line_number > 0 ? fmt::format("line {}: ", line_number) : "") << label << e.what()
        << "\n";
  } else {
    err << "  caused by: " << e.what() << "\n";
  }
  try {
    if (const auto* failure = dynamic_cast<const CommandFailure*>(&e); failure != nullptr) {
      // The message already holds the original's; go on with what it wraps.
      try {
        std::rethrow_exception(failure->cause);
      } catch (const std::exception& original) {
        std::rethrow_if_nested(original);
      }
    } else {
      std::rethrow_if_nested(e);
    }
  } catch (const std::exception& cause) {
    PrintError(cause, line_number, depth + 1);
  } catch (...) {
    err << "  caused by: unknown error\n";
  }
}

std::string ReplSession::Impl::SuggestOption(const CLI::App* command,
                                             const std::vector<std::string>& words,
                                             size_t first) const {
  std::vector<std::string> option_names;
  for (const CLI::Option* option : command->get_options()) {
    for (const std::string& name : option->get_lnames()) option_names.push_back("--" + name);
  }
  for (size_t k = first; k < words.size(); ++k) {
    const std::string& word = words[k];
    if (word.rfind("--", 0) != 0) continue;
    const std::string name = word.substr(0, word.find('='));
    if (std::find(option_names.begin(), option_names.end(), name) != option_names.end()) continue;
    return DidYouMean(name, option_names);
  }
  return "";
}

int ReplSession::Impl::Dispatch(const std::vector<std::string>& words) {
  // Walk the command words ourselves first: an unknown one gets "did you mean", and we know
  // which command a parse error or --help belongs to.
  CLI::App* command = &app_;
  size_t used = 0;
  while (used < words.size() && children_.count(command) > 0) {
    const std::string& word = words[used];
    if (word == "-h" || word == "--help") break;
    CLI::App* child = FindChild(command, word);
    if (child == nullptr) {
      if (command == &app_) {
        if (word == "?") return Dispatch({"help"});
        throw BadInput(fmt::format("unknown command '{}'{} (help lists the commands)", word,
                                   DidYouMean(word, ChildNames(command, true))));
      }
      if (handlers_.count(command) > 0 && word.rfind('-', 0) == 0) break;
      throw BadInput(fmt::format(
          "{}: unknown subcommand '{}'{} (expected {})", CommandPath(command), word,
          DidYouMean(word, ChildNames(command, true)), Join(ChildNames(command, false), ", ")));
    }
    command = child;
    ++used;
  }
  if (command == &app_) {
    PrintCommandList();
    return kExitOk;
  }
  if (used == words.size() && handlers_.count(command) == 0) {
    throw BadInput(fmt::format("{}: missing subcommand (expected {})", CommandPath(command),
                               Join(ChildNames(command, false), ", ")));
  }

  // CLI11 takes the words reversed; "-.5" would read as an option, so give it its leading zero.
  std::vector<std::string> reversed(words.rbegin(), words.rend());
  for (std::string& word : reversed) {
    if (word.size() > 2 && word[0] == '-' && word[1] == '.' && std::isdigit(word[2])) {
      word.insert(1, "0");
    }
  }
  args_ = CommandArgs{};
  try {
    app_.parse(reversed);
    // Unexpected words are collected (allow_extras) rather than thrown, to name them in order.
    const std::vector<std::string> extras = app_.remaining(true);
    if (!extras.empty()) {
      throw BadInput(fmt::format("{}: unexpected {} '{}'{} (help {} shows the usage)",
                                 CommandPath(command), extras.size() > 1 ? "words" : "word",
                                 Join(extras), SuggestOption(command, words, used),
                                 CommandPath(command)));
    }
  } catch (const CLI::CallForHelp&) {
    const CLI::App* parent = command->get_parent();
    out() << command->help(parent == &app_ || parent == nullptr ? "" : CommandPath(parent));
    return kExitOk;
  } catch (const CLI::CallForAllHelp&) {
    out() << command->help("", CLI::AppFormatMode::All);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    throw BadInput(CommandPath(command) + ": " + e.what() + SuggestOption(command, words, used) +
                   " (help " + CommandPath(command) + " shows the usage)");
  }
  try {
    return handlers_.at(command)();
  } catch (const BadInput&) {
    throw;
  } catch (const std::exception& e) {
    const std::string path = CommandPath(command);
    if (std::string(e.what()).rfind(path + ":", 0) == 0) throw;
    throw CommandFailure(path, e);
  }
}

int ReplSession::Impl::Execute(const std::string& line, int line_number) {
  try {
    const size_t first = line.find_first_not_of(" \t\r\n");
    if (first == std::string::npos) return kExitOk;
    if (options_.echo) {
      const size_t last = line.find_last_not_of(" \t\r\n");
      out() << "> " << line.substr(first, last - first + 1) << "\n";
    }
    current_words_ = SplitLine(line);
    if (current_words_.empty()) return kExitOk;
    const int status = Dispatch(current_words_);
    out().flush();
    return status;
  } catch (const BadInput& e) {
    PrintError(e, line_number);
  } catch (const LineSyntaxError& e) {
    PrintError(e, line_number);
  } catch (const std::exception& e) {
    // Files that do not exist, scenes that do not load, values the planner refuses: all come
    // from what was typed, so they count as bad input.
    PrintError(e, line_number);
  } catch (...) {
    io_.out->flush();
    *io_.err << (line_number > 0 ? fmt::format("line {}: ", line_number) : "")
             << "error: unknown error\n";
  }
  return kExitBadInput;
}

}  // namespace roboplace::app
