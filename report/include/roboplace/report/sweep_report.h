// Reports of weight sweeps and of the paper's studies: self-contained HTML pages with inline
// SVG (no scripts, no network; a Content-Security-Policy forbids every fetch except inline
// styles and data: images), every user string escaped, fixed-precision numbers and no
// timestamps, so the same input gives the same bytes.
//
//   - RenderSweepReport: a ternary plot of the weight simplex (k1, k2, k3) with each point
//     coloured by a chosen metric (viridis, infeasible points crossed out), the trade-off
//     between dexterity (mean condition number c over the robots) and separation (smallest J5
//     distance) with its Pareto front, and a table of every point. Wall times are left out so
//     that a merged sweep and an unsharded one give the same page.
//   - RenderMonteCarloReport: execution rate, collisions and failures by reason, histograms of
//     the minimum clearance, of the J5 distance and of the planning time, and the patient poses.
//   - RenderFig4Report: the paper's Fig. 4, the scaled condition number 1 - 1/c of each robot
//     per trajectory without (C1, C2) and with (C1d, C2d) the separation criterion, and the
//     mean deterioration beside the paper's 35 %.
//   - RenderFig2Report: the paper's Fig. 2, the three individual-criteria plans drawn from the
//     side at the first trajectory and from the top, with the mean base-to-target distances.
//
// Usage:
//   report::SweepReportInput input;
//   input.scene_name = scene.name;  input.robots = {"guide", "insert"};
//   input.rows = rows;  input.metric = "min_clearance";
//   WriteFileAtomically("sweep.html", report::RenderSweepReport(input));
#pragma once

#include <string>
#include <vector>

#include "roboplace/planner/scene.h"
#include "roboplace/planner/study.h"
#include "roboplace/planner/sweep.h"

namespace roboplace::report {

/// The metrics a sweep can be coloured by: Q, c (mean over robots), phi (mean over robots), e,
/// min_j5_distance, min_clearance, execution_rate.
std::vector<std::string> SweepMetrics();
/// Value of a metric for one row (NaN when undefined); throws std::invalid_argument naming the
/// metric and the valid ones.
double SweepMetricValue(const planner::SweepRow& row, const std::string& metric);
/// Ids of the feasible rows on the Pareto front of (mean c: lower is better, min J5 distance:
/// higher is better), sorted by mean c.
std::vector<int> SweepParetoFront(const std::vector<planner::SweepRow>& rows);

struct SweepReportInput {
  std::string scene_name;
  std::vector<std::string> robots;  ///< Names, scene order ("robot 1", ... when empty).
  std::vector<planner::SweepRow> rows;
  std::string metric = "c";  ///< One of SweepMetrics().
  std::string version;
  std::string generated_by;  ///< The command line.
};
/// Throws std::invalid_argument on an unknown metric.
std::string RenderSweepReport(const SweepReportInput& input);

struct MonteCarloReportInput {
  std::string scene_name;
  std::vector<std::string> robots;
  std::vector<planner::MonteCarloRow> rows;
  const planner::MonteCarloOptions* options = nullptr;  ///< Optional: the ranges drawn from.
  std::string version;
  std::string generated_by;
};
/// Wall times appear (the planning-time histogram): the page is deterministic for given rows.
std::string RenderMonteCarloReport(const MonteCarloReportInput& input);

struct Fig4ReportInput {
  std::string scene_name;
  const planner::Fig4Result* result = nullptr;  ///< Required.
  std::string version;
  std::string generated_by;
};
std::string RenderFig4Report(const Fig4ReportInput& input);

struct Fig2ReportInput {
  const planner::Scene* scene = nullptr;        ///< Required.
  const planner::Fig2Result* result = nullptr;  ///< Required.
  std::string version;
  std::string generated_by;
};
std::string RenderFig2Report(const Fig2ReportInput& input);

}  // namespace roboplace::report
