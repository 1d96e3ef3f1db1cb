// The placement variables: the tool-roll convention, base poses, and packing to a flat vector.
#include "roboplace/planner/placement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "roboplace/planner/scene.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

TEST(ToolPose, PutsZAlongTheAxisAndXTowardsTheBaseAtRollZero) {
  const Vector3 p_WQ(0.1, 0.2, 1.0);
  const Vector3 d_W = Vector3(0.2, -0.1, -1.0).normalized();
  const Vector3 p_WB(-0.6, 0.4, 0.5);
  const Isometry3 X_WT = ToolPose(p_WQ, d_W, p_WB, 0.0);
  const Matrix3 R = X_WT.linear();
  EXPECT_NEAR((R.transpose() * R - Matrix3::Identity()).norm(), 0.0, 1e-14);
  EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
  EXPECT_NEAR((R.col(2) - d_W).norm(), 0.0, 1e-14);
  EXPECT_NEAR((X_WT.translation() - p_WQ).norm(), 0.0, 1e-15);
  // x_T: the unit vector orthogonal to the axis, from the axis towards the base origin.
  Vector3 towards = p_WB - p_WQ;
  towards -= towards.dot(d_W) * d_W;
  EXPECT_NEAR((R.col(0) - towards.normalized()).norm(), 0.0, 1e-14);
}

TEST(ToolPose, RollTurnsTheFrameAboutTheAxisRightHanded) {
  const Vector3 p_WQ(0, 0, 1), d_W(0, 0, -1), p_WB(1, 0, 0);
  const Isometry3 X0 = ToolPose(p_WQ, d_W, p_WB, 0.0);
  const Isometry3 X90 = ToolPose(p_WQ, d_W, p_WB, kPi / 2);
  EXPECT_NEAR((X0.linear().col(0) - Vector3(1, 0, 0)).norm(), 0.0, 1e-15);
  // Rotating +90 deg about z_T = -z_W takes x_T to y_T = z_T x x_T = (0, -1, 0).
  EXPECT_NEAR((X90.linear().col(0) - Vector3(0, -1, 0)).norm(), 0.0, 1e-15);
  const Matrix3 expected = X0.linear() * AxisAngleRotation(Vector3::UnitZ(), 0.7);
  EXPECT_NEAR((ToolPose(p_WQ, d_W, p_WB, 0.7).linear() - expected).norm(), 0.0, 1e-14);
}

TEST(ToolPose, FallsBackToWorldXWhenTheBaseIsOnTheAxis) {
  const Isometry3 X = ToolPose(Vector3(0, 0, 1), Vector3(0, 0, -1), Vector3(0, 0, 0.2), 0.0);
  EXPECT_NEAR((X.linear().col(0) - Vector3(1, 0, 0)).norm(), 0.0, 1e-15);
  const Isometry3 Y = ToolPose(Vector3(0, 0, 1), Vector3(1, 0, 0), Vector3(2, 0, 1), 0.0);
  EXPECT_NEAR((Y.linear().col(0) - Vector3(0, 1, 0)).norm(), 0.0, 1e-15);
}

Scene TwoRobotScene(RollMode mode) {
  Scene scene;
  scene.robots.resize(2);
  scene.robots[0].base_z = 0.7;
  scene.robots[0].base_yaw = DegToRad(90);
  scene.robots[1].base_z = 0.8;
  scene.trajectories.resize(3);
  scene.options.roll = mode;
  return scene;
}

TEST(Placement, PacksBasesThenRollsAndUnpacksTheSame) {
  for (RollMode mode : {RollMode::kPerRobot, RollMode::kPerTrajectory}) {
    const Scene scene = TwoRobotScene(mode);
    const int n = NumVariables(scene);
    EXPECT_EQ(n, mode == RollMode::kPerRobot ? 6 : 10);
    std::vector<double> x(n);
    for (int i = 0; i < n; ++i) x[i] = 0.1 * i - 0.3;
    const Placement placement = Unpack(scene, x.data());
    EXPECT_EQ(Pack(placement), x);
    EXPECT_DOUBLE_EQ(placement.base_xy[1].y(), x[3]);
    if (mode == RollMode::kPerRobot) {
      EXPECT_DOUBLE_EQ(placement.RollAt(1, 2), x[5]);
    } else {
      EXPECT_DOUBLE_EQ(placement.RollAt(1, 2), x[4 + 3 + 2]);
      EXPECT_DOUBLE_EQ(placement.RollAt(0, 1), x[5]);
    }
  }
}

TEST(Placement, BasePoseTakesHeightAndYawFromTheScene) {
  const Scene scene = TwoRobotScene(RollMode::kPerRobot);
  Placement placement;
  placement.base_xy = {Vector2(0.1, -0.5), Vector2(-0.2, 0.6)};
  placement.roll = {{0.0}, {0.0}};
  const Isometry3 X_WB = BasePose(scene, placement, 0);
  EXPECT_NEAR((X_WB.translation() - Vector3(0.1, -0.5, 0.7)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((X_WB.linear().col(0) - Vector3(0, 1, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(BasePose(scene, placement, 1).translation().z(), 0.8, 1e-15);
}

// The shipped KR6 R900's base link is a box 0.26 x 0.24 m centred 20 mm behind the base axis: its
// farthest corner is (-0.15, +-0.12) m from the axis.
TEST(FootprintRadius, IsTheFarthestReachOfTheBaseGeometryFromTheBaseAxis) {
  const Scene scene = LoadScene(roboplace::testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  EXPECT_NEAR(FootprintRadius(*scene.robots[0].robot), std::hypot(0.15, 0.12), 1e-12);
}

// Two bases nearer than the sum of their footprint radii overlap, and the placement says so;
// farther apart, not.
TEST(BasesOverlap, NamesBothRobotsWhenTheirFootprintsOverlap) {
  const Scene scene = LoadScene(roboplace::testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  const double need = 2.0 * std::hypot(0.15, 0.12);
  Placement placement;
  placement.base_xy = {Vector2(-0.3, -0.6), Vector2(-0.3, -0.6 + 0.99 * need)};
  placement.roll = {{0.0}, {0.0}};
  const std::string overlap = BasesOverlap(scene, placement);
  EXPECT_NE(overlap.find("the bases of guide and instrument overlap"), std::string::npos)
      << overlap;
  EXPECT_NE(overlap.find("need 384 mm"), std::string::npos) << overlap;
  placement.base_xy[1] = Vector2(-0.3, -0.6 + 1.01 * need);
  EXPECT_EQ(BasesOverlap(scene, placement), "");
}

}  // namespace
}  // namespace roboplace::planner
