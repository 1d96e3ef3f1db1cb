// The interactive planner (app/repl/repl.h): text helpers, completion, the session's state rules,
// the scripted sessions of tests/app/golden/*.in against their transcripts *.out, exit statuses,
// and the terminal (completion, history, Ctrl-C, Ctrl-D) under a pseudo-terminal through tmux.
//
// ROBOPLACE_UPDATE_GOLDEN=1 rewrites the transcripts from the current output.
#include "repl/repl.h"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <regex>
#include <sstream>
#include <thread>

#include "roboplace/planner/scene.h"
#include "test_support.h"

namespace roboplace::app {
namespace {
namespace fs = std::filesystem;
using roboplace::testing::DataPath;
using roboplace::testing::MakeTempDir;
using roboplace::testing::ReadFile;
using roboplace::testing::SourcePath;
using roboplace::testing::WriteFile;

std::string ShellQuote(const std::string& text) {
  std::string quoted = "'";
  for (char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::string DefaultScene() { return DataPath("scenes/phantom_dual_kr6.yaml"); }
bool HaveDefaultScene() { return fs::exists(DefaultScene()); }

// A session in this process, writing into strings.
struct InProcess {
  std::ostringstream out, err;
  ReplSession session{Io{&out, &err, false}, ReplOptions{}};
  int Run(const std::string& line) { return session.Execute(line); }
  std::string TakeOut() {
    std::string text = out.str();
    out.str("");
    return text;
  }
  std::string TakeErr() {
    std::string text = err.str();
    err.str("");
    return text;
  }
};

// The binary in a fresh folder (HOME too) with stdout and stderr merged in order.
struct ScriptRun {
  int exit_code = -1;
  std::string output;
  std::string folder;
};

ScriptRun RunScript(const std::string& args, const std::string& input,
                    const std::string& folder = MakeTempDir()) {
  std::error_code ec;
  fs::create_directory_symlink(SourcePath("data"), fs::path(folder) / "data", ec);
  WriteFile(folder + "/stdin.txt", input);
  const std::string command = "cd " + ShellQuote(folder) + " && HOME=" + ShellQuote(folder) +
                              " NO_COLOR=1 " + ShellQuote(ROBOPLACE_BINARY) + " " + args +
                              " <stdin.txt >output.txt 2>&1";
  const int status = std::system(command.c_str());
  ScriptRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  run.output = ReadFile(folder + "/output.txt");
  run.folder = folder;
  return run;
}

// What may differ between runs: the temporary folder, the source folder, wall times.
std::string Normalize(std::string text, const std::string& folder) {
  auto replace_all = [&](const std::string& from, const std::string& to) {
    if (from.empty()) return;
    for (size_t at = text.find(from); at != std::string::npos;
         at = text.find(from, at + to.size())) {
      text.replace(at, from.size(), to);
    }
  };
  replace_all(fs::weakly_canonical(folder).string(), "$TMP");
  replace_all(folder, "$TMP");
  replace_all(fs::weakly_canonical(SourcePath("")).string(), "$SRC/");
  replace_all("$SRC//", "$SRC/");
  static const std::regex seconds(R"(\b\d+\.\d+ s\b)");
  return std::regex_replace(text, seconds, "#.### s");
}

// ---------------------------------------------------------------------------------------------
// Text helpers.

TEST(SplitLine, SplitsAtBlanksAndKeepsQuotedTextTogether) {
  EXPECT_EQ(SplitLine("  set   weights 1 2 3 "),
            (std::vector<std::string>{"set", "weights", "1", "2", "3"}));
  EXPECT_EQ(SplitLine("load 'my scene.yaml'"), (std::vector<std::string>{"load", "my scene.yaml"}));
  EXPECT_EQ(SplitLine(R"(load "a \"b\" c")"), (std::vector<std::string>{"load", "a \"b\" c"}));
  EXPECT_EQ(SplitLine(R"(load my\ scene.yaml)"),
            (std::vector<std::string>{"load", "my scene.yaml"}));
  EXPECT_EQ(SplitLine("a''b"), (std::vector<std::string>{"ab"}));
  EXPECT_EQ(SplitLine("''"), (std::vector<std::string>{""}));
}

TEST(SplitLine, DropsCommentsButNotHashesInsideWords) {
  EXPECT_EQ(SplitLine("# a comment"), std::vector<std::string>{});
  EXPECT_EQ(SplitLine("show # the scene"), (std::vector<std::string>{"show"}));
  EXPECT_EQ(SplitLine("save a#b.yaml"), (std::vector<std::string>{"save", "a#b.yaml"}));
}

TEST(SplitLine, RejectsUnterminatedQuotesAndATrailingBackslash) {
  EXPECT_THROW(SplitLine("load 'scene.yaml"), LineSyntaxError);
  EXPECT_THROW(SplitLine("load \"scene.yaml"), LineSyntaxError);
  EXPECT_THROW(SplitLine("load scene\\"), LineSyntaxError);
}

TEST(EditDistance, CountsInsertionsDeletionsSubstitutionsAndSwaps) {
  EXPECT_EQ(EditDistance("", ""), 0);
  EXPECT_EQ(EditDistance("show", "show"), 0);
  EXPECT_EQ(EditDistance("shw", "show"), 1);
  EXPECT_EQ(EditDistance("sohw", "show"), 1);  // Swapped neighbours count once.
  EXPECT_EQ(EditDistance("ab", "ba"), 1);
  EXPECT_EQ(EditDistance("abc", "ca"), 3);
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3);
  EXPECT_EQ(EditDistance("", "plan"), 4);
}

TEST(DidYouMean, SuggestsCloseCommandsOnly) {
  const std::vector<std::string> commands = {"load", "save", "show", "set", "plan", "check"};
  EXPECT_EQ(DidYouMean("shw", commands), "; did you mean 'show'?");
  EXPECT_EQ(DidYouMean("pla", commands), "; did you mean 'plan'?");
  EXPECT_EQ(DidYouMean("xyzzy", commands), "");
  EXPECT_EQ(ClosestMatches("sve", commands).front(), "save");
  EXPECT_EQ(DidYouMean("se", commands), "; did you mean 'set'?");
}

TEST(ParseFiniteNumber, AcceptsNumbersAndNamesTheBadOnes) {
  EXPECT_DOUBLE_EQ(ParseFiniteNumber("-0.25", "x"), -0.25);
  EXPECT_DOUBLE_EQ(ParseFiniteNumber("1e-3", "x"), 1e-3);
  for (const std::string bad : {"abc", "1.5m", "", "nan", "NaN", "inf", "-inf", "1e999"}) {
    try {
      ParseFiniteNumber(bad, "set patient: X");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("set patient: X"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("'" + bad + "'"), std::string::npos) << e.what();
    }
  }
}

TEST(SplitNumberWords, AcceptsBlankAndCommaSeparatedLists) {
  const std::vector<std::string> expected = {"0.1", "0.6", "0.3"};
  EXPECT_EQ(SplitNumberWords({"0.1", "0.6", "0.3"}), expected);
  EXPECT_EQ(SplitNumberWords({"0.1,0.6,0.3"}), expected);
  EXPECT_EQ(SplitNumberWords({"0.1,", "0.6,", "0.3"}), expected);
}

TEST(CompleteFileName, ListsMatchingFilesAndMarksFolders) {
  const std::string dir = MakeTempDir();
  fs::create_directory(dir + "/scenes");
  WriteFile(dir + "/scene_a.yaml", "");
  WriteFile(dir + "/scene_b.yaml", "");
  WriteFile(dir + "/.hidden", "");
  EXPECT_EQ(
      CompleteFileName(dir + "/sc"),
      (std::vector<std::string>{dir + "/scene_a.yaml", dir + "/scene_b.yaml", dir + "/scenes/"}));
  EXPECT_EQ(CompleteFileName(dir + "/."), (std::vector<std::string>{dir + "/.hidden"}));
  EXPECT_TRUE(CompleteFileName(dir + "/nothing").empty());
  EXPECT_TRUE(CompleteFileName("/no/such/folder/x").empty());
}

// ---------------------------------------------------------------------------------------------
// The session in this process.

TEST(ReplSession, SuggestsTheNearestCommandForAnUnknownOne) {
  InProcess repl;
  EXPECT_EQ(repl.Run("shwo scene"), kExitBadInput);
  EXPECT_NE(repl.TakeErr().find("unknown command 'shwo'; did you mean 'show'?"), std::string::npos);
  EXPECT_EQ(repl.Run("set wieghts 1 2 3"), kExitBadInput);
  EXPECT_NE(repl.TakeErr().find("did you mean 'weights'?"), std::string::npos);
  EXPECT_EQ(repl.Run("plan --sed 3"), kExitBadInput);
  EXPECT_NE(repl.TakeErr().find("did you mean '--seed'?"), std::string::npos);
}

TEST(ReplSession, RefusesCommandsThatNeedASceneWithoutOne) {
  InProcess repl;
  for (const char* line : {"show", "plan", "check", "set weights 1 1 1", "traj remove T1",
                           "save x.yaml", "evaluate 0 0 0 0 0 0", "report r.html"}) {
    EXPECT_EQ(repl.Run(line), kExitBadInput) << line;
    EXPECT_NE(repl.TakeErr().find("no scene loaded"), std::string::npos) << line;
  }
}

TEST(ReplSession, ReportsNothingToUndoOrRedo) {
  InProcess repl;
  EXPECT_EQ(repl.Run("undo"), kExitBadInput);
  EXPECT_NE(repl.TakeErr().find("nothing to undo"), std::string::npos);
  EXPECT_EQ(repl.Run("redo"), kExitBadInput);
  EXPECT_NE(repl.TakeErr().find("nothing to redo"), std::string::npos);
}

TEST(ReplSession, NamesTheMissingSceneFile) {
  InProcess repl;
  EXPECT_EQ(repl.Run("load /no/such/scene.yaml"), kExitBadInput);
  EXPECT_NE(repl.TakeErr().find("/no/such/scene.yaml"), std::string::npos);
  EXPECT_EQ(repl.Run("load 'unterminated.yaml"), kExitBadInput);
  EXPECT_NE(repl.TakeErr().find("unterminated"), std::string::npos);
}

TEST(ReplSession, PrintsHelpForEveryCommand) {
  InProcess repl;
  EXPECT_EQ(repl.Run("help"), kExitOk);
  const std::string list = repl.TakeOut();
  for (const char* command : {"load", "save", "show", "set weights", "set patient", "set robot",
                              "traj add", "traj remove", "traj edit", "plan", "evaluate", "check",
                              "report", "undo", "help", "quit"}) {
    EXPECT_NE(list.find(command), std::string::npos) << command;
  }
  EXPECT_EQ(repl.Run("help plan"), kExitOk);
  const std::string plan = repl.TakeOut();
  for (const char* option : {"--solver", "--starts", "--seed", "--weights", "--threads"}) {
    EXPECT_NE(plan.find(option), std::string::npos) << option;
  }
  EXPECT_EQ(repl.Run("help traj edit"), kExitOk);
  EXPECT_NE(repl.TakeOut().find("--entry"), std::string::npos);
  EXPECT_EQ(repl.Run("plan --help"), kExitOk);
  EXPECT_NE(repl.TakeOut().find("--starts"), std::string::npos);
  EXPECT_EQ(repl.Run("help plna"), kExitBadInput);
  EXPECT_NE(repl.TakeErr().find("did you mean 'plan'?"), std::string::npos);
}

TEST(ReplSession, IgnoresBlankLinesAndCommentsAndQuits) {
  InProcess repl;
  EXPECT_EQ(repl.Run(""), kExitOk);
  EXPECT_EQ(repl.Run("   # nothing"), kExitOk);
  EXPECT_FALSE(repl.session.quit_requested());
  EXPECT_EQ(repl.Run("quit"), kExitOk);
  EXPECT_TRUE(repl.session.quit_requested());
}

TEST(ReplSession, CompletesCommandsSubcommandsAndOptions) {
  InProcess repl;
  EXPECT_EQ(repl.session.Complete("sh").candidates, std::vector<std::string>{"show"});
  EXPECT_EQ(repl.session.Complete("re").candidates, (std::vector<std::string>{"redo", "report"}));
  EXPECT_EQ(repl.session.Complete("show ").candidates,
            (std::vector<std::string>{"plan", "robot", "scene", "trajectory"}));
  EXPECT_EQ(repl.session.Complete("set ").candidates,
            (std::vector<std::string>{"patient", "robot", "weights"}));
  EXPECT_EQ(repl.session.Complete("traj e").candidates, std::vector<std::string>{"edit"});
  EXPECT_EQ(repl.session.Complete("plan --s").candidates,
            (std::vector<std::string>{"--seed", "--solver", "--starts"}));
  EXPECT_EQ(repl.session.Complete("plan --solver ").candidates,
            (std::vector<std::string>{"auto", "ceres", "nelder-mead"}));
  EXPECT_EQ(repl.session.Complete("plan --seed 3 --th").candidates,
            std::vector<std::string>{"--threads"});
  EXPECT_EQ(repl.session.Complete("help tr").candidates, std::vector<std::string>{"traj"});
  EXPECT_EQ(repl.session.Complete("help traj ").candidates,
            (std::vector<std::string>{"add", "edit", "remove"}));
  const Completion partial = repl.session.Complete("plan --st");
  EXPECT_EQ(partial.word, "--st");
  EXPECT_EQ(partial.prefix, "--st");
}

TEST(ReplSession, CompletesFileNamesAfterLoadSaveAndReport) {
  InProcess repl;
  const std::string dir = MakeTempDir();
  WriteFile(dir + "/my scene.yaml", "");
  const Completion load = repl.session.Complete("load " + dir + "/my");
  EXPECT_TRUE(load.files);
  EXPECT_EQ(load.candidates, std::vector<std::string>{dir + "/my scene.yaml"});
  const Completion quoted = repl.session.Complete("report '" + dir + "/my sc");
  EXPECT_EQ(quoted.candidates, std::vector<std::string>{dir + "/my scene.yaml"});
  EXPECT_EQ(quoted.prefix, dir + "/my sc");
  EXPECT_EQ(repl.session.Complete("save " + SourcePath("dat")).candidates,
            std::vector<std::string>{SourcePath("data/")});
}

class ReplWithScene : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveDefaultScene()) GTEST_SKIP() << "no " << DefaultScene();
    ASSERT_EQ(repl_.session.Load(DefaultScene()), kExitOk) << repl_.TakeErr();
    scene_ = planner::LoadScene(DefaultScene());
    repl_.TakeOut();
  }
  std::string ShowScene() {
    repl_.TakeOut();
    EXPECT_EQ(repl_.Run("show scene"), kExitOk);
    return repl_.TakeOut();
  }
  InProcess repl_;
  planner::Scene scene_;
};

TEST_F(ReplWithScene, CompletesRobotAndTrajectoryNames) {
  std::vector<std::string> robots, trajectories;
  for (const auto& r : scene_.robots) robots.push_back(r.name);
  for (const auto& t : scene_.trajectories) trajectories.push_back(t.name);
  std::sort(robots.begin(), robots.end());
  std::sort(trajectories.begin(), trajectories.end());
  EXPECT_EQ(repl_.session.Complete("show robot ").candidates, robots);
  EXPECT_EQ(repl_.session.Complete("set robot ").candidates, robots);
  EXPECT_EQ(repl_.session.Complete("show trajectory ").candidates, trajectories);
  EXPECT_EQ(repl_.session.Complete("traj remove ").candidates, trajectories);
  EXPECT_EQ(repl_.session.Complete("traj edit ").candidates, trajectories);
  EXPECT_EQ(repl_.session.Complete("set robot " + robots[0] + " pos").candidates,
            std::vector<std::string>{"posture"});
  const std::vector<std::string> postures =
      repl_.session.Complete("set robot " + robots[0] + " posture ").candidates;
  EXPECT_EQ(postures.size(), 9u);
  EXPECT_EQ(repl_.session.Complete("traj edit " + trajectories[0] + " --e").candidates,
            std::vector<std::string>{"--entry"});
}

TEST_F(ReplWithScene, LeavesTheSceneUnchangedWhenAnEditIsBad) {
  const std::string before = ShowScene();
  const std::string robot = scene_.robots[0].name, trajectory = scene_.trajectories[0].name;
  const std::vector<std::string> bad = {
      "set weights 1 2",
      "set weights 1 nan 2",
      "set weights -1 0 0",
      "set weights 0 0 0",
      "set patient 0 0 0 0 0",
      "set patient 0 0 abc 0 0 0",
      "set patient 0 0 inf 0 0 0",
      "traj add " + trajectory + " 0 0 0 0 0 0.05",
      "traj add NEW 0 0 0 0 0 0",
      "traj add NEW 0 0 0 0 0",
      "traj remove NO_SUCH",
      "traj edit NO_SUCH --entry 0 0 0",
      "traj edit " + trajectory,
      "traj edit " + trajectory + " --entry 0 0",
      "traj edit " + trajectory + " --entry nan 0 0",
      "set robot NO_SUCH base 0 0",
      "set robot " + robot + " base 0",
      "set robot " + robot + " elbow up",
      "set robot " + robot + " posture sideways",
      "set robot " + robot + " tool /no/such/tool.yaml",
      "set robot " + robot + " start 99 99",
      "set robot " + robot + " bounds 1 0 0 1",
      "set robot " + robot + " role spectator",
      "traj",
      "set",
      "load /no/such/file.yaml",
  };
  for (const std::string& line : bad) {
    EXPECT_EQ(repl_.Run(line), kExitBadInput) << line;
    EXPECT_FALSE(repl_.TakeErr().empty()) << line;
    EXPECT_EQ(repl_.TakeOut(), "") << line;
  }
  EXPECT_EQ(ShowScene(), before);
  EXPECT_EQ(repl_.Run("undo"), kExitBadInput);  // None of them became an undo step.
}

TEST_F(ReplWithScene, RemovingTheLastTrajectoryIsRefused) {
  for (size_t i = 1; i < scene_.trajectories.size(); ++i) {
    EXPECT_EQ(repl_.Run("traj remove " + scene_.trajectories[i].name), kExitOk) << repl_.TakeErr();
  }
  EXPECT_EQ(repl_.Run("traj remove " + scene_.trajectories[0].name), kExitBadInput);
  EXPECT_NE(repl_.TakeErr().find("at least one trajectory"), std::string::npos);
}

TEST_F(ReplWithScene, UndoAndRedoStepThroughEdits) {
  const std::string original = ShowScene();
  const std::string t = scene_.trajectories[0].name;
  ASSERT_EQ(repl_.Run("set weights 0.2 0.5 0.3"), kExitOk) << repl_.TakeErr();
  const std::string weighted = ShowScene();
  ASSERT_EQ(repl_.Run("traj edit " + t + " --name RENAMED --target 0.01,0.02,-0.05"), kExitOk)
      << repl_.TakeErr();
  const std::string renamed = ShowScene();
  EXPECT_NE(renamed.find("RENAMED"), std::string::npos);
  ASSERT_EQ(repl_.Run("undo"), kExitOk);
  EXPECT_EQ(ShowScene().substr(0, 200), weighted.substr(0, 200));
  ASSERT_EQ(repl_.Run("undo"), kExitOk);
  const std::string back = ShowScene();
  EXPECT_EQ(back.substr(0, back.find("undo:")), original.substr(0, original.find("undo:")));
  EXPECT_EQ(repl_.Run("undo"), kExitBadInput);
  ASSERT_EQ(repl_.Run("redo"), kExitOk);
  ASSERT_EQ(repl_.Run("redo"), kExitOk);
  const std::string again = ShowScene();
  EXPECT_EQ(again.substr(0, again.find("undo:")), renamed.substr(0, renamed.find("undo:")));
  EXPECT_EQ(repl_.Run("redo"), kExitBadInput);
  // A new edit after an undo drops the redo steps.
  ASSERT_EQ(repl_.Run("undo"), kExitOk);
  ASSERT_EQ(repl_.Run("set patient 0 0 0.9 0 0 90"), kExitOk);
  EXPECT_EQ(repl_.Run("redo"), kExitBadInput);
}

TEST_F(ReplWithScene, SavesASceneThatLoadsBackTheSame) {
  const std::string dir = MakeTempDir();
  ASSERT_EQ(repl_.Run("traj add EXTRA 0.01 0.02 0.1 0.01 0.02 0.04"), kExitOk) << repl_.TakeErr();
  ASSERT_EQ(repl_.Run("set patient 0.01 -0.02 0.95 1 2 3"), kExitOk) << repl_.TakeErr();
  const std::string edited = ShowScene();
  ASSERT_EQ(repl_.Run("save " + dir + "/saved.yaml"), kExitOk) << repl_.TakeErr();
  EXPECT_FALSE(fs::exists(dir + "/.saved.yaml.tmp"));
  ASSERT_EQ(repl_.Run("load " + dir + "/saved.yaml"), kExitOk) << repl_.TakeErr();
  const std::string loaded = ShowScene();
  // Same scene but for its source line and the undo count.
  auto body = [](const std::string& text) {
    const size_t start = text.find('\n') + 1;
    return text.substr(start, text.find("plan:") - start);
  };
  EXPECT_EQ(body(loaded), body(edited));
}

TEST_F(ReplWithScene, SurvivesRandomLines) {
  // Words that make up valid and invalid commands, shuffled: nothing may throw or crash, and the
  // session must still answer afterwards.
  const std::vector<std::string> vocabulary = {"show",
                                               "set",
                                               "traj",
                                               "weights",
                                               "patient",
                                               "robot",
                                               "add",
                                               "remove",
                                               "edit",
                                               "undo",
                                               "redo",
                                               "help",
                                               "scene",
                                               "plan",
                                               "trajectory",
                                               "--entry",
                                               "--target",
                                               "--name",
                                               "0",
                                               "-1",
                                               "0.05",
                                               "1e9",
                                               "nan",
                                               "-inf",
                                               "'",
                                               "\"",
                                               "\\",
                                               "#",
                                               ",",
                                               "base",
                                               "start",
                                               "posture",
                                               "tool",
                                               "bounds",
                                               "role",
                                               "none",
                                               "auto",
                                               "front/up/noflip",
                                               scene_.robots[0].name,
                                               scene_.trajectories[0].name,
                                               "--",
                                               "-h",
                                               "=",
                                               "\t",
                                               "é",
                                               std::string(300, 'x')};
  std::mt19937 rng{42};
  std::uniform_int_distribution<size_t> pick(0, vocabulary.size() - 1), length(0, 9);
  for (int line = 0; line < 3000; ++line) {
    std::string text;
    const size_t words = length(rng);
    for (size_t w = 0; w < words; ++w) text += (w ? " " : "") + vocabulary[pick(rng)];
    const int status = repl_.Run(text);
    EXPECT_TRUE(status == kExitOk || status == kExitBadInput || status == kExitNegative) << text;
    if (repl_.session.quit_requested()) break;
  }
  repl_.TakeOut();
  repl_.TakeErr();
  EXPECT_EQ(repl_.Run("help"), kExitOk);
}

// ---------------------------------------------------------------------------------------------
// Scripted sessions through the binary.

TEST(ReplScript, ExitsZeroWhenEveryCommandSucceeds) {
  const ScriptRun run = RunScript("repl --no-scene", "help\n# a comment\n\nhelp show\nquit\n");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output.find("roboplace>"), std::string::npos) << "no prompt in scripts";
  EXPECT_EQ(run.output.find("\033["), std::string::npos) << "no colours in scripts";
}

TEST(ReplScript, ExitsTwoAfterBadInputButRunsTheRest) {
  const ScriptRun run = RunScript("repl --no-scene", "nonsense\nhelp\n");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("line 1: error: unknown command 'nonsense'"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("commands ("), std::string::npos) << run.output;
}

TEST(ReplScript, StopsReadingAtQuit) {
  const ScriptRun run = RunScript("repl --no-scene", "quit\nnonsense\n");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output, "");
}

TEST(ReplScript, EndsQuietlyAtTheEndOfInput) {
  const ScriptRun run = RunScript("repl --no-scene", "");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_EQ(run.output, "");
}

TEST(ReplScript, ExitsTwoWhenTheStartingSceneIsMissing) {
  const ScriptRun run = RunScript("repl no_such_scene.yaml", "help\n");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_NE(run.output.find("no_such_scene.yaml"), std::string::npos) << run.output;
}

TEST(ReplScript, SurvivesBinaryGarbage) {
  std::mt19937 rng{42};
  std::uniform_int_distribution<int> byte(0, 255);
  std::string input;
  for (int i = 0; i < 20000; ++i) input += static_cast<char>(byte(rng));
  input += "\nhelp\n";
  const ScriptRun run = RunScript("repl --no-scene", input);
  EXPECT_EQ(run.exit_code, 2) << "not a crash: " << run.exit_code;
  EXPECT_NE(run.output.find("commands ("), std::string::npos);
}

TEST(ReplScript, WithoutArgumentsRunsTheRepl) {
  if (!HaveDefaultScene()) GTEST_SKIP() << "no " << DefaultScene();
  const ScriptRun run = RunScript("", "show robot\nshow scene\n");
  EXPECT_EQ(run.exit_code, 2) << run.output;  // `show robot` lacks its NAME.
  EXPECT_NE(run.output.find("loaded scene"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("trajectories ("), std::string::npos) << run.output;
}

TEST(ReplScript, TheReportSaysHowTheSceneWasEditedSinceItWasLoaded) {
  if (!HaveDefaultScene()) GTEST_SKIP() << "no " << DefaultScene();
  // The report's input checksums are of the files as loaded; the edits made since are named.
  const ScriptRun run = RunScript("repl data/scenes/phantom_dual_kr6.yaml",
                                  "set weights 0.2 0.5 0.3\n"
                                  "set robot guide start -0.5 -0.8\n"
                                  "undo\n"
                                  "plan --starts 1\n"
                                  "report edited.html\n"
                                  "load data/scenes/phantom_dual_kr6.yaml\n"
                                  "plan --starts 1\n"
                                  "report loaded.html\n");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string edited = ReadFile(run.folder + "/edited.html");
  EXPECT_NE(edited.find("repl: plan --starts 1; the scene edited since it was loaded: set weights "
                        "0.2 0.5 0.3<"),
            std::string::npos);
  EXPECT_EQ(edited.find("set robot guide start"), std::string::npos);  // Undone.
  const std::string loaded = ReadFile(run.folder + "/loaded.html");
  EXPECT_NE(loaded.find("repl: plan --starts 1<"), std::string::npos);
  EXPECT_EQ(loaded.find("edited since"), std::string::npos);
}

TEST(ReplScript, NegativeEvaluationExitsOne) {
  if (!HaveDefaultScene()) GTEST_SKIP() << "no " << DefaultScene();
  // Both bases far from the patient: nothing reachable, an expected negative outcome.
  const planner::Scene scene = planner::LoadScene(DefaultScene());
  std::string placement;
  for (size_t r = 0; r < scene.robots.size(); ++r) {
    const planner::Bounds& b = scene.RobotBounds(static_cast<int>(r));
    placement += fmt::format("{} {} ", b.x_max, b.y_max);
  }
  // One roll per robot, or per robot and trajectory (the default scene's mode).
  const size_t rolls = scene.options.roll == planner::RollMode::kPerTrajectory
                           ? scene.robots.size() * scene.trajectories.size()
                           : scene.robots.size();
  for (size_t k = 0; k < rolls; ++k) placement += "0 ";
  const ScriptRun run =
      RunScript("repl data/scenes/phantom_dual_kr6.yaml", "evaluate " + placement + "\n");
  EXPECT_EQ(run.exit_code, 1) << run.output;
}

// Every tests/app/golden/NAME.in is a session whose transcript must equal NAME.out. A first line
// "# args: ..." replaces the default arguments.
class GoldenSession : public ::testing::TestWithParam<std::string> {};

std::vector<std::string> GoldenNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(SourcePath("tests/app/golden"), ec)) {
    if (entry.path().extension() == ".in") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST_P(GoldenSession, MatchesItsTranscript) {
  const std::string name = GetParam();
  const std::string in_path = SourcePath("tests/app/golden/" + name + ".in");
  const std::string out_path = SourcePath("tests/app/golden/" + name + ".out");
  const std::string input = ReadFile(in_path);
  std::string args = "repl --echo --hide-times data/scenes/phantom_dual_kr6.yaml";
  if (input.rfind("# args:", 0) == 0) {
    args = input.substr(7, input.find('\n') - 7);
  } else if (!HaveDefaultScene()) {
    GTEST_SKIP() << "no " << DefaultScene();
  }
  const ScriptRun run = RunScript(args, input);
  const std::string transcript =
      Normalize(run.output, run.folder) + "[exit " + std::to_string(run.exit_code) + "]\n";
  const char* update = std::getenv("ROBOPLACE_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    WriteFile(out_path, transcript);
    GTEST_SKIP() << "wrote " << out_path;
  }
  ASSERT_TRUE(fs::exists(out_path)) << out_path << " missing; run with ROBOPLACE_UPDATE_GOLDEN=1";
  const std::string expected = ReadFile(out_path);
  EXPECT_EQ(transcript, expected) << "transcript of " << in_path
                                  << " differs; ROBOPLACE_UPDATE_GOLDEN=1 regenerates";
}

INSTANTIATE_TEST_SUITE_P(Repl, GoldenSession, ::testing::ValuesIn(GoldenNames()),
                         [](const ::testing::TestParamInfo<std::string>& test) {
                           std::string name = test.param;
                           for (char& c : name) {
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           }
                           return name;
                         });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(GoldenSession);

// ---------------------------------------------------------------------------------------------
// The terminal, under tmux.

bool HaveTmux() { return std::system("command -v tmux >/dev/null 2>&1") == 0; }

// One private tmux server (its own socket) running the REPL in a 160x48 window.
class TmuxRepl {
 public:
  explicit TmuxRepl(const std::string& home, const std::string& args = "repl --no-scene") {
    static int counter = 0;
    socket_ = fmt::format("roboplace-test-{}-{}", ::getpid(), counter++);
    const std::string command = "cd " + ShellQuote(home) + " && env HOME=" + ShellQuote(home) +
                                " TERM=xterm NO_COLOR=1 " + ShellQuote(ROBOPLACE_BINARY) + " " +
                                args;
    Tmux("new-session -d -s repl -x 160 -y 48 " + ShellQuote(command));
  }
  ~TmuxRepl() { Tmux("kill-server"); }

  int Tmux(const std::string& args) const {
    return std::system(("tmux -L " + socket_ + " " + args + " >/dev/null 2>&1").c_str());
  }
  void Keys(const std::string& keys) const { Tmux("send-keys -t repl " + keys); }
  void Type(const std::string& text) const { Tmux("send-keys -t repl -l " + ShellQuote(text)); }
  std::string Screen() const {
    std::string screen;
    FILE* pipe =
        ::popen(("tmux -L " + socket_ + " capture-pane -p -t repl 2>/dev/null").c_str(), "r");
    if (pipe == nullptr) return screen;
    char buffer[4096];
    while (size_t n = std::fread(buffer, 1, sizeof(buffer), pipe)) screen.append(buffer, n);
    ::pclose(pipe);
    return screen;
  }
  bool Alive() const { return Tmux("has-session -t repl") == 0; }
  // Waits until the screen shows `text` (seconds at most); returns whether it did.
  bool WaitFor(const std::string& text, double seconds = 20.0) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (Screen().find(text) != std::string::npos) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  bool WaitForExit(double seconds = 20.0) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (!Alive()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

 private:
  std::string socket_;
};

TEST(ReplTerminal, TabCompletesACommand) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  const std::string home = MakeTempDir();
  TmuxRepl tmux(home);
  ASSERT_TRUE(tmux.WaitFor("roboplace>")) << tmux.Screen();
  tmux.Type("sh");
  tmux.Keys("Tab");
  tmux.Type("plan");  // The screen drops trailing blanks: show the space with the next word.
  ASSERT_TRUE(tmux.WaitFor("roboplace> show plan")) << tmux.Screen();
  // Ambiguous: Tab lists the candidates under the line.
  tmux.Keys("C-u");
  tmux.Type("re");
  tmux.Keys("Tab");
  ASSERT_TRUE(tmux.WaitFor("redo    report")) << tmux.Screen();
  tmux.Keys("C-u");
  tmux.Type("plan --sta");
  tmux.Keys("Tab");
  tmux.Type("4");
  EXPECT_TRUE(tmux.WaitFor("plan --starts 4")) << tmux.Screen();
  tmux.Keys("C-d");
}

TEST(ReplTerminal, CompletesFileNamesAndSceneNames) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  if (!HaveDefaultScene()) GTEST_SKIP() << "no " << DefaultScene();
  const std::string home = MakeTempDir();
  std::error_code ec;
  fs::create_directory_symlink(SourcePath("data"), fs::path(home) / "data", ec);
  TmuxRepl tmux(home);
  ASSERT_TRUE(tmux.WaitFor("roboplace>")) << tmux.Screen();
  tmux.Type("load data/scenes/phantom_d");
  tmux.Keys("Tab");
  ASSERT_TRUE(tmux.WaitFor("load data/scenes/phantom_dual_kr6.yaml")) << tmux.Screen();
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("loaded scene")) << tmux.Screen();
  const planner::Scene scene = planner::LoadScene(DefaultScene());
  const std::string robot = scene.robots[0].name;
  tmux.Type("show robot " + robot.substr(0, robot.size() - 1));
  tmux.Keys("Tab");
  tmux.Keys("Enter");
  EXPECT_TRUE(tmux.WaitFor("robot '" + robot + "' (")) << tmux.Screen();
  tmux.Keys("C-d");
  EXPECT_TRUE(tmux.WaitForExit());
}

TEST(ReplTerminal, KeepsHistoryInHomeAcrossSessions) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  const std::string home = MakeTempDir();
  {
    TmuxRepl tmux(home);
    ASSERT_TRUE(tmux.WaitFor("roboplace>")) << tmux.Screen();
    tmux.Type("help show");
    tmux.Keys("Enter");
    ASSERT_TRUE(tmux.WaitFor("Usage")) << tmux.Screen();
    tmux.Type("quit");
    tmux.Keys("Enter");
    ASSERT_TRUE(tmux.WaitForExit()) << tmux.Screen();
  }
  ASSERT_TRUE(fs::exists(home + "/.roboplace_history"));
  EXPECT_NE(ReadFile(home + "/.roboplace_history").find("help"), std::string::npos);
  TmuxRepl tmux(home);
  ASSERT_TRUE(tmux.WaitFor("roboplace>")) << tmux.Screen();
  tmux.Keys("Up");
  tmux.Keys("Up");
  EXPECT_TRUE(tmux.WaitFor("roboplace> help show")) << tmux.Screen();
  tmux.Keys("C-u");
  tmux.Keys("C-d");
}

TEST(ReplTerminal, CtrlCClearsTheLineAndCtrlDQuits) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  const std::string home = MakeTempDir();
  TmuxRepl tmux(home);
  ASSERT_TRUE(tmux.WaitFor("roboplace>")) << tmux.Screen();
  tmux.Type("nonsense that is never run");
  // Read by the line editor first: the terminal turns Ctrl-C into SIGINT at once and drops the
  // input not read yet (this test failed once so).
  ASSERT_TRUE(tmux.WaitFor("roboplace> nonsense that is never run")) << tmux.Screen();
  tmux.Keys("C-c");
  ASSERT_TRUE(tmux.WaitFor("never run^C")) << tmux.Screen();
  tmux.Type("undo");
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("nothing to undo")) << tmux.Screen();
  EXPECT_EQ(tmux.Screen().find("unknown command 'nonsense'"), std::string::npos) << tmux.Screen();
  EXPECT_TRUE(tmux.Alive());
  tmux.Keys("C-d");
  EXPECT_TRUE(tmux.WaitForExit()) << tmux.Screen();
}

TEST(ReplTerminal, CtrlCCancelsARunningPlan) {
  if (!HaveTmux()) GTEST_SKIP() << "tmux is not installed";
  if (!HaveDefaultScene()) GTEST_SKIP() << "no " << DefaultScene();
  const std::string home = MakeTempDir();
  TmuxRepl tmux(home, "repl " + ShellQuote(DefaultScene()));
  ASSERT_TRUE(tmux.WaitFor("loaded scene", 60)) << tmux.Screen();
  // Long enough to be still running when Ctrl-C comes; "plan cancelled" is printed only when
  // the cancel flag was set, however long the planner takes to notice it.
  tmux.Type("plan --starts 1000");
  tmux.Keys("Enter");
  ASSERT_TRUE(tmux.WaitFor("Ctrl-C cancels")) << tmux.Screen();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  tmux.Keys("C-c");
  ASSERT_TRUE(tmux.WaitFor("plan cancelled", 180)) << tmux.Screen();
  tmux.Type("show plan");
  tmux.Keys("Enter");
  EXPECT_TRUE(tmux.WaitFor("no plan yet")) << tmux.Screen();
  EXPECT_TRUE(tmux.Alive());
  tmux.Keys("C-d");
  EXPECT_TRUE(tmux.WaitForExit()) << tmux.Screen();
}

}  // namespace
}  // namespace roboplace::app
