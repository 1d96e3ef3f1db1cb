// Internals of the inverse kinematics shared by ik.cc, ik_opw.cc, ik_ur.cc and ik_numeric.cc.
//
// The closed-form solvers work in canonical angles theta (theta_k = sign_k * q_k + offset_k)
// between the canonical base frame C and flange frame E of the model; they fill one slot per
// branch index (IkBranch::index()), so the branch of a slot is known without labelling rules.
#pragma once

#include <array>
#include <cmath>
#include <string>

#include "roboplace/core/ik.h"
#include "roboplace/core/ik_model.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/pose.h"
#include "roboplace/core/robot.h"

namespace roboplace::internal {

inline constexpr int kNumBranches = 8;
/// Below this (m or rad) a free angle of a singular pose is chosen instead of computed.
inline constexpr double kDegenerate = 1e-12;
/// Below this (m or rad) a pose is reported as singular.
inline constexpr double kSingularTolerance = 1e-9;
/// Geometry tests of the detection (parallel, perpendicular, intersecting), rad and m.
inline constexpr double kGeometryTolerance = 1e-6;

using Angles = std::array<double, kNumJoints>;

/// Up to eight canonical solutions, slot = branch index.
struct CanonicalSolutions {
  std::array<Angles, kNumBranches> theta;
  std::array<bool, kNumBranches> valid;
  std::array<bool, kNumBranches> singular;
};

/// How a closed form treats singular poses: preferred values of the angles a singularity leaves
/// free (canonical angles) and the tolerances, widened by the model error of a URDF that is the
/// ideal geometry only to round-off (see SolveSettingsFor in ik.cc).
struct SolveSettings {
  double theta1 = 0.0;                   ///< Shoulder singularity (OPW and UR).
  double theta4 = 0.0;                   ///< OPW wrist singularity.
  double theta6 = 0.0;                   ///< UR wrist singularity.
  double degenerate = kDegenerate;       ///< m or rad: free angle chosen below this.
  double singular = kSingularTolerance;  ///< m (shoulder) or rad (wrist): flagged below this.
  double singular_elbow = 1e-7;  ///< |sin| of the elbow angle; 1e-8 is round-off at full stretch.
};

/// OPW forward kinematics: X_CE at canonical angles.
Isometry3 OpwForward(const OpwParameters& p, const Angles& theta);
/// Every OPW branch for the flange pose X_CE.
void OpwSolve(const OpwParameters& p, const Isometry3& X_CE, const SolveSettings& settings,
              CanonicalSolutions* out);

/// UR (standard DH, alpha = (pi/2, 0, 0, pi/2, -pi/2, 0)) forward kinematics: X_CE.
Isometry3 UrForward(const UrParameters& p, const Angles& theta);
/// Every UR branch for the flange pose X_CE.
void UrSolve(const UrParameters& p, const Isometry3& X_CE, const SolveSettings& settings,
             CanonicalSolutions* out);

/// The joint axes at q = 0, in B: unit directions and one point of each.
struct ZeroGeometry {
  std::array<Vector3, kNumJoints> w;
  std::array<Vector3, kNumJoints> p;
  Isometry3 X_BF = Isometry3::Identity();
};
ZeroGeometry ComputeZeroGeometry(const Robot& robot);

/// The last step of DeriveOpw and DeriveUr: offset 6, which turns the solver's flange frame E
/// about its z axis as close as possible to the tip frame at q = 0, then the model's offsets,
/// signs, X_BC and X_FE. `forward(theta)` is the family's X_CE at canonical angles.
template <typename Forward>
void FinishModel(const ZeroGeometry& zero, const Isometry3& X_BC, const Angles& signs,
                 Angles offsets, Forward forward, IkModel* model) {
  const Matrix3 A = zero.X_BF.linear().transpose() * X_BC.linear() * forward(offsets).linear();
  offsets[5] = std::atan2(A(0, 1) - A(1, 0), A(0, 0) + A(1, 1));
  model->offsets = offsets;
  model->signs = signs;
  model->X_BC = X_BC;
  model->X_FE = zero.X_BF.inverse() * X_BC * forward(offsets);
}

/// Try to recognise an OPW arm and fill model (kind, opw, offsets, signs, X_BC, X_FE).
/// Returns false with the failed test in *why.
bool DeriveOpw(const ZeroGeometry& zero, IkModel* model, std::string* why);
/// Same for a UR-type arm.
bool DeriveUr(const ZeroGeometry& zero, IkModel* model, std::string* why);

/// A base solution of the numeric fallback: inside the limits, with its geometric label.
struct NumericSolution {
  JointVector q;
  IkBranch branch;
};
/// Levenberg-Marquardt from the seed (if any), 8 sign patterns and 64 pseudo-random seeds (the
/// same every call); writes the distinct converged solutions, sorted by label then q, to
/// out[0..capacity) and returns their number.
int NumericSolve(const Robot& robot, const Isometry3& X_BT, const JointVector* seed,
                 NumericSolution* out, int capacity);

/// Geometric branch label of a configuration by the rules documented in ik.h (used by the numeric
/// fallback; the closed forms know their branch by construction).
IkBranch GeometricBranch(const Robot& robot, const KinematicState& state,
                         const KinematicState& zero_state);

/// Position (m) and rotation (rad, to first order) error between two poses, the larger.
double PoseError(const Isometry3& X_a, const Isometry3& X_b);

/// 6D error [p_target - p; log(R_target R^T)] of the TCP at `state` (base frame, linear first).
Eigen::Matrix<double, 6, 1> TcpPoseError(const KinematicState& state, const Isometry3& X_BT);

/// Up to `iterations` damped Gauss-Newton steps of q towards the TCP pose X_BT on the true chain.
/// Used when the URDF deviates from the ideal geometry by round-off (model refine_iterations).
void PolishSolution(const Robot& robot, const Isometry3& X_BT, int iterations, JointVector* q);

/// Angle wrapped to (-pi, pi], without library calls for the common |a| < 3 pi case.
inline double Wrap(double a) {
  constexpr double kTwoPi = 2.0 * kPi;
  if (a > kPi) {
    a -= kTwoPi;
    if (a > kPi) a = std::remainder(a, kTwoPi);
  } else if (a <= -kPi) {
    a += kTwoPi;
    if (a <= -kPi) a = std::remainder(a, kTwoPi);
  }
  if (a <= -kPi) a += kTwoPi;
  return a;
}

}  // namespace roboplace::internal
