// `roboplace sweep`, `merge` and `study` end to end through the binary: the grid, shards that
// merge to the unsharded output, results independent of --jobs, resume, bad input rejected
// with exit code 2 and a precise message, and the reports.
#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "roboplace/planner/sweep.h"
#include "test_support.h"

namespace roboplace::app {
namespace {

using roboplace::testing::DataPath;
using roboplace::testing::MakeTempDir;
using roboplace::testing::ReadFile;
using roboplace::testing::RunRoboplace;
using roboplace::testing::WriteFile;
using ::testing::HasSubstr;
using ::testing::Not;

// A quick scene (one start, few evaluations) in a fresh folder; returns its path.
std::string WriteScene(const std::string& dir) {
  const std::string yaml = R"(
name: sweep-cli
robots:
  - name: guide
    urdf: )" + DataPath("robots/kuka_kr6r900sixx.urdf") +
                           R"(
    tool: )" + DataPath("tools/guide_tube.yaml") +
                           R"(
    role: guide
    base: {z: 0.8}
    bounds: {x: [-1.2, -0.2], y: [-1.0, 1.0]}
  - name: insert
    urdf: )" + DataPath("robots/kuka_kr6r900sixx.urdf") +
                           R"(
    tool: )" + DataPath("tools/drill.yaml") +
                           R"(
    role: insert
    base: {z: 0.8, yaw_deg: 180}
    bounds: {x: [0.2, 1.2], y: [-1.0, 1.0]}
patient:
  X_WP: {xyz: [0, 0, 1.1], rpy_deg: [0, 0, 0]}
trajectories:
  - {name: T1, entry: [0.0, 0.0, 0.09], target: [0.0, 0.0, 0.03]}
  - {name: T2, entry: [0.05, 0.03, 0.075], target: [0.01, 0.01, 0.02]}
options: {starts: 1, max_evaluations: 150, seed: 3}
verification: {step: 0.005}
allowed_contacts:
  - [guide/tool, insert/tool]
)";
  const std::string path = dir + "/scene.yaml";
  WriteFile(path, yaml);
  return path;
}

class SweepCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = MakeTempDir();
    scene_ = WriteScene(dir_);
  }
  std::string Path(const std::string& name) const { return dir_ + "/" + name; }
  std::string dir_;
  std::string scene_;
};

// Rows of a CSV with the timing column removed.
std::string WithoutTiming(const std::string& csv) {
  planner::CsvTable table = planner::ParseCsv(csv, "csv");
  planner::CsvTable stripped;
  for (std::size_t c = 0; c < table.header.size(); ++c) {
    if (planner::IsTimingColumn(table.header[c])) continue;
    stripped.header.push_back(table.header[c]);
  }
  for (const auto& row : table.rows) {
    std::vector<std::string> fields;
    for (std::size_t c = 0; c < table.header.size(); ++c) {
      if (!planner::IsTimingColumn(table.header[c])) fields.push_back(row[c]);
    }
    stripped.rows.push_back(fields);
  }
  return planner::WriteCsv(stripped);
}

TEST_F(SweepCli, HelpListsTheOptions) {
  const auto sweep = RunRoboplace("sweep --help");
  EXPECT_EQ(sweep.exit_code, 0);
  for (const char* option : {"--k-step", "--k1", "--jobs", "--shard", "--output", "--report",
                             "--metric", "--json", "--fresh"}) {
    EXPECT_THAT(sweep.out, HasSubstr(option));
  }
  EXPECT_EQ(RunRoboplace("merge --help").exit_code, 0);
  const auto study = RunRoboplace("study montecarlo --help");
  EXPECT_EQ(study.exit_code, 0);
  EXPECT_THAT(study.out, HasSubstr("--yaw-range"));
  EXPECT_THAT(study.out, HasSubstr("--plan-seed"));
  const auto fig4 = RunRoboplace("study fig4 --help");
  EXPECT_EQ(fig4.exit_code, 0);
  for (const char* option : {"--solver", "--starts", "--plan-seed", "--weights", "--samples"}) {
    EXPECT_THAT(fig4.out, HasSubstr(option));  // the plan options of docs/studies.md's Fig. 4 rows
  }
  EXPECT_EQ(RunRoboplace("study fig2 --help").exit_code, 0);
}

TEST_F(SweepCli, TheGridHasSixtySixPointsAndShardsPickIdsModuloN) {
  const auto r =
      RunRoboplace("sweep '" + scene_ + "' --shard 22/22 --jobs 2 -o '" + Path("s.csv") + "'");
  ASSERT_NE(r.exit_code, 2) << r.err;
  const planner::CsvTable table = planner::ParseCsv(ReadFile(Path("s.csv")), "s.csv");
  ASSERT_EQ(table.rows.size(), 3u);
  EXPECT_EQ(table.rows[0][0], "21");
  EXPECT_EQ(table.rows[1][0], "43");
  EXPECT_EQ(table.rows[2][0], "65");  // the last of 66
  EXPECT_THAT(r.out, HasSubstr("3 of 66 grid points"));
}

TEST_F(SweepCli, ThreeShardsMergeToTheUnshardedSweepAndJobsDoNotMatter) {
  const std::string grid = " --k-step 0.5";
  const auto full =
      RunRoboplace("sweep '" + scene_ + "'" + grid + " --jobs 1 -o '" + Path("full.csv") + "'");
  ASSERT_NE(full.exit_code, 2) << full.err;
  const auto two =
      RunRoboplace("sweep '" + scene_ + "'" + grid + " --jobs 2 -o '" + Path("jobs2.csv") + "'");
  ASSERT_NE(two.exit_code, 2) << two.err;
  EXPECT_EQ(WithoutTiming(ReadFile(Path("full.csv"))), WithoutTiming(ReadFile(Path("jobs2.csv"))));
  std::string shards;
  for (int i = 1; i <= 3; ++i) {
    const std::string out = Path("shard" + std::to_string(i) + ".csv");
    const auto r = RunRoboplace("sweep '" + scene_ + "'" + grid + " --jobs 2 --shard " +
                                std::to_string(i) + "/3 -o '" + out + "'");
    ASSERT_NE(r.exit_code, 2) << r.err;
    shards += " '" + out + "'";
  }
  const auto merged =
      RunRoboplace("merge" + shards + " -o '" + Path("merged.csv") + "' --expect 6");
  EXPECT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_THAT(merged.err, HasSubstr("merged 6 row(s) from 3 file(s)"));
  EXPECT_EQ(WithoutTiming(ReadFile(Path("merged.csv"))), WithoutTiming(ReadFile(Path("full.csv"))));
  const auto compare = RunRoboplace("merge" + shards + " --compare '" + Path("full.csv") + "'");
  EXPECT_EQ(compare.exit_code, 0) << compare.err;
  // Two shards of three leave ids missing: exit 1 and the ids.
  const auto partial = RunRoboplace("merge '" + Path("shard1.csv") + "' '" + Path("shard2.csv") +
                                    "' --expect 6 -o '" + Path("partial.csv") + "'");
  EXPECT_EQ(partial.exit_code, 1);
  EXPECT_THAT(partial.err, HasSubstr("2 id(s) missing: 2 5"));
}

TEST_F(SweepCli, JsonShardsMergeToo) {
  std::string shards;
  for (int i = 1; i <= 2; ++i) {
    const std::string out = Path("s" + std::to_string(i) + ".json");
    const auto r = RunRoboplace("sweep '" + scene_ + "' --k-step 0.5 --shard " + std::to_string(i) +
                                "/2 -o '" + out + "'");
    ASSERT_NE(r.exit_code, 2) << r.err;
    shards += " '" + out + "'";
  }
  const auto merged = RunRoboplace("merge" + shards + " -o '" + Path("all.json") + "'");
  EXPECT_EQ(merged.exit_code, 0) << merged.err;
  const nlohmann::json j = nlohmann::json::parse(ReadFile(Path("all.json")));
  EXPECT_EQ(j["rows"].size(), 6u);
  EXPECT_EQ(j["grid"]["points"], 6);
  EXPECT_EQ(j["format"], "roboplace-sweep");
}

TEST_F(SweepCli, ResumeSkipsRowsAlreadyInTheOutput) {
  const std::string out = Path("resume.csv");
  const auto first =
      RunRoboplace("sweep '" + scene_ + "' --k-step 0.5 --shard 1/2 -o '" + out + "'");
  ASSERT_NE(first.exit_code, 2) << first.err;
  const std::string before = ReadFile(out);
  const auto second = RunRoboplace("sweep '" + scene_ + "' --k-step 0.5 -o '" + out + "'");
  ASSERT_NE(second.exit_code, 2) << second.err;
  EXPECT_THAT(second.err, HasSubstr("3 row(s) already there, 3 of this share to run"));
  const planner::CsvTable a = planner::ParseCsv(before, "before");
  const planner::CsvTable b = planner::ParseCsv(ReadFile(out), "after");
  ASSERT_EQ(b.rows.size(), 6u);
  // The kept rows are byte-identical, their timing included: they were not run again.
  for (const auto& row : a.rows) {
    const int id = std::stoi(row[0]);
    EXPECT_EQ(b.rows[id], row) << id;
  }
  // Nothing left: a third run plans nothing.
  const std::string complete = ReadFile(out);
  const auto third = RunRoboplace("sweep '" + scene_ + "' --k-step 0.5 -o '" + out + "'");
  EXPECT_THAT(third.err, HasSubstr("6 row(s) already there, 0 of this share to run"));
  EXPECT_EQ(ReadFile(out), complete);
  // Another grid in the same file is refused; --fresh starts over.
  const auto other = RunRoboplace("sweep '" + scene_ + "' --k-step 0.25 -o '" + out + "'");
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_THAT(other.err, HasSubstr("written by a different sweep"));
}

TEST_F(SweepCli, BadRangesAndShardsAreRejectedWithExitCodeTwo) {
  const std::string s = "sweep '" + scene_ + "' ";
  const auto expect_error = [&](const std::string& args, const std::string& message) {
    const auto r = RunRoboplace(s + args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_THAT(r.err, HasSubstr(message)) << args;
    EXPECT_EQ(r.out, "") << args;
  };
  expect_error("--k1 0.8:0.2:0.1", "--k1: '0.8:0.2:0.1': start 0.8 is above end 0.2");
  expect_error("--k2 0:1", "--k2: expected A:B:STEP (e.g. 0:1:0.1), got '0:1'");
  expect_error("--k3 0:1:0", "--k3: '0:1:0': step must be greater than 0");
  expect_error("--k1 0:2:0.5", "--k1: '0:2:0.5': weights must lie in [0, 1], got 2");
  expect_error("--k-step 0.3", "--k-step: 0.3 does not divide 1");
  expect_error("--k-step abc", "--k-step: step 'abc' of 'abc' is not a plain decimal number");
  expect_error("--k1 0.5:0.5:1 --k2 0.5:0.5:1 --k3 0.5:0.5:1",
               "no weight triple of the ranges k1 0.5:0.5:1, k2 0.5:0.5:1, k3 0.5:0.5:1 sums to 1");
  expect_error("--shard 0/3",
               "--shard: expected I/N with integers 1 <= I <= N <= 100000 (e.g. "
               "2/8), got '0/3'");
  expect_error("--shard 4/3", "got '4/3'");
  expect_error("--shard 3", "got '3'");
  expect_error("--shard a/b", "got 'a/b'");
  expect_error("--jobs 0", "--jobs: must be >= 1, got 0");
  expect_error("-o out.txt", "-o: 'out.txt': expected a file name ending in .csv or .json");
  expect_error("--weights 1,0,0", "--weights: sweep sets k1, k2, k3 itself");
  expect_error("--threads 2", "--threads: sweep plans each point with one thread; use --jobs");
  expect_error("--report r.html --metric speed", "--metric: unknown metric 'speed'");
  const auto missing = RunRoboplace("sweep '" + Path("nope.yaml") + "'");
  EXPECT_EQ(missing.exit_code, 2);
  const auto merge = RunRoboplace("merge a.csv b.json");
  EXPECT_EQ(merge.exit_code, 2);
  EXPECT_THAT(merge.err, HasSubstr("are of different types"));
}

TEST_F(SweepCli, ReportsAreSelfContainedAndDeterministic) {
  const auto r = RunRoboplace("sweep '" + scene_ + "' --k-step 0.5 -o '" + Path("s.json") +
                              "' --report '" + Path("a.html") + "' --metric min_j5_distance");
  ASSERT_NE(r.exit_code, 2) << r.err;
  const std::string html = ReadFile(Path("a.html"));
  EXPECT_THAT(html, HasSubstr("Content-Security-Policy"));
  EXPECT_THAT(html, HasSubstr("Weight simplex"));
  EXPECT_THAT(html, HasSubstr("Dexterity versus separation"));
  EXPECT_THAT(html, HasSubstr("c guide"));
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("nan")));
  // The report of the merged file is the sweep's report, the command line in the footer aside.
  const auto m = RunRoboplace("merge '" + Path("s.json") + "' -o '" + Path("m.json") +
                              "' --report '" + Path("b.html") + "' --metric min_j5_distance");
  EXPECT_EQ(m.exit_code, 0) << m.err;
  const auto body = [](const std::string& page) { return page.substr(0, page.find("<footer")); };
  EXPECT_EQ(body(ReadFile(Path("b.html"))), body(html));
  // An unknown metric is refused before any planning.
  const auto bad = RunRoboplace("merge '" + Path("s.json") + "' --report '" + Path("c.html") +
                                "' --metric speed");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--metric: unknown metric 'speed' (expected one of Q, c, phi"));
}

TEST_F(SweepCli, MonteCarloRunsShardsAndReports) {
  const auto bad = RunRoboplace("study montecarlo '" + scene_ + "' --samples 2 --yaw-range 30:10");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--yaw-range: expected MIN:MAX with MIN <= MAX, got 30:10"));
  const auto carry = RunRoboplace("study montecarlo '" + scene_ + "' --samples 2 --carry head");
  EXPECT_EQ(carry.exit_code, 2);
  EXPECT_THAT(carry.err, HasSubstr("--carry: the scene has no environment object 'head'"));

  const auto r =
      RunRoboplace("study montecarlo '" + scene_ + "' --samples 4 --seed 5 --jobs 2 --json -o '" +
                   Path("mc.csv") + "' --report '" + Path("mc.html") + "'");
  ASSERT_NE(r.exit_code, 2) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["summary"]["samples"], 4);
  EXPECT_EQ(j["summary"]["trajectories"], 8);
  EXPECT_EQ(j["rows"].size(), 4u);
  EXPECT_THAT(ReadFile(Path("mc.html")), HasSubstr("Failures by reason"));
  std::string shards;
  for (int i = 1; i <= 2; ++i) {
    const std::string out = Path("mc" + std::to_string(i) + ".csv");
    const auto s = RunRoboplace("study montecarlo '" + scene_ + "' --samples 4 --seed 5 --shard " +
                                std::to_string(i) + "/2 -o '" + out + "'");
    ASSERT_NE(s.exit_code, 2) << s.err;
    shards += " '" + out + "'";
  }
  const auto merged = RunRoboplace("merge" + shards + " --compare '" + Path("mc.csv") + "'");
  EXPECT_EQ(merged.exit_code, 0) << merged.err;
}

TEST_F(SweepCli, Fig4AndFig2StudiesPrintTheirFigures) {
  const auto fig4 = RunRoboplace("study fig4 '" + scene_ + "' --min-trajectories 4 --jobs 2 -o '" +
                                 Path("fig4.json") + "' --report '" + Path("fig4.html") + "'");
  ASSERT_NE(fig4.exit_code, 2) << fig4.err;
  EXPECT_THAT(fig4.out, HasSubstr("mean deterioration"));
  EXPECT_THAT(fig4.out, HasSubstr("the paper: about 35 %"));
  EXPECT_THAT(fig4.out, HasSubstr("Fig. 3 reading"));
  const nlohmann::json j = nlohmann::json::parse(ReadFile(Path("fig4.json")));
  EXPECT_EQ(j["samples"], 2);
  // Each of the 4 plans verified (or infeasible), printed with its check; the Fig. 3 reading
  // adds them up per weighting.
  ASSERT_EQ(j["plans"].size(), 4u);
  int executed_without = 0;
  for (const nlohmann::json& plan : j["plans"]) {
    EXPECT_EQ(plan["trajectories"], 2);
    EXPECT_EQ(plan["verified"].get<bool>(), plan["executed"] == 2 && plan["feasible"].get<bool>());
    if (!plan["separation"].get<bool>()) executed_without += plan["executed"].get<int>();
    const std::string line =
        plan["feasible"].get<bool>()
            ? fmt::format("verified {}, {}/2 trajectories executed",
                          plan["verified"].get<bool>() ? "yes" : "no", plan["executed"].get<int>())
            : std::string("not verified (plan infeasible)");
    EXPECT_THAT(fig4.out, HasSubstr(line));
  }
  EXPECT_EQ(j["fig3"]["without"]["plans"], 2);
  EXPECT_EQ(j["fig3"]["without"]["executed"], executed_without);
  EXPECT_TRUE(j["fig3"]["with"].contains("robot_collisions"));
  const std::string fig4_html = ReadFile(Path("fig4.html"));
  EXPECT_THAT(fig4_html, HasSubstr("C1d"));
  EXPECT_THAT(fig4_html, HasSubstr("Fig. 3: the plans verified"));
  const auto fig2 =
      RunRoboplace("study fig2 '" + scene_ + "' --json --report '" + Path("fig2.html") + "'");
  ASSERT_NE(fig2.exit_code, 2) << fig2.err;
  const nlohmann::json cases = nlohmann::json::parse(fig2.out)["cases"];
  ASSERT_EQ(cases.size(), 3u);
  for (const nlohmann::json& c : cases) {
    const nlohmann::json& v = c["verification"];
    EXPECT_EQ(v["feasible"], c["feasible"]);
    EXPECT_EQ(v["trajectories"], 2);
    EXPECT_EQ(v["verified"].get<bool>(), v["feasible"].get<bool>() && v["executed"] == 2);
    EXPECT_EQ(v["min_clearance"]["distance"].is_null(), !v["feasible"].get<bool>());
  }
  const std::string fig2_html = ReadFile(Path("fig2.html"));
  EXPECT_THAT(fig2_html, HasSubstr("Side view"));
  EXPECT_THAT(fig2_html, HasSubstr("<th>verified</th>"));
  // The text output prints each plan's check under it.
  const auto fig2_text = RunRoboplace("study fig2 '" + scene_ + "'");
  for (const nlohmann::json& c : cases) {
    if (c["feasible"].get<bool>()) {
      EXPECT_THAT(fig2_text.out, HasSubstr(fmt::format("{}/2 trajectories executed, min clearance",
                                                       c["verification"]["executed"].get<int>())));
    }
  }
}

}  // namespace
}  // namespace roboplace::app
