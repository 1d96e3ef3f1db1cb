// The REPL's loops: libedit on a terminal (prompt, history, completion, Ctrl-C), plain lines
// otherwise; and the `repl` subcommand.
#include <fmt/format.h>
#include <histedit.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <clocale>
#include <csignal>
#include <cstdlib>
#include <cwchar>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "repl/repl.h"
#include "signals.h"

namespace roboplace::app {
namespace {

volatile std::sig_atomic_t g_prompt_interrupted = 0;
volatile std::sig_atomic_t g_command_interrupted = 0;
volatile std::sig_atomic_t g_window_changed = 0;

extern "C" void OnSigintAtPrompt(int) { g_prompt_interrupted = 1; }
extern "C" void OnSigintInCommand(int) { g_command_interrupted = 1; }
extern "C" void OnSigwinch(int) { g_window_changed = 1; }

std::string HistoryPath(const ReplOptions& options) {
  if (!options.history_file.empty()) return ExpandHome(options.history_file);
  const char* home = std::getenv("HOME");
  if (home == nullptr || *home == '\0') return "";
  return std::string(home) + "/.roboplace_history";
}

bool UseColour() {
  const char* no_colour = std::getenv("NO_COLOR");
  const char* term = std::getenv("TERM");
  return (no_colour == nullptr || *no_colour == '\0') &&
         (term == nullptr || std::string(term) != "dumb");
}

// What the libedit callbacks need; reached through EL_CLIENTDATA.
struct Terminal {
  EditLine* editline = nullptr;
  History* history = nullptr;
  ReplSession* session = nullptr;
  std::string prompt;
  bool line_cancelled = false;
};

Terminal* TerminalOf(EditLine* editline) {
  void* data = nullptr;
  el_get(editline, EL_CLIENTDATA, &data);
  return static_cast<Terminal*>(data);
}

char* Prompt(EditLine* editline) { return TerminalOf(editline)->prompt.data(); }

// Reads one character for libedit from standard input (UTF-8), so that Ctrl-C at the prompt can
// end the line: the handler interrupts read(), and the line is then discarded.
int ReadCharacter(EditLine* editline, wchar_t* character) {
  Terminal* terminal = TerminalOf(editline);
  std::mbstate_t state{};
  for (;;) {
    if (g_prompt_interrupted != 0) {
      g_prompt_interrupted = 0;
      terminal->line_cancelled = true;
      // Show where the line was dropped, then end it like Enter would.
      (void)!::write(STDOUT_FILENO, "^C", 2);
      *character = L'\n';
      return 1;
    }
    if (g_window_changed != 0) {
      g_window_changed = 0;
      el_resize(editline);
      el_set(editline, EL_REFRESH);
    }
    char byte = 0;
    const ssize_t n = ::read(STDIN_FILENO, &byte, 1);
    if (n == 1) {
      const size_t used = std::mbrtowc(character, &byte, 1, &state);
      if (used == static_cast<size_t>(-2)) continue;  // More bytes of this character follow.
      if (used == static_cast<size_t>(-1)) {
        state = std::mbstate_t{};
        *character = static_cast<unsigned char>(byte);
      }
      return 1;
    }
    if (n == 0) return 0;
    if (errno != EINTR) return -1;
  }
}

size_t CountCharacters(const std::string& utf8) {
  return static_cast<size_t>(std::count_if(utf8.begin(), utf8.end(), [](char c) {
    return (static_cast<unsigned char>(c) & 0xC0) != 0x80;
  }));
}

std::string EscapeWord(const std::string& word) {
  std::string escaped;
  for (char c : word) {
    if (std::string(" \t'\"\\#;&|<>()$`").find(c) != std::string::npos) escaped += '\\';
    escaped += c;
  }
  return escaped;
}

std::string CommonPrefix(const std::vector<std::string>& words) {
  std::string prefix = words.front();
  for (const std::string& word : words) {
    size_t k = 0;
    while (k < prefix.size() && k < word.size() && prefix[k] == word[k]) ++k;
    prefix.resize(k);
  }
  return prefix;
}

int TerminalColumns() {
  winsize size{};
  if (::ioctl(STDOUT_FILENO, TIOCGWINSZ, &size) == 0 && size.ws_col > 0) return size.ws_col;
  return 80;
}

// Tab: insert the completion, or the common part of the candidates and list them.
unsigned char Complete(EditLine* editline, int) {
  Terminal* terminal = TerminalOf(editline);
  const LineInfo* line = el_line(editline);
  const std::string before(line->buffer, static_cast<size_t>(line->cursor - line->buffer));
  const Completion completion = terminal->session->Complete(before);
  if (completion.candidates.empty()) return CC_ERROR;
  const std::string common = CommonPrefix(completion.candidates);
  if (completion.candidates.size() == 1 || common.size() > completion.prefix.size()) {
    std::string text = EscapeWord(common);
    const bool folder = completion.files && !common.empty() && common.back() == '/';
    if (completion.candidates.size() == 1 && !folder) text += ' ';
    el_deletestr(editline, static_cast<int>(CountCharacters(completion.word)));
    if (el_insertstr(editline, text.c_str()) != 0) return CC_ERROR;
    return CC_REFRESH;
  }
  // Ambiguous: list the candidates (file names without their folder) under the line.
  std::vector<std::string> shown;
  size_t width = 0;
  for (const std::string& candidate : completion.candidates) {
    std::string name = candidate;
    if (completion.files) {
      const size_t slash = name.find_last_of('/', name.size() >= 2 ? name.size() - 2 : 0);
      if (slash != std::string::npos && slash + 1 < name.size()) name = name.substr(slash + 1);
    }
    width = std::max(width, CountCharacters(name));
    shown.push_back(name);
  }
  const size_t column = width + 2;
  const size_t per_row = std::max<size_t>(1, static_cast<size_t>(TerminalColumns()) / column);
  std::string listing = "\n";
  for (size_t k = 0; k < shown.size(); ++k) {
    listing += shown[k];
    const bool end_of_row = (k + 1) % per_row == 0 || k + 1 == shown.size();
    listing += end_of_row ? "\n" : std::string(column - CountCharacters(shown[k]), ' ');
  }
  std::fwrite(listing.data(), 1, listing.size(), stdout);
  std::fflush(stdout);
  return CC_REDISPLAY;
}

std::string MakePrompt(const ReplSession& session, bool colour) {
  const std::string label = session.PromptLabel();
  const std::string text = label.empty() ? "roboplace" : "roboplace:" + label;
  // \1 brackets the escape sequences that take no room on the screen (EL_PROMPT_ESC).
  return colour ? "\1\033[1;36m\1" + text + "\1\033[0m\1> " : text + "> ";
}

int RunInteractive(ReplSession& session, const ReplOptions& options, const Io& io) {
  std::setlocale(LC_CTYPE, "");
  const bool colour = UseColour();
  Terminal terminal;
  terminal.session = &session;
  HistEvent event;
  terminal.history = history_init();
  history(terminal.history, &event, H_SETSIZE, 1000);
  history(terminal.history, &event, H_SETUNIQUE, 1);
  const std::string history_path = HistoryPath(options);
  if (!history_path.empty()) history(terminal.history, &event, H_LOAD, history_path.c_str());

  EditLine* editline = el_init("roboplace", stdin, stdout, stderr);
  terminal.editline = editline;
  el_set(editline, EL_CLIENTDATA, &terminal);
  el_set(editline, EL_EDITOR, "emacs");
  el_set(editline, EL_PROMPT_ESC, Prompt, '\1');
  el_set(editline, EL_HIST, history, terminal.history);
  el_set(editline, EL_GETCFN, ReadCharacter);
  el_set(editline, EL_ADDFN, "roboplace-complete", "Complete the word", Complete);
  el_set(editline, EL_BIND, "^I", "roboplace-complete", nullptr);
  el_source(editline, nullptr);  // The user's ~/.editrc, when there is one.

  for (;;) {
    terminal.prompt = MakePrompt(session, colour);
    int count = 0;
    const char* raw = nullptr;
    {
      g_prompt_interrupted = 0;
      ScopedSignalHandler sigint(SIGINT, OnSigintAtPrompt);
      ScopedSignalHandler sigwinch(SIGWINCH, OnSigwinch);
      raw = el_gets(editline, &count);
    }
    if (raw == nullptr) {
      *io.out << "\n";
      break;  // Ctrl-D on an empty line, or standard input closed.
    }
    std::string line(raw);
    if (terminal.line_cancelled) {
      terminal.line_cancelled = false;
      continue;
    }
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    if (line.find_first_not_of(" \t") == std::string::npos) continue;
    history(terminal.history, &event, H_ENTER, line.c_str());
    if (!history_path.empty()) history(terminal.history, &event, H_SAVE, history_path.c_str());
    {
      // A plan installs its own handler (cancel); any other command runs to its end.
      ScopedSignalHandler sigint(SIGINT, OnSigintInCommand);
      g_command_interrupted = 0;
      session.Execute(line);
    }
    if (g_command_interrupted != 0) {
      g_command_interrupted = 0;
      io.out->flush();
      *io.err << "(Ctrl-C: only a running plan can be cancelled)\n";
    }
    io.out->flush();
    if (session.quit_requested()) break;
  }
  el_end(editline);
  history_end(terminal.history);
  return kExitOk;
}

int RunScript(ReplSession& session) {
  bool bad_input = false, negative = false;
  std::string line;
  int line_number = 0;
  while (!session.quit_requested() && std::getline(std::cin, line)) {
    ++line_number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const int status = session.Execute(line, line_number);
    bad_input = bad_input || status == kExitBadInput;
    negative = negative || status == kExitNegative;
  }
  return bad_input ? kExitBadInput : negative ? kExitNegative : kExitOk;
}

}  // namespace

int RunRepl(const ReplOptions& given, const Io& io) {
  ReplOptions options = given;
  if (const char* hide = std::getenv("ROBOPLACE_HIDE_TIMES"); hide != nullptr && *hide != '\0') {
    options.hide_times = true;
  }
  const bool interactive = ::isatty(STDIN_FILENO) != 0;
  Io session_io = io;
  session_io.err_is_terminal = interactive && ::isatty(STDERR_FILENO) != 0;
  ReplSession session(session_io, options);
  session.set_interactive(interactive);
  if (interactive) {
    *io.out << "roboplace " << ROBOPLACE_VERSION
            << " interactive planner: help lists the commands, Tab completes, Ctrl-D quits\n";
  }
  std::string scene = options.scene;
  std::error_code ec;
  if (scene.empty() && !options.no_scene && std::filesystem::exists(DefaultScenePath(), ec)) {
    scene = DefaultScenePath();
  }
  int startup = kExitOk;
  if (!options.no_scene && !scene.empty()) {
    startup = session.Load(scene);
  } else if (interactive) {
    *io.out << "no scene loaded: load FILE\n";
  }
  if (interactive) return RunInteractive(session, options, session_io);
  const int status = RunScript(session);
  return std::max(status, startup);
}

void SetupReplCommand(CLI::App& app, CommandRunner* runner) {
  CLI::App* repl =
      app.add_subcommand("repl", "Interactive planner (also: roboplace with no arguments)");
  auto options = std::make_shared<ReplOptions>();
  repl->add_option("scene", options->scene,
                   "Scene to load (default: data/scenes/phantom_dual_kr6.yaml)");
  repl->add_flag("--no-scene", options->no_scene, "Start without a scene");
  repl->add_flag("--echo", options->echo, "Print each command before its output (transcripts)");
  repl->add_flag("--hide-times", options->hide_times,
                 "Print wall times as 0 (also ROBOPLACE_HIDE_TIMES=1)");
  repl->add_option("--history", options->history_file,
                   "History file (default: ~/.roboplace_history)");
  repl->footer(
      "When standard input is not a terminal, commands are read line by line without prompts;\n"
      "the exit status is 2 if any command had bad input, else 1 if a plan or check was negative.");
  repl->callback(
      [runner, options] { *runner = [options](const Io& io) { return RunRepl(*options, io); }; });
}

}  // namespace roboplace::app
