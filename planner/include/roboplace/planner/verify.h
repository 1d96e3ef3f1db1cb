// Verification of a plan: every trajectory executed in simulation, with full-link clearance.
//
// For each trajectory the guide robots hold their tools at the entry point and each insertion
// robot is sampled at most every VerificationOptions::step from entry to target. Every robot
// starts on the IK branch the plan recorded for it (the solution of that branch nearest to the
// plan's q); along the insertion the solution of the same branch nearest to the previous sample
// is taken, so the motion stays on one continuous branch. At every sample it requires:
//   - an IK solution on that branch                          (failure "unreachable")
//   - no joint moving more than max_joint_step               (failure "joint jump")
//   - every joint at least joint_margin inside its limits    (failure "joint limit")
//   - the normalized condition number <= max_condition_number (failure "singularity")
//   - every checked body pair at least clearance_margin apart (failure "collision" when the
//     bodies touch or overlap, "clearance" when they are closer than the margin)
// The first failure is recorded (what, where along the line, which bodies or joint and value);
// sampling goes on after a failure whenever every robot still has a configuration, so minimum
// clearance, worst condition number and smallest joint margin cover the whole insertion.
// Thresholds and their defaults: VerificationOptions (scene.h) and docs/verification.md.
//
// Robustness re-runs the verification with the patient frame perturbed, X_WP' = X_WP * X_PP',
// X_PP' drawn uniformly within +-robustness_translation per axis and +-robustness_rotation
// about each axis of P (fixed seed: scene.options.seed), the placement and the plan's branches
// held fixed. The environment stays where the scene puts it.
//
// Usage:
//   VerificationResult v = VerifyPlan(scene, plan);       // builds the collision world once
//   if (!v.all_pass()) ... v.trajectories[i].failure, .detail, .failure_s
#pragma once

#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/verification.h"

namespace roboplace::planner {

/// TrajectoryCheck::failure values.
inline constexpr char kFailureUnreachable[] = "unreachable";
inline constexpr char kFailureJointJump[] = "joint jump";
inline constexpr char kFailureJointLimit[] = "joint limit";
inline constexpr char kFailureSingularity[] = "singularity";
inline constexpr char kFailureCollision[] = "collision";
inline constexpr char kFailureClearance[] = "clearance";

/// Throws std::invalid_argument naming the option and value when an option is out of range
/// (step > 0, margins >= 0, max_joint_step > 0, max_condition_number >= 1, samples >= 0, ...).
void ValidateVerificationOptions(const VerificationOptions& options);

/// Verifies every trajectory of the plan and, when scene.verification.robustness_samples > 0,
/// its robustness. Builds the collision world of the scene once. Throws std::invalid_argument
/// on options out of range or a plan that does not match the scene (robot or roll counts).
VerificationResult VerifyPlan(const Scene& scene, const PlanResult& plan);

/// Same with a collision world already built for this scene (reused across calls).
VerificationResult VerifyPlan(const Scene& scene, const PlanResult& plan, CollisionWorld* world);

/// Verifies a feasible plan into itself (plan->verification, with a world built for the scene
/// when `world` is null). A plan whose check fails becomes infeasible, its reason the first
/// failing trajectory (and, for a collision when the scene turned the clearance term off, that
/// the links were never weighted). An infeasible plan is left as it is.
void VerifyIntoPlan(const Scene& scene, PlanResult* plan, CollisionWorld* world = nullptr);

/// Plan() and then VerifyIntoPlan: the planning call for a plan to use. A plan whose execution
/// check fails is never returned feasible. When the search found every pose reachable but the
/// check fails, plans again with seed + 1, + 2, ... up to scene.options.replans times and returns
/// the first plan that passes, else the one that executes the most trajectories (the earliest of
/// equals); not with weights.k_clearance 0, whose search does not see the links. solver.rounds
/// counts the searches, solver.seed is the kept one's, and the evaluations and seconds are summed.
/// (A cancelled plan is returned unverified.) `world`, when given, is VerifyIntoPlan's.
PlanResult PlanAndVerify(const Scene& scene, const PlannerSettings& settings = {},
                         const ProgressCallback& progress = {}, CollisionWorld* world = nullptr);

/// The execution check of trajectory i alone (index into scene.trajectories).
TrajectoryCheck CheckTrajectory(const Scene& scene, const PlanResult& plan, int trajectory,
                                CollisionWorld* world);

/// The plan re-verified under scene.verification.robustness_samples perturbed patient poses.
RobustnessResult CheckRobustness(const Scene& scene, const PlanResult& plan, CollisionWorld* world);

}  // namespace roboplace::planner
