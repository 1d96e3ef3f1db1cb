#include "roboplace/planner/sweep.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "parallel.h"
#include "roboplace/planner/optimizer.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

using ::testing::HasSubstr;

// The message of the std::invalid_argument that `f` throws ("" when it does not throw).
template <typename F>
std::string InvalidArgumentMessage(F f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

template <typename F>
std::string RuntimeErrorMessage(F f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

SweepRow MakeRow(int id, double k1, double k2, double k3) {
  SweepRow row;
  row.id = id;
  row.k1 = k1;
  row.k2 = k2;
  row.k3 = k3;
  row.Q = 1.0 / 3.0 + id;
  row.c = {1.25 + id * 0.1, 2.0 / 7.0 + 1.0};
  row.phi = {0.1 * id, 0.3};
  row.e = 2.5;
  row.min_j5_distance = 0.4;
  row.min_clearance = id % 2 == 0 ? std::numeric_limits<double>::quiet_NaN() : 0.0123;
  row.execution_rate = 1.0;
  row.feasible = id % 3 != 0;
  row.x = {-0.7, 0.65};
  row.y = {0.1, -1e-5};
  row.roll_deg = {{12.5}, {-170.25}};
  row.reason = id == 4 ? "collision: guide/link_3, \"insert\"/tool" : "";
  row.seconds = 0.5 + id;
  return row;
}

const SweepLayout kTwoRobots{2, 1};

TEST(SweepGrid, StepOneTenthGivesSixtySixPointsSummingExactlyToOne) {
  const SweepGrid grid = MakeSweepGrid({});
  ASSERT_EQ(grid.points.size(), 66u);
  EXPECT_EQ(grid.denominator, 10);
  EXPECT_EQ(grid.k1, "0:1:0.1");
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> seen;
  for (std::size_t i = 0; i < grid.points.size(); ++i) {
    const SweepPoint& p = grid.points[i];
    EXPECT_EQ(p.id, static_cast<int>(i));
    EXPECT_EQ(p.n1 + p.n2 + p.n3, 10);
    EXPECT_GE(p.n3, 0);
    seen.insert({p.n1, p.n2, p.n3});
  }
  EXPECT_EQ(seen.size(), 66u);
  // Ids: k1 ascending, then k2 ascending.
  EXPECT_EQ(grid.points[0].k3(), 1.0);
  EXPECT_EQ(grid.points[1].k2(), 0.1);
  EXPECT_EQ(grid.points[65].k1(), 1.0);
  // The paper's weights are a grid point, exactly as the decimal reads.
  bool has_paper = false;
  for (const SweepPoint& p : grid.points) {
    has_paper = has_paper || (p.k1() == 0.1 && p.k2() == 0.6 && p.k3() == 0.3);
  }
  EXPECT_TRUE(has_paper);
}

TEST(SweepGrid, PointCountFollowsTheTriangularNumbers) {
  EXPECT_EQ(MakeSweepGrid({.k_step = "0.05"}).points.size(), 231u);  // 21 * 22 / 2
  EXPECT_EQ(MakeSweepGrid({.k_step = "0.25"}).points.size(), 15u);
  EXPECT_EQ(MakeSweepGrid({.k_step = "1"}).points.size(), 3u);
  EXPECT_EQ(MakeSweepGrid({.k_step = "0.01"}).points.size(), 5151u);
}

TEST(SweepGrid, RangesRestrictTheSimplex) {
  // k1 fixed at 0.1, k2 from 0 to 0.9: k3 follows.
  const SweepGrid grid = MakeSweepGrid({.k1 = "0.1:0.1:0.1", .k2 = "0:0.9:0.1"});
  ASSERT_EQ(grid.points.size(), 10u);
  for (const SweepPoint& p : grid.points) EXPECT_EQ(p.n1, 1);
  EXPECT_EQ(grid.points.back().n3, 0);
  // Mixed decimals: the common denominator is 100.
  const SweepGrid fine = MakeSweepGrid({.k_step = "0.05", .k1 = "0:0.5:0.25", .k3 = "0.3:0.3:1"});
  EXPECT_EQ(fine.denominator, 100);
  ASSERT_EQ(fine.points.size(), 3u);
  EXPECT_EQ(fine.points[1].k1(), 0.25);
  EXPECT_EQ(fine.points[1].k2(), 0.45);
  EXPECT_EQ(fine.points[1].k3(), 0.3);
  EXPECT_EQ(fine.k3, "0.3:0.3:1");
}

TEST(SweepGrid, IdsAreIndependentOfHowTheSpecIsSpelled) {
  const SweepGrid a = MakeSweepGrid({.k_step = "0.1"});
  const SweepGrid b = MakeSweepGrid({.k_step = "0.10", .k1 = "0:1.0:0.1"});
  ASSERT_EQ(a.points.size(), b.points.size());
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    EXPECT_EQ(a.points[i].k1(), b.points[i].k1());
    EXPECT_EQ(a.points[i].k2(), b.points[i].k2());
  }
}

TEST(SweepGrid, BadRangesAreRejectedWithThePreciseProblem) {
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k1 = "0.1:0.5"}); }),
            "--k1: expected A:B:STEP (e.g. 0:1:0.1), got '0.1:0.5'");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k2 = "0.8:0.2:0.1"}); }),
            "--k2: '0.8:0.2:0.1': start 0.8 is above end 0.2");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k3 = "0:1:0"}); }),
            "--k3: '0:1:0': step must be greater than 0");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k1 = "0:1.5:0.1"}); }),
            "--k1: '0:1.5:0.1': weights must lie in [0, 1], got 1.5");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k1 = "-0.1:1:0.1"}); }),
            "--k1: start '-0.1' of '-0.1:1:0.1' is not a plain decimal number such as 0.25");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k1 = "0:1:0.1e-1"}); }),
            "--k1: step '0.1e-1' of '0:1:0.1e-1' is not a plain decimal number such as 0.25");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k1 = "0:1:0.0000001"}); }),
            "--k1: step '0.0000001' of '0:1:0.0000001' has more than 6 decimals");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k_step = "0.3"}); }),
            "--k-step: 0.3 does not divide 1 (use e.g. 0.1, 0.05, 0.2, 0.25)");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k_step = "abc"}); }),
            "--k-step: step 'abc' of 'abc' is not a plain decimal number such as 0.25");
  EXPECT_EQ(InvalidArgumentMessage([] { MakeSweepGrid({.k_step = "0"}); }),
            "--k-step: '0': step must be greater than 0");
  EXPECT_THAT(InvalidArgumentMessage([] { MakeSweepGrid({.k1 = "0:1:0.0001"}); }),
              HasSubstr("10001 values, at most 1001"));
  EXPECT_EQ(InvalidArgumentMessage(
                [] { MakeSweepGrid({.k1 = "0.5:0.5:1", .k2 = "0.5:0.5:1", .k3 = "0.5:0.5:1"}); }),
            "no weight triple of the ranges k1 0.5:0.5:1, k2 0.5:0.5:1, k3 0.5:0.5:1 sums to 1");
}

TEST(SweepShard, ParsesIOverNAndRejectsEverythingElse) {
  const Shard s = ParseShard("2/3");
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 3);
  for (const char* bad :
       {"0/3", "4/3", "3", "1/0", "a/b", "1/3x", "/3", "1/", "-1/3", "1/200000", " 1/3", ""}) {
    EXPECT_EQ(InvalidArgumentMessage([&] { ParseShard(bad); }),
              std::string("--shard: expected I/N with integers 1 <= I <= N <= 100000 (e.g. 2/8), "
                          "got '") +
                  bad + "'")
        << bad;
  }
}

TEST(SweepShard, ShardsPartitionTheGridDeterministically) {
  const SweepGrid grid = MakeSweepGrid({});
  std::map<int, int> owner;
  std::size_t total = 0;
  for (int i = 1; i <= 4; ++i) {
    const std::vector<SweepPoint> points = ShardPoints(grid, {i, 4});
    total += points.size();
    // Balanced: 66 = 17 + 17 + 16 + 16.
    EXPECT_EQ(points.size(), i <= 2 ? 17u : 16u);
    for (const SweepPoint& p : points) {
      EXPECT_TRUE(owner.emplace(p.id, i).second) << p.id;
    }
  }
  EXPECT_EQ(total, 66u);
  EXPECT_EQ(ShardPoints(grid, {1, 1}).size(), 66u);
  EXPECT_EQ(ShardPoints(grid, {2, 4}).front().id, 1);
}

TEST(SweepNumbers, FormatNumberRoundTripsEveryDouble) {
  for (double v : {0.1, 1.0 / 3.0, -2.5e-7, 123456789.125, 1e300, 0.30000000000000004}) {
    EXPECT_EQ(ParseNumber(FormatNumber(v), "v"), v) << FormatNumber(v);
  }
  EXPECT_EQ(FormatNumber(0.1), "0.1");
  EXPECT_EQ(FormatNumber(-0.0), "0");
  EXPECT_EQ(FormatNumber(1.0), "1");
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::quiet_NaN()), "");
  EXPECT_TRUE(std::isnan(ParseNumber("", "v")));
  EXPECT_EQ(FormatNumber(std::numeric_limits<double>::infinity()), "inf");
  EXPECT_EQ(RuntimeErrorMessage([] { ParseNumber("1.2.3", "file: line 2: column Q"); }),
            "file: line 2: column Q: not a number: '1.2.3'");
}

TEST(SweepCsv, HeaderNamesEveryColumnOfTheIssue) {
  const std::vector<std::string> header = SweepCsvHeader(kTwoRobots);
  const std::vector<std::string> expected = {"id",
                                             "k1",
                                             "k2",
                                             "k3",
                                             "Q",
                                             "c_r1",
                                             "c_r2",
                                             "phi_r1",
                                             "phi_r2",
                                             "e",
                                             "min_j5_distance",
                                             "min_clearance",
                                             "execution_rate",
                                             "feasible",
                                             "x_r1",
                                             "y_r1",
                                             "x_r2",
                                             "y_r2",
                                             "roll_r1_deg",
                                             "roll_r2_deg",
                                             "reason",
                                             "seconds"};
  EXPECT_EQ(header, expected);
  const std::vector<std::string> per_trajectory = SweepCsvHeader({2, 3});
  EXPECT_THAT(per_trajectory, ::testing::Contains("roll_r2_t3_deg"));
}

TEST(SweepCsv, WritesAndReadsBackEveryFieldExactly) {
  std::vector<SweepRow> rows;
  for (int id = 0; id < 6; ++id) rows.push_back(MakeRow(id, 0.1 * id, 0.0, 1.0 - 0.1 * id));
  const std::string csv = SweepToCsv(kTwoRobots, rows);
  SweepLayout layout;
  const std::vector<SweepRow> back = SweepFromCsv(csv, "sweep.csv", &layout);
  EXPECT_EQ(layout, kTwoRobots);
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_TRUE(SameResult(rows[i], back[i])) << i;
    EXPECT_EQ(rows[i].seconds, back[i].seconds);
  }
  // Reading and rewriting reproduces the bytes (what makes merges exact).
  EXPECT_EQ(SweepToCsv(layout, back), csv);
  // The quoted reason survives.
  EXPECT_EQ(back[4].reason, "collision: guide/link_3, \"insert\"/tool");
  EXPECT_THAT(csv, HasSubstr("\"collision: guide/link_3, \"\"insert\"\"/tool\""));
}

TEST(SweepCsv, RowsNotMatchingTheLayoutAreRefused) {
  SweepRow row = MakeRow(0, 0, 0, 1);
  row.c.pop_back();
  EXPECT_THAT(InvalidArgumentMessage([&] { SweepToCsv(kTwoRobots, {row}); }),
              HasSubstr("sweep row 0: per-robot values do not match 2 robots"));
}

TEST(SweepCsv, BadFilesNameTheLineAndColumn) {
  const std::string header = "id,k1\n";
  EXPECT_EQ(RuntimeErrorMessage([&] { SweepFromCsv(header, "s.csv"); }),
            "s.csv: missing column 'k2'");
  std::string csv = SweepToCsv(kTwoRobots, {MakeRow(0, 0, 0, 1), MakeRow(1, 0, 0.1, 0.9)});
  const std::string broken = csv.replace(csv.find("0.9,"), 3, "x.9");
  EXPECT_EQ(RuntimeErrorMessage([&] { SweepFromCsv(broken, "s.csv"); }),
            "s.csv: line 3: column k3: not a number: 'x.9'");
  EXPECT_EQ(RuntimeErrorMessage([] { ParseCsv("a,b\n1,2,3\n", "t.csv"); }),
            "t.csv: row 2: 3 fields, the header has 2");
  EXPECT_EQ(RuntimeErrorMessage([] { ParseCsv("a,b\n\"1,2\n", "t.csv"); }),
            "t.csv: line 2: unterminated quoted field");
  EXPECT_EQ(RuntimeErrorMessage([] { ParseCsv("", "t.csv"); }),
            "t.csv: empty file, expected a CSV header");
}

TEST(SweepCsv, AcceptsWindowsLineEnds) {
  const CsvTable table = ParseCsv("id,x\r\n0,1\r\n1,\"a\r\nb\"\r\n", "t.csv");
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.rows[1][1], "a\r\nb");
}

TEST(SweepJson, WritesAndReadsBackEveryFieldExactly) {
  std::vector<SweepRow> rows;
  for (int id = 0; id < 5; ++id) rows.push_back(MakeRow(id, 0.0, 0.1 * id, 1.0 - 0.1 * id));
  SweepMeta meta{"phantom", {"guide", "insert"}, "0:1:0.1", "0:1:0.1", "0:1:0.1", 66};
  const nlohmann::json j = SweepToJson(meta, rows);
  EXPECT_TRUE(j["rows"][0]["min_clearance"].is_null());
  SweepMeta back_meta;
  const std::vector<SweepRow> back =
      SweepFromJson(nlohmann::json::parse(j.dump(2)), "s.json", &back_meta);
  ASSERT_EQ(back.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_TRUE(SameResult(rows[i], back[i])) << i;
  EXPECT_EQ(back_meta.grid_points, 66);
  EXPECT_EQ(back_meta.robots, meta.robots);
  EXPECT_EQ(SweepToJson(back_meta, back).dump(2), j.dump(2));
  EXPECT_THAT(RuntimeErrorMessage([] {
                SweepFromJson({{"format", "x"}}, "s.json");
              }),
              HasSubstr("s.json: not a sweep file"));
}

TEST(SweepResume, KeepsMatchingRowsAndRunsOnlyTheRest) {
  const SweepGrid grid = MakeSweepGrid({});
  std::vector<SweepRow> existing;
  for (int id : {0, 5, 7}) {
    const SweepPoint& p = grid.points[id];
    existing.push_back(MakeRow(id, p.k1(), p.k2(), p.k3()));
  }
  const std::vector<SweepRow> kept = RowsToResume(grid, existing, "out.csv");
  EXPECT_EQ(kept.size(), 3u);
  const std::vector<SweepPoint> pending = PendingPoints(grid.points, kept);
  EXPECT_EQ(pending.size(), 63u);
  for (const SweepPoint& p : pending) EXPECT_TRUE(p.id != 0 && p.id != 5 && p.id != 7);
  // Shard + resume: only this shard's missing points remain.
  EXPECT_EQ(PendingPoints(ShardPoints(grid, {1, 2}), kept).size(), 32u);  // 33 minus ids 0
}

TEST(SweepResume, RefusesAFileOfAnotherSweep) {
  const SweepGrid grid = MakeSweepGrid({});
  EXPECT_EQ(RuntimeErrorMessage([&] { RowsToResume(grid, {MakeRow(3, 0.5, 0.2, 0.3)}, "o.csv"); }),
            "o.csv: row id 3 has k = (0.5, 0.2, 0.3), the grid has (0, 0.3, 0.7): written by a "
            "different sweep; choose another output file or remove it");
  EXPECT_THAT(RuntimeErrorMessage([&] { RowsToResume(grid, {MakeRow(70, 0, 0, 1)}, "o.csv"); }),
              HasSubstr("o.csv: row id 70 is not a point of this grid (66 points)"));
}

std::vector<SweepRow> GridRows(const std::vector<SweepPoint>& points) {
  std::vector<SweepRow> rows;
  for (const SweepPoint& p : points) rows.push_back(MakeRow(p.id, p.k1(), p.k2(), p.k3()));
  return rows;
}

TEST(SweepMerge, ThreeShardsMergeToTheUnshardedFile) {
  const SweepGrid grid = MakeSweepGrid({});
  const std::string full = SweepToCsv(kTwoRobots, GridRows(grid.points));
  std::vector<std::pair<std::string, CsvTable>> parts;
  for (int i = 3; i >= 1; --i) {  // any order
    std::vector<SweepRow> rows = GridRows(ShardPoints(grid, {i, 3}));
    for (SweepRow& row : rows) row.seconds += 100.0;  // timings vary between runs
    const std::string name = "shard" + std::to_string(i) + ".csv";
    parts.emplace_back(name, ParseCsv(SweepToCsv(kTwoRobots, rows), name));
  }
  MergeSummary summary;
  const CsvTable merged = MergeCsvTables(parts, 66, &summary);
  EXPECT_EQ(summary.files, 3);
  EXPECT_EQ(summary.rows, 66);
  EXPECT_EQ(summary.duplicates, 0);
  EXPECT_TRUE(summary.missing.empty());
  EXPECT_EQ(CompareCsvTables(merged, ParseCsv(full, "full.csv")), "");
  // Byte-identical once the timing column agrees.
  CsvTable untimed = merged;
  const CsvTable full_table = ParseCsv(full, "full.csv");
  for (std::size_t i = 0; i < untimed.rows.size(); ++i) {
    untimed.rows[i].back() = full_table.rows[i].back();
  }
  EXPECT_EQ(WriteCsv(untimed), full);
}

TEST(SweepMerge, OverlapsAreDroppedConflictsAndGapsReported) {
  const SweepGrid grid = MakeSweepGrid({});
  const std::vector<SweepRow> rows = GridRows(grid.points);
  const std::vector<SweepRow> first(rows.begin(), rows.begin() + 40);
  std::vector<SweepRow> second(rows.begin() + 30, rows.begin() + 60);
  MergeSummary summary;
  MergeCsvTables({{"a.csv", ParseCsv(SweepToCsv(kTwoRobots, first), "a.csv")},
                  {"b.csv", ParseCsv(SweepToCsv(kTwoRobots, second), "b.csv")}},
                 66, &summary);
  EXPECT_EQ(summary.rows, 60);
  EXPECT_EQ(summary.duplicates, 10);
  EXPECT_EQ(summary.missing, (std::vector<int>{60, 61, 62, 63, 64, 65}));
  second[0].Q += 1.0;  // id 30 now disagrees
  EXPECT_THAT(RuntimeErrorMessage([&] {
                MergeCsvTables({{"a.csv", ParseCsv(SweepToCsv(kTwoRobots, first), "a.csv")},
                                {"b.csv", ParseCsv(SweepToCsv(kTwoRobots, second), "b.csv")}},
                               0, nullptr);
              }),
              HasSubstr("row id 30 differs between a.csv and b.csv in column Q"));
  EXPECT_THAT(RuntimeErrorMessage([&] {
                MergeCsvTables({{"a.csv", ParseCsv(SweepToCsv(kTwoRobots, first), "a.csv")},
                                {"c.csv", ParseCsv(SweepToCsv({3, 1}, {}), "c.csv")}},
                               0, nullptr);
              }),
              HasSubstr("c.csv: columns differ from a.csv"));
}

TEST(SweepMerge, JsonShardsMergeToTheUnshardedDocument) {
  const SweepGrid grid = MakeSweepGrid({.k_step = "0.25"});
  const SweepMeta meta{"phantom", {"guide", "insert"},
                       grid.k1,   grid.k2,
                       grid.k3,   static_cast<int>(grid.points.size())};
  const nlohmann::json full = SweepToJson(meta, GridRows(grid.points));
  std::vector<std::pair<std::string, nlohmann::json>> parts;
  for (int i = 1; i <= 2; ++i) {
    std::vector<SweepRow> rows = GridRows(ShardPoints(grid, {i, 2}));
    for (SweepRow& row : rows) row.seconds *= 3.0;
    parts.emplace_back("s.json", nlohmann::json::parse(SweepToJson(meta, rows).dump(2)));
  }
  MergeSummary summary;
  const nlohmann::json merged = MergeJsonTables(parts, 0, &summary);
  EXPECT_EQ(summary.rows, 15);
  EXPECT_TRUE(summary.missing.empty());
  EXPECT_EQ(CompareJsonTables(merged, full), "");
  parts.pop_back();
  MergeJsonTables(parts, 0, &summary);
  EXPECT_EQ(summary.missing.size(), 7u);  // the expected count comes from grid.points
}

TEST(SweepParallel, RunsEveryItemOnceOnAnyNumberOfThreads) {
  for (int jobs : {1, 2, 5, 64}) {
    std::vector<std::atomic<int>> hits(100);
    std::set<int> workers;
    std::mutex mutex;
    RunInParallel(100, jobs, [&](int item, int worker) {
      hits[item]++;
      const std::lock_guard<std::mutex> lock(mutex);
      workers.insert(worker);
    });
    for (const auto& h : hits) EXPECT_EQ(h.load(), 1);
    for (int w : workers) EXPECT_LT(w, jobs);
  }
}

TEST(SweepParallel, RethrowsTheFirstFailureAndHonoursCancel) {
  EXPECT_THROW(RunInParallel(50, 2,
                             [](int item, int) {
                               if (item == 7) throw std::runtime_error("item 7 failed");
                             }),
               std::runtime_error);
  std::atomic<bool> cancel{true};
  std::atomic<int> ran{0};
  RunInParallel(
      50, 2, [&](int, int) { ran++; }, &cancel);
  EXPECT_EQ(ran.load(), 0);
  EXPECT_THROW(RunInParallel(1, 0, [](int, int) {}), std::invalid_argument);
}

// A small two-robot scene, planned quickly (one start, few evaluations): the tests check how
// sweeps run, not how good the plans are.
Scene SmallScene() {
  const std::string yaml = R"(
name: sweep-test
robots:
  - name: guide
    urdf: ../robots/kuka_kr6r900sixx.urdf
    tool: ../tools/guide_tube.yaml
    role: guide
    base: {z: 0.8}
    bounds: {x: [-1.2, -0.2], y: [-1.0, 1.0]}
  - name: insert
    urdf: ../robots/kuka_kr6r900sixx.urdf
    tool: ../tools/drill.yaml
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
  return LoadSceneFromString(yaml, roboplace::testing::DataPath("scenes/sweep_test.yaml"));
}

TEST(SweepRun, RowsAreIdenticalWhateverTheNumberOfJobs) {
  const Scene scene = SmallScene();
  const SweepGrid grid = MakeSweepGrid({.k_step = "0.5"});
  ASSERT_EQ(grid.points.size(), 6u);
  std::vector<int> progress_done;
  const std::vector<SweepRow> one =
      RunSweep(scene, grid.points, {.jobs = 1}, [&](const SweepRow&, const SweepProgress& p) {
        progress_done.push_back(p.done);
        EXPECT_EQ(p.total, 6);
      });
  const std::vector<SweepRow> two = RunSweep(scene, grid.points, {.jobs = 2});
  EXPECT_EQ(progress_done, (std::vector<int>{1, 2, 3, 4, 5, 6}));
  ASSERT_EQ(one.size(), 6u);
  ASSERT_EQ(two.size(), 6u);
  for (std::size_t i = 0; i < one.size(); ++i) {
    EXPECT_EQ(one[i].id, static_cast<int>(i));
    EXPECT_TRUE(SameResult(one[i], two[i])) << "id " << i;
    EXPECT_GT(one[i].seconds, 0.0);
  }
  // Byte-identical files but for the timing column.
  EXPECT_EQ(CompareCsvTables(ParseCsv(SweepToCsv(SweepLayoutOf(scene), one), "1"),
                             ParseCsv(SweepToCsv(SweepLayoutOf(scene), two), "2")),
            "");
}

TEST(SweepRun, ARowIsThePlanOfItsWeights) {
  const Scene scene = SmallScene();
  const SweepGrid grid = MakeSweepGrid({.k_step = "0.5"});
  const SweepPoint& point = grid.points[1];  // (0, 0.5, 0.5)
  const SweepRow row = RunSweepPoint(scene, point, nullptr);
  const Scene weighted = SceneForWeights(scene, 0.0, 0.5, 0.5);
  EXPECT_EQ(weighted.options.threads, 1);
  EXPECT_EQ(weighted.verification.robustness_samples, 0);
  const PlanResult plan = Plan(weighted);
  EXPECT_EQ(row.Q, plan.cost.Q);
  EXPECT_EQ(row.k2, 0.5);
  EXPECT_EQ(row.x[1], plan.placement.base_xy[1].x());
  EXPECT_EQ(row.feasible, plan.status == PlanStatus::kFeasible);
  if (row.feasible) {
    EXPECT_FALSE(std::isnan(row.min_clearance));  // verified
    EXPECT_GE(row.execution_rate, 0.0);
  } else {
    EXPECT_EQ(row.reason, plan.reason);
  }
}

TEST(SweepRun, ACancelledSweepKeepsNoHalfDoneRow) {
  const Scene scene = SmallScene();
  const SweepGrid grid = MakeSweepGrid({.k_step = "0.5"});
  std::atomic<bool> cancel{false};
  const std::vector<SweepRow> rows = RunSweep(scene, grid.points, {.jobs = 1, .cancel = &cancel},
                                              [&](const SweepRow&, const SweepProgress& p) {
                                                if (p.done == 2) cancel = true;
                                              });
  EXPECT_EQ(rows.size(), 2u);
  EXPECT_THROW(RunSweep(scene, grid.points, {.jobs = 0}), std::invalid_argument);
}

}  // namespace
}  // namespace roboplace::planner
