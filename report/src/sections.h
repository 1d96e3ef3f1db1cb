// The sections of the plan report (private to report/): each renders one HTML fragment from
// the shared, read-only context of a render.
#pragma once

#include <string>
#include <vector>

#include "drawing.h"
#include "plots.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"
#include "roboplace/report/report.h"

namespace roboplace::report::internal {

/// Everything a section needs, derived once per render.
struct PlanContext {
  const planner::Scene& scene;
  const planner::PlanResult& plan;
  const ReportInput& input;
  std::vector<Isometry3> X_WB;  ///< Planned base pose of every robot.
  IdSource* ids;                ///< Unique SVG ids for this page.
  MeshCache* meshes;            ///< Reduced mesh vertex sets, computed once per render.

  int num_robots() const { return static_cast<int>(scene.robots.size()); }
  /// Robot name, escaped for HTML.
  std::string RobotLabel(int r) const;
  /// Entry, target and axis (entry to target, unit) of trajectory i in W.
  Vector3 EntryW(int i) const;
  Vector3 TargetW(int i) const;
  Vector3 AxisW(int i) const;
  /// The verification of trajectory i (matched by index, then by name); null when none.
  const planner::TrajectoryCheck* Check(int i) const;
  /// The plan's record of trajectory i (by index, then by name); null when none.
  const planner::TrajectoryRecord* Record(int i) const;
  /// Robot r's pose at the entry of trajectory i (or its first pose); null when none.
  const planner::PoseRecord* EntryPose(int i, int r) const;
  /// Robot r's deepest pose along trajectory i when it inserts; null when none.
  const planner::PoseRecord* TargetPose(int i, int r) const;
};

/// HTML fragments, each a <section> (or a part of one).
std::string SummarySection(const PlanContext& ctx);
std::string TopViewSection(const PlanContext& ctx);
std::string TrajectoriesSection(const PlanContext& ctx);
std::string ConvergenceSection(const PlanContext& ctx);
std::string ClearanceSection(const PlanContext& ctx);
std::string DexteritySection(const PlanContext& ctx);
std::string RobustnessSection(const PlanContext& ctx);
std::string TraceabilitySection(const PlanContext& ctx);

/// Extent (m, on the view plane) that holds every trajectory's robots and the environment, so
/// that all trajectory cards share one scale.
Bounds2 TrajectoryViewExtent(const PlanContext& ctx, View view);
/// Extent of a close-up of trajectory i: the entry, the target and the joint-5 origins.
Bounds2 CloseUpExtent(const PlanContext& ctx, int i, View view);
/// The robots at trajectory i drawn in one view (side or front) over `extent`, in a drawing of
/// width x height CSS px; a close-up leaves out the robot names and tick labels.
std::string TrajectoryViewSvg(const PlanContext& ctx, int i, View view, const Bounds2& extent,
                              double width, double height, bool close_up);
/// Small inline SVG: each joint's position within its limits (margin zone shaded).
std::string JointBarsSvg(const Robot& robot, const JointVector& q, double margin, int r);

/// A <figure> holding an SVG of the given width (CSS px) with a caption wrapped to that width.
std::string Figure(const std::string& svg_markup, double width, const std::string& caption_html);

/// "<p class="na">Not computed: why.</p>"
std::string NotComputed(const std::string& what);

}  // namespace roboplace::report::internal
