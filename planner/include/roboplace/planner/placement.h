// The optimization variables: where each robot's base stands and how each tool is rolled.
//
// Tool-roll convention (docs/method.md, "Tool pose and roll"): at a point p of trajectory i with
// axis d_i (entry to target, into the patient), robot r's TCP frame T has origin p and z_T = d_i;
// at roll 0, x_T is the unit vector orthogonal to d_i pointing from the axis towards robot r's
// base origin; roll alpha turns T about z_T by alpha (right hand). If d_i is vertical above the
// base (no defined direction), the world x axis is used in place of the base direction.
#pragma once

#include <string>
#include <vector>

#include "roboplace/planner/scene.h"

namespace roboplace::planner {

struct Placement {
  std::vector<Vector2> base_xy;           ///< [robot], m in W.
  std::vector<std::vector<double>> roll;  ///< [robot][0] (per robot) or [robot][trajectory], rad.

  /// Roll of robot r at trajectory i under either roll mode.
  double RollAt(int r, int i) const { return roll[r].size() == 1 ? roll[r][0] : roll[r][i]; }
};

/// Base pose X_WB of robot r in W for this placement (fixed z and yaw from the scene).
Isometry3 BasePose(const Scene& scene, const Placement& placement, int r);

/// TCP pose X_WT of robot r at point p_WQ on trajectory i (axis d_W), per the roll convention.
Isometry3 ToolPose(const Vector3& p_WQ, const Vector3& d_W, const Vector3& p_WB, double roll);

/// The radius of a robot's footprint on the floor: the farthest its base-fixed collision
/// geometry (the links before joint 1, which no joint angle moves) reaches from the base's
/// vertical axis; primitives by their corners and rim points, meshes by their vertices, so never
/// more than the geometry reaches. 0 for a robot without base geometry.
double FootprintRadius(const Robot& robot);

/// Why the placement cannot be built when two robots' footprints overlap (carts standing in each
/// other: their base axes nearer than the sum of the radii), naming both and the distances; ""
/// otherwise.
std::string BasesOverlap(const Scene& scene, const Placement& placement);

/// Number of variables and packing to/from a flat vector: x_0, y_0, x_1, y_1, ..., then rolls.
int NumVariables(const Scene& scene);
std::vector<double> Pack(const Placement& placement);
Placement Unpack(const Scene& scene, const double* x);

}  // namespace roboplace::planner
