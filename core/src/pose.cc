#include "roboplace/core/pose.h"

#include <cmath>

namespace roboplace {

Matrix3 RotationFromRpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Vector3::UnitZ()) * Eigen::AngleAxisd(pitch, Vector3::UnitY()) *
          Eigen::AngleAxisd(roll, Vector3::UnitX()))
      .toRotationMatrix();
}

Vector3 RpyFromRotation(const Matrix3& R) {
  // R = Rz(y) Ry(p) Rx(r): R(2,0) = -sin(p).
  const double sp = std::clamp(-R(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  double roll, yaw;
  if (std::abs(sp) < 1.0 - 1e-12) {
    roll = std::atan2(R(2, 1), R(2, 2));
    yaw = std::atan2(R(1, 0), R(0, 0));
  } else {
    // Gimbal lock: only roll -+ yaw is defined; put it all in yaw.
    roll = 0.0;
    yaw = std::atan2(-R(0, 1), R(1, 1));
  }
  return {roll, pitch, yaw};
}

Isometry3 MakePose(const Vector3& xyz, const Vector3& rpy) {
  Isometry3 X = Isometry3::Identity();
  X.linear() = RotationFromRpy(rpy.x(), rpy.y(), rpy.z());
  X.translation() = xyz;
  return X;
}

Matrix3 AxisAngleRotation(const Vector3& u, double angle) {
  const double s = std::sin(angle), c = std::cos(angle), t = 1.0 - c;
  Matrix3 R;
  R << t * u.x() * u.x() + c, t * u.x() * u.y() - s * u.z(), t * u.x() * u.z() + s * u.y(),
      t * u.x() * u.y() + s * u.z(), t * u.y() * u.y() + c, t * u.y() * u.z() - s * u.x(),
      t * u.x() * u.z() - s * u.y(), t * u.y() * u.z() + s * u.x(), t * u.z() * u.z() + c;
  return R;
}

double WrapToPi(double angle) {
  double a = std::remainder(angle, 2.0 * kPi);
  if (a <= -kPi) a += 2.0 * kPi;
  return a;
}

bool IsFinite(const Isometry3& X) { return X.matrix().allFinite(); }

}  // namespace roboplace
