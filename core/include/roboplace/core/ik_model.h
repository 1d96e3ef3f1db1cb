// The closed-form inverse-kinematics model of a robot, derived from its URDF at load time.
//
// The loader detects the arm's geometry and fills one of these; ik.h solves with it. Solver
// angles relate to URDF joint angles by theta_k = sign_k * q_k + offset_k, and the solver works
// between its canonical base frame C and its canonical flange frame E, placed in the robot's
// frames by X_BC and X_FE. The model is verified against forward kinematics on random
// configurations before use; `verification_error` is the worst pose error found (metres or
// radians).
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
  double verification_error = 0.0;
  std::string note;  ///< Why this kind was chosen (e.g. "axes 4-6 do not intersect").
};

}  // namespace roboplace
