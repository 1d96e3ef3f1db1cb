#include "roboplace/core/kinematics.h"

#include <cmath>

namespace roboplace {

namespace {

// a * b of rotation blocks, as plain 3x3 matrices: Eigen's products of 3x3 blocks of 4x4
// transforms are not inlined. Same arithmetic, in the same order.
inline Matrix3 Times(const Matrix3& a, const Matrix3& b) { return a.lazyProduct(b); }

// R * AxisAngleRotation(axis, angle) from sin and cos, in a few products where the axis is a
// coordinate axis (every shipped robot's joints): +-e_i, with j, k the next axes in turn, turns
// columns j and k by the angle and scales column i by (1 - cos) + cos, exactly the coefficients
// AxisAngleRotation gives (its zero products add nothing), so the result is R times that matrix.
// Other axes: the full product.
inline Matrix3 TimesJointRotation(const Matrix3& R, const Vector3& axis, double angle) {
  int i = -1;
  for (int d = 0; d < 3; ++d) {
    if (axis[d] == 1.0 || axis[d] == -1.0) {
      if (axis[(d + 1) % 3] == 0.0 && axis[(d + 2) % 3] == 0.0) i = d;
      break;
    }
  }
  if (i < 0) return Times(R, AxisAngleRotation(axis, angle));
  const double s = std::sin(angle), c = std::cos(angle), t = 1.0 - c;
  const int j = (i + 1) % 3, k = (i + 2) % 3;
  // Rotation coefficients (k, j) and (j, k): +-s (the axis's sign), as AxisAngleRotation's
  // t * 0 * 0 + s * u_i and t * 0 * 0 - s * u_i.
  const double kj = 0.0 + s * axis[i], jk = 0.0 - s * axis[i];
  Matrix3 out;
  out.col(i) = R.col(i) * (t * axis[i] * axis[i] + c);
  out.col(j) = R.col(j) * c + R.col(k) * kj;
  out.col(k) = R.col(j) * jk + R.col(k) * c;
  return out;
}

}  // namespace

void ForwardKinematics(const Robot& robot, const JointVector& q, KinematicState* state) {
  state->q = q;
  state->X_BL[0].setIdentity();
  Matrix3 R_BP = Matrix3::Identity();
  Vector3 p_BP = Vector3::Zero();
  for (int k = 0; k < kNumJoints; ++k) {
    const ChainJoint& joint = robot.joint(k);
    // Joint frame J_k = L_{k-1} * X_PJ, then the rotation about its axis.
    const Matrix3 R_PJ = joint.X_PJ.linear();
    const Vector3 p_PJ = joint.X_PJ.translation();
    // (A joint frame not turned from its parent, as in most URDFs: R_BP itself.)
    const Matrix3 R_BJ = R_PJ == Matrix3::Identity() ? R_BP : Times(R_BP, R_PJ);
    const Vector3 p_BJ = p_BP + R_BP * p_PJ;
    state->p_BJ[k] = p_BJ;
    state->w_BJ[k] = R_BJ * joint.axis;
    R_BP = TimesJointRotation(R_BJ, joint.axis, q[k]);
    p_BP = p_BJ;
    Isometry3& X_BL = state->X_BL[k + 1];
    X_BL.linear() = R_BP;
    X_BL.translation() = p_BJ;
    X_BL.makeAffine();
  }
  state->X_BF = Compose(state->X_BL[kNumJoints], robot.X_L6F());
  state->X_BT = Compose(state->X_BF, robot.tool().X_FT);
}

Isometry3 TcpPose(const Robot& robot, const JointVector& q) {
  KinematicState state;
  ForwardKinematics(robot, q, &state);
  return state.X_BT;
}

Jacobian TcpJacobian(const KinematicState& state) {
  Jacobian J;
  const Vector3 p_BT = state.X_BT.translation();
  for (int k = 0; k < kNumJoints; ++k) {
    const Vector3& w = state.w_BJ[k];
    J.block<3, 1>(0, k) = w.cross(p_BT - state.p_BJ[k]);
    J.block<3, 1>(3, k) = w;
  }
  return J;
}

void LinkPoses(const Robot& robot, const KinematicState& state, std::vector<Isometry3>* X_BL) {
  const auto& links = robot.links();
  X_BL->resize(links.size());
  for (size_t i = 0; i < links.size(); ++i) {
    (*X_BL)[i] = state.X_BL[links[i].frame] * links[i].X_AL;
  }
}

}  // namespace roboplace
