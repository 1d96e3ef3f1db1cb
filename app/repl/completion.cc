// Tab completion in the REPL: commands, options, and the values each position takes (files,
// robots, trajectories, robot properties).
#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "repl/session.h"

namespace roboplace::app {
namespace {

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

}  // namespace roboplace::app
