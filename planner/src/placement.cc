#include "roboplace/planner/placement.h"

#include <cmath>

namespace roboplace::planner {

Isometry3 BasePose(const Scene& scene, const Placement& placement, int r) {
  const SceneRobot& robot = scene.robots[r];
  Isometry3 X_WB = Isometry3::Identity();
  X_WB.linear() = AxisAngleRotation(Vector3::UnitZ(), robot.base_yaw);
  X_WB.translation() = Vector3(placement.base_xy[r].x(), placement.base_xy[r].y(), robot.base_z);
  return X_WB;
}

Isometry3 ToolPose(const Vector3& p_WQ, const Vector3& d_W, const Vector3& p_WB, double roll) {
  const Vector3 z = d_W.normalized();
  // Roll zero: x_T points from the trajectory axis towards the base origin.
  Vector3 x0 = p_WB - p_WQ;
  x0 -= x0.dot(z) * z;
  if (x0.norm() < 1e-9) {
    // The base lies on the axis: fall back to the world x axis (or y when the axis is along x).
    x0 = Vector3::UnitX() - z.x() * z;
    if (x0.norm() < 1e-6) x0 = Vector3::UnitY() - z.y() * z;
  }
  x0.normalize();
  const Vector3 y0 = z.cross(x0);
  const double c = std::cos(roll), s = std::sin(roll);
  Isometry3 X_WT = Isometry3::Identity();
  X_WT.linear().col(0) = c * x0 + s * y0;
  X_WT.linear().col(1) = c * y0 - s * x0;
  X_WT.linear().col(2) = z;
  X_WT.translation() = p_WQ;
  return X_WT;
}

int NumVariables(const Scene& scene) {
  const int n = static_cast<int>(scene.robots.size());
  const int rolls = scene.options.roll == RollMode::kPerRobot
                        ? n
                        : n * static_cast<int>(scene.trajectories.size());
  return 2 * n + rolls;
}

std::vector<double> Pack(const Placement& placement) {
  std::vector<double> x;
  for (const Vector2& xy : placement.base_xy) {
    x.push_back(xy.x());
    x.push_back(xy.y());
  }
  for (const auto& rolls : placement.roll) x.insert(x.end(), rolls.begin(), rolls.end());
  return x;
}

Placement Unpack(const Scene& scene, const double* x) {
  const int n = static_cast<int>(scene.robots.size());
  const int per_robot =
      scene.options.roll == RollMode::kPerRobot ? 1 : static_cast<int>(scene.trajectories.size());
  Placement placement;
  placement.base_xy.resize(n);
  placement.roll.assign(n, std::vector<double>(per_robot, 0.0));
  for (int r = 0; r < n; ++r) placement.base_xy[r] = Vector2(x[2 * r], x[2 * r + 1]);
  const double* rolls = x + 2 * n;
  for (int r = 0; r < n; ++r) {
    for (int i = 0; i < per_robot; ++i) placement.roll[r][i] = rolls[r * per_robot + i];
  }
  return placement;
}

}  // namespace roboplace::planner
