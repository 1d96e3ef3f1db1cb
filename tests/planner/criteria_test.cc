// The paper's criteria on hand-computed cases: k_ij and phi (mean + population std, eq. 3-4),
// the separation e (eq. 5), the objective Q (eq. 6) and the condition number of a pose (eqs. 1-2)
// against an SVD of a finite-difference Jacobian.
#include "roboplace/planner/criteria.h"

#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <random>

#include "roboplace/core/kinematics.h"
#include "roboplace/core/urdf_loader.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

TEST(JointLimitCoefficients, AreSquaredOffsetsFromMidRangeOverHalfRange) {
  JointVector mid, half, q;
  mid << 0, 2, -1, 0, 0, 0;
  half << 2, 2, 1, 4, 1, 0.5;
  q << 1, 3, -2, -4, 0, 0.25;
  const JointVector k = JointLimitCoefficients(q, mid, half);
  // (1/2)^2, (1/2)^2, (-1/1)^2, (-4/4)^2, 0, (0.25/0.5)^2
  EXPECT_DOUBLE_EQ(k[0], 0.25);
  EXPECT_DOUBLE_EQ(k[1], 0.25);
  EXPECT_DOUBLE_EQ(k[2], 1.0);
  EXPECT_DOUBLE_EQ(k[3], 1.0);
  EXPECT_DOUBLE_EQ(k[4], 0.0);
  EXPECT_DOUBLE_EQ(k[5], 0.25);
}

TEST(JointLimitCoefficients, AreZeroAtMidRangeAndOneAtTheLimitsOfARealRobot) {
  const Robot robot = LoadRobotFromUrdf(testing::DataPath("robots/kuka_kr6r900sixx.urdf"));
  const JointVector lower = robot.lower_limits(), upper = robot.upper_limits();
  EXPECT_NEAR(JointLimitCoefficients(robot, 0.5 * (lower + upper)).norm(), 0.0, 1e-15);
  const JointVector at_upper = JointLimitCoefficients(robot, upper);
  const JointVector at_lower = JointLimitCoefficients(robot, lower);
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(at_upper[i], 1.0, 1e-12);
    EXPECT_NEAR(at_lower[i], 1.0, 1e-12);
  }
}

TEST(JointLimitAvoidance, IsTheMeanPlusThePopulationStandardDeviation) {
  JointVector k;
  k << 0, 0.25, 1, 0, 0, 0.25;
  // mean 0.25; deviations -0.25, 0, 0.75, -0.25, -0.25, 0; variance 0.75 / 6 = 0.125.
  EXPECT_NEAR(PoseJointLimitAvoidance(k), 0.25 + std::sqrt(0.125), 1e-15);

  JointLimitAccumulator phi;
  phi.Add(0.0);
  phi.Add(1.0);
  EXPECT_DOUBLE_EQ(phi.mean(), 0.5);
  EXPECT_DOUBLE_EQ(phi.std_dev(), 0.5);  // the sample std would be 0.7071
  EXPECT_DOUBLE_EQ(phi.Value(), 1.0);
  EXPECT_EQ(phi.count(), 2);
}

TEST(JointLimitAvoidance, PoolsAllTheCoefficientsOfAllPoses) {
  // phi over m x n values is not the mean of the per-pose phi values.
  JointVector a = JointVector::Zero(), b = JointVector::Constant(1.0);
  JointLimitAccumulator pooled;
  pooled.Add(a);
  pooled.Add(b);
  EXPECT_DOUBLE_EQ(pooled.Value(), 1.0);  // mean 0.5, std 0.5
  EXPECT_DOUBLE_EQ(0.5 * (PoseJointLimitAvoidance(a) + PoseJointLimitAvoidance(b)), 0.5);
  JointLimitAccumulator empty;
  EXPECT_EQ(empty.Value(), 0.0);
}

TEST(SeparationCriterion, IsTheInverseDistanceOfTheJointFiveOrigins) {
  EXPECT_DOUBLE_EQ(SeparationCriterion(Vector3(0, 0, 0), Vector3(0.3, 0.4, 0)), 2.0);
  EXPECT_DOUBLE_EQ(SeparationCriterion(Vector3(1, 1, 1), Vector3(1, 1, 1.25)), 4.0);
  EXPECT_TRUE(std::isinf(SeparationCriterion(Vector3(1, 2, 3), Vector3(1, 2, 3))));
}

TEST(Objective, WeighsTheSumsOfTheTerms) {
  Weights w;  // paper eq. 8: 0.1, 0.6, 0.3
  const double c[] = {2.0, 3.0}, phi[] = {0.5, 0.25};
  // 0.1 (2 + 3) + 0.6 (0.5 + 0.25) + 0.3 * 4
  EXPECT_NEAR(Objective(w, c, phi, 2, 4.0), 0.5 + 0.45 + 1.2, 1e-15);
  w.k1 = 1.0, w.k2 = 0.0, w.k3 = 0.0;
  EXPECT_DOUBLE_EQ(Objective(w, c, phi, 2, 4.0), 5.0);
  EXPECT_DOUBLE_EQ(Objective(w, c, phi, 1, 4.0), 2.0);
}

// The TCP twist Jacobian by central differences of forward kinematics (linear rows: dp/dq;
// angular rows: the axis-angle of dR R^T), independent of TcpJacobian.
Jacobian FiniteDifferenceJacobian(const Robot& robot, const JointVector& q) {
  Jacobian J;
  const double h = 1e-6;
  for (int k = 0; k < 6; ++k) {
    JointVector qp = q, qm = q;
    qp[k] += h;
    qm[k] -= h;
    const Isometry3 Xp = TcpPose(robot, qp), Xm = TcpPose(robot, qm);
    J.block<3, 1>(0, k) = (Xp.translation() - Xm.translation()) / (2 * h);
    const Eigen::AngleAxisd rotation(Xp.linear() * Xm.linear().transpose());
    J.block<3, 1>(3, k) = rotation.axis() * rotation.angle() / (2 * h);
  }
  return J;
}

TEST(PoseConditionNumber, MatchesAnSvdOfTheNormalizedJacobian) {
  RobotLoadOptions options;
  options.tool_file = testing::DataPath("tools/drill.yaml");
  const Robot robot = LoadRobotFromUrdf(testing::DataPath("robots/kuka_kr6r900sixx.urdf"), options);
  std::mt19937 rng{42};
  KinematicState state;
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = testing::RandomJoints(robot, rng);
    ForwardKinematics(robot, q, &state);
    const double L = 0.25 + 0.05 * trial;
    Jacobian J_N = FiniteDifferenceJacobian(robot, q);
    J_N.topRows<3>() /= L;
    const Eigen::JacobiSVD<Jacobian> svd(J_N);
    const auto& sigma = svd.singularValues();
    const double expected = sigma[0] / sigma[5];
    if (expected > 1e4) continue;  // too close to a singularity for finite differences
    EXPECT_NEAR(PoseConditionNumber(state, L), expected, 1e-5 * expected) << "trial " << trial;
    EXPECT_GE(PoseConditionNumber(state, L), 1.0);
  }
}

TEST(PoseConditionNumber, IsExactOnAHandBuiltJacobian) {
  // Every axis through the TCP: no linear velocity at all, J = [0; I], singular.
  KinematicState state;
  for (int k = 0; k < 6; ++k) {
    state.p_BJ[k] = Vector3::Zero();
    state.w_BJ[k] = Vector3::Unit(k % 3);
  }
  state.X_BT.setIdentity();
  EXPECT_TRUE(std::isinf(PoseConditionNumber(state, 0.3)));
  // Joints 0-2 at unit distance along z, x, y of the TCP with axes x, y, z: linear columns
  // w x (p_T - p_J) = (x) x (-z) = +y, (y) x (-x) = +z, (z) x (-y) = +x, unit length; joints 3-5
  // through the TCP. J = [[P, 0], [I, I]] with P a permutation; at L = 1 the singular values are
  // those of [[P, 0], [I, I]]: J^T J = [[2I, I], [I, I]] has eigenvalues (3 +- sqrt 5) / 2, so
  // cond = sqrt((3 + sqrt 5) / (3 - sqrt 5)) = (3 + sqrt 5) / 2 = golden ratio squared.
  state.p_BJ[0] = Vector3(0, 0, 1);
  state.p_BJ[1] = Vector3(1, 0, 0);
  state.p_BJ[2] = Vector3(0, 1, 0);
  const double golden = (1.0 + std::sqrt(5.0)) / 2.0;
  EXPECT_NEAR(PoseConditionNumber(state, 1.0), golden * golden, 1e-12);
  // L = 2 halves the linear rows: J^T J = [[1.25 I, I], [I, I]], eigenvalues (2.25 +- sqrt(4.0625))/2.
  const double root = std::sqrt(2.25 * 2.25 - 4.0 * 0.25);
  EXPECT_NEAR(PoseConditionNumber(state, 2.0),
              std::sqrt((2.25 + root) / (2.25 - root)), 1e-12);
}

}  // namespace
}  // namespace roboplace::planner
