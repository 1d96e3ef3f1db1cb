// A 6-DOF serial arm: its kinematic chain, joint limits, collision geometry, tool and IK model.
//
// A Robot is loaded once from a URDF (see urdf_loader.h), validated, and immutable afterwards;
// algorithms are free functions that take it by const reference (kinematics.h, ik.h) and keep
// their scratch in caller-owned state, so one Robot can be shared by many threads.
//
// Chain convention (URDF's): the base frame B is the base link's frame. Joint k (1..6) has a
// fixed frame J_k = L_{k-1} * X_{L(k-1)J(k)} (the URDF joint origin, with any fixed joints in
// between folded in) and turns about a unit axis given in J_k; the moving link frame is
// L_k = J_k * Rot(axis_k, q_k). The tip link frame F is L_6 * X_L6F, and the TCP is
// T = F * tool.X_FT.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "roboplace/core/geometry.h"
#include "roboplace/core/ik_model.h"
#include "roboplace/core/pose.h"
#include "roboplace/core/tool.h"

namespace roboplace {

inline constexpr int kNumJoints = 6;

struct JointLimits {
  double lower = 0.0;     ///< rad
  double upper = 0.0;     ///< rad
  double velocity = 0.0;  ///< rad/s; 0 when the URDF gives none
};

struct ChainJoint {
  std::string name;
  /// Fixed pose of this joint's frame J_k in the previous moving link frame L_{k-1}
  /// (L_0 = base frame B).
  Isometry3 X_PJ = Isometry3::Identity();
  Vector3 axis = Vector3::UnitZ();  ///< Unit rotation axis in J_k.
  JointLimits limits;
  bool continuous = false;  ///< URDF type "continuous" (limits then default to +-pi).
};

/// A link with its collision geometry, rigidly attached to one moving frame of the chain.
struct ChainLink {
  std::string name;
  int frame = 0;  ///< 0: attached to the base frame; k in 1..6: to moving link frame L_k.
  Isometry3 X_AL = Isometry3::Identity();  ///< Link frame L in the attachment frame A.
  std::vector<PlacedShape> collision;      ///< In the link frame L.
};

class Robot {
 public:
  Robot() = default;
  Robot(std::string name, std::string base_link, std::string tip_link,
        std::array<ChainJoint, kNumJoints> joints, Isometry3 X_L6F, std::vector<ChainLink> links,
        Tool tool, std::string source);

  const std::string& name() const { return name_; }
  const std::string& base_link() const { return base_link_; }
  const std::string& tip_link() const { return tip_link_; }
  const std::array<ChainJoint, kNumJoints>& joints() const { return joints_; }
  const ChainJoint& joint(int k) const { return joints_[k]; }  ///< k in 0..5.
  /// Tip link frame F in the last moving link frame L_6.
  const Isometry3& X_L6F() const { return X_L6F_; }
  /// Every link of the robot that carries collision geometry or lies on the chain.
  const std::vector<ChainLink>& links() const { return links_; }
  const Tool& tool() const { return tool_; }
  const std::string& source() const { return source_; }
  const IkModel& ik_model() const { return ik_model_; }

  JointVector lower_limits() const;
  JointVector upper_limits() const;
  /// True when q is inside the limits (tolerance in radians).
  bool WithinLimits(const JointVector& q, double tolerance = 1e-9) const;

  /// Copy of this robot with another tool (the IK model is re-derived for the new TCP).
  Robot WithTool(Tool tool) const;
  /// Sets the IK model; used by the loader after derivation and verification.
  void set_ik_model(IkModel model) { ik_model_ = std::move(model); }

 private:
  std::string name_;
  std::string base_link_;
  std::string tip_link_;
  std::array<ChainJoint, kNumJoints> joints_;
  Isometry3 X_L6F_ = Isometry3::Identity();
  std::vector<ChainLink> links_;
  Tool tool_;
  std::string source_;
  IkModel ik_model_;
};

}  // namespace roboplace
