// The REPL session's internals (private to app/repl/): the state of a session (the scene with
// its undo and redo stacks, the current plan), the values a command line sets, the errors a
// command throws, and ReplSession::Impl, whose members are defined by concept: the command tree
// and dispatch (command_tree.cc), the state and undo (session.cc), the scene commands
// (scene_commands.cc, edit_commands.cc), planning (planning_commands.cc), help (help.cc) and
// completion (completion.cc).
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <exception>
#include <functional>
#include <map>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "commands/cmd_export.h"
#include "commands/plan_options.h"
#include "repl/repl.h"
#include "roboplace/core/pose.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::app {

using planner::PlanResult;
using planner::Scene;
using planner::SceneRobot;
using planner::Trajectory;

// Bad input from the user: the command did nothing; exit code 2.
struct BadInput : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// An error from below a command (a file, the planner), named after the command; `cause` keeps
// the original with its nested causes for the printed chain.
struct CommandFailure : std::runtime_error {
  CommandFailure(const std::string& command, const std::exception& e)
      : std::runtime_error(command + ": " + e.what()), cause(std::current_exception()) {}
  std::exception_ptr cause;
};

constexpr size_t kMaxUndo = 200;

// Every value a command line can set, reset before each parse so that nothing typed on one line
// leaks into the next (CLI11 leaves unset options' variables alone).
struct CommandArgs {
  ExportTargets export_targets;
  std::string path;
  std::string name;
  std::string property;
  std::vector<std::string> values;
  std::vector<std::string> entry;
  std::vector<std::string> target;
  std::string new_name;
  std::vector<std::string> words;
  PlanCliOptions plan;
  bool no_verify = false;
};

// What the words after a command complete to.
enum class ArgKind { kNone, kFile, kRobot, kTrajectory, kCommand, kRobotProperty };

struct SceneState {
  Scene scene;
  long revision = 0;
  std::string edit;  // The command that produced this state.
};

struct PlanState {
  Scene scene;  // The scene as planned (with the plan options applied).
  PlanResult result;
  long revision = 0;  // Revision of the session's scene it was planned for.
  std::string command;
  std::vector<std::string> edits;  // The scene's edits since it was loaded, oldest first.
};

/// Fixed-point text that never shows "-0.00" for a value that rounds to zero.
std::string Fixed(double value, int digits);
std::string Vec3(const Vector3& v, int digits = 4);
std::string Join(const std::vector<std::string>& words, const std::string& separator = " ");
std::string PoseText(const Isometry3& X);
std::string BoundsText(const planner::Bounds& b);
std::string PostureText(const planner::PostureChoice& posture);
/// A word for the line as the user would retype it (quoted when needed).
std::string QuoteWord(const std::string& word);
/// The numbers `names` from words (split further at commas); throws BadInput naming `what`.
std::vector<double> Numbers(const std::vector<std::string>& words, const std::string& what,
                            const std::vector<std::string>& names);

class ReplSession::Impl {
 public:
  Impl(const Io& io, const ReplOptions& options) : io_(io), options_(options) { BuildCommands(); }

  int Execute(const std::string& line, int line_number);
  int LoadScene(const std::string& path);
  int LoadReported(const std::string& path);
  Completion Complete(const std::string& text) const;

  bool quit_requested_ = false;
  bool interactive_ = false;
  std::atomic<bool> cancel_{false};
  std::optional<SceneState> current_;

 private:
  CLI::App* Add(CLI::App* parent, const std::string& name, const std::string& description,
                std::function<int()> handler, std::vector<ArgKind> args = {});
  void BuildCommands();
  CLI::App* FindChild(const CLI::App* parent, const std::string& name) const;
  std::vector<std::string> ChildNames(const CLI::App* parent, bool with_aliases) const;
  std::string CommandPath(const CLI::App* command) const;
  int Dispatch(const std::vector<std::string>& words);
  std::string SuggestOption(const CLI::App* command, const std::vector<std::string>& words,
                            size_t first) const;
  void PrintError(const std::exception& e, int line_number, int depth = 0);

  const SceneState& RequireScene(const std::string& what) const;
  int RequireRobot(const Scene& scene, const std::string& name, const std::string& what) const;
  int RequireTrajectory(const Scene& scene, const std::string& name, const std::string& what) const;
  bool PlanFresh() const { return plan_ && current_ && plan_->revision == current_->revision; }
  int ApplyEdit(const std::string& what, const std::function<std::string(Scene*)>& edit);
  std::string EditText() const;
  std::vector<std::string> EditsSinceLoad() const;

  int RunLoad();
  int RunSave();
  int RunShowScene();
  int RunShowPlan();
  int RunShowRobot();
  int RunShowTrajectory();
  int RunSetWeights();
  int RunSetPatient();
  int RunSetRobot();
  int RunTrajAdd();
  int RunTrajRemove();
  int RunTrajEdit();
  int RunPlan();
  int RunEvaluate();
  int RunCheck();
  int RunReport();
  int RunExport();
  int RunUndo();
  int RunRedo();
  int RunHelp();
  void PrintCommandList() const;

  std::ostream& out() const { return *io_.out; }

  Io io_;
  ReplOptions options_;
  CLI::App app_{"roboplace interactive planner", ""};
  CommandArgs args_;
  std::map<const CLI::App*, std::function<int()>> handlers_;
  std::map<const CLI::App*, std::vector<CLI::App*>> children_;
  std::map<const CLI::App*, std::vector<ArgKind>> arg_kinds_;
  std::vector<std::string> current_words_;  // The line being run, for edit descriptions.

  std::vector<SceneState> undo_;
  std::vector<SceneState> redo_;
  long next_revision_ = 1;
  std::optional<PlanState> plan_;
};

}  // namespace roboplace::app
