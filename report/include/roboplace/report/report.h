// The plan report: one self-contained HTML page (inline CSS and SVG, no scripts, no network)
// that explains a plan to the surgical team and archives it.
//
// RenderPlanReport is a pure function of its input: the same scene, plan and extras give the
// same bytes (no timestamps, no host names, fixed-precision numbers), so reports can be
// golden-tested and diffed. Sections (docs/report.md): summary; top view of the room to scale;
// each trajectory with the robots drawn in their poses (side and front views) and a table of
// its criteria; convergence; clearance along each insertion; dexterity heat maps; robustness to
// registration error; traceability (version, command line, input checksums). Optional data
// that is missing (no verification, no heat maps) is shown as "not computed".
//
// Every user-provided string (scene, robot, trajectory and link names, paths, messages, the
// command line) is HTML-escaped. The page carries a Content-Security-Policy that forbids every
// fetch except inline styles and data: images, and prints on A4 with a page per section.
//
// Usage:
//   report::ReportInput input;
//   input.scene = &scene;  input.plan = &plan;  input.version = "0.1.0";
//   input.generated_by = "roboplace plan phantom.yaml --report plan.html";
//   WriteFile("plan.html", report::RenderPlanReport(input));
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "roboplace/planner/dexterity_map.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/workspace_hull.h"

namespace roboplace::report {

using Vector2 = planner::Vector2;

/// A scalar field over a grid of base positions of one robot, the other robots held at their
/// planned bases (a dexterity map). Cell (ix, iy) is centred on the floor point
/// (x0 + ix dx, y0 + iy dy) in W (metres) and its value is values[iy * nx + ix]; a NaN value
/// marks a base position with no feasible solution (drawn hatched).
struct Heatmap {
  std::string title;                 ///< What the value is, e.g. "Q with the other robots held".
  int robot = 0;                     ///< Index of the robot whose base moves.
  double x0 = 0.0, y0 = 0.0;         ///< Centre of cell (0, 0), m in W.
  double dx = 0.0, dy = 0.0;         ///< Cell pitch, m (> 0).
  int nx = 0, ny = 0;                ///< Cells along x and y.
  std::vector<double> values;        ///< nx * ny, row-major (rows along y), NaN = infeasible.
  Vector2 chosen = Vector2::Zero();  ///< The planned base of `robot`, m in W.
};

struct ReportInput {
  const planner::Scene* scene = nullptr;      ///< Required.
  const planner::PlanResult* plan = nullptr;  ///< Required.
  /// Floor regions used for the initial guesses: [robot][polygon][vertex], m in W. Optional.
  std::vector<std::vector<std::vector<Vector2>>> workspace_regions;
  std::vector<Heatmap> dexterity;  ///< Optional dexterity maps.
  std::string version;             ///< Program version, e.g. "0.1.0".
  std::string generated_by;        ///< The command line that produced the report.
  /// Input files that differ from those the plan was made from (planner::ChangedInputs), when
  /// the report is drawn anyway: named in an alert at the top and in the traceability section.
  std::vector<planner::InputChange> changed_inputs;
};

/// A planner dexterity map as a heat map: infeasible cells become NaN, the title names the
/// value and the robot, and the planned base of that robot is marked.
Heatmap HeatmapFromDexterityMap(const planner::Scene& scene, const planner::Placement& placement,
                                const planner::DexterityMap& map);

/// The planner's floor regions as ReportInput::workspace_regions ([robot][polygon][vertex]).
std::vector<std::vector<std::vector<Vector2>>> WorkspaceRegions(
    const planner::Scene& scene, const std::vector<planner::FloorRegion>& regions);

/// The plan report as a complete HTML document (UTF-8). Throws std::invalid_argument when the
/// scene or plan is missing or inconsistent (placement size versus robots, heat map sizes).
std::string RenderPlanReport(const ReportInput& input);

/// Escapes &, <, >, " and ' (and control characters) for HTML text and attribute values.
std::string HtmlEscape(std::string_view text);

}  // namespace roboplace::report
