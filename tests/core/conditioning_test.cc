// The normalized condition number (paper eqs. 1-2) and the characteristic length.
#include "roboplace/core/conditioning.h"

#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <array>
#include <random>

#include "roboplace/core/kinematics.h"
#include "roboplace/core/urdf_loader.h"
#include "test_support.h"

namespace roboplace {
namespace {

TEST(ConditionNumber, IsTheRatioOfExtremeSingularValuesOfADiagonalJacobian) {
  Jacobian J = Jacobian::Zero();
  J.diagonal() << 2.0, 1.0, 0.5, 4.0, 1.0, 1.0;
  EXPECT_NEAR(ConditionNumber(J), 8.0, 1e-12);
  EXPECT_NEAR(InverseConditionNumber(J), 0.125, 1e-12);
}

TEST(NormalizedJacobian, DividesOnlyTheLinearRowsByTheLength) {
  // Linear rows 0.3 I, angular rows I: normalization by L = 0.3 makes it isotropic (c = 1).
  Jacobian J = Jacobian::Identity();
  J.topLeftCorner<3, 3>() *= 0.3;
  EXPECT_NEAR(ConditionNumber(J), 1.0 / 0.3, 1e-12);
  const Jacobian J_N = NormalizedJacobian(J, 0.3);
  EXPECT_NEAR(ConditionNumber(J_N), 1.0, 1e-12);
  EXPECT_NEAR(J_N(0, 0), 1.0, 1e-15);
  EXPECT_NEAR(J_N(3, 3), 1.0, 1e-15);
}

TEST(ConditionNumber, AgreesWithAnSvdOnRandomMatrices) {
  std::mt19937 rng(42);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 1000; ++i) {
    Jacobian J;
    for (int k = 0; k < 36; ++k) J.data()[k] = n(rng);
    const Eigen::JacobiSVD<Jacobian> svd(J);
    const double expected = svd.singularValues()(0) / svd.singularValues()(5);
    // Through the Gram matrix the relative error is about epsilon * c^2.
    const double tolerance = 1e-12 + 1e-14 * expected * expected;
    EXPECT_NEAR(ConditionNumber(J) / expected, 1.0, tolerance) << "c = " << expected;
    EXPECT_NEAR(InverseConditionNumber(J) * expected, 1.0, tolerance) << "c = " << expected;
  }
}

// J = U diag(sigma) V^T with random orthogonal U, V: the condition number is known exactly.
Jacobian WithSingularValues(const std::array<double, 6>& sigma, std::mt19937* rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  auto orthogonal = [&] {
    Jacobian M;
    for (int k = 0; k < 36; ++k) M.data()[k] = n(*rng);
    return Jacobian(Eigen::HouseholderQR<Jacobian>(M).householderQ());
  };
  Eigen::Matrix<double, 6, 1> s;
  for (int k = 0; k < 6; ++k) s[k] = sigma[k];
  return orthogonal() * s.asDiagonal() * orthogonal().transpose();
}

TEST(ConditionNumber, IsExactForRepeatedClusteredAndWideSpectra) {
  // Repeated extreme singular values (a multiple root of the characteristic polynomial), near
  // repeats, all equal, and condition numbers up to 1e5.
  const std::vector<std::array<double, 6>> spectra = {{1, 1, 1, 1, 1, 1},
                                                      {1, 1, 1, 2, 3, 4},
                                                      {1, 2, 3, 4, 4, 4},
                                                      {1, 1, 2, 2, 3, 3},
                                                      {1, 1 + 1e-9, 2, 3, 5, 5 - 1e-9},
                                                      {0.01, 0.01, 1, 1, 1, 1},
                                                      {1e-3, 1, 1, 1, 1, 1e2},
                                                      {1e-5, 1e-5, 1, 1, 1, 1},
                                                      {0.2, 0.3, 0.5, 0.7, 1.1, 1.3}};
  std::mt19937 rng(7);
  for (const auto& sigma : spectra) {
    for (int trial = 0; trial < 20; ++trial) {
      const Jacobian J = WithSingularValues(sigma, &rng);
      const double expected = *std::max_element(sigma.begin(), sigma.end()) /
                              *std::min_element(sigma.begin(), sigma.end());
      const double tolerance = 1e-12 + 1e-14 * expected * expected;
      EXPECT_NEAR(ConditionNumber(J) / expected, 1.0, tolerance)
          << "sigma = " << sigma[0] << ", ..., " << sigma[5];
    }
  }
}

TEST(ConditionNumber, IsInfiniteAndItsInverseZeroForASingularJacobian) {
  Jacobian J = Jacobian::Identity();
  J.col(4) = J.col(3);
  EXPECT_TRUE(std::isinf(ConditionNumber(J)));
  EXPECT_EQ(InverseConditionNumber(J), 0.0);
  EXPECT_EQ(InverseConditionNumber(Jacobian::Zero()), 0.0);
}

TEST(CharacteristicLength, NoRandomPostureOrLengthConditionsTheKr6Better) {
  const Robot robot = LoadRobotFromUrdf(testing::DataPath("robots/kuka_kr6r900sixx.urdf"),
                                        {.kinematics_only = true});
  const CharacteristicLength L = ComputeCharacteristicLength(robot);
  EXPECT_GT(L.length, 0.05);
  EXPECT_LT(L.length, 1.5);
  EXPECT_GE(L.condition_number, 1.0);
  EXPECT_TRUE(robot.WithinLimits(L.q));
  KinematicState state;
  ForwardKinematics(robot, L.q, &state);
  EXPECT_NEAR(ConditionNumber(NormalizedJacobian(TcpJacobian(state), L.length)), L.condition_number,
              1e-9);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> length(0.05, 2.0);
  for (int i = 0; i < 3000; ++i) {
    ForwardKinematics(robot, testing::RandomJoints(robot, rng), &state);
    const double c = ConditionNumber(NormalizedJacobian(TcpJacobian(state), length(rng)));
    EXPECT_GE(c, L.condition_number - 1e-6);
  }
}

TEST(CharacteristicLength, IsDeterministic) {
  const Robot robot =
      LoadRobotFromUrdf(testing::DataPath("robots/ur5.urdf"), {.kinematics_only = true});
  const CharacteristicLength a = ComputeCharacteristicLength(robot);
  const CharacteristicLength b = ComputeCharacteristicLength(robot);
  EXPECT_EQ(a.length, b.length);
  EXPECT_EQ(a.q, b.q);
}

}  // namespace
}  // namespace roboplace
