#include "roboplace/planner/placement.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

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

double FootprintRadius(const Robot& robot) {
  double radius = 0.0;
  auto reach = [&radius](const Vector3& p_B) { radius = std::max(radius, p_B.head<2>().norm()); };
  for (const ChainLink& link : robot.links()) {
    if (link.frame != 0) continue;
    for (const PlacedShape& placed : link.collision) {
      const Isometry3 X_BS = link.X_AL * placed.X_LS;
      const Shape& shape = placed.shape;
      switch (shape.kind) {
        case ShapeKind::kBox:
          for (int corner = 0; corner < 8; ++corner) {
            const Vector3 sign((corner & 1) ? 1.0 : -1.0, (corner & 2) ? 1.0 : -1.0,
                               (corner & 4) ? 1.0 : -1.0);
            reach(X_BS * (0.5 * shape.size.cwiseProduct(sign)));
          }
          break;
        case ShapeKind::kSphere:
          reach(X_BS.translation());
          radius = std::max(radius, X_BS.translation().head<2>().norm() + shape.radius);
          break;
        case ShapeKind::kCylinder:
        case ShapeKind::kCapsule:
          for (int k = 0; k < 32; ++k) {
            const double angle = 2.0 * kPi * k / 32;
            for (const double end : {-0.5, 0.5}) {
              reach(X_BS * Vector3(shape.radius * std::cos(angle), shape.radius * std::sin(angle),
                                   end * shape.length));
            }
          }
          break;
        case ShapeKind::kMesh:
          if (shape.mesh) {
            for (const Vector3& v : shape.mesh->vertices) reach(X_BS * v);
          }
          break;
      }
    }
  }
  return radius;
}

std::string BasesOverlap(const Scene& scene, const Placement& placement) {
  const int robots = static_cast<int>(scene.robots.size());
  for (int a = 0; a < robots; ++a) {
    for (int b = a + 1; b < robots; ++b) {
      if (!scene.robots[a].robot || !scene.robots[b].robot) continue;
      const double r_a = FootprintRadius(*scene.robots[a].robot);
      const double r_b = FootprintRadius(*scene.robots[b].robot);
      const Vector2& xy_a = placement.base_xy[a];
      const Vector2& xy_b = placement.base_xy[b];
      const double apart = (xy_a - xy_b).norm();
      if (!(r_a > 0.0 && r_b > 0.0) || apart >= r_a + r_b) continue;
      return fmt::format(
          "the bases of {} and {} overlap: at ({:.3f}, {:.3f}) m and ({:.3f}, {:.3f}) m they are "
          "{:.0f} mm apart, and their footprints (radius {:.0f} mm and {:.0f} mm around the base "
          "axes) need {:.0f} mm; give the robots floor regions (bounds) with room for both",
          scene.robots[a].name, scene.robots[b].name, xy_a.x(), xy_a.y(), xy_b.x(), xy_b.y(),
          1e3 * apart, 1e3 * r_a, 1e3 * r_b, 1e3 * (r_a + r_b));
    }
  }
  return "";
}

}  // namespace roboplace::planner
