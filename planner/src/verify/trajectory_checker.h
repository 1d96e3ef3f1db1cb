// The execution check of one trajectory (internal): TrajectoryChecker walks the insertion,
// solving every robot's IK on its branch, checking joints, conditioning and clearance at each
// sample; with the helpers it shares with the plan-level checks in verify.cc.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "parallel.h"
#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/study.h"
#include "roboplace/planner/verify.h"

namespace roboplace::planner::verification {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// IK is asked for solutions this far (rad) outside the joint limits as well, so that a branch
// running out of its range is reported as "joint limit" with the value it needs, not as
// "unreachable".
constexpr double kIkLimitTolerance = DegToRad(90.0);
// A solution whose TCP misses the asked pose by more than this (m, rad) is not a solution.
constexpr double kIkPoseTolerance = 1e-6;
// At most this many overlapping pairs are named in a collision failure's detail.
constexpr int kPairsInDetail = 4;

inline double Millimetres(double metres) { return 1000.0 * metres; }

// Position (m) or rotation (rad) error between two poses, the larger.
inline double PoseError(const Isometry3& X_a, const Isometry3& X_b) {
  const double position = (X_a.translation() - X_b.translation()).norm();
  const Eigen::AngleAxisd rotation(X_a.linear().transpose() * X_b.linear());
  return std::max(position, std::abs(rotation.angle()));
}

// Smallest distance (rad) of q to a joint limit, negative outside, and the joint.
inline std::pair<double, int> JointMargin(const Robot& robot, const JointVector& q) {
  double margin = kInfinity;
  int joint = 0;
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimits& limits = robot.joint(k).limits;
    const double m = std::min(q[k] - limits.lower, limits.upper - q[k]);
    if (m < margin) {
      margin = m;
      joint = k;
    }
  }
  return {margin, joint};
}

inline std::string JointLabel(const Robot& robot, int k) {
  return fmt::format("joint {} ({})", k + 1, robot.joint(k).name);
}

// Characteristic length of each robot: the scene's cached value, computed when absent.
inline std::vector<double> CharacteristicLengths(const Scene& scene) {
  std::vector<double> lengths;
  for (const SceneRobot& robot : scene.robots) {
    lengths.push_back(robot.characteristic_length > 0.0
                          ? robot.characteristic_length
                          : ComputeCharacteristicLength(*robot.robot).length);
  }
  return lengths;
}

inline void CheckPlanMatchesScene(const Scene& scene, const PlanResult& plan) {
  const std::size_t n = scene.robots.size();
  const std::size_t m = scene.trajectories.size();
  if (plan.placement.base_xy.size() != n || plan.placement.roll.size() != n) {
    throw std::invalid_argument(fmt::format(
        "plan: placement has {} base positions and {} roll lists for the scene's {} robots",
        plan.placement.base_xy.size(), plan.placement.roll.size(), n));
  }
  for (std::size_t r = 0; r < n; ++r) {
    const std::size_t rolls = plan.placement.roll[r].size();
    if (rolls != 1 && rolls != m) {
      throw std::invalid_argument(
          fmt::format("plan: placement.roll[{}] ('{}') has {} values; expected 1 or {}", r,
                      scene.robots[r].name, rolls, m));
    }
  }
  for (const SceneRobot& robot : scene.robots) {
    if (!robot.robot) {
      throw std::invalid_argument("scene: robot '" + robot.name + "' has no loaded model");
    }
  }
}

// The plan's record of robot r at the entry of the trajectory named `name` (index i), if any.
inline const PoseRecord* EntryRecord(const Scene& scene, const PlanResult& plan, int i, int r) {
  const TrajectoryRecord* trajectory = nullptr;
  for (const TrajectoryRecord& record : plan.trajectories) {
    if (record.name == scene.trajectories[i].name) trajectory = &record;
  }
  if (trajectory == nullptr && plan.trajectories.size() == scene.trajectories.size()) {
    trajectory = &plan.trajectories[i];
  }
  if (trajectory == nullptr) return nullptr;
  for (const PoseRecord& pose : trajectory->poses) {
    if (pose.robot == r && pose.at_entry && pose.reachable) return &pose;
  }
  return nullptr;
}

// One robot while one trajectory is checked.
struct RobotRun {
  const SceneRobot* scene_robot = nullptr;
  const Robot* robot = nullptr;
  bool guide = true;
  Isometry3 X_WB = Isometry3::Identity();
  Isometry3 X_BW = Isometry3::Identity();
  double roll = 0.0;
  double characteristic_length = 1.0;
  // The branch to follow; chosen at the entry when the plan does not give it.
  bool branch_known = false;
  IkBranch branch;
  bool has_seed = false;
  JointVector seed = JointVector::Zero();
  // The configuration at the current sample.
  bool has_q = false;
  JointVector q = JointVector::Zero();
  KinematicState state;
  Vector3 p_WJ5 = Vector3::Zero();
};

// Another IK branch, and roll, of one robot than the plan's, for a trajectory the plan's choice
// fails.
struct Alternative {
  int robot = -1;
  IkBranch branch;
  double roll = 0.0;
};

// The configuration of every robot at one sample a check evaluated (the joint-path export).
struct SampleRecord {
  double s = 0.0;
  std::vector<JointVector> q;  // [robot], rad
};

class TrajectoryChecker {
 public:
  // With `stop_at_failure`, the check ends at its first failure (a perturbed patient pose only
  // needs to know whether it passes); otherwise it runs to the target for the report. Without
  // `exact_minimum`, the smallest clearance it reports may be a lower bound (the least bound of
  // the samples that cleared the margin by their bound), for a caller that makes exact only the
  // smallest of many; with `exact_below`, exact only where it is below that clearance (a caller
  // that has found one already: the minimum it reports otherwise may be a bound above it).
  TrajectoryChecker(const Scene& scene, const PlanResult& plan, int trajectory,
                    const std::vector<double>& characteristic_lengths, CollisionWorld* world,
                    bool stop_at_failure = false, bool exact_minimum = true,
                    double exact_below = kInfinity, const Alternative* alternative = nullptr)
      : options_(scene.verification),
        world_(world),
        stop_at_failure_(stop_at_failure),
        exact_minimum_(exact_minimum),
        exact_below_(exact_below) {
    const Trajectory& trajectory_in_p = scene.trajectories[trajectory];
    check_.name = trajectory_in_p.name;
    p_WE_ = scene.X_WP * trajectory_in_p.p_PE;
    const Vector3 p_WG = scene.X_WP * trajectory_in_p.p_PG;
    length_ = (p_WG - p_WE_).norm();
    if (!(length_ > 0.0)) {
      throw std::invalid_argument("scene: trajectory '" + check_.name + "': entry equals target");
    }
    d_W_ = (p_WG - p_WE_) / length_;
    robots_.resize(scene.robots.size());
    for (int r = 0; r < static_cast<int>(robots_.size()); ++r) {
      RobotRun& run = robots_[r];
      run.scene_robot = &scene.robots[r];
      run.robot = scene.robots[r].robot.get();
      run.guide = scene.robots[r].role == RobotRole::kGuide;
      run.X_WB = BasePose(scene, plan.placement, r);
      run.X_BW = run.X_WB.inverse();
      run.roll = plan.placement.RollAt(r, trajectory);
      run.characteristic_length = characteristic_lengths[r];
      if (const PoseRecord* record = EntryRecord(scene, plan, trajectory, r)) {
        run.branch_known = true;
        run.branch = record->branch;
        run.has_seed = true;
        run.seed = record->q;
      } else if (!run.scene_robot->posture.automatic) {
        run.branch_known = true;
        run.branch = run.scene_robot->posture.branch;
      }
      if (!run.guide) has_insertion_ = true;
    }
    if (alternative != nullptr) {
      RobotRun& run = robots_.at(alternative->robot);
      run.branch_known = true;
      run.branch = alternative->branch;
      run.has_seed = false;
      run.roll = alternative->roll;
    }
    check_.min_clearance.distance = kInfinity;
    check_.j5_distance = robots_.size() < 2 ? 0.0 : kInfinity;
    check_.worst_condition_number = 0.0;
    check_.min_joint_margin = kInfinity;
  }

  TrajectoryCheck Run() {
    const int intervals =
        has_insertion_ ? std::max(1, static_cast<int>(std::ceil(length_ / options_.step - 1e-9)))
                       : 0;
    for (int k = 0; k <= intervals; ++k) {
      const double s = intervals == 0 ? 0.0 : static_cast<double>(k) / intervals;
      const Vector3 p_WQ = p_WE_ + s * length_ * d_W_;
      bool placed = true;
      for (int r = 0; r < static_cast<int>(robots_.size()) && placed; ++r) {
        RobotRun& run = robots_[r];
        if (run.guide && k > 0) continue;  // Holds still at the entry.
        placed = Solve(r, run.guide ? p_WE_ : p_WQ, s, k == 0);
      }
      if (!placed) break;
      ++check_.samples;
      if (recorder_ != nullptr) {
        SampleRecord& sample = recorder_->emplace_back();
        sample.s = s;
        for (const RobotRun& run : robots_) sample.q.push_back(run.q);
      }
      Measure(s);
      if (stop_at_failure_ && !check_.failure.empty()) break;
    }
    if (exact_minimum_) {
      RefineMinimumClearance();
    } else {
      for (const BoundedSample& sample : bounded_) {
        if (sample.bound < check_.min_clearance.distance) check_.min_clearance = sample.record;
      }
      bounded_.clear();
    }
    check_.ok = check_.failure.empty();
    return std::move(check_);
  }

  // Run() then appends every evaluated sample's configurations to *recorder (null: none).
  void set_recorder(std::vector<SampleRecord>* recorder) { recorder_ = recorder; }

  // Robot r's branch (after Run: the one it took) and roll.
  const IkBranch& branch(int r) const { return robots_[r].branch; }
  double roll(int r) const { return robots_[r].roll; }

  // The distinct IK branches of robot r at the entry with tool roll `roll` whose configuration
  // keeps every joint the check's margin inside its limits.
  std::vector<IkBranch> EntryBranches(int r, double roll) {
    const RobotRun& run = robots_[r];
    const Isometry3 X_BT = run.X_BW * ToolPose(p_WE_, d_W_, run.X_WB.translation(), roll);
    IkOptions ik_options;
    ik_options.all_turns = true;
    ik_options.limit_tolerance = kIkLimitTolerance;
    InverseKinematics(*run.robot, X_BT, ik_options, &ik_);
    std::vector<IkBranch> branches;
    for (const IkSolution& solution : ik_.solutions) {
      if (JointMargin(*run.robot, solution.q).first < options_.joint_margin) continue;
      if (std::find(branches.begin(), branches.end(), solution.branch) == branches.end())
        branches.push_back(solution.branch);
    }
    return branches;
  }

 private:
  std::string Where(double s) const {
    return fmt::format("s = {:.3f} ({:.1f} mm of {:.1f} mm)", s, Millimetres(s * length_),
                       Millimetres(length_));
  }

  void Fail(const char* what, double s, std::string detail, const std::string& robot = "",
            int joint = -1, double value = 0.0, std::vector<std::string> bodies = {}) {
    if (!check_.failure.empty()) return;
    check_.failure = what;
    check_.failure_s = s;
    check_.detail = std::move(detail);
    check_.failure_robot = robot;
    check_.failure_joint = joint;
    check_.failure_value = value;
    check_.failure_bodies = std::move(bodies);
  }

  // The solution to take among ik_: on the branch, nearest to `reference` when given, otherwise
  // the one farthest inside the limits.
  const IkSolution* Pick(const RobotRun& run, const JointVector* reference) const {
    const IkSolution* best = nullptr;
    double best_score = kInfinity;
    for (const IkSolution& solution : ik_.solutions) {
      if (!(solution.branch == run.branch)) continue;
      const double score = reference != nullptr ? (solution.q - *reference).squaredNorm()
                                                : -JointMargin(*run.robot, solution.q).first;
      if (score < best_score) {
        best_score = score;
        best = &solution;
      }
    }
    return best;
  }

  // Chooses the branch at the entry when the plan gives none: the solution inside the limits
  // with the smallest condition number (else the one least outside them).
  void ChooseBranch(RobotRun* run) {
    double best_margin = -kInfinity, best_condition = kInfinity;
    for (const IkSolution& solution : ik_.solutions) {
      const double margin = std::min(JointMargin(*run->robot, solution.q).first, 0.0);
      ForwardKinematics(*run->robot, solution.q, &run->state);
      const double condition =
          ConditionNumber(NormalizedJacobian(TcpJacobian(run->state), run->characteristic_length));
      if (margin > best_margin || (margin == best_margin && condition < best_condition)) {
        best_margin = margin;
        best_condition = condition;
        run->branch = solution.branch;
        run->branch_known = true;
      }
    }
  }

  // Solves robot r for its TCP at p_WQ on this trajectory, checks the configuration and places
  // the robot in the collision world. False when there is no configuration to continue from.
  bool Solve(int r, const Vector3& p_WQ, double s, bool first_sample) {
    RobotRun& run = robots_[r];
    const Robot& robot = *run.robot;
    const std::string& name = run.scene_robot->name;
    const Isometry3 X_BT = run.X_BW * ToolPose(p_WQ, d_W_, run.X_WB.translation(), run.roll);
    const JointVector* reference = first_sample ? (run.has_seed ? &run.seed : nullptr) : &run.q;
    IkOptions ik_options;
    ik_options.all_turns = true;
    ik_options.limit_tolerance = kIkLimitTolerance;
    // At a singular pose the free angle is taken from the reference, keeping the motion smooth.
    if (reference != nullptr) ik_options.seed = *reference;
    InverseKinematics(robot, X_BT, ik_options, &ik_);
    if (first_sample && !run.branch_known) ChooseBranch(&run);

    const IkSolution* solution = run.branch_known ? Pick(run, reference) : nullptr;
    if (solution == nullptr) {
      std::set<std::string> others;
      for (const IkSolution& other : ik_.solutions) others.insert(ToString(other.branch));
      std::string why = "no IK solution: the pose is out of reach";
      if (!others.empty()) {
        std::string list;
        for (const std::string& label : others) list += (list.empty() ? "" : ", ") + label;
        why = fmt::format("no IK solution on branch {} (solutions exist on: {})",
                          ToString(run.branch), list);
      }
      Fail(kFailureUnreachable, s, fmt::format("{}: {} at {}", name, why, Where(s)), name);
      return false;
    }
    const JointVector q = solution->q;
    ForwardKinematics(robot, q, &run.state);
    const double pose_error = PoseError(run.state.X_BT, X_BT);
    if (pose_error > kIkPoseTolerance) {
      Fail(kFailureUnreachable, s,
           fmt::format("{}: the IK solution misses the pose by {:.3g} at {}", name, pose_error,
                       Where(s)),
           name);
      return false;
    }

    if (!first_sample) {
      int joint = 0;
      const double step = (q - run.q).cwiseAbs().maxCoeff(&joint);
      if (step > options_.max_joint_step) {
        Fail(kFailureJointJump, s,
             fmt::format("{}: {} moves {:.1f} deg in one sample up to {} (at most {:.1f} deg "
                         "allowed): the IK branch {} is not continuous here",
                         name, JointLabel(robot, joint), RadToDeg(step), Where(s),
                         RadToDeg(options_.max_joint_step), ToString(run.branch)),
             name, joint, step);
      }
    }

    const auto [margin, joint] = JointMargin(robot, q);
    check_.min_joint_margin = std::min(check_.min_joint_margin, margin);
    if (margin < options_.joint_margin) {
      const JointLimits& limits = robot.joint(joint).limits;
      const double limit =
          q[joint] - limits.lower < limits.upper - q[joint] ? limits.lower : limits.upper;
      Fail(kFailureJointLimit, s,
           fmt::format("{}: {} at {:.2f} deg is {:.2f} deg {} its limit {:.2f} deg (margin "
                       "{:.2f} deg) at {}",
                       name, JointLabel(robot, joint), RadToDeg(q[joint]),
                       RadToDeg(std::abs(margin)), margin < 0.0 ? "outside" : "inside",
                       RadToDeg(limit), RadToDeg(options_.joint_margin), Where(s)),
           name, joint, q[joint]);
    }

    const double condition =
        ConditionNumber(NormalizedJacobian(TcpJacobian(run.state), run.characteristic_length));
    check_.worst_condition_number = std::max(check_.worst_condition_number, condition);
    if (!(condition <= options_.max_condition_number)) {
      Fail(kFailureSingularity, s,
           fmt::format("{}: condition number {:.4g} above {:.4g} at {}", name, condition,
                       options_.max_condition_number, Where(s)),
           name, -1, condition);
    }

    run.q = q;
    run.has_q = true;
    run.p_WJ5 = run.X_WB * run.state.p_BJ[4];
    world_->SetConfiguration(r, run.X_WB, run.state);
    return true;
  }

  // Clearance and J5 distance with every robot placed at sample s.
  void Measure(double s) {
    for (std::size_t a = 0; a < robots_.size(); ++a) {
      for (std::size_t b = a + 1; b < robots_.size(); ++b) {
        check_.j5_distance =
            std::min(check_.j5_distance, (robots_[a].p_WJ5 - robots_[b].p_WJ5).norm());
      }
    }
    // A lower bound first (meshes that are not convex as their hulls, or as their covers where
    // the minimum is made exact: a tighter bound spares samples the refinement), exact when it is
    // below the margin: a sample whose bound clears the margin passes whatever its exact
    // clearance. Below it, only the pairs that may come within the margin are measured exactly:
    // when none does, what they were found to be at least is a lower bound (tighter than the
    // hulls', often the clearance itself), refined later where the minimum needs it.
    // Where the minimum is made exact, the entry is measured exactly: the guides hold still from
    // there on, so what is measured between their bodies and with the environment holds at every
    // later sample (the world's cache), and the bounds of those samples are the moving pairs'.
    // Later bounds are sought only below the least exact clearance found so far: a sample known
    // to be at least that needs no refinement (its profile shows that clearance).
    bool exact = true;
    const double cap = exact_minimum_ ? check_.min_clearance.distance : kInfinity;
    ClearanceRecord clearance =
        world_->MinimumClearanceBound(&exact, /*covers=*/exact_minimum_, cap);
    const bool above_minimum = clearance.body_a.empty() && cap < kInfinity;
    if (!exact && exact_minimum_ && check_.samples == 1) {
      clearance = world_->MinimumClearance();
      exact = true;
    }
    if (!exact && clearance.distance < options_.clearance_margin) {
      double at_least = options_.clearance_margin;
      const ClearanceRecord below =
          world_->MinimumClearanceBelow(options_.clearance_margin, &at_least);
      if (!below.body_a.empty()) {
        clearance = below;
        exact = true;
      } else {
        clearance.distance = at_least;
      }
    }
    clearance.s = s;
    check_.clearance_profile.emplace_back(s, clearance.distance);
    if (!exact && !above_minimum) {
      BoundedSample& sample = bounded_.emplace_back();
      sample.bound = clearance.distance;
      sample.record = clearance;
      sample.profile_index = static_cast<int>(check_.clearance_profile.size()) - 1;
      for (const RobotRun& run : robots_) sample.q.push_back(run.q);
    } else if (clearance.distance < check_.min_clearance.distance) {
      RecordMinimum(clearance);
    }
    if (clearance.distance < options_.clearance_margin && check_.failure.empty()) {
      const bool contact = clearance.distance <= 0.0;
      std::string pairs;
      const std::vector<ClearanceRecord> close = world_->ClearancesBelow(options_.clearance_margin);
      for (int i = 0; i < std::min<int>(kPairsInDetail, static_cast<int>(close.size())); ++i) {
        pairs += fmt::format("{}{} and {} ({:.1f} mm)", i == 0 ? "" : "; ", close[i].body_a,
                             close[i].body_b, Millimetres(close[i].distance));
      }
      if (close.size() > kPairsInDetail) {
        pairs += fmt::format("; and {} more pairs", close.size() - kPairsInDetail);
      }
      // Two tools meeting: the instrument passing through the guide, unless the scene says so.
      const std::string hint =
          clearance.body_a.ends_with("/tool") && clearance.body_b.ends_with("/tool")
              ? fmt::format(
                    "; if one tool passes through the other, list [{}, {}] under "
                    "allowed_contacts",
                    clearance.body_a, clearance.body_b)
              : "";
      Fail(contact ? kFailureCollision : kFailureClearance, s,
           fmt::format(
               "{} {} and {} {} at {} (clearance margin {:.1f} mm): {}{}",
               contact ? "collision between" : "too close:", clearance.body_a, clearance.body_b,
               contact ? fmt::format("(overlap {:.1f} mm)", Millimetres(-clearance.distance))
                       : fmt::format("({:.1f} mm apart)", Millimetres(clearance.distance)),
               Where(s), Millimetres(options_.clearance_margin), pairs, hint),
           "", -1, clearance.distance, {clearance.body_a, clearance.body_b});
    }
  }

  void RecordMinimum(const ClearanceRecord& clearance) {
    check_.min_clearance = clearance;
    check_.min_clearance_q.clear();
    for (const RobotRun& run : robots_) check_.min_clearance_q.push_back(run.q);
  }

  // The trajectory's smallest clearance made exact: the samples known only by a lower bound are
  // measured exactly, smallest bound first, while their bound is below the least exact clearance
  // found (the rest cannot be smaller). Mostly one sample, often none.
  void RefineMinimumClearance() {
    std::sort(bounded_.begin(), bounded_.end(), [](const BoundedSample& a, const BoundedSample& b) {
      return a.bound < b.bound || (a.bound == b.bound && a.profile_index < b.profile_index);
    });
    for (const BoundedSample& sample : bounded_) {
      if (sample.bound >= std::min(check_.min_clearance.distance, exact_below_)) break;
      for (int r = 0; r < static_cast<int>(robots_.size()); ++r) {
        robots_[r].q = sample.q[r];
        world_->SetConfiguration(r, robots_[r].X_WB, sample.q[r]);
      }
      // Only a clearance below the least found matters: a sample with none keeps its bound in
      // the profile.
      ClearanceRecord clearance =
          world_->MinimumClearanceBelow(std::min(check_.min_clearance.distance, exact_below_));
      if (clearance.body_a.empty()) continue;
      auto& [s, distance] = check_.clearance_profile[sample.profile_index];
      clearance.s = s;
      distance = clearance.distance;
      RecordMinimum(clearance);
    }
    bounded_.clear();
  }

  // A sample whose clearance is known only by a lower bound (MinimumClearanceBound).
  struct BoundedSample {
    double bound = 0.0;
    ClearanceRecord record;  // The bound's pair.
    int profile_index = 0;
    std::vector<JointVector> q;  // [robot]
  };

  const VerificationOptions& options_;
  CollisionWorld* world_;
  bool stop_at_failure_ = false;
  bool exact_minimum_ = true;
  double exact_below_ = kInfinity;
  std::vector<BoundedSample> bounded_;
  std::vector<SampleRecord>* recorder_ = nullptr;
  Vector3 p_WE_ = Vector3::Zero();
  Vector3 d_W_ = Vector3::UnitZ();
  double length_ = 0.0;
  bool has_insertion_ = false;
  std::vector<RobotRun> robots_;
  IkResult ik_;
  TrajectoryCheck check_;
};

// VerifyPlan's check of every trajectory (no robustness), with the configurations of each
// sample of the check it reports (the fallback's where it took one): samples[i] for trajectory i.
VerificationResult VerifyRecordingSamples(const Scene& scene, const PlanResult& plan,
                                          CollisionWorld* world,
                                          std::vector<std::vector<SampleRecord>>* samples);

}  // namespace roboplace::planner::verification
