// Sweeps of the objective's weights k1, k2, k3 over the simplex k1 + k2 + k3 = 1: the grid, its
// shards, one planned-and-verified row per weight triple, the CSV and JSON files that hold the
// rows, resuming and merging them.
//
// The grid is exact: weights are decimal numbers (at most 6 decimals) held as integers over a
// common denominator 10^d, so step 0.1 gives exactly the 66 triples (n1, n2, 10 - n1 - n2) / 10
// and never loses or duplicates a point to rounding. Point ids run 0, 1, ... in order of k1
// ascending, then k2 ascending (id 0 is (0, 0, 1) on the full grid); they depend only on the grid
// specification, never on shards, jobs or timing. Shard I/N (1-based) holds the points whose
// id % N == I - 1: a deterministic, interleaved and therefore balanced share.
//
// Each point is planned with threads = 1 on its own copy of the scene (the point's weights; the
// scene's seed, solver and starts) and verified with robustness off, so a row is a deterministic
// function of the scene and the point: rows are identical whatever the number of jobs or shards,
// and the only column that varies between runs is the wall time `seconds` (the last CSV column).
//
// Files (docs/sweeps.md): CSV with one row per point sorted by id, or JSON
// {"format": "roboplace-sweep", ..., "rows": [...]}. Numbers are written in the shortest form
// that reads back to the same double, so reading and rewriting a file reproduces its bytes, and
// merging shard files (MergeCsvTables / MergeJsonTables, keyed by the `id` column) gives the
// bytes of the unsharded file except the timing columns. The merge is generic over id-keyed
// tables and serves the Monte Carlo study files as well (study.h).
//
// Usage:
//   SweepGrid grid = MakeSweepGrid({.k_step = "0.1"});            // 66 points
//   std::vector<SweepPoint> mine = ShardPoints(grid, ParseShard("2/3"));
//   std::vector<SweepRow> rows = RunSweep(scene, mine, {.jobs = 2}, on_progress);
//   WriteFile("sweep.csv", SweepToCsv(SweepLayoutOf(scene), rows));
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

class CollisionWorld;

/// What to sweep. Each range is "A:B:STEP" (decimals in [0, 1], A <= B, STEP > 0, both ends
/// included when STEP divides B - A); a range left empty means every value of the grid, i.e.
/// 0:1:k_step. Points are the triples of the three ranges that sum to exactly 1. Every member has
/// an initializer, so `{.k_step = "0.05"}` names only what it sets.
struct SweepGridSpec {
  std::string k_step = "0.1";  ///< Step of the ranges not given; must divide 1 (0.1, 0.05, 0.25).
  std::string k1{};            ///< "" = 0:1:k_step.
  std::string k2{};
  std::string k3{};
};

/// One weight triple: k_i = n_i / denominator exactly.
struct SweepPoint {
  int id = 0;
  std::int64_t n1 = 0, n2 = 0, n3 = 0;
  std::int64_t denominator = 1;
  double k1() const { return static_cast<double>(n1) / static_cast<double>(denominator); }
  double k2() const { return static_cast<double>(n2) / static_cast<double>(denominator); }
  double k3() const { return static_cast<double>(n3) / static_cast<double>(denominator); }
};

struct SweepGrid {
  SweepGridSpec spec;              ///< As given.
  std::string k1, k2, k3;          ///< The ranges actually used, "A:B:STEP" in canonical form.
  std::int64_t denominator = 1;    ///< 10^decimals.
  std::vector<SweepPoint> points;  ///< Sorted by id; points[i].id == i.
};

/// Largest grid MakeSweepGrid builds, and the most values one range may have.
inline constexpr int kMaxSweepPoints = 100000;
inline constexpr int kMaxRangeValues = 1001;

/// Builds the grid. Throws std::invalid_argument naming the option and the offending text:
/// "--k1: expected A:B:STEP, got '0.1:0.5'", "--k2: 0.8:0.2:0.1: start 0.8 is above end 0.2",
/// "--k-step: 0.3 does not divide 1", "--k3: ...: more than 6 decimals", "no weight triple of
/// the ranges sums to 1", and grids larger than kMaxSweepPoints.
SweepGrid MakeSweepGrid(const SweepGridSpec& spec);

/// Shard I of N, 1 <= I <= N.
struct Shard {
  int index = 1;
  int count = 1;
};
/// Parses "I/N" (integers, 1 <= I <= N <= 100000); throws std::invalid_argument with the text.
Shard ParseShard(const std::string& text);
/// Whether point (or sample) `id` belongs to the shard: id % count == index - 1.
inline bool InShard(int id, const Shard& shard) { return id % shard.count == shard.index - 1; }
/// The grid's points that belong to the shard, in id order.
std::vector<SweepPoint> ShardPoints(const SweepGrid& grid, const Shard& shard);

/// Column layout of a scene's rows: robots and rolls per robot (1, or one per trajectory).
struct SweepLayout {
  int robots = 2;
  int rolls = 1;
  bool operator==(const SweepLayout&) const = default;
};
SweepLayout SweepLayoutOf(const Scene& scene);

/// The outcome of planning and verifying one weight triple.
struct SweepRow {
  int id = 0;
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;
  double Q = 0.0;
  std::vector<double> c;    ///< [robot] mean normalized condition number (>= 1).
  std::vector<double> phi;  ///< [robot] joint-limit avoidance.
  double e = 0.0;           ///< 1/m, mean inverse J5 distance.
  /// m, smallest J5 distance: over every verified insertion sample when the plan was verified,
  /// else over the plan's poses at the entries.
  double min_j5_distance = 0.0;
  double min_clearance = 0.0;   ///< m, smallest full-link clearance; NaN when not verified.
  double execution_rate = 0.0;  ///< Passing trajectories / all; 0 when not verified.
  bool feasible = false;        ///< The optimizer found a feasible placement.
  std::vector<double> x, y;     ///< [robot] base position in W, m.
  std::vector<std::vector<double>> roll_deg;  ///< [robot][1 or trajectory] tool roll, degrees.
  std::string reason;    ///< Infeasible reason, else the first verification failure, else "".
  double seconds = 0.0;  ///< Wall time of planning + verification: the only varying column.
};

/// Rows equal in every field but `seconds` (NaN equals NaN).
bool SameResult(const SweepRow& a, const SweepRow& b);

/// Plans and verifies one point: the scene with the point's weights, threads = 1, robustness
/// samples 0; a feasible plan is verified, an infeasible one is not. `world` is a collision
/// world of this scene, reused across calls by one thread (null: one is built). `cancel` is
/// passed to the optimizer (a cancelled row has reason "cancelled" and must not be kept).
/// Throws what Plan and VerifyPlan throw (bad scene or options).
SweepRow RunSweepPoint(const Scene& scene, const SweepPoint& point, CollisionWorld* world,
                       const std::atomic<bool>* cancel = nullptr);

/// The scene a sweep or study plans for given weights: weights k1..k3 replaced, threads = 1,
/// verification robustness samples 0 (the rest, k_clearance included, as in the scene).
Scene SceneForWeights(const Scene& scene, double k1, double k2, double k3);

/// Plans `scene` (as given: callers set weights and threads) and verifies a feasible plan with
/// `world` (a collision world of the scene, or null). The verification is stored in
/// plan.verification; the plan's status is left as the optimizer set it.
PlanResult PlanAndVerifyQuietly(const Scene& scene, CollisionWorld* world,
                                const std::atomic<bool>* cancel = nullptr);

/// The SweepRow fields of a plan (without id, weights and seconds); reason: the plan's reason
/// when infeasible, else "TRAJECTORY: FAILURE" of the first failing verified trajectory.
SweepRow SweepRowFromPlan(const Scene& scene, const PlanResult& plan);

struct SweepOptions {
  int jobs = 1;  ///< Worker threads (>= 1). Results do not depend on it.
  /// When set and true, workers take no new point; RunSweep returns the rows finished so far.
  const std::atomic<bool>* cancel = nullptr;
};

/// Progress of a sweep or study: called once per finished item from the worker that finished
/// it, serialized by a mutex (never concurrently), in completion order.
struct SweepProgress {
  int done = 0;
  int total = 0;
  double elapsed_seconds = 0.0;
};
using SweepRowCallback = std::function<void(const SweepRow& row, const SweepProgress& progress)>;

/// Runs every point on `options.jobs` threads (each with its own scene copy and collision world)
/// and returns the rows sorted by id. Throws std::invalid_argument when jobs < 1; an exception
/// in a worker stops the others and is rethrown here.
std::vector<SweepRow> RunSweep(const Scene& scene, const std::vector<SweepPoint>& points,
                               const SweepOptions& options, const SweepRowCallback& on_row = {});

// ---- Files -------------------------------------------------------------------------------

/// A table read from or written to CSV (RFC 4180: fields with a comma, quote or newline are
/// quoted, quotes doubled; "\n" line ends).
struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;  ///< Each as long as the header.
};
/// Throws std::runtime_error "SOURCE: line N: ..." on unbalanced quotes or a row whose field
/// count differs from the header's; an empty text throws too. "\r\n" line ends are accepted.
CsvTable ParseCsv(const std::string& text, const std::string& source);
std::string WriteCsv(const CsvTable& table);

/// A double in the shortest text that reads back to it; "" for NaN, "inf"/"-inf" otherwise
/// non-finite.
std::string FormatNumber(double value);
/// Inverse of FormatNumber; throws std::runtime_error "WHAT: not a number: 'TEXT'".
double ParseNumber(const std::string& text, const std::string& what);

/// Column names for a layout: id, k1, k2, k3, Q, c_r1.., phi_r1.., e, min_j5_distance,
/// min_clearance, execution_rate, feasible, x_r1, y_r1, .., roll_r1_deg (or roll_r1_t1_deg ..
/// with one roll per trajectory), reason, seconds.
std::vector<std::string> SweepCsvHeader(const SweepLayout& layout);
/// Rows as CSV, in the given order (callers sort by id). Throws std::invalid_argument when a
/// row does not match the layout.
std::string SweepToCsv(const SweepLayout& layout, const std::vector<SweepRow>& rows);
/// Reads a sweep CSV (any robot count, columns found by name). Throws std::runtime_error naming
/// the source, the line and the column on a missing column or a bad value.
std::vector<SweepRow> SweepFromCsv(const std::string& text, const std::string& source,
                                   SweepLayout* layout = nullptr);

/// What a sweep file says about where it came from (JSON files only).
struct SweepMeta {
  std::string scene;                ///< Scene name.
  std::vector<std::string> robots;  ///< Robot names, scene order.
  std::string k1, k2, k3;           ///< Canonical ranges of the grid.
  int grid_points = 0;              ///< Points of the whole grid (all shards).
};
SweepMeta SweepMetaOf(const Scene& scene, const SweepGrid& grid);

/// {"format": "roboplace-sweep", "version": 1, "scene", "robots", "grid": {...}, "rows": [...]};
/// NaN is written as null.
nlohmann::json SweepToJson(const SweepMeta& meta, const std::vector<SweepRow>& rows);
std::vector<SweepRow> SweepFromJson(const nlohmann::json& json, const std::string& source,
                                    SweepMeta* meta = nullptr);

/// Reads a sweep file by its extension (.csv or .json). Throws naming the file.
std::vector<SweepRow> ReadSweepFile(const std::string& text, const std::string& path,
                                    SweepLayout* layout = nullptr);

// ---- Resume and merge --------------------------------------------------------------------

/// Rows of an existing output that can be kept for this grid: each row's id must be a grid
/// point with the same weights, else std::runtime_error "SOURCE: row id 5 has k = (...), the
/// grid has (...): written by a different sweep" (use a new file).
std::vector<SweepRow> RowsToResume(const SweepGrid& grid, const std::vector<SweepRow>& existing,
                                   const std::string& source);
/// The points of `points` that have no row in `done`.
std::vector<SweepPoint> PendingPoints(const std::vector<SweepPoint>& points,
                                      const std::vector<SweepRow>& done);

/// Whether a column holds wall times (its name ends in "seconds"): left out of equality checks.
bool IsTimingColumn(const std::string& name);

/// What a merge found.
struct MergeSummary {
  int files = 0;
  int rows = 0;              ///< Distinct ids in the result.
  int duplicates = 0;        ///< Rows found in more than one input (equal but for timing).
  std::vector<int> missing;  ///< Ids absent between 0 and the expected count (or the largest id).
};

/// Joins id-keyed CSV tables (first column "id", identical headers): rows sorted by id; a row
/// found twice is kept once when equal but for timing columns, else std::runtime_error naming
/// both files and the column. `expected` > 0: ids 0..expected-1 are expected (missing ones
/// listed), else 0..max id. inputs are (source name, table).
CsvTable MergeCsvTables(const std::vector<std::pair<std::string, CsvTable>>& inputs, int expected,
                        MergeSummary* summary);
/// Same for JSON files {"format", ..., "rows": [{"id": ...}, ...]}: every key but "rows" must be
/// equal across inputs; the result carries those keys and the merged rows. `expected` <= 0 takes
/// grid.points / samples from the files when present.
nlohmann::json MergeJsonTables(const std::vector<std::pair<std::string, nlohmann::json>>& inputs,
                               int expected, MergeSummary* summary);
/// The first difference between two id-keyed tables, timing columns excluded; "" when equal.
std::string CompareCsvTables(const CsvTable& a, const CsvTable& b);
std::string CompareJsonTables(const nlohmann::json& a, const nlohmann::json& b);

}  // namespace roboplace::planner
