// The closed-form inverse-kinematics model of a robot, derived from its URDF at load time.
//
// The loader detects the arm's geometry and fills one of these; ik.h solves with it. Solver
// angles relate to URDF joint angles by theta_k = sign_k * q_k + offset_k, and the solver works
// between its canonical base frame C and its canonical flange frame E, placed in the robot's
// frames by X_BC and X_FE. Note the sign of the offsets: opw_kinematics and the published OPW
// tables write theta = sign * q - offset, so their KR6 offset (0, -90 deg, 0, ...) is our
// (0, +90 deg, 0, ...).
// The model is verified against forward kinematics on random configurations before use;
// `verification_error` is the worst pose error found (metres or radians).
#pragma once

#include <array>
#include <string>

#include "roboplace/core/pose.h"

namespace roboplace {

enum class IkKind {
  kNumeric,  ///< No closed form recognised: damped least squares from many seeds.
  kOpw,      ///< Ortho-parallel base with spherical wrist (KUKA KR6, ABB IRB 120, Staubli TX2).
  kUr,       ///< Three parallel axes (UR5, UR5e).
};
const char* ToString(IkKind kind);

/// Brandstoetter-Angerer-Hofbaur parameters, metres.
struct OpwParameters {
  double a1 = 0, a2 = 0, b = 0, c1 = 0, c2 = 0, c3 = 0, c4 = 0;
};

/// Standard Denavit-Hartenberg parameters of a UR-type arm, metres and radians.
struct UrParameters {
  std::array<double, 6> d{};
  std::array<double, 6> a{};
  std::array<double, 6> alpha{};
};

struct IkModel {
  IkKind kind = IkKind::kNumeric;
  OpwParameters opw;
  UrParameters ur;
  std::array<double, 6> offsets{};                ///< rad
  std::array<double, 6> signs{1, 1, 1, 1, 1, 1};  ///< +-1
  Isometry3 X_BC = Isometry3::Identity();         ///< Solver base frame in the robot base.
  Isometry3 X_FE = Isometry3::Identity();         ///< Solver flange frame in the tip link.
  /// Worst pose error (m or rad) of the final solutions over the verification configurations.
  double verification_error = 0.0;
  /// Worst pose error of the raw closed form before polishing (the URDF's deviation from the
  /// ideal geometry, e.g. 2e-10 for rpy values written as 1.570796327).
  double model_error = 0.0;
  /// Newton steps on the true chain applied to each closed-form solution; 0 when the raw closed
  /// form is exact to round-off (model_error <= 1e-12), else 2.
  int refine_iterations = 0;
  std::string note;  ///< Why this kind was chosen (e.g. "axes 4-6 do not intersect").
};

}  // namespace roboplace
