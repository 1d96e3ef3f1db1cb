// InverseKinematics and DeriveIkModel: the closed forms of ik_opw.cc and ik_ur.cc mapped to URDF
// joint angles, limits and turn copies, the verification of a derived model, and the labels.
#include "roboplace/core/ik.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <stdexcept>

#include "ik_internal.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"

namespace roboplace {

using internal::Angles;
using internal::CanonicalSolutions;
using internal::kNumBranches;
using internal::SolveSettings;
using internal::Wrap;

const char* ToString(IkKind kind) {
  switch (kind) {
    case IkKind::kNumeric:
      return "numeric";
    case IkKind::kOpw:
      return "opw";
    case IkKind::kUr:
      return "ur";
  }
  return "unknown";
}

IkBranch IkBranch::FromIndex(int index) {
  if (index < 0 || index >= kNumBranches) {
    throw std::invalid_argument("IK branch index " + std::to_string(index) + " is not in 0..7");
  }
  IkBranch branch;
  branch.shoulder_front = (index & 4) == 0;
  branch.elbow_up = (index & 2) == 0;
  branch.wrist_flip = (index & 1) != 0;
  return branch;
}

std::string ToString(const IkBranch& branch) {
  std::string text = branch.shoulder_front ? "front" : "back";
  text += branch.elbow_up ? "/up" : "/down";
  text += branch.wrist_flip ? "/flip" : "/noflip";
  return text;
}

IkBranch ParseIkBranch(const std::string& text) {
  IkBranch branch;
  bool seen[3] = {false, false, false};
  std::string word;
  std::istringstream words(text);
  const auto fail = [&text](const std::string& why) -> std::invalid_argument {
    return std::invalid_argument("IK branch \"" + text + "\": " + why +
                                 " (expected e.g. \"front/up/noflip\": front|back, up|down, "
                                 "flip|noflip)");
  };
  while (std::getline(words, word, '/')) {
    word.erase(0, word.find_first_not_of(" \t"));
    word.erase(word.find_last_not_of(" \t") + 1);
    std::transform(word.begin(), word.end(), word.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    int slot;
    if (word == "front" || word == "back") {
      slot = 0;
      branch.shoulder_front = word == "front";
    } else if (word == "up" || word == "down") {
      slot = 1;
      branch.elbow_up = word == "up";
    } else if (word == "flip" || word == "noflip") {
      slot = 2;
      branch.wrist_flip = word == "flip";
    } else {
      throw fail("unknown word \"" + word + "\"");
    }
    if (seen[slot]) throw fail("\"" + word + "\" repeats a choice");
    seen[slot] = true;
  }
  if (!seen[0] || !seen[1] || !seen[2]) throw fail("needs all three choices");
  return branch;
}

namespace internal {

ZeroGeometry ComputeZeroGeometry(const Robot& robot) {
  KinematicState state;
  ForwardKinematics(robot, JointVector::Zero(), &state);
  ZeroGeometry zero;
  for (int k = 0; k < kNumJoints; ++k) {
    zero.w[k] = state.w_BJ[k].normalized();
    zero.p[k] = state.p_BJ[k];
  }
  zero.X_BF = state.X_BF;
  return zero;
}

double PoseError(const Isometry3& X_a, const Isometry3& X_b) {
  const double position = (X_a.translation() - X_b.translation()).norm();
  // ||R_a - R_b||_F = 2 sqrt(2) sin(angle / 2): the angle itself, to first order.
  const double rotation = (X_a.linear() - X_b.linear()).norm() / std::sqrt(2.0);
  return std::max(position, rotation);
}

Eigen::Matrix<double, 6, 1> TcpPoseError(const KinematicState& state, const Isometry3& X_BT) {
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = X_BT.translation() - state.X_BT.translation();
  const Eigen::AngleAxisd rotation(Matrix3(X_BT.linear() * state.X_BT.linear().transpose()));
  e.tail<3>() = rotation.angle() * rotation.axis();
  return e;
}

void PolishSolution(const Robot& robot, const Isometry3& X_BT, int iterations, JointVector* q) {
  KinematicState state;
  for (int i = 0; i < iterations; ++i) {
    ForwardKinematics(robot, *q, &state);
    const Eigen::Matrix<double, 6, 1> e = TcpPoseError(state, X_BT);
    if (e.norm() < 1e-15) return;
    const Jacobian J = TcpJacobian(state);
    Jacobian H = J.transpose() * J;
    H.diagonal().array() += 1e-14;
    *q += H.ldlt().solve(J.transpose() * e);
  }
}

}  // namespace internal

namespace {

constexpr double kTwoPi = 2.0 * kPi;
constexpr int kMaxCopies = 8;  // per joint; limits wider than +-8 pi are not supported

JointVector ToJoints(const IkModel& model, const Angles& theta) {
  JointVector q;
  for (int k = 0; k < kNumJoints; ++k) {
    q[k] = Wrap(model.signs[k] * (theta[k] - model.offsets[k]));
  }
  return q;
}

// Free angles from the seed (or 0) and singularity tolerances widened by the model error.
SolveSettings SolveSettingsFor(const IkModel& model, const std::optional<JointVector>& seed) {
  const JointVector q = seed ? *seed : JointVector::Zero();
  SolveSettings settings;
  settings.theta1 = model.signs[0] * q[0] + model.offsets[0];
  settings.theta4 = model.signs[3] * q[3] + model.offsets[3];
  settings.theta6 = model.signs[5] * q[5] + model.offsets[5];
  settings.degenerate += 10.0 * model.model_error;
  settings.singular += 10.0 * model.model_error;
  settings.singular_elbow += std::sqrt(10.0 * model.model_error);
  return settings;
}

// Base solutions of the closed form in URDF angles, wrapped to (-pi, pi], slot = branch index,
// polished on the true chain when the model asks for it. No limits applied.
void ClosedFormSolve(const Robot& robot, const IkModel& model, const Isometry3& X_BT,
                     const SolveSettings& settings, std::array<JointVector, kNumBranches>* q,
                     CanonicalSolutions* canonical) {
  const Isometry3 X_CE = model.X_BC.inverse() * X_BT * robot.tool().X_FT.inverse() * model.X_FE;
  if (model.kind == IkKind::kOpw) {
    internal::OpwSolve(model.opw, X_CE, settings, canonical);
  } else {
    internal::UrSolve(model.ur, X_CE, settings, canonical);
  }
  for (int slot = 0; slot < kNumBranches; ++slot) {
    if (!canonical->valid[slot]) continue;
    (*q)[slot] = ToJoints(model, canonical->theta[slot]);
    if (model.refine_iterations > 0) {
      internal::PolishSolution(robot, X_BT, model.refine_iterations, &(*q)[slot]);
      for (int k = 0; k < kNumJoints; ++k) (*q)[slot][k] = Wrap((*q)[slot][k]);
    }
  }
}

// Appends q (or, with all_turns, every combination of its 2 pi copies) inside the limits.
// Returns false when some joint has no copy inside its limits.
bool AppendWithinLimits(const Robot& robot, const JointVector& q, const IkBranch& branch,
                        const IkOptions& options, IkResult* result) {
  const double tol = options.limit_tolerance;
  if (!options.all_turns) {
    // The common case of the cost model's calls (which take every wrapped solution): all
    // joints within, one solution, q itself (+ 0.0, as the general case computes it).
    bool within = true;
    for (int k = 0; k < kNumJoints && within; ++k) {
      const JointLimits& limits = robot.joint(k).limits;
      within = q[k] >= limits.lower - tol && q[k] <= limits.upper + tol;
    }
    if (within) {
      IkSolution& solution = result->solutions.emplace_back();
      for (int k = 0; k < kNumJoints; ++k) solution.q[k] = q[k] + 0.0;
      solution.branch = branch;
      return true;
    }
  }
  std::array<int, kNumJoints> first{}, count{};
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimits& limits = robot.joint(k).limits;
    const double lo = limits.lower - tol, hi = limits.upper + tol;
    int n_lo, n_hi;
    if (q[k] >= lo && q[k] <= hi) {
      n_lo = n_hi = 0;  // the common case, without divisions
      if (options.all_turns) {
        while (n_lo > -kMaxCopies && q[k] + kTwoPi * (n_lo - 1) >= lo) --n_lo;
        while (n_hi - n_lo + 1 < kMaxCopies && q[k] + kTwoPi * (n_hi + 1) <= hi) ++n_hi;
      }
    } else {
      constexpr double kFar = 1000.0;  // turns; keeps the int conversion defined
      n_lo = static_cast<int>(std::clamp(std::ceil((lo - q[k]) / kTwoPi), -kFar, kFar));
      n_hi = static_cast<int>(std::clamp(std::floor((hi - q[k]) / kTwoPi), -kFar, kFar));
      while (n_lo <= n_hi && q[k] + kTwoPi * n_lo < lo) ++n_lo;
      while (n_hi >= n_lo && q[k] + kTwoPi * n_hi > hi) --n_hi;
      if (n_hi < n_lo) return false;
      if (!options.all_turns) n_lo = n_hi = std::clamp(0, n_lo, n_hi);  // nearest to wrapped
    }
    first[k] = n_lo;
    count[k] = std::min(n_hi - n_lo + 1, kMaxCopies);
  }
  std::array<int, kNumJoints> digit{};
  while (true) {
    IkSolution& solution = result->solutions.emplace_back();
    for (int k = 0; k < kNumJoints; ++k) solution.q[k] = q[k] + kTwoPi * (first[k] + digit[k]);
    solution.branch = branch;
    int k = kNumJoints - 1;
    while (k >= 0 && ++digit[k] == count[k]) digit[k--] = 0;
    if (k < 0) break;
  }
  return true;
}

IkBranch BranchOfSlot(int slot) {
  IkBranch branch;
  branch.shoulder_front = (slot & 4) == 0;
  branch.elbow_up = (slot & 2) == 0;
  branch.wrist_flip = (slot & 1) != 0;
  return branch;
}

// Verification of a closed-form model against forward kinematics on random configurations.
struct Verification {
  bool ok = true;
  double worst_error = 0.0;
  std::string failure;
};

Verification Verify(const Robot& robot, const IkModel& model, int configurations) {
  Verification v;
  std::mt19937 rng(20140901);
  KinematicState state;
  std::array<JointVector, kNumBranches> q;
  CanonicalSolutions canonical{};
  for (int i = 0; i < configurations; ++i) {
    JointVector q_true;
    for (int k = 0; k < kNumJoints; ++k) {
      const JointLimits& limits = robot.joint(k).limits;
      q_true[k] = UniformReal(rng, limits.lower, limits.upper);
    }
    ForwardKinematics(robot, q_true, &state);
    const Isometry3 X_BT = state.X_BT;
    ClosedFormSolve(robot, model, X_BT, SolveSettingsFor(model, q_true), &q, &canonical);
    double closest = kPi;
    for (int slot = 0; slot < kNumBranches; ++slot) {
      if (!canonical.valid[slot]) continue;
      ForwardKinematics(robot, q[slot], &state);
      const double error = internal::PoseError(state.X_BT, X_BT);
      if (!(error <= v.worst_error)) v.worst_error = error;  // also catches NaN
      double distance = 0.0;
      for (int k = 0; k < kNumJoints; ++k) {
        distance = std::max(distance, std::abs(Wrap(q[slot][k] - q_true[k])));
      }
      closest = std::min(closest, distance);
    }
    if (!(closest < 1e-6)) {
      std::ostringstream why;
      why << "the closed form misses q = [" << q_true.transpose() << "] (closest solution "
          << closest << " rad away)";
      v.ok = false;
      v.failure = why.str();
      return v;
    }
  }
  if (!(v.worst_error <= 1e-9)) {
    std::ostringstream why;
    why << "the closed form reproduces poses only to " << v.worst_error << " (> 1e-9)";
    v.ok = false;
    v.failure = why.str();
  }
  return v;
}

}  // namespace

void InverseKinematics(const Robot& robot, const Isometry3& X_BT, const IkOptions& options,
                       IkResult* result) {
  result->solutions.clear();
  result->singular = false;
  result->numeric = false;
  if (result->solutions.capacity() < 64) result->solutions.reserve(64);
  if (!IsFinite(X_BT)) return;
  const IkModel& model = robot.ik_model();

  if (model.kind == IkKind::kNumeric) {
    result->numeric = true;
    constexpr int kCapacity = 32;
    std::array<internal::NumericSolution, kCapacity> found;
    const int n = internal::NumericSolve(robot, X_BT, options.seed ? &*options.seed : nullptr,
                                         found.data(), kCapacity);
    for (int i = 0; i < n; ++i)
      AppendWithinLimits(robot, found[i].q, found[i].branch, options, result);
    return;
  }

  std::array<JointVector, kNumBranches> q;
  CanonicalSolutions canonical{};
  ClosedFormSolve(robot, model, X_BT, SolveSettingsFor(model, options.seed), &q, &canonical);
  for (int slot = 0; slot < kNumBranches; ++slot) {
    if (!canonical.valid[slot]) continue;
    if (AppendWithinLimits(robot, q[slot], BranchOfSlot(slot), options, result)) {
      result->singular = result->singular || canonical.singular[slot];
    }
  }
}

IkModel DeriveIkModel(const Robot& robot) {
  constexpr int kVerificationConfigurations = 200;
  const internal::ZeroGeometry zero = internal::ComputeZeroGeometry(robot);
  std::string not_opw, not_ur;
  IkModel model;
  if (internal::DeriveOpw(zero, &model, &not_opw) || internal::DeriveUr(zero, &model, &not_ur)) {
    Verification raw = Verify(robot, model, kVerificationConfigurations);
    model.model_error = raw.worst_error;
    if (raw.ok && raw.worst_error > 1e-12) {
      // The URDF is the ideal geometry only to round-off: polish each solution on the chain.
      model.refine_iterations = 2;
      raw = Verify(robot, model, kVerificationConfigurations);
    }
    model.verification_error = raw.worst_error;
    if (raw.ok) {
      std::ostringstream note;
      note << (model.kind == IkKind::kOpw ? "ortho-parallel base with spherical wrist"
                                          : "three parallel axes 2-4 (UR type)")
           << "; verified on " << kVerificationConfigurations << " random configurations";
      if (model.refine_iterations > 0) {
        note << "; raw closed-form error " << model.model_error
             << " (URDF not ideal to round-off), each solution polished by "
             << model.refine_iterations << " Newton steps";
      }
      model.note = note.str();
      return model;
    }
    const std::string failure =
        std::string(ToString(model.kind)) + " model rejected: " + raw.failure;
    const double model_error = model.model_error;
    model = IkModel();
    model.model_error = model_error;
    model.note = failure + "; numeric fallback";
    return model;
  }
  model = IkModel();
  model.note = "not OPW: " + not_opw + "; not UR: " + not_ur + "; numeric fallback";
  return model;
}

}  // namespace roboplace
