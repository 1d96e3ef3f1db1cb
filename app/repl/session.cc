// The REPL session's state: the scene and its revisions, edits validated before they apply,
// undo and redo, loading; and ReplSession's public face over its Impl.
#include "repl/session.h"

#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "roboplace/planner/scene.h"

namespace roboplace::app {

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
