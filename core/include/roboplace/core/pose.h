// Poses, rotations and the fixed-size vector types used throughout roboplace.
//
// Frames follow monogram notation: X_AB is the pose of frame B measured in frame A, so
// X_AC = X_AB * X_BC reads letter by letter. Angles are radians inside the library; roll, pitch,
// yaw follow URDF (fixed axes): R = Rz(yaw) * Ry(pitch) * Rx(roll).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace roboplace {

using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;
using Isometry3 = Eigen::Isometry3d;
/// Joint positions of a 6-DOF arm, radians.
using JointVector = Eigen::Matrix<double, 6, 1>;
/// Geometric Jacobian: rows 0-2 linear velocity, rows 3-5 angular velocity.
using Jacobian = Eigen::Matrix<double, 6, 6>;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
inline constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

/// R = Rz(yaw) Ry(pitch) Rx(roll), as URDF's rpy.
Matrix3 RotationFromRpy(double roll, double pitch, double yaw);
/// Inverse of RotationFromRpy; returns (roll, pitch, yaw) with pitch in [-pi/2, pi/2].
Vector3 RpyFromRotation(const Matrix3& R);
/// Pose from a translation (metres) and URDF rpy (radians).
Isometry3 MakePose(const Vector3& xyz, const Vector3& rpy);
/// Rotation of angle (radians) about a unit axis, by Rodrigues' formula.
Matrix3 AxisAngleRotation(const Vector3& unit_axis, double angle);
/// X_AC = X_AB * X_BC, computed on plain 3x3 and 3-vector values (Eigen does not inline the
/// product of two Isometry3's 3x3 blocks); the same arithmetic as the operator. Always inlined:
/// GCC otherwise calls it, and the call and its copies cost twice the product (forward
/// kinematics and the collision world's placements compose millions of poses in a plan).
[[gnu::always_inline]] inline Isometry3 Compose(const Isometry3& X_AB, const Isometry3& X_BC) {
  const Matrix3 R_AB = X_AB.linear();
  const Matrix3 R_BC = X_BC.linear();
  Isometry3 X_AC;
  X_AC.linear() = R_AB.lazyProduct(R_BC);
  X_AC.translation() = R_AB * X_BC.translation() + X_AB.translation();
  X_AC.makeAffine();
  return X_AC;
}
/// Wraps an angle to (-pi, pi].
double WrapToPi(double angle);
/// True when every coefficient is finite.
bool IsFinite(const Isometry3& X);

}  // namespace roboplace
