// The REPL's session: the command set (one CLI11 app built once), the scene with its undo and
// redo stacks, the current plan, and completion. The terminal and script loops are in
// repl_terminal.cc, the text helpers in repl_text.cc.
#include "repl.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "file_output.h"
#include "plan_commands.h"
#include "plan_options.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/verification.h"
#include "roboplace/planner/verify.h"

namespace roboplace::app {
namespace {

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

// Fixed-point text that never shows "-0.00" for a value that rounds to zero.
std::string Fixed(double value, int digits) {
  std::string text = fmt::format("{:.{}f}", value, digits);
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string Vec3(const Vector3& v, int digits = 4) {
  return "[" + Fixed(v.x(), digits) + ", " + Fixed(v.y(), digits) + ", " + Fixed(v.z(), digits) +
         "]";
}

std::string Join(const std::vector<std::string>& words, const std::string& separator = " ") {
  std::string text;
  for (size_t i = 0; i < words.size(); ++i) text += (i > 0 ? separator : "") + words[i];
  return text;
}

std::string PoseText(const Isometry3& X) {
  const Vector3 rpy = RpyFromRotation(X.linear()) * (180.0 / kPi);
  return fmt::format("xyz {} m, rpy {} deg", Vec3(X.translation()), Vec3(rpy, 2));
}

std::string BoundsText(const planner::Bounds& b) {
  return fmt::format("x [{:.3f}, {:.3f}] m, y [{:.3f}, {:.3f}] m", b.x_min, b.x_max, b.y_min,
                     b.y_max);
}

std::string PostureText(const planner::PostureChoice& posture) {
  return posture.automatic ? "auto" : ToString(posture.branch);
}

// A word for the line as the user would retype it (quoted when needed).
std::string QuoteWord(const std::string& word) {
  if (!word.empty() && word.find_first_of(" \t'\"\\#") == std::string::npos) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::vector<double> Numbers(const std::vector<std::string>& words, const std::string& what,
                            const std::vector<std::string>& names) {
  const std::vector<std::string> parts = SplitNumberWords(words);
  if (parts.size() != names.size()) {
    throw BadInput(fmt::format("{}: expected {} numbers ({}), got {}", what, names.size(),
                               Join(names), parts.size()));
  }
  std::vector<double> values;
  for (size_t i = 0; i < parts.size(); ++i) {
    values.push_back(ParseFiniteNumber(parts[i], what + ": " + names[i]));
  }
  return values;
}

// The cancel flag of the running plan, read by the SIGINT handler installed while planning.
std::atomic<bool>* g_plan_cancel = nullptr;

extern "C" void OnSigintWhilePlanning(int) {
  if (std::atomic<bool>* flag = g_plan_cancel) flag->store(true);
}

// Installs the planning SIGINT handler for its lifetime (no SA_RESTART: blocking calls return).
class ScopedPlanSigint {
 public:
  explicit ScopedPlanSigint(std::atomic<bool>* cancel) {
    g_plan_cancel = cancel;
    struct sigaction action {};
    action.sa_handler = OnSigintWhilePlanning;
    sigemptyset(&action.sa_mask);
    action.sa_flags = 0;
    sigaction(SIGINT, &action, &previous_);
  }
  ~ScopedPlanSigint() {
    sigaction(SIGINT, &previous_, nullptr);
    g_plan_cancel = nullptr;
  }
  ScopedPlanSigint(const ScopedPlanSigint&) = delete;
  ScopedPlanSigint& operator=(const ScopedPlanSigint&) = delete;

 private:
  struct sigaction previous_ {};
};

// Splits the text before the cursor into complete words and the partial last word (raw as typed
// and unescaped). An open quote is closed for the purpose.
void SplitForCompletion(const std::string& text, std::vector<std::string>* words,
                        std::string* partial_raw, std::string* partial) {
  size_t start = 0;
  char quote = 0;
  bool in_word = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == quote)
        quote = 0;
      else if (c == '\\' && quote == '"')
        ++i;
      continue;
    }
    if (c == ' ' || c == '\t') {
      in_word = false;
      continue;
    }
    if (!in_word) {
      start = i;
      in_word = true;
    }
    if (c == '\'' || c == '"') quote = c;
    if (c == '\\') ++i;
  }
  *partial_raw = in_word ? text.substr(start) : "";
  const std::string complete = in_word ? text.substr(0, start) : text;
  try {
    *words = SplitLine(complete);
  } catch (const LineSyntaxError&) {
    *words = {};
  }
  partial->clear();
  if (!partial_raw->empty()) {
    std::string raw = *partial_raw;
    if (quote != 0) raw += quote;
    if (!raw.empty() && raw.back() == '\\') raw.pop_back();
    try {
      const std::vector<std::string> split = SplitLine(raw);
      *partial = split.empty() ? "" : split.front();
    } catch (const LineSyntaxError&) {
      *partial = *partial_raw;
    }
  }
}

}  // namespace

std::string DefaultScenePath() {
  // Installed: the data beside the binary (PREFIX/bin/roboplace, PREFIX/share/roboplace); built
  // in a tree: the source tree's data/.
  std::error_code error;
  const std::filesystem::path executable = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    const std::filesystem::path installed = executable.parent_path().parent_path() / "share" /
                                            "roboplace" / "scenes" / "phantom_dual_kr6.yaml";
    if (std::filesystem::exists(installed, error)) return installed.string();
  }
  return std::string(ROBOPLACE_DATA_DIR) + "/scenes/phantom_dual_kr6.yaml";
}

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

const SceneState& ReplSession::Impl::RequireScene(const std::string& what) const {
  if (!current_) {
    throw BadInput(what + ": no scene loaded; load SCENE first (e.g. load " + DefaultScenePath() +
                   ")");
  }
  return *current_;
}

int ReplSession::Impl::RequireRobot(const Scene& scene, const std::string& name,
                                    const std::string& what) const {
  const int r = scene.FindRobot(name);
  if (r >= 0) return r;
  std::vector<std::string> names;
  for (const SceneRobot& robot : scene.robots) names.push_back(robot.name);
  throw BadInput(fmt::format("{}: no robot '{}'{} (robots: {})", what, name,
                             DidYouMean(name, names), Join(names, ", ")));
}

int ReplSession::Impl::RequireTrajectory(const Scene& scene, const std::string& name,
                                         const std::string& what) const {
  const int i = scene.FindTrajectory(name);
  if (i >= 0) return i;
  std::vector<std::string> names;
  for (const Trajectory& t : scene.trajectories) names.push_back(t.name);
  throw BadInput(fmt::format("{}: no trajectory '{}'{} (trajectories: {})", what, name,
                             DidYouMean(name, names), Join(names, ", ")));
}

std::string ReplSession::Impl::EditText() const {
  std::vector<std::string> quoted;
  for (const std::string& word : current_words_) quoted.push_back(QuoteWord(word));
  return Join(quoted);
}

std::vector<std::string> ReplSession::Impl::EditsSinceLoad() const {
  std::vector<std::string> edits;
  auto loaded = [](const SceneState& state) { return state.edit.rfind("load ", 0) == 0; };
  if (!current_ || loaded(*current_)) return edits;
  edits.push_back(current_->edit);
  bool found = false;
  for (auto it = undo_.rbegin(); it != undo_.rend() && !found; ++it) {
    found = loaded(*it);
    if (!found) edits.push_back(it->edit);
  }
  if (!found) edits.push_back("...");  // The load is older than the undo history keeps.
  std::reverse(edits.begin(), edits.end());
  return edits;
}

int ReplSession::Impl::ApplyEdit(const std::string& what,
                                 const std::function<std::string(Scene*)>& edit) {
  const SceneState& state = RequireScene(what);
  Scene next = state.scene;
  const std::string confirmation = edit(&next);
  try {
    planner::ValidateScene(next);
  } catch (const std::exception&) {
    std::throw_with_nested(BadInput(what + ": rejected, the scene is unchanged"));
  }
  const bool was_fresh = PlanFresh();
  undo_.push_back(std::move(*current_));
  if (undo_.size() > kMaxUndo) undo_.erase(undo_.begin());
  redo_.clear();
  current_ = SceneState{std::move(next), next_revision_++, EditText()};
  out() << confirmation << "\n";
  if (was_fresh) out() << "the plan is now stale: plan again (or undo)\n";
  return kExitOk;
}

int ReplSession::Impl::LoadScene(const std::string& path) {
  const std::string file = ExpandHome(path);
  Scene scene = planner::LoadScene(file);
  std::vector<std::string> robots, trajectories;
  for (const SceneRobot& robot : scene.robots) {
    robots.push_back(fmt::format("{} ({})", robot.name, planner::ToString(robot.role)));
  }
  for (const Trajectory& t : scene.trajectories) trajectories.push_back(t.name);
  out() << fmt::format("loaded scene '{}' from {}: robots {}; trajectories {}\n", scene.name, file,
                       Join(robots, ", "), Join(trajectories, ", "));
  if (current_) {
    undo_.push_back(std::move(*current_));
    if (undo_.size() > kMaxUndo) undo_.erase(undo_.begin());
    redo_.clear();
  }
  current_ = SceneState{std::move(scene), next_revision_++,
                        current_words_.empty() ? "load " + QuoteWord(path) : EditText()};
  if (plan_) out() << "the plan is now stale: plan again (or undo)\n";
  return kExitOk;
}

int ReplSession::Impl::RunLoad() { return LoadScene(args_.path); }

int ReplSession::Impl::LoadReported(const std::string& path) {
  current_words_ = {"load", path};
  try {
    return LoadScene(path);
  } catch (const std::exception& e) {
    PrintError(e, 0);
  } catch (...) {
    *io_.err << "error: unknown error\n";
  }
  return kExitBadInput;
}

int ReplSession::Impl::RunSave() {
  const Scene& scene = RequireScene("save").scene;
  const std::string file = ExpandHome(args_.path);
  std::vector<std::string> inputs;
  for (const SceneRobot& robot : scene.robots) {
    inputs.push_back(robot.urdf_path);
    if (!robot.tool_path.empty()) inputs.push_back(robot.tool_path);
  }
  RefuseOverwritingInput(file, inputs);
  WriteFileAtomically(file, planner::SceneToYaml(scene, file));
  out() << "saved the scene to " << file << "\n";
  return kExitOk;
}

int ReplSession::Impl::RunShowScene() {
  const SceneState& state = RequireScene("show scene");
  const Scene& s = state.scene;
  std::ostream& o = out();
  o << fmt::format("scene '{}'{}\n", s.name, s.source.empty() ? "" : " from " + s.source);
  o << "patient X_WP: " << PoseText(s.X_WP) << "\n";
  o << fmt::format("weights: k1 {}, k2 {}, k3 {} (k_clearance {}, clearance margin {} m)\n",
                   s.weights.k1, s.weights.k2, s.weights.k3, s.weights.k_clearance,
                   s.weights.clearance_margin);
  o << fmt::format("options: solver {}, starts {}, seed {}, roll {}, threads {}",
                   planner::ToString(s.options.solver), s.options.starts, s.options.seed,
                   planner::ToString(s.options.roll),
                   s.options.threads == 0 ? "auto" : std::to_string(s.options.threads));
  if (s.options.planning_joint_margin) {
    o << fmt::format(", planning joint margin {:.1f} deg (the check asks {:.1f})",
                     RadToDeg(*s.options.planning_joint_margin),
                     RadToDeg(s.verification.joint_margin));
  }
  o << "\n";
  o << "floor bounds: " << BoundsText(s.bounds) << "\n";
  o << fmt::format("robots ({}):\n", s.robots.size());
  for (const SceneRobot& r : s.robots) {
    o << fmt::format(
        "  {:<12} {:<6} base z {:.4f} m yaw {:.2f} deg, start {}, posture {}, L {:.4f} m\n", r.name,
        planner::ToString(r.role), r.base_z, RadToDeg(r.base_yaw),
        r.start ? fmt::format("({:.4f}, {:.4f})", r.start->x(), r.start->y()) : std::string("none"),
        PostureText(r.posture), r.characteristic_length);
  }
  o << fmt::format("trajectories ({}, patient frame, m):\n", s.trajectories.size());
  for (const Trajectory& t : s.trajectories) {
    o << fmt::format("  {:<12} entry {} target {} length {:.4f}\n", t.name, Vec3(t.p_PE),
                     Vec3(t.p_PG), (t.p_PG - t.p_PE).norm());
  }
  if (!plan_) {
    o << "plan: none (plan computes one)\n";
  } else if (PlanFresh()) {
    o << fmt::format("plan: up to date, {}\n", planner::ToString(plan_->result.status));
  } else {
    o << "plan: STALE (the scene changed since; plan again)\n";
  }
  o << fmt::format("undo: {} step(s), redo: {} step(s)\n", undo_.size(), redo_.size());
  return kExitOk;
}

int ReplSession::Impl::RunShowPlan() {
  if (!plan_) throw BadInput("show plan: no plan yet; run plan");
  std::ostream& o = out();
  if (PlanFresh()) {
    o << fmt::format("plan: up to date (from: {})\n", plan_->command);
  } else {
    o << fmt::format(
        "plan: STALE, the scene changed since it was computed (last change: {}); "
        "plan again, or undo\n",
        current_ ? current_->edit : std::string("none"));
  }
  PlanResult shown = plan_->result;
  if (options_.hide_times) shown.solver.seconds = 0.0;
  PrintPlanSummary(plan_->scene, shown, o);
  return kExitOk;
}

int ReplSession::Impl::RunShowRobot() {
  const Scene& s = RequireScene("show robot").scene;
  const int index = RequireRobot(s, args_.name, "show robot");
  const SceneRobot& r = s.robots[index];
  std::ostream& o = out();
  o << fmt::format("robot '{}' ({})\n", r.name, planner::ToString(r.role));
  o << "  urdf: " << r.urdf_path << "\n";
  o << "  tool: " << (r.tool_path.empty() ? std::string("none") : r.tool_path) << "\n";
  if (r.robot) o << "  model: " << r.robot->name() << ", tool " << r.robot->tool().name << "\n";
  o << fmt::format("  base: z {:.4f} m, yaw {:.2f} deg\n", r.base_z, RadToDeg(r.base_yaw));
  o << "  start: "
    << (r.start ? fmt::format("({:.4f}, {:.4f}) m", r.start->x(), r.start->y())
                : std::string("none (chosen by the planner)"))
    << "\n";
  o << "  posture: " << PostureText(r.posture) << "\n";
  o << "  bounds: " << BoundsText(s.RobotBounds(index)) << (r.bounds ? "" : " (the scene's)")
    << "\n";
  o << fmt::format("  characteristic length L: {:.4f} m\n", r.characteristic_length);
  if (r.robot) {
    o << "  joint limits (deg):";
    for (const ChainJoint& joint : r.robot->joints()) {
      o << fmt::format(" [{:.1f}, {:.1f}]", RadToDeg(joint.limits.lower),
                       RadToDeg(joint.limits.upper));
    }
    o << "\n";
  }
  if (plan_) {
    const int planned = plan_->scene.FindRobot(r.name);
    const planner::Placement& p = plan_->result.placement;
    if (planned >= 0 && planned < static_cast<int>(p.base_xy.size())) {
      std::vector<std::string> rolls;
      for (double roll : p.roll[planned]) rolls.push_back(fmt::format("{:.2f}", RadToDeg(roll)));
      o << fmt::format("  plan{}: base ({:.4f}, {:.4f}) m, roll {} deg\n",
                       PlanFresh() ? "" : " (stale)", p.base_xy[planned].x(),
                       p.base_xy[planned].y(), Join(rolls, ", "));
    }
  }
  return kExitOk;
}

int ReplSession::Impl::RunShowTrajectory() {
  const Scene& s = RequireScene("show trajectory").scene;
  const int index = RequireTrajectory(s, args_.name, "show trajectory");
  const Trajectory& t = s.trajectories[index];
  std::ostream& o = out();
  const Vector3 p_WE = s.X_WP * t.p_PE, p_WG = s.X_WP * t.p_PG;
  const Vector3 d_W = (p_WG - p_WE).normalized();
  o << fmt::format("trajectory '{}'\n", t.name);
  o << fmt::format("  patient frame: entry {} target {} m\n", Vec3(t.p_PE), Vec3(t.p_PG));
  o << fmt::format("  world frame:   entry {} target {} m\n", Vec3(p_WE), Vec3(p_WG));
  o << fmt::format("  length {:.4f} m, direction (world) {}\n", (t.p_PG - t.p_PE).norm(),
                   Vec3(d_W));
  if (!plan_) return kExitOk;
  const std::string note = PlanFresh() ? "" : " (stale plan)";
  for (const planner::TrajectoryRecord& record : plan_->result.trajectories) {
    if (record.name != t.name) continue;
    o << fmt::format("  plan{}: {}, J5 distance {:.4f} m{}\n", note,
                     record.reachable ? "reachable" : "NOT reachable", record.j5_distance,
                     record.failure.empty() ? "" : ", " + record.failure);
  }
  if (plan_->result.verification) {
    for (const planner::TrajectoryCheck& check : plan_->result.verification->trajectories) {
      if (check.name != t.name) continue;
      o << fmt::format(
          "  check{}: {}{}, min clearance {:.4f} m ({} - {}), worst condition {:.2f}\n", note,
          check.ok ? "ok" : "FAILED: " + check.failure,
          check.detail.empty() ? "" : " (" + check.detail + ")", check.min_clearance.distance,
          check.min_clearance.body_a, check.min_clearance.body_b, check.worst_condition_number);
    }
  }
  return kExitOk;
}

int ReplSession::Impl::RunSetWeights() {
  const std::vector<std::string> parts = SplitNumberWords(args_.values);
  if (parts.size() != 3) {
    throw BadInput(fmt::format("set weights: expected 3 numbers (K1 K2 K3), got {}", parts.size()));
  }
  return ApplyEdit("set weights", [&](Scene* scene) {
    try {
      scene->weights = ParseWeights(Join(parts, ","), scene->weights, "set weights");
    } catch (const std::runtime_error& e) {
      throw BadInput(e.what());
    }
    return fmt::format("weights: k1 {}, k2 {}, k3 {}", scene->weights.k1, scene->weights.k2,
                       scene->weights.k3);
  });
}

int ReplSession::Impl::RunSetPatient() {
  const std::vector<double> v =
      Numbers(args_.values, "set patient", {"X", "Y", "Z", "ROLL", "PITCH", "YAW"});
  return ApplyEdit("set patient", [&](Scene* scene) {
    scene->X_WP = MakePose(Vector3(v[0], v[1], v[2]),
                           Vector3(DegToRad(v[3]), DegToRad(v[4]), DegToRad(v[5])));
    return "patient X_WP: " + PoseText(scene->X_WP);
  });
}

int ReplSession::Impl::RunSetRobot() {
  const std::string what = "set robot " + args_.name + " " + args_.property;
  const int r = RequireRobot(RequireScene("set robot").scene, args_.name, "set robot");
  const std::vector<std::string> properties = {"base", "start",  "posture",
                                               "tool", "bounds", "role"};
  const std::string& property = args_.property;
  if (std::find(properties.begin(), properties.end(), property) == properties.end()) {
    throw BadInput(fmt::format("set robot: unknown property '{}'{} (expected {})", property,
                               DidYouMean(property, properties), Join(properties, ", ")));
  }
  const std::vector<std::string>& values = args_.values;
  const bool none = values.size() == 1 && values[0] == "none";
  if (property == "base") {
    const std::vector<double> v = Numbers(values, what, {"Z", "YAW"});
    return ApplyEdit(what, [&](Scene* scene) {
      SceneRobot& robot = scene->robots[r];
      robot.base_z = v[0];
      robot.base_yaw = DegToRad(v[1]);
      return fmt::format("robot {}: base z {:.4f} m, yaw {:.2f} deg", robot.name, robot.base_z,
                         RadToDeg(robot.base_yaw));
    });
  }
  if (property == "start") {
    const std::optional<std::vector<double>> v =
        none ? std::nullopt : std::optional(Numbers(values, what, {"X", "Y"}));
    return ApplyEdit(what, [&](Scene* scene) {
      SceneRobot& robot = scene->robots[r];
      if (v) {
        robot.start = planner::Vector2((*v)[0], (*v)[1]);
      } else {
        robot.start.reset();
      }
      return fmt::format("robot {}: start {}", robot.name,
                         robot.start
                             ? fmt::format("({:.4f}, {:.4f}) m", robot.start->x(), robot.start->y())
                             : std::string("none"));
    });
  }
  if (property == "bounds") {
    const std::optional<std::vector<double>> v =
        none ? std::nullopt
             : std::optional(Numbers(values, what, {"XMIN", "XMAX", "YMIN", "YMAX"}));
    return ApplyEdit(what, [&](Scene* scene) {
      SceneRobot& robot = scene->robots[r];
      if (v) {
        robot.bounds = planner::Bounds{(*v)[0], (*v)[1], (*v)[2], (*v)[3]};
      } else {
        robot.bounds.reset();
      }
      return fmt::format("robot {}: bounds {}{}", robot.name, BoundsText(scene->RobotBounds(r)),
                         robot.bounds ? "" : " (the scene's)");
    });
  }
  if (values.size() != 1) {
    throw BadInput(fmt::format("{}: expected one value, got {}", what, values.size()));
  }
  if (property == "posture") {
    planner::PostureChoice posture;
    if (values[0] != "auto") {
      try {
        posture.branch = ParseIkBranch(values[0]);
      } catch (const std::exception&) {
        throw BadInput(fmt::format(
            "{}: expected 'auto' or shoulder/elbow/wrist words such as 'front/up/noflip' "
            "(front|back, up|down, flip|noflip), got '{}'",
            what, values[0]));
      }
      posture.automatic = false;
    }
    return ApplyEdit(what, [&](Scene* scene) {
      scene->robots[r].posture = posture;
      return fmt::format("robot {}: posture {}", scene->robots[r].name, PostureText(posture));
    });
  }
  if (property == "role") {
    if (values[0] != "guide" && values[0] != "insert") {
      throw BadInput(fmt::format("{}: expected 'guide' or 'insert', got '{}'", what, values[0]));
    }
    return ApplyEdit(what, [&](Scene* scene) {
      scene->robots[r].role =
          values[0] == "guide" ? planner::RobotRole::kGuide : planner::RobotRole::kInsert;
      return fmt::format("robot {}: role {}", scene->robots[r].name, values[0]);
    });
  }
  // tool FILE | none: the robot is reloaded with the new tool (its IK model and L change).
  std::string tool_path;
  if (!none) {
    std::error_code ec;
    tool_path = std::filesystem::absolute(ExpandHome(values[0]), ec).lexically_normal().string();
    if (!std::filesystem::is_regular_file(tool_path, ec)) {
      throw BadInput(fmt::format("{}: file not found: {}", what, values[0]));
    }
  }
  Scene with_tool = RequireScene(what).scene;
  try {
    planner::SetRobotTool(&with_tool, r, tool_path);
  } catch (const std::exception&) {
    std::throw_with_nested(BadInput(what + ": cannot load the robot with this tool"));
  }
  return ApplyEdit(what, [&](Scene* scene) {
    *scene = std::move(with_tool);
    const SceneRobot& robot = scene->robots[r];
    return fmt::format("robot {}: tool {} (L {:.4f} m)", robot.name,
                       tool_path.empty() ? std::string("none") : tool_path,
                       robot.characteristic_length);
  });
}

int ReplSession::Impl::RunTrajAdd() {
  const std::vector<double> v =
      Numbers(args_.values, "traj add " + args_.name, {"EX", "EY", "EZ", "TX", "TY", "TZ"});
  const Scene& current = RequireScene("traj add").scene;
  if (current.FindTrajectory(args_.name) >= 0) {
    throw BadInput(
        fmt::format("traj add: trajectory '{}' exists already (traj edit changes it)", args_.name));
  }
  return ApplyEdit("traj add " + args_.name, [&](Scene* scene) {
    Trajectory t;
    t.name = args_.name;
    t.p_PE = Vector3(v[0], v[1], v[2]);
    t.p_PG = Vector3(v[3], v[4], v[5]);
    scene->trajectories.push_back(t);
    return fmt::format(
        "added trajectory {}: entry {} target {} (patient frame, m), length {:.4f} m", t.name,
        Vec3(t.p_PE), Vec3(t.p_PG), (t.p_PG - t.p_PE).norm());
  });
}

int ReplSession::Impl::RunTrajRemove() {
  const int i = RequireTrajectory(RequireScene("traj remove").scene, args_.name, "traj remove");
  return ApplyEdit("traj remove " + args_.name, [&](Scene* scene) {
    scene->trajectories.erase(scene->trajectories.begin() + i);
    return fmt::format("removed trajectory {} ({} left)", args_.name, scene->trajectories.size());
  });
}

int ReplSession::Impl::RunTrajEdit() {
  const std::string what = "traj edit " + args_.name;
  const int i = RequireTrajectory(RequireScene("traj edit").scene, args_.name, "traj edit");
  if (args_.entry.empty() && args_.target.empty() && args_.new_name.empty()) {
    throw BadInput(what + ": nothing to change; give --entry X Y Z, --target X Y Z or --name NEW");
  }
  std::optional<Vector3> entry, target;
  if (!args_.entry.empty()) {
    const std::vector<double> v = Numbers(args_.entry, what + " --entry", {"X", "Y", "Z"});
    entry = Vector3(v[0], v[1], v[2]);
  }
  if (!args_.target.empty()) {
    const std::vector<double> v = Numbers(args_.target, what + " --target", {"X", "Y", "Z"});
    target = Vector3(v[0], v[1], v[2]);
  }
  if (!args_.new_name.empty() && args_.new_name != args_.name &&
      RequireScene(what).scene.FindTrajectory(args_.new_name) >= 0) {
    throw BadInput(fmt::format("{} --name: trajectory '{}' exists already", what, args_.new_name));
  }
  return ApplyEdit(what, [&](Scene* scene) {
    Trajectory& t = scene->trajectories[i];
    if (entry) t.p_PE = *entry;
    if (target) t.p_PG = *target;
    if (!args_.new_name.empty()) t.name = args_.new_name;
    return fmt::format("trajectory {}: entry {} target {} (patient frame, m), length {:.4f} m",
                       t.name, Vec3(t.p_PE), Vec3(t.p_PG), (t.p_PG - t.p_PE).norm());
  });
}

int ReplSession::Impl::RunPlan() {
  const SceneState& state = RequireScene("plan");
  Scene planned = state.scene;
  try {
    ApplyPlanOptions(args_.plan, &planned);
    planner::ValidateScene(planned);
  } catch (const std::exception& e) {
    throw BadInput(std::string("plan: ") + e.what());
  }
  cancel_.store(false);
  if (interactive_) *io_.err << "planning... (Ctrl-C cancels)\n";
  PlanResult result;
  {
    ScopedPlanSigint sigint(&cancel_);
    result = PlanAndVerify(planned, io_, &cancel_);
  }
  if (cancel_.load()) {
    cancel_.store(false);
    out() << "plan cancelled; " << (plan_ ? "the previous plan is kept" : "there is no plan")
          << "\n";
    return kExitNegative;
  }
  plan_ = PlanState{std::move(planned), std::move(result), state.revision, EditText(),
                    EditsSinceLoad()};
  PlanResult shown = plan_->result;
  if (options_.hide_times) shown.solver.seconds = 0.0;
  PrintPlanSummary(plan_->scene, shown, out());
  const bool verified = !shown.verification || shown.verification->all_pass();
  return shown.status == planner::PlanStatus::kFeasible && verified ? kExitOk : kExitNegative;
}

int ReplSession::Impl::RunEvaluate() {
  const Scene& scene = RequireScene("evaluate").scene;
  const std::vector<std::string> parts = SplitNumberWords(args_.values);
  std::vector<double> values;
  for (size_t k = 0; k < parts.size(); ++k) {
    values.push_back(ParseFiniteNumber(parts[k], fmt::format("evaluate: value {}", k + 1)));
  }
  planner::Placement placement;
  try {
    placement = ParsePlacement(scene, values, "evaluate");
  } catch (const std::exception& e) {
    throw BadInput(e.what());
  }
  PlanResult evaluation = EvaluatePlacement(scene, placement, !args_.no_verify);
  if (options_.hide_times) evaluation.solver.seconds = 0.0;
  PrintEvaluation(scene, evaluation, out());
  return evaluation.status == planner::PlanStatus::kFeasible ? kExitOk : kExitNegative;
}

int ReplSession::Impl::RunCheck() {
  const Scene& scene = RequireScene("check").scene;
  if (!plan_) throw BadInput("check: no plan to check; run plan first");
  planner::VerificationResult verification;
  if (PlanFresh()) {
    verification = plan_->result.verification ? *plan_->result.verification
                                              : planner::VerifyPlan(plan_->scene, plan_->result);
  } else {
    // The what-if the engineer wants after an edit: does the planned placement still work?
    const planner::Placement& placement = plan_->result.placement;
    bool fits = placement.base_xy.size() == scene.robots.size() &&
                placement.roll.size() == scene.robots.size();
    for (const std::vector<double>& roll : placement.roll) {
      fits = fits && (roll.size() == 1 || roll.size() == scene.trajectories.size());
    }
    if (!fits) {
      throw BadInput(
          "check: the plan no longer fits the scene (robots or per-trajectory rolls "
          "changed); plan again");
    }
    out() << "the scene changed since the plan: checking the planned placement on the current "
             "scene\n";
    const PlanResult evaluation = EvaluatePlacement(scene, placement, false);
    verification = planner::VerifyPlan(scene, evaluation);
  }
  PrintVerification(PlanFresh() ? plan_->scene : scene, verification, out());
  return verification.all_pass() ? kExitOk : kExitNegative;
}

int ReplSession::Impl::RunReport() {
  RequireScene("report");
  if (!plan_) throw BadInput("report: no plan to report; run plan first");
  if (!PlanFresh()) {
    throw BadInput("report: the plan is stale (the scene changed since); plan again, or undo");
  }
  const std::string file = ExpandHome(args_.path);
  std::vector<std::string> inputs;
  if (!plan_->scene.source.empty()) inputs.push_back(plan_->scene.source);
  for (const SceneRobot& robot : plan_->scene.robots) {
    inputs.push_back(robot.urdf_path);
    if (!robot.tool_path.empty()) inputs.push_back(robot.tool_path);
  }
  RefuseOverwritingInput(file, inputs);
  // The scene file's checksum is of the file as loaded: the report says what was changed since.
  std::string command = "repl: " + plan_->command;
  if (!plan_->edits.empty()) {
    command += "; the scene edited since it was loaded: " + Join(plan_->edits, "; ");
  }
  const std::string html = RenderPlanHtml(plan_->scene, plan_->result, command);
  WriteFileAtomically(file, html);
  out() << "wrote the report to " << file << "\n";
  return kExitOk;
}

int ReplSession::Impl::RunUndo() {
  if (undo_.empty()) throw BadInput("undo: nothing to undo");
  const bool was_fresh = PlanFresh();
  redo_.push_back(std::move(*current_));
  current_ = std::move(undo_.back());
  undo_.pop_back();
  out() << "undone: " << redo_.back().edit << "\n";
  if (plan_ && PlanFresh() && !was_fresh) out() << "the plan is up to date again\n";
  if (was_fresh) out() << "the plan is now stale: plan again (or redo)\n";
  return kExitOk;
}

int ReplSession::Impl::RunRedo() {
  if (redo_.empty()) throw BadInput("redo: nothing to redo");
  const bool was_fresh = PlanFresh();
  undo_.push_back(std::move(*current_));
  current_ = std::move(redo_.back());
  redo_.pop_back();
  out() << "redone: " << current_->edit << "\n";
  if (plan_ && PlanFresh() && !was_fresh) out() << "the plan is up to date again\n";
  if (was_fresh) out() << "the plan is now stale: plan again (or undo)\n";
  return kExitOk;
}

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

Completion ReplSession::Impl::Complete(const std::string& text) const {
  Completion completion;
  std::vector<std::string> words;
  std::string partial;
  SplitForCompletion(text, &words, &completion.word, &partial);
  completion.prefix = partial;

  // Walk the commands as typed; then count the positional words and find a pending option.
  const CLI::App* command = &app_;
  size_t k = 0;
  while (k < words.size()) {
    const CLI::App* child = FindChild(command, words[k]);
    if (child == nullptr) break;
    command = child;
    ++k;
  }
  std::vector<std::string> positionals;
  const CLI::Option* pending = nullptr;
  int pending_left = 0;
  for (; k < words.size(); ++k) {
    const std::string& word = words[k];
    if (word.rfind('-', 0) == 0 && word.size() > 1 && !std::isdigit(word[1]) && word[1] != '.') {
      pending = nullptr;
      pending_left = 0;
      try {
        const CLI::Option* option = command->get_option_no_throw(word);
        if (option != nullptr && option->get_items_expected_max() > 0) {
          pending = option;
          pending_left = option->get_items_expected_max();
        }
      } catch (...) {
      }
      continue;
    }
    if (pending != nullptr && pending_left > 0) {
      --pending_left;
      if (pending_left == 0) pending = nullptr;
      continue;
    }
    positionals.push_back(word);
  }

  std::vector<std::string> candidates;
  auto add = [&](const std::vector<std::string>& names) {
    candidates.insert(candidates.end(), names.begin(), names.end());
  };
  const Scene* scene = current_ ? &current_->scene : nullptr;
  auto robot_names = [&] {
    std::vector<std::string> names;
    if (scene != nullptr) {
      for (const SceneRobot& r : scene->robots) names.push_back(r.name);
    }
    return names;
  };
  auto trajectory_names = [&] {
    std::vector<std::string> names;
    if (scene != nullptr) {
      for (const Trajectory& t : scene->trajectories) names.push_back(t.name);
    }
    return names;
  };

  if (partial.rfind('-', 0) == 0 && command != &app_) {
    for (const CLI::Option* option : command->get_options()) {
      for (const std::string& name : option->get_lnames()) candidates.push_back("--" + name);
    }
  } else if (pending != nullptr) {
    if (pending->check_lname("solver")) add({"nelder-mead", "ceres", "auto"});
  } else if (children_.count(command) > 0 && positionals.empty()) {
    add(ChildNames(command, false));
  } else if (command->get_name() == "help" && command->get_parent() == &app_) {
    const CLI::App* target = &app_;
    for (const std::string& word : positionals) {
      const CLI::App* child = target == nullptr ? nullptr : FindChild(target, word);
      target = child;
    }
    if (target != nullptr) add(ChildNames(target, false));
  } else {
    const auto kinds = arg_kinds_.find(command);
    const size_t index = positionals.size();
    ArgKind kind = ArgKind::kNone;
    if (kinds != arg_kinds_.end() && index < kinds->second.size()) kind = kinds->second[index];
    if (command->get_name() == "robot" && command->get_parent() != nullptr &&
        command->get_parent()->get_name() == "set" && index == 2) {
      const std::string& property = positionals[1];
      if (property == "posture") {
        add({"auto"});
        for (int b = 0; b < 8; ++b) candidates.push_back(ToString(IkBranch::FromIndex(b)));
      } else if (property == "tool") {
        kind = ArgKind::kFile;
        add({"none"});
      } else if (property == "start" || property == "bounds") {
        add({"none"});
      } else if (property == "role") {
        add({"guide", "insert"});
      }
    }
    switch (kind) {
      case ArgKind::kFile:
        completion.files = true;
        add(CompleteFileName(partial));
        break;
      case ArgKind::kRobot:
        add(robot_names());
        break;
      case ArgKind::kTrajectory:
        add(trajectory_names());
        break;
      case ArgKind::kCommand:
        add(ChildNames(&app_, false));
        break;
      case ArgKind::kRobotProperty:
        add({"base", "start", "posture", "tool", "bounds", "role"});
        break;
      case ArgKind::kNone:
        break;
    }
  }
  for (const std::string& candidate : candidates) {
    if (candidate.rfind(partial, 0) == 0) completion.candidates.push_back(candidate);
  }
  std::sort(completion.candidates.begin(), completion.candidates.end());
  completion.candidates.erase(
      std::unique(completion.candidates.begin(), completion.candidates.end()),
      completion.candidates.end());
  return completion;
}

ReplSession::ReplSession(const Io& io, const ReplOptions& options)
    : impl_(std::make_unique<Impl>(io, options)) {}

ReplSession::~ReplSession() = default;

int ReplSession::Execute(const std::string& line, int line_number) {
  return impl_->Execute(line, line_number);
}

int ReplSession::Load(const std::string& path) { return impl_->LoadReported(path); }

Completion ReplSession::Complete(const std::string& text_before_cursor) const {
  try {
    return impl_->Complete(text_before_cursor);
  } catch (...) {
    return {};
  }
}

bool ReplSession::quit_requested() const { return impl_->quit_requested_; }

std::string ReplSession::PromptLabel() const {
  if (!impl_->current_) return "";
  const Scene& scene = impl_->current_->scene;
  // The file's stem is short and has no blanks; scene names are prose ("Phantom A, dual KR6").
  return scene.source.empty() ? scene.name : std::filesystem::path(scene.source).stem().string();
}

std::atomic<bool>* ReplSession::cancel_flag() { return &impl_->cancel_; }

void ReplSession::set_interactive(bool interactive) { impl_->interactive_ = interactive; }

}  // namespace roboplace::app
