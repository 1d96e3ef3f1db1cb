// The interactive planner: a session for the engineers at the operating table.
//
// `roboplace` with no arguments, or `roboplace repl [SCENE]`, starts it. Each line is one command
// (load, save, show, set, traj, plan, evaluate, check, report, undo, redo, help, quit), split into
// words as a shell would (quotes, backslashes, # comments) and parsed by one CLI11 app built once,
// so the options of `plan` are spelt exactly as on the command line (plan_options.h). See
// docs/repl.md for the commands and their output.
//
// On a terminal: line editing, persistent history in ~/.roboplace_history ($HOME respected), tab
// completion of commands, options, file, robot and trajectory names (libedit), Ctrl-C clears the
// line at the prompt and cancels a running plan, Ctrl-D quits. When standard input is not a
// terminal the lines are read without prompts or colours and the exit status says whether every
// command succeeded: 0 all did, 2 at least one had bad input, else 1 when a plan, evaluation or
// check was negative.
//
// Every scene edit is validated (planner::ValidateScene) on a copy and applied only when valid,
// so a bad command leaves the state unchanged; the previous scenes are kept for undo and redo.
// A plan remembers the scene revision it was computed for: any edit makes it stale until it is
// planned again (or the edit undone), and `show plan` says so.
//
// Usage:
//   ReplSession session(io, {});
//   session.Execute("load data/scenes/phantom_dual_kr6.yaml");  // returns an exit code
//   session.Execute("plan --starts 4");
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.h"

namespace roboplace::app {

struct ReplOptions {
  std::string scene{};      ///< Scene loaded at start; "" = the default scene when it exists.
  bool no_scene = false;    ///< Start without a scene (ignores `scene` and the default).
  bool echo = false;        ///< Print each command ("> line") before its output (transcripts).
  bool hide_times = false;  ///< Print wall times as 0 (reproducible transcripts).
  /// History file; "" = $HOME/.roboplace_history. Used on a terminal only.
  std::string history_file{};
};

/// Path of the scene loaded when none is given (data/scenes/phantom_dual_kr6.yaml).
std::string DefaultScenePath();

/// Runs a session on standard input; returns the exit code (see the top of this file).
int RunRepl(const ReplOptions& options, const Io& io);

/// Registers `repl [SCENE] [--echo] [--hide-times] [--no-scene]`.
void SetupReplCommand(CLI::App& app, CommandRunner* runner);

/// What a Tab press completes: the partial word before the cursor and what it may become.
struct Completion {
  std::string word;    ///< The partial word as typed (quotes, backslashes), possibly empty.
  std::string prefix;  ///< The same word unescaped: every candidate starts with it.
  std::vector<std::string> candidates;  ///< Sorted, unique full words (unescaped).
  bool files = false;  ///< File names: folders end in '/' and take no trailing space.
};

/// The state of one session (scene, undo/redo stacks, plan) and its command set. Execute never
/// throws: errors are printed on io.err and returned as exit codes.
class ReplSession {
 public:
  ReplSession(const Io& io, const ReplOptions& options);
  ~ReplSession();
  ReplSession(const ReplSession&) = delete;
  ReplSession& operator=(const ReplSession&) = delete;

  /// Runs one line; returns 0, 1 (negative outcome) or 2 (bad input). Blank lines and comments
  /// return 0. `line_number` > 0 is named in error messages (scripts).
  int Execute(const std::string& line, int line_number = 0);

  /// Loads a scene as `load` does (message or error printed); returns the exit code.
  int Load(const std::string& path);

  /// Completion of the text before the cursor.
  Completion Complete(const std::string& text_before_cursor) const;

  /// True after `quit` or `exit`.
  bool quit_requested() const;
  /// Short name for the prompt: the scene file's stem, else its name ("" without a scene).
  std::string PromptLabel() const;
  /// Flag set by Ctrl-C; `plan` passes it to the planner as its cancel flag.
  std::atomic<bool>* cancel_flag();
  /// Called when the session is interactive (terminal): e.g. progress is drawn.
  void set_interactive(bool interactive);

 private:
  class Impl;
  std::unique_ptr<Impl> impl_;
};

// Text helpers of the session, public for tests.

/// Thrown for a line that cannot be split into words (unterminated quote).
struct LineSyntaxError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Splits a line into words like a POSIX shell: blanks separate; '...' keeps everything; "..."
/// keeps all but \" and \\; a backslash escapes the next character; an unquoted # starts a
/// comment. Throws LineSyntaxError on an unterminated quote or a trailing backslash.
std::vector<std::string> SplitLine(const std::string& line);

/// Edit distance: insertions, deletions, substitutions and swaps of neighbours count one each
/// (optimal string alignment; case-sensitive).
int EditDistance(const std::string& a, const std::string& b);

/// The candidates closest to `word` (at most 3, nearest first) within a distance that grows with
/// the word's length; a candidate that starts with `word` always qualifies.
std::vector<std::string> ClosestMatches(const std::string& word,
                                        const std::vector<std::string>& candidates);

/// " (did you mean 'a' or 'b'?)" style suffix; "" when there is no close candidate.
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

/// Parses a finite number (the whole word); throws std::runtime_error naming `what` and the word.
double ParseFiniteNumber(const std::string& word, const std::string& what);

/// Numbers from words, each word split further at commas ("1,2,3" or "1, 2, 3" or "1 2 3").
std::vector<std::string> SplitNumberWords(const std::vector<std::string>& words);

/// Expands a leading "~/" to $HOME.
std::string ExpandHome(const std::string& path);

/// File-name candidates for a partial path (folders end in '/'); hidden files only when the
/// partial name starts with '.'.
std::vector<std::string> CompleteFileName(const std::string& partial);

}  // namespace roboplace::app
