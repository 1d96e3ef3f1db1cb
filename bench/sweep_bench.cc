// Sweeps and studies of the default scene (data/scenes/phantom_dual_kr6.yaml): the 66-point
// weight sweep on 2 jobs (target <= 30 s on 2 cores) and the 200-pose Monte Carlo study
// (target <= 2 min), each run once per repetition since one run takes seconds to minutes; plus
// the cheap parts (grid, CSV round trip, merge) that must stay negligible beside them.
//
//   roboplace_bench --benchmark_filter='Sweep|MonteCarlo'
// Figures go to docs/sweeps.md and docs/studies.md, never into assertions.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "roboplace/planner/scene.h"
#include "roboplace/planner/study.h"
#include "roboplace/planner/sweep.h"

namespace roboplace::planner {
namespace {

const Scene& DefaultScene() {
  static const Scene scene =
      LoadScene(std::string(ROBOPLACE_SOURCE_DIR) + "/data/scenes/phantom_dual_kr6.yaml");
  return scene;
}

void BM_Sweep66(benchmark::State& state) {
  const Scene& scene = DefaultScene();
  const SweepGrid grid = MakeSweepGrid(SweepGridSpec{});
  const int jobs = static_cast<int>(state.range(0));
  int feasible = 0;
  for (auto _ : state) {
    const std::vector<SweepRow> rows = RunSweep(scene, grid.points, {.jobs = jobs});
    feasible = 0;
    for (const SweepRow& row : rows) feasible += row.feasible ? 1 : 0;
    benchmark::DoNotOptimize(rows.data());
  }
  state.counters["points"] = static_cast<double>(grid.points.size());
  state.counters["feasible"] = feasible;
}
BENCHMARK(BM_Sweep66)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_MonteCarlo200(benchmark::State& state) {
  const Scene& scene = DefaultScene();
  MonteCarloOptions options;
  options.samples = 200;
  options.carried = ObjectsAtPatientOrigin(scene);
  const std::vector<int> ids = PendingSamples(options, {1, 1}, {});
  const int jobs = static_cast<int>(state.range(0));
  MonteCarloSummary summary;
  for (auto _ : state) {
    summary = SummarizeMonteCarlo(RunMonteCarlo(scene, options, ids, jobs));
  }
  state.counters["execution_rate"] = summary.execution_rate;
  state.counters["collisions"] = summary.collisions;
}
BENCHMARK(BM_MonteCarlo200)->Arg(2)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

void BM_SweepGridStep001(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(MakeSweepGrid(SweepGridSpec{"0.01", "", "", ""}).points.size());
}
BENCHMARK(BM_SweepGridStep001)->Unit(benchmark::kMicrosecond);

std::vector<SweepRow> SyntheticRows(int n) {
  std::vector<SweepRow> rows(n);
  for (int i = 0; i < n; ++i) {
    SweepRow& row = rows[i];
    row.id = i;
    row.k1 = i * 1e-3;
    row.Q = 1.0 / (i + 3);
    row.c = {4.0 + i * 1e-4, 5.0};
    row.phi = {0.3, 0.31};
    row.x = {-0.4, 0.3};
    row.y = {-0.8, 0.8};
    row.roll_deg = {{12.5}, {-33.0}};
    row.seconds = 1.25;
  }
  return rows;
}

void BM_SweepCsvRoundTrip1000(benchmark::State& state) {
  const std::vector<SweepRow> rows = SyntheticRows(1000);
  for (auto _ : state) {
    const std::string csv = SweepToCsv({2, 1}, rows);
    benchmark::DoNotOptimize(SweepFromCsv(csv, "bench.csv").size());
  }
}
BENCHMARK(BM_SweepCsvRoundTrip1000)->Unit(benchmark::kMillisecond);

void BM_MergeCsv8Shards1000(benchmark::State& state) {
  const std::vector<SweepRow> rows = SyntheticRows(1000);
  std::vector<std::pair<std::string, CsvTable>> shards;
  for (int s = 0; s < 8; ++s) {
    std::vector<SweepRow> part;
    for (const SweepRow& row : rows) {
      if (row.id % 8 == s) part.push_back(row);
    }
    shards.emplace_back("shard", ParseCsv(SweepToCsv({2, 1}, part), "shard"));
  }
  for (auto _ : state) {
    MergeSummary summary;
    benchmark::DoNotOptimize(MergeCsvTables(shards, 1000, &summary).rows.size());
  }
}
BENCHMARK(BM_MergeCsv8Shards1000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace roboplace::planner
