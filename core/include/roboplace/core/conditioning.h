// Dexterity measures: the normalized Jacobian, its condition number, and the characteristic
// length L that normalizes it (Khan & Angeles 2006), as used by the paper's eqs. 1-2.
//
// J_N = diag(I/L, I) J; c = sigma_max(J_N) / sigma_min(J_N) >= 1, computed exactly from the
// extreme eigenvalues of the 6x6 Gram matrix J_N^T J_N (cheaper than an SVD). A singular
// Jacobian gives c = +infinity and inverse 0.
#pragma once

#include "roboplace/core/pose.h"
#include "roboplace/core/robot.h"

namespace roboplace {

/// diag(I/L, I) * J.
Jacobian NormalizedJacobian(const Jacobian& J, double characteristic_length);

/// Condition number of an already normalized Jacobian (>= 1, +inf when singular).
double ConditionNumber(const Jacobian& J_N);

/// Inverse condition number 1/c in [0, 1] (0 when singular); never NaN for finite J.
double InverseConditionNumber(const Jacobian& J_N);

struct CharacteristicLength {
  double length = 1.0;                      ///< L, metres.
  JointVector q = JointVector::Zero();      ///< Posture attaining the minimum.
  double condition_number = 0.0;            ///< cond(J_N) at that posture with that L (>= 1).
};

struct CharacteristicLengthOptions {
  int starts = 24;          ///< Random starts of the local search.
  unsigned seed = 7;        ///< Fixed seed: the result is deterministic.
  int max_evaluations = 4000;  ///< Per start.
};

/// L and the posture that minimise cond(diag(I/L, I) J(q)) over q within the limits and L > 0.
CharacteristicLength ComputeCharacteristicLength(const Robot& robot,
                                                 const CharacteristicLengthOptions& options = {});

}  // namespace roboplace
