// The Python module's weight sweeps: sweep() and sweep_columns(), rows as dicts with the
// CSV's columns.
#include <fmt/format.h>

#include <atomic>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.h"
#include "roboplace/planner/sweep.h"

namespace roboplace::python {

namespace {

// One row as {column: value} with the CSV's columns (SweepCsvHeader) in its order: numbers as
// floats (NaN where the CSV field is empty), id as int, feasible as bool, reason as str.
py::dict SweepRowDict(const std::vector<std::string>& header, const planner::SweepRow& row) {
  std::vector<py::object> values = {py::int_(row.id), py::float_(row.k1), py::float_(row.k2),
                                    py::float_(row.k3), py::float_(row.Q)};
  for (double v : row.c) values.push_back(py::float_(v));
  for (double v : row.phi) values.push_back(py::float_(v));
  for (double v : {row.e, row.min_j5_distance, row.min_clearance, row.execution_rate}) {
    values.push_back(py::float_(v));
  }
  values.push_back(py::bool_(row.feasible));
  for (std::size_t r = 0; r < row.x.size() && r < row.y.size(); ++r) {
    values.push_back(py::float_(row.x[r]));
    values.push_back(py::float_(row.y[r]));
  }
  for (const auto& rolls : row.roll_deg) {
    for (double v : rolls) values.push_back(py::float_(v));
  }
  values.push_back(py::str(row.reason));
  values.push_back(py::float_(row.seconds));
  if (values.size() != header.size()) {
    throw std::logic_error(fmt::format("sweep row {}: {} values for {} columns", row.id,
                                       values.size(), header.size()));
  }
  py::dict dict;
  for (std::size_t i = 0; i < header.size(); ++i) dict[py::str(header[i])] = values[i];
  return dict;
}

py::list Sweep(const Scene& scene, const std::string& k_step, const std::string& k1,
               const std::string& k2, const std::string& k3,
               const std::optional<std::string>& shard, int jobs,
               const std::optional<std::string>& solver, const std::optional<long long>& starts,
               const std::optional<long long>& seed) {
  if (jobs < 1) throw std::invalid_argument(fmt::format("jobs: must be >= 1, got {}", jobs));
  // As `roboplace sweep`: the grid sets the weights and each point plans with one thread.
  const Scene swept = SceneWithOptions(scene, solver, starts, seed, py::none(), py::none());
  const planner::SweepGrid grid = planner::MakeSweepGrid({k_step, k1, k2, k3});
  const planner::Shard part = shard ? planner::ParseShard(*shard) : planner::Shard{};
  const std::vector<planner::SweepPoint> points = planner::ShardPoints(grid, part);
  std::atomic<bool> cancel{false};
  const std::vector<planner::SweepRow> rows =
      RunInterruptibly(&cancel, [&swept, &points, jobs, &cancel] {
        return planner::RunSweep(swept, points, {jobs, &cancel});
      });
  const std::vector<std::string> header = planner::SweepCsvHeader(planner::SweepLayoutOf(swept));
  py::list out;
  for (const planner::SweepRow& row : rows) out.append(SweepRowDict(header, row));
  return out;
}

}  // namespace

void BindSweep(py::module_& m) {
  m.def("sweep", &Sweep, py::arg("scene"), py::arg("k_step") = "0.1", py::arg("k1") = "",
        py::arg("k2") = "", py::arg("k3") = "", py::arg("shard") = py::none(), py::arg("jobs") = 1,
        py::arg("solver") = py::none(), py::arg("starts") = py::none(),
        py::arg("seed") = py::none(),
        "Plans and verifies every weight triple of the grid (`roboplace sweep`, docs/sweeps.md); "
        "ranges 'A:B:STEP', shard 'I/N'. Returns one dict per point, sorted by id, with the "
        "CSV's columns.");
  m.def(
      "sweep_columns",
      [](const Scene& scene) { return planner::SweepCsvHeader(planner::SweepLayoutOf(scene)); },
      py::arg("scene"), "The columns of the scene's sweep rows, in CSV order.");
}

}  // namespace roboplace::python
