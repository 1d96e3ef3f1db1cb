#include "plan_html.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "format.h"
#include "sections.h"
#include "svg.h"

namespace roboplace::report::internal {

const char* RoleLabel(RobotRole role) {
  return role == RobotRole::kGuide ? "guide (holds at the entry)" : "insert (entry → target)";
}

std::string Swatch(int r) {
  return fmt::format("<span class=\"sw\" style=\"background:{}\"></span>", RobotColour(r));
}

// Smallest distance to a limit over the joints of q, and which joint.
JointMargin SmallestJointMargin(const Robot& robot, const JointVector& q) {
  JointMargin best{std::numeric_limits<double>::infinity(), -1};
  for (int k = 0; k < kNumJoints; ++k) {
    const double m =
        std::min(q[k] - robot.joint(k).limits.lower, robot.joint(k).limits.upper - q[k]);
    if (m < best.margin) best = {m, k};
  }
  return best;
}

std::string PointLabel(const PoseRecord& pose, double length) {
  if (pose.at_entry && pose.s <= 0.0) return "entry";
  if (pose.s >= 1.0) return "target";
  return "s = " + Fixed(pose.s, 2) + " (" + Mm(pose.s * length) + ")";
}

std::string StatusBadge(bool ok, const std::string& pass_text, const std::string& fail_text) {
  return ok ? "<span class=\"badge pass\">✓ " + pass_text + "</span>"
            : "<span class=\"badge fail\">✗ " + fail_text + "</span>";
}

std::string RollText(const PlanContext& ctx, int r, int i) {
  const planner::Placement& p = ctx.plan.placement;
  if (r >= static_cast<int>(p.roll.size()) || p.roll[r].empty()) return "—";
  if (p.roll[r].size() == 1) return Deg(p.roll[r][0]);
  if (i >= 0 && i < static_cast<int>(p.roll[r].size())) return Deg(p.roll[r][i]);
  const auto [lo, hi] = std::minmax_element(p.roll[r].begin(), p.roll[r].end());
  return Deg(*lo) + " … " + Deg(*hi) + " (per trajectory)";
}

// The stacked bar of Q's weighted terms.

std::string TermsBarSvg(const std::vector<Term>& terms, double total) {
  svg::Builder b(640, 30);
  double sum = 0.0;
  for (const Term& t : terms) sum += std::max(0.0, std::isfinite(t.value) ? t.value : 0.0);
  if (!(sum > 0.0)) return "";
  double x = 0.0;
  for (const Term& t : terms) {
    const double v = std::max(0.0, std::isfinite(t.value) ? t.value : 0.0);
    const double w = 640.0 * v / sum;
    if (w <= 0.0) continue;
    b.Rect(x, 2, w, 26, svg::Style().Fill(t.colour).Extra("stroke=\"#fff\""));
    if (w > 70) {
      b.Text({x + w / 2, 19}, t.name + " " + Percent(v / sum),
             svg::TextStyle().Size(11).Anchor("middle").Fill("#000"));
    }
    x += w;
  }
  return b.Finish("Share of each weighted term in Q = " + Fixed(total, 4), "bar");
}

}  // namespace roboplace::report::internal
