// Forward kinematics, joint origins and the geometric TCP Jacobian of a Robot.
//
// Usage:
//   KinematicState state;
//   ForwardKinematics(robot, q, &state);      // fills every frame, no heap allocation
//   Jacobian J = TcpJacobian(state);          // 6x6, linear rows first, base frame, about TCP
//
// Cost: about 6 small rotation builds and 8 rigid-transform products; all storage is fixed size.
#pragma once

#include <array>

#include "roboplace/core/pose.h"
#include "roboplace/core/robot.h"

namespace roboplace {

/// Every frame of the chain at one configuration, in the base frame B.
struct KinematicState {
  JointVector q = JointVector::Zero();
  std::array<Isometry3, kNumJoints + 1> X_BL;  ///< [0] = identity (base), [k] = moving link L_k.
  std::array<Vector3, kNumJoints> p_BJ;        ///< Origin of joint frame J_k, k = 1..6 at [k-1].
  std::array<Vector3, kNumJoints> w_BJ;        ///< Unit axis of joint k in B.
  Isometry3 X_BF = Isometry3::Identity();      ///< Tip link (flange) frame.
  Isometry3 X_BT = Isometry3::Identity();      ///< TCP frame.
};

/// Fills `state` for joint positions q (radians). Never allocates.
void ForwardKinematics(const Robot& robot, const JointVector& q, KinematicState* state);

/// Pose of the TCP in the base frame at q.
Isometry3 TcpPose(const Robot& robot, const JointVector& q);

/// Geometric Jacobian of the TCP point and frame, expressed in B, linear rows first:
/// [v_BT; w_B] = J * qdot.
Jacobian TcpJacobian(const KinematicState& state);

/// Pose of every link of robot.links() in B, in the same order.
void LinkPoses(const Robot& robot, const KinematicState& state, std::vector<Isometry3>* X_BL);

}  // namespace roboplace
