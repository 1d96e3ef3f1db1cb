#include "roboplace/planner/verify.h"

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

#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"
#include "roboplace/planner/parallel.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/study.h"

namespace roboplace::planner {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// IK is asked for solutions this far (rad) outside the joint limits as well, so that a branch
// running out of its range is reported as "joint limit" with the value it needs, not as
// "unreachable".
constexpr double kIkLimitTolerance = DegToRad(90.0);
// A solution whose TCP misses the asked pose by more than this (m, rad) is not a solution.
constexpr double kIkPoseTolerance = 1e-6;
// At most this many overlapping pairs are named in a collision failure's detail.
constexpr int kPairsInDetail = 4;

double Millimetres(double metres) { return 1000.0 * metres; }

// Position (m) or rotation (rad) error between two poses, the larger.
double PoseError(const Isometry3& X_a, const Isometry3& X_b) {
  const double position = (X_a.translation() - X_b.translation()).norm();
  const Eigen::AngleAxisd rotation(X_a.linear().transpose() * X_b.linear());
  return std::max(position, std::abs(rotation.angle()));
}

// Smallest distance (rad) of q to a joint limit, negative outside, and the joint.
std::pair<double, int> JointMargin(const Robot& robot, const JointVector& q) {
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

std::string JointLabel(const Robot& robot, int k) {
  return fmt::format("joint {} ({})", k + 1, robot.joint(k).name);
}

// Characteristic length of each robot: the scene's cached value, computed when absent.
std::vector<double> CharacteristicLengths(const Scene& scene) {
  std::vector<double> lengths;
  for (const SceneRobot& robot : scene.robots) {
    lengths.push_back(robot.characteristic_length > 0.0
                          ? robot.characteristic_length
                          : ComputeCharacteristicLength(*robot.robot).length);
  }
  return lengths;
}

void CheckPlanMatchesScene(const Scene& scene, const PlanResult& plan) {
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
const PoseRecord* EntryRecord(const Scene& scene, const PlanResult& plan, int i, int r) {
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
    // A lower bound first (meshes that are not convex as their hulls), exact when it is below
    // the margin: a sample whose bound clears the margin passes whatever its exact clearance.
    bool exact = true;
    ClearanceRecord clearance = world_->MinimumClearanceBound(&exact);
    if (!exact && clearance.distance < options_.clearance_margin) {
      clearance = world_->MinimumClearance();
      exact = true;
    }
    clearance.s = s;
    check_.clearance_profile.emplace_back(s, clearance.distance);
    if (!exact) {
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
  Vector3 p_WE_ = Vector3::Zero();
  Vector3 d_W_ = Vector3::UnitZ();
  double length_ = 0.0;
  bool has_insertion_ = false;
  std::vector<RobotRun> robots_;
  IkResult ik_;
  TrajectoryCheck check_;
};

// Grid rolls tried for a fallback: the planned roll plus k times 30 degrees, nearest first.
constexpr int kFallbackRolls = 12;

// Trajectory i when the plan's own branches and rolls fail it (`planned`): each other branch of
// one robot at its planned roll, and with a roll per trajectory then each other grid roll (nearest
// the planned first) with each branch there. Of the alternatives that pass at the planned rolls,
// the one with the most clearance; else those of the first roll at which any passes. Returns the
// full check of the one taken, or `planned` when none executes the trajectory.
TrajectoryCheck Fallback(const Scene& scene, const PlanResult& plan, int i,
                         const std::vector<double>& characteristic_lengths, CollisionWorld* world,
                         bool stop_at_failure, bool exact_minimum, TrajectoryCheck planned,
                         const TrajectoryChecker& planned_checker,
                         std::optional<Alternative>* taken) {
  const int robots = static_cast<int>(scene.robots.size());
  std::optional<Alternative> best;
  double best_clearance = -kInfinity;
  auto attempt = [&](const Alternative& alternative) {
    const TrajectoryCheck check =
        TrajectoryChecker(scene, plan, i, characteristic_lengths, world, /*stop_at_failure=*/true,
                          /*exact_minimum=*/false, kInfinity, &alternative)
            .Run();
    if (check.ok && check.min_clearance.distance > best_clearance) {
      best_clearance = check.min_clearance.distance;
      best = alternative;
    }
  };
  TrajectoryChecker probe(scene, plan, i, characteristic_lengths, world);
  for (int r = 0; r < robots; ++r) {
    const double roll = planned_checker.roll(r);
    for (const IkBranch& branch : probe.EntryBranches(r, roll)) {
      if (!(branch == planned_checker.branch(r))) attempt(Alternative{r, branch, roll});
    }
  }
  const bool per_trajectory =
      std::any_of(plan.placement.roll.begin(), plan.placement.roll.end(),
                  [](const std::vector<double>& r) { return r.size() > 1; });
  for (int k = 1; per_trajectory && !best && k <= kFallbackRolls / 2; ++k) {
    for (const int sign : {1, -1}) {
      if (sign < 0 && 2 * k == kFallbackRolls) continue;  // +180 and -180 are one roll.
      for (int r = 0; r < robots; ++r) {
        if (plan.placement.roll[r].size() <= 1) continue;
        const double roll = planned_checker.roll(r) + sign * k * (2.0 * kPi / kFallbackRolls);
        for (const IkBranch& branch : probe.EntryBranches(r, roll))
          attempt(Alternative{r, branch, roll});
      }
    }
  }
  if (!best) return planned;
  *taken = best;
  TrajectoryCheck check = TrajectoryChecker(scene, plan, i, characteristic_lengths, world,
                                            stop_at_failure, exact_minimum, kInfinity, &*best)
                              .Run();
  const double planned_roll = planned_checker.roll(best->robot);
  check.fallback =
      fmt::format("{}: branch {}{}", scene.robots[best->robot].name, ToString(best->branch),
                  best->roll == planned_roll
                      ? std::string()
                      : fmt::format(", roll {:.1f} deg", RadToDeg(WrapToPi(best->roll))));
  check.planned_failure = planned.failure + ": " + planned.detail;
  return check;
}

// Every trajectory checked. With `fallbacks`, a trajectory the plan's choice fails is tried on
// other branches and rolls (Fallback), and what was taken is stored there; otherwise each
// trajectory is checked with the alternative `fallbacks` holds for it, if any.
VerificationResult VerifyTrajectories(const Scene& scene, const PlanResult& plan,
                                      const std::vector<double>& characteristic_lengths,
                                      CollisionWorld* world, bool stop_at_failure = false,
                                      bool exact_minimum = true,
                                      std::vector<std::optional<Alternative>>* fallbacks = nullptr,
                                      bool find_fallbacks = false) {
  VerificationResult result;
  result.min_clearance.distance = kInfinity;
  int passed = 0;
  const int count = static_cast<int>(scene.trajectories.size());
  if (fallbacks != nullptr) fallbacks->resize(count);
  for (int i = 0; i < count; ++i) {
    const Alternative* alternative =
        fallbacks != nullptr && !find_fallbacks && (*fallbacks)[i] ? &*(*fallbacks)[i] : nullptr;
    TrajectoryChecker checker(scene, plan, i, characteristic_lengths, world, stop_at_failure,
                              exact_minimum, kInfinity, alternative);
    TrajectoryCheck check = checker.Run();
    if (!check.ok && find_fallbacks) {
      check = Fallback(scene, plan, i, characteristic_lengths, world, stop_at_failure,
                       exact_minimum, std::move(check), checker, &(*fallbacks)[i]);
    }
    if (check.ok) ++passed;
    if (check.min_clearance.distance < result.min_clearance.distance) {
      result.min_clearance = check.min_clearance;
    }
    result.trajectories.push_back(std::move(check));
  }
  result.execution_rate = count == 0 ? 0.0 : static_cast<double>(passed) / count;
  return result;
}

RobustnessResult Robustness(const Scene& scene, const PlanResult& plan,
                            const std::vector<double>& characteristic_lengths,
                            CollisionWorld* world,
                            const std::vector<std::optional<Alternative>>& fallbacks = {}) {
  const VerificationOptions& options = scene.verification;
  RobustnessResult result;
  result.samples = options.robustness_samples;
  result.translation = options.robustness_translation;
  result.rotation = options.robustness_rotation;
  result.worst_min_clearance = kInfinity;
  // The perturbations drawn first, in order, so that they do not depend on the threads.
  std::mt19937 rng(scene.options.seed);
  std::vector<std::pair<Vector3, Vector3>> perturbations(options.robustness_samples);
  for (auto& [p_PP, rpy] : perturbations) {
    for (int axis = 0; axis < 3; ++axis)
      p_PP[axis] = options.robustness_translation * UniformSymmetric(rng);
    for (int axis = 0; axis < 3; ++axis)
      rpy[axis] = options.robustness_rotation * UniformSymmetric(rng);
  }
  // The patient's own body (the environment objects around P's origin: the head) moves with it.
  const std::vector<std::string> carried = ObjectsAtPatientOrigin(scene);
  // Each perturbation checked on its own worker's scene copy and collision world (worker 0 uses
  // the caller's); the results reduced in order below.
  const int samples = options.robustness_samples;
  const int workers = WorkerCount(samples, WorkerThreads(scene.options));
  std::vector<Scene> perturbed(workers, scene);
  std::vector<CollisionWorld> clones;
  for (int w = 1; w < workers; ++w) clones.push_back(world->Clone());
  std::vector<VerificationResult> checked(samples);
  // Perturbation k applied to a worker's scene copy and world.
  auto perturb = [&](int k, Scene* moved, CollisionWorld* moved_world) {
    const auto& [p_PP, rpy] = perturbations[k];
    moved->X_WP = scene.X_WP * MakePose(p_PP, rpy);
    // A carried object keeps its pose in P: X_WS' = X_WP' X_WP^-1 X_WS.
    const Isometry3 X_WWnew = moved->X_WP * scene.X_WP.inverse();
    for (size_t i = 0; i < scene.environment.size(); ++i) {
      const EnvironmentObject& object = scene.environment[i];
      if (std::find(carried.begin(), carried.end(), object.name) == carried.end()) continue;
      moved->environment[i].shape.X_LS = X_WWnew * object.shape.X_LS;
      moved_world->SetObjectPose(object.name, moved->environment[i].shape.X_LS);
    }
  };
  // Pass or fail from the bounds (each perturbation's smallest clearance may be a lower bound).
  RunInParallel(samples, workers, [&](int k, int worker) {
    CollisionWorld* moved_world = worker == 0 ? world : &clones[worker - 1];
    perturb(k, &perturbed[worker], moved_world);
    std::vector<std::optional<Alternative>> taken = fallbacks;  // The nominal check's.
    checked[k] = VerifyTrajectories(perturbed[worker], plan, characteristic_lengths, moved_world,
                                    /*stop_at_failure=*/true, /*exact_minimum=*/false,
                                    fallbacks.empty() ? nullptr : &taken);
  });
  // The smallest clearance over all of them, as the bounds give it: exact on primitives and
  // convex meshes, a lower bound where a concave mesh was measured by its hull (exact, it would
  // re-measure every perturbed trajectory on the triangles: most of a vendor-mesh plan's time).
  for (const VerificationResult& v : checked) {
    for (const TrajectoryCheck& trajectory : v.trajectories) {
      result.worst_min_clearance =
          std::min(result.worst_min_clearance, trajectory.min_clearance.distance);
    }
  }
  for (const EnvironmentObject& object : scene.environment) {
    if (std::find(carried.begin(), carried.end(), object.name) != carried.end()) {
      world->SetObjectPose(object.name, object.shape.X_LS);  // Back where the scene has it.
    }
  }

  int executable = 0;
  double worst_rate = kInfinity, worst_rate_clearance = kInfinity;
  for (int k = 0; k < samples; ++k) {
    const VerificationResult& v = checked[k];
    if (v.all_pass()) {
      ++executable;
      continue;
    }
    // The worst perturbation: fewest trajectories executable, then the smallest clearance.
    if (v.execution_rate < worst_rate ||
        (v.execution_rate == worst_rate && v.min_clearance.distance < worst_rate_clearance)) {
      worst_rate = v.execution_rate;
      worst_rate_clearance = v.min_clearance.distance;
      const auto failed = std::find_if(v.trajectories.begin(), v.trajectories.end(),
                                       [](const TrajectoryCheck& c) { return !c.ok; });
      const auto& [p_PP, rpy] = perturbations[k];
      result.worst_failure = fmt::format(
          "perturbation {} (translation {:+.2f}, {:+.2f}, {:+.2f} mm; rotation {:+.2f}, {:+.2f}, "
          "{:+.2f} deg): execution rate {:.2f}; {}: {}: {}",
          k, Millimetres(p_PP.x()), Millimetres(p_PP.y()), Millimetres(p_PP.z()), RadToDeg(rpy.x()),
          RadToDeg(rpy.y()), RadToDeg(rpy.z()), v.execution_rate, failed->name, failed->failure,
          failed->detail);
    }
  }
  result.executable_fraction = samples > 0 ? static_cast<double>(executable) / samples : 0.0;
  return result;
}

}  // namespace

void ValidateVerificationOptions(const VerificationOptions& options) {
  auto check = [](bool ok, const char* key, double value, const char* rule) {
    if (!ok) {
      throw std::invalid_argument(fmt::format("verification.{}: {}, got {}", key, rule, value));
    }
  };
  check(std::isfinite(options.step) && options.step > 0.0, "step", options.step,
        "must be a positive length (m)");
  check(std::isfinite(options.joint_margin) && options.joint_margin >= 0.0, "joint_margin",
        options.joint_margin, "must be >= 0 (rad)");
  check(options.max_joint_step > 0.0, "max_joint_step", options.max_joint_step,
        "must be > 0 (rad)");
  check(options.max_condition_number >= 1.0, "max_condition_number", options.max_condition_number,
        "must be at least 1");
  check(std::isfinite(options.clearance_margin) && options.clearance_margin >= 0.0,
        "clearance_margin", options.clearance_margin, "must be >= 0 (m)");
  check(options.robustness_samples >= 0, "robustness_samples", options.robustness_samples,
        "must not be negative");
  check(std::isfinite(options.robustness_translation) && options.robustness_translation >= 0.0,
        "robustness_translation", options.robustness_translation, "must be >= 0 (m)");
  check(std::isfinite(options.robustness_rotation) && options.robustness_rotation >= 0.0,
        "robustness_rotation", options.robustness_rotation, "must be >= 0 (rad)");
}

VerificationResult VerifyPlan(const Scene& scene, const PlanResult& plan) {
  CollisionWorld world(scene);
  return VerifyPlan(scene, plan, &world);
}

VerificationResult VerifyPlan(const Scene& scene, const PlanResult& plan, CollisionWorld* world) {
  ValidateVerificationOptions(scene.verification);
  CheckPlanMatchesScene(scene, plan);
  const std::vector<double> lengths = CharacteristicLengths(scene);
  std::vector<std::optional<Alternative>> fallbacks;
  VerificationResult result = VerifyTrajectories(scene, plan, lengths, world,
                                                 /*stop_at_failure=*/false, /*exact_minimum=*/true,
                                                 &fallbacks, /*find_fallbacks=*/true);
  // A plan that fails at the nominal patient pose is not re-checked under perturbed ones; the
  // perturbed checks keep the branches and rolls the nominal one took.
  if (scene.verification.robustness_samples > 0 && result.all_pass()) {
    result.robustness = Robustness(scene, plan, lengths, world, fallbacks);
  }
  return result;
}

TrajectoryCheck CheckTrajectory(const Scene& scene, const PlanResult& plan, int trajectory,
                                CollisionWorld* world) {
  ValidateVerificationOptions(scene.verification);
  CheckPlanMatchesScene(scene, plan);
  if (trajectory < 0 || trajectory >= static_cast<int>(scene.trajectories.size())) {
    throw std::invalid_argument(fmt::format("trajectory index {} out of range (scene has {})",
                                            trajectory, scene.trajectories.size()));
  }
  return TrajectoryChecker(scene, plan, trajectory, CharacteristicLengths(scene), world).Run();
}

RobustnessResult CheckRobustness(const Scene& scene, const PlanResult& plan,
                                 CollisionWorld* world) {
  ValidateVerificationOptions(scene.verification);
  CheckPlanMatchesScene(scene, plan);
  return Robustness(scene, plan, CharacteristicLengths(scene), world);
}

}  // namespace roboplace::planner
