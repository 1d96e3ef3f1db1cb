#include "roboplace/planner/cost.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <random>

#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/criteria.h"

namespace roboplace::planner {
namespace {

constexpr int kBranches = 8;
constexpr double kNoLimit = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTwoPi = 2.0 * kPi;
/// Condition numbers above this count as this: a pose that close to a singularity is as bad as
/// one at it, and the cap keeps Q finite (+inf at an exact singularity).
constexpr double kConditionCap = 1e3;
/// J5 distances below this count as this (1 mm), so e stays finite.
constexpr double kMinSeparation = 1e-3;
/// Largest joint change between consecutive poses of one insertion on one branch; more is a
/// jump (a wrist flip through a singularity, or a 2 pi unwinding), not a continuous motion.
constexpr double kMaxJointStep = DegToRad(60.0);
/// Joint positions this far (rad) outside a limit count as inside (round-off of the IK).
constexpr double kLimitTolerance = 1e-12;
/// Upper bound of the clearance penalty used in Q.
constexpr double kClearanceCap = 1e3;
/// Violation charged for a pose where the branch has no solution although the wrist centre lies
/// inside the reach shell (a branch-specific limit of the arm's reach), in the violation's units.
constexpr double kMissingBranchViolation = 0.1;
/// Weight of the pull towards the middle of the reach shell of a pose without a solution.
constexpr double kShellPull = 0.05;
/// Q of infeasible variables: offset + kPerFailure * failing pairs + kPerViolation * violation.
constexpr double kPerFailure = 10.0;
constexpr double kPerViolation = 100.0;

// std::nearbyint(x), without its library call where |x| < 0.5 (the common case here: the IK's
// angles are wrapped to (-pi, pi], and so are mid-ranges and references mostly).
inline double NearestTurns(double x) {
  return std::abs(x) < 0.5 ? std::copysign(0.0, x) : std::nearbyint(x);
}

// How far v lies outside [lo, hi] (0 inside).
inline double LimitExcess(double v, double lo, double hi) {
  return v < lo ? lo - v : (v > hi ? v - hi : 0.0);
}

// Picks the copy q + 2 pi n of one joint inside [lo, hi] nearest `reference`; returns the
// distance (rad) of the nearest copy to the interval when none fits (then *out is that copy).
// Joints whose range is narrower than 2 pi have at most one copy inside: the one nearest the
// mid-range, found directly.
inline double SelectTurn(double q, double lo, double hi, bool wide, double reference, double mid,
                         double* out) {
  if (!wide) {
    const double v = q + kTwoPi * NearestTurns((mid - q) / kTwoPi);
    *out = v;
    const double excess = LimitExcess(v, lo, hi);
    return excess <= kLimitTolerance ? 0.0 : excess;
  }
  const double n0 = NearestTurns((reference - q) / kTwoPi);
  // The copy nearest the reference, inside the limits and nearer than pi (less a margin for
  // rounding): every other copy is at least pi away, so the search below would pick it too.
  {
    const double v = q + (n0 + 0.0) * kTwoPi;  // as the search computes its dn = 0
    const double excess = LimitExcess(v, lo, hi);
    if (excess <= kLimitTolerance && std::abs(v - reference) < kPi - 1e-9) {
      *out = v;
      return 0.0;
    }
  }
  double best = 0.0, best_gap = std::numeric_limits<double>::infinity();
  double best_outside = 0.0, best_excess = std::numeric_limits<double>::infinity();
  for (int dn = -2; dn <= 2; ++dn) {
    const double v = q + (n0 + dn) * kTwoPi;
    const double excess = LimitExcess(v, lo, hi);
    if (excess <= kLimitTolerance) {
      const double gap = std::abs(v - reference);
      if (gap < best_gap) best_gap = gap, best = v;
    } else if (excess < best_excess) {
      best_excess = excess, best_outside = v;
    }
  }
  if (best_gap < std::numeric_limits<double>::infinity()) {
    *out = best;
    return 0.0;
  }
  *out = best_outside;
  return best_excess;
}

}  // namespace

struct CostModel::RobotModel {
  const Robot* robot = nullptr;
  double L = 1.0;
  Matrix3 R_BW = Matrix3::Identity();
  double z = 0.0;
  double footprint = 0.0;  ///< FootprintRadius: two bases nearer than the sum overlap.
  JointVector lower, upper, mid, half_range;
  /// The limits shrunk by the verification's joint margin: a pose is usable inside these only.
  JointVector usable_lower, usable_upper;
  std::array<bool, kNumJoints> wide{};  ///< Usable range of at least 2 pi: several turns fit.
  Vector3 p_TJ5 = Vector3::Zero();
  // Reach shell of the wrist centre (joint-5 origin) about the shoulder (joint-2 origin), which
  // turns with joint 1 about its axis (point axis_point, direction axis) at radius shoulder_radius
  // and height shoulder_height along it.
  Vector3 axis_point = Vector3::Zero(), axis = Vector3::UnitZ();
  double shoulder_radius = 0.0, shoulder_height = 0.0;
  double shell_min = 0.0, shell_max = 0.0;  ///< m, sampled |p_J5 - p_J2|.

  /// Distance of the wrist point p_BW from the shoulder, the shoulder turned towards it (front)
  /// or away from it (back), whichever is closer to the shell; and how far outside the shell.
  double ShellDistance(const Vector3& p_BW, double* from_shoulder) const {
    double front = 0.0, back = 0.0;
    ShoulderDistances(p_BW, &front, &back);
    auto outside = [&](double d) {
      return std::max(0.0, d - shell_max) + std::max(0.0, shell_min - d);
    };
    const bool use_front = outside(front) <= outside(back);
    *from_shoulder = use_front ? front : back;
    return outside(*from_shoulder);
  }
  /// Distances of the point p_BW from the nearest and the farthest point of the shoulder's
  /// circle about joint 1's axis.
  void ShoulderDistances(const Vector3& p_BW, double* front, double* back) const {
    const Vector3 v = p_BW - axis_point;
    const double h = v.dot(axis);
    const double rho = (v - h * axis).norm();
    const double dz = h - shoulder_height;
    *front = std::hypot(rho - shoulder_radius, dz);
    *back = std::hypot(rho + shoulder_radius, dz);
  }
  bool flip_invariant = false;  ///< Wrist flip leaves c and p_J5 unchanged (spherical wrist).
  /// The joint-5 origin is fixed in the TCP frame (at p_TJ5) whatever q is: at every tool roll
  /// about a trajectory's axis it lies on one circle about that axis (CannotReach).
  bool wrist_centre_fixed = false;
  bool automatic = true;
  int fixed_branch = 0;
  bool guide = true;
};

struct CostModel::SlotModel {
  int robot = 0;
  int trajectory = 0;
  int roll_index = 0;     ///< Into x.
  int first_pose = 0;     ///< Index of its first pose among all poses.
  std::vector<double> s;  ///< Points along the trajectory, 0 = entry, 1 = target.
};

// Scratch of one thread. Sized at construction; Evaluate never allocates (IkResult vectors keep
// their capacity after the first call).
class CostModel::Workspace {
 public:
  std::vector<IkResult> ik;                           ///< [point of the current slot]
  std::vector<Isometry3> X_BT;                        ///< [point]
  std::vector<std::array<JointVector, kBranches>> q;  ///< [point][branch] selected turns
  std::vector<std::array<double, kBranches>> c;       ///< [point][branch], NaN = not computed
  std::vector<std::array<Vector3, kBranches>> p_BJ5;  ///< [point][branch]
  std::vector<std::array<double, kBranches>> phi;     ///< [point][branch]
  std::vector<std::array<int, kBranches>> raw;        ///< [point][branch] solution index or -1
  KinematicState state;
  IkOptions ik_options;

  // Per pose (all slots): the chosen solution.
  std::vector<JointVector> pose_q;
  std::vector<double> pose_c, pose_phi;
  std::vector<Vector3> pose_p_WJ5;
  std::vector<int> pose_branch;
  std::vector<char> pose_reachable;
  // Per slot.
  std::vector<char> slot_ok;
  std::vector<double> slot_violation;
  std::vector<int> slot_branch;
  std::vector<std::string> slot_failure;  ///< Only filled when recording.
  /// The base position and roll the slot's entries above were computed for: a slot asked again
  /// with the same ones is not recomputed (NaN: none yet).
  std::vector<std::array<double, 3>> slot_inputs;
  std::vector<Isometry3> X_WB;
  std::vector<PoseSolution> solutions;
  std::unique_ptr<ClearanceTerm::Scratch> clearance_scratch;
  CostBreakdown breakdown;
  std::vector<double> trajectory_c, trajectory_phi;  ///< [robot], EvaluateTrajectory's terms.

  // SelectGridRolls: every pair at every grid roll, and the combinations' ordering.
  struct RollEntry {
    bool ok = false;
    double violation = 0.0;
    double own = 0.0;                 ///< Clearance penalty of the robot's own pairs (Q's units).
    double own_touching = 0.0;        ///< Its lower bound with contacts as touching (-1: not yet).
    bool own_contact = false;         ///< Whether that bound met a contact (else it is `own`).
    double c = 0.0;                   ///< Mean over the pair's poses.
    double phi = 0.0;                 ///< mean + std over the pair's poses.
    Vector3 p_WJ5 = Vector3::Zero();  ///< At the entry.
  };
  int table_grid = 0;
  /// [slot] the base position its table rows were computed at (NaN: none): the rows of a robot
  /// whose base has not moved since are kept, their own penalties with them.
  std::vector<std::array<double, 2>> table_base;
  std::vector<RollEntry> table;      ///< [slot * grid + k]
  std::vector<JointVector> table_q;  ///< [(slot * grid + k) * max_points + point]
  std::vector<double> robot_c, robot_phi, robot_violation;  ///< [robot * grid + k] (per robot)
  std::vector<int> robot_failures;                          ///< [robot * grid + k] (per robot)
  std::vector<double> robot_own;                            ///< [robot * grid + k] (per robot)
  std::vector<std::pair<double, int>> combinations;         ///< (Q without clearance, code)
  std::vector<std::pair<double, int>> deferred;             ///< (lower bound of Q, code)
  std::vector<int> digits;                                  ///< [robot] grid index
  std::vector<double> combo_c, combo_phi;                   ///< [robot]
  int max_points = 1;
};

CostModel::CostModel(const Scene& scene, std::shared_ptr<const ClearanceTerm> clearance)
    : scene_(&scene), clearance_(std::move(clearance)) {
  num_variables_ = NumVariables(scene);
  const int n = static_cast<int>(scene.robots.size());
  const int T = static_cast<int>(scene.trajectories.size());
  for (const Trajectory& t : scene.trajectories) {
    p_WE_.push_back(scene.X_WP * t.p_PE);
    p_WG_.push_back(scene.X_WP * t.p_PG);
    d_W_.push_back((p_WG_.back() - p_WE_.back()).normalized());
  }

  std::mt19937 rng(20240601u);
  for (int r = 0; r < n; ++r) {
    const SceneRobot& sr = scene.robots[r];
    RobotModel m;
    m.robot = sr.robot.get();
    m.L = sr.characteristic_length;
    m.R_BW = AxisAngleRotation(Vector3::UnitZ(), -sr.base_yaw);
    m.z = sr.base_z;
    m.footprint = FootprintRadius(*sr.robot);
    m.lower = m.robot->lower_limits();
    m.upper = m.robot->upper_limits();
    m.mid = 0.5 * (m.lower + m.upper);
    m.half_range = 0.5 * (m.upper - m.lower);
    const double joint_margin =
        scene.options.planning_joint_margin.value_or(scene.verification.joint_margin);
    for (int j = 0; j < kNumJoints; ++j) {
      // The margin never empties a range: a joint narrower than twice the margin keeps its mid.
      const double margin = std::min(joint_margin, m.half_range[j]);
      m.usable_lower[j] = m.lower[j] + margin;
      m.usable_upper[j] = m.upper[j] - margin;
      m.wide[j] = m.usable_upper[j] - m.usable_lower[j] >= kTwoPi - 1e-12;
    }
    m.automatic = sr.posture.automatic;
    m.fixed_branch = sr.posture.branch.index();
    m.guide = sr.role == RobotRole::kGuide;

    KinematicState state, flipped;
    ForwardKinematics(*m.robot, m.mid, &state);
    m.p_TJ5 = state.X_BT.inverse() * state.p_BJ[4];
    ForwardKinematics(*m.robot, JointVector::Zero(), &state);
    m.axis = state.w_BJ[0].normalized();
    m.axis_point = state.p_BJ[0];
    {
      const Vector3 v = state.p_BJ[1] - m.axis_point;
      m.shoulder_height = v.dot(m.axis);
      m.shoulder_radius = (v - m.shoulder_height * m.axis).norm();
    }
    m.shell_min = std::numeric_limits<double>::infinity();
    m.shell_max = 0.0;
    bool flip_invariant = true;
    bool wrist_centre_fixed = true;
    for (int k = 0; k < 4000; ++k) {
      JointVector q;
      for (int j = 0; j < kNumJoints; ++j) {
        q[j] = UniformReal(rng, m.lower[j], m.upper[j]);
      }
      ForwardKinematics(*m.robot, q, &state);
      const double d = (state.p_BJ[4] - state.p_BJ[1]).norm();
      m.shell_min = std::min(m.shell_min, d);
      m.shell_max = std::max(m.shell_max, d);
      if (k < 16) {
        wrist_centre_fixed =
            wrist_centre_fixed && (state.X_BT.inverse() * state.p_BJ[4] - m.p_TJ5).norm() < 1e-9;
        // Flip: q4 + pi, -q5, q6 + pi reaches the same TCP pose; with a spherical wrist it leaves
        // the joint-5 origin and the condition number unchanged.
        JointVector qf = q;
        qf[3] += kPi, qf[4] = -qf[4], qf[5] += kPi;
        ForwardKinematics(*m.robot, qf, &flipped);
        const double c_a = PoseConditionNumber(state, m.L), c_b = PoseConditionNumber(flipped, m.L);
        flip_invariant =
            flip_invariant && (state.X_BT.matrix() - flipped.X_BT.matrix()).norm() < 1e-9 &&
            (state.p_BJ[4] - flipped.p_BJ[4]).norm() < 1e-9 && std::abs(c_a - c_b) <= 1e-7 * c_a;
      }
    }
    m.flip_invariant = flip_invariant;
    m.wrist_centre_fixed = wrist_centre_fixed;
    robots_.push_back(m);
  }

  int pose = 0;
  const int samples = scene.options.insertion_samples;
  for (int r = 0; r < n; ++r) {
    for (int i = 0; i < T; ++i) {
      SlotModel slot;
      slot.robot = r;
      slot.trajectory = i;
      slot.roll_index = 2 * n + (scene.options.roll == RollMode::kPerRobot ? r : r * T + i);
      slot.first_pose = pose;
      slot.s.push_back(0.0);
      if (!robots_[r].guide) {
        for (int k = 1; k <= samples; ++k) slot.s.push_back(static_cast<double>(k) / (samples + 1));
        slot.s.push_back(1.0);
      }
      pose += static_cast<int>(slot.s.size());
      slots_.push_back(std::move(slot));
    }
  }

  for (const SceneRobot& robot : scene.robots) {
    if (robot.role == RobotRole::kInsert) insertion_points_ = samples + 2;
  }
  const double pairs = 0.5 * n * (n - 1);
  const Weights& w = scene.weights;
  const double feasible_max =
      w.k1 * n * std::min(kConditionCap, scene.verification.max_condition_number) + w.k2 * n * 1.5 +
      w.k3 * pairs / kMinSeparation + (clearance_ ? w.k_clearance * kClearanceCap : 0.0);
  infeasible_offset_ = std::max(1e3, 2.0 * feasible_max);
}

CostModel::~CostModel() = default;

int CostModel::num_poses() const {
  int count = 0;
  for (const SlotModel& slot : slots_) count += static_cast<int>(slot.s.size());
  return count;
}

const Vector3& CostModel::p_TJ5(int r) const { return robots_[r].p_TJ5; }

void CostModel::WorkspaceDeleter::operator()(Workspace* workspace) const { delete workspace; }

CostModel::WorkspacePtr CostModel::MakeWorkspace() const {
  WorkspacePtr ws(new Workspace());
  size_t max_points = 1;
  for (const SlotModel& slot : slots_) max_points = std::max(max_points, slot.s.size());
  ws->max_points = static_cast<int>(max_points);
  ws->digits.resize(robots_.size());
  ws->combo_c.resize(robots_.size());
  ws->combo_phi.resize(robots_.size());
  ws->ik.resize(max_points);
  for (IkResult& result : ws->ik) result.solutions.reserve(16);
  ws->X_BT.resize(max_points);
  ws->q.resize(max_points);
  ws->c.resize(max_points);
  ws->p_BJ5.resize(max_points);
  ws->phi.resize(max_points);
  ws->raw.resize(max_points);
  // Every branch, raw: the joint limits and 2 pi turns are applied here, which also tells how
  // far outside the limits an infeasible pose is.
  ws->ik_options.all_turns = false;
  ws->ik_options.limit_tolerance = 4.0 * kPi;  // every wrapped solution passes
  const int poses = num_poses();
  ws->pose_q.resize(poses);
  ws->pose_c.resize(poses);
  ws->pose_phi.resize(poses);
  ws->pose_p_WJ5.resize(poses);
  ws->pose_branch.resize(poses);
  ws->pose_reachable.resize(poses);
  ws->slot_ok.resize(slots_.size());
  ws->slot_violation.resize(slots_.size());
  ws->slot_branch.resize(slots_.size());
  ws->slot_failure.resize(slots_.size());
  ws->slot_inputs.assign(slots_.size(), {kNaN, kNaN, kNaN});
  ws->X_WB.resize(robots_.size());
  ws->solutions.resize(poses);
  if (clearance_) ws->clearance_scratch = clearance_->MakeScratch();
  ws->breakdown.c.resize(robots_.size());
  ws->breakdown.phi.resize(robots_.size());
  ws->trajectory_c.resize(robots_.size());
  ws->trajectory_phi.resize(robots_.size());
  return ws;
}

const CostBreakdown& CostModel::LastBreakdown(const Workspace& workspace) const {
  return workspace.breakdown;
}

double CostModel::Evaluate(const double* x, Workspace* ws) const {
  EvaluateInto(x, ws, false);
  return ws->breakdown.Q;
}

double CostModel::Evaluate(const double* x, Workspace* ws, double bound) const {
  EvaluateInto(x, ws, false, bound);
  return ws->breakdown.Q;
}

double CostModel::AddClearance(double Q0, int count, double scale, double bound, Workspace* ws,
                               double* penalty) const {
  const double k = scene_->weights.k_clearance;
  if (!(bound < kNoLimit)) {
    *penalty =
        std::min(scale * SolutionsPenalty(count, kNoLimit, ClearancePairs{}, ws), kClearanceCap);
    return Q0 + k * *penalty;
  }
  if (Q0 >= bound) {
    *penalty = 0.0;
    return Q0;
  }
  // The penalty that takes Q to the bound, a little above it so that rounding cannot make an
  // exact value below the bound look like one above; beyond the cap only the cap matters.
  const double to_bound = (bound - Q0) / k * (1.0 + 1e-12);
  const double limit = std::min(to_bound, kClearanceCap);
  const double measured = scale * SolutionsPenalty(count, limit / scale, ClearancePairs{}, ws);
  *penalty = std::min(measured, kClearanceCap);
  const double Q = Q0 + k * *penalty;
  // Stopped above a limit below the cap: only known to be at least the bound.
  return measured > limit && limit < kClearanceCap ? std::max(Q, bound) : Q;
}

bool CostModel::CannotReach(const double* x, int robot) const {
  const RobotModel& m = robots_[robot];
  if (!m.wrist_centre_fixed) return false;
  // The shell was sampled: the margin covers the samples' shortfall from the true extremes.
  constexpr double kMargin = 0.02;
  const Vector3 p_WB(x[2 * robot], x[2 * robot + 1], m.z);
  // At every roll the wrist centre is on the circle of radius rho about the axis point offset
  // along the axis by the TCP-frame z of p_TJ5; its distances from the shoulder's circle are
  // within rho of the centre's (front and back are distances to the nearest and farthest
  // shoulder positions, both 1-Lipschitz).
  const double along = m.p_TJ5.z();
  const double rho = std::hypot(m.p_TJ5.x(), m.p_TJ5.y());
  const int T = static_cast<int>(p_WE_.size());
  for (int i = 0; i < T; ++i) {
    const SlotModel& slot = slots_[robot * T + i];
    for (const double s : slot.s) {
      // C: the centre of the wrist centre's circle at this point of the axis.
      const Vector3 p_WC = p_WE_[i] + s * (p_WG_[i] - p_WE_[i]) + along * d_W_[i];
      double front = 0.0, back = 0.0;
      m.ShoulderDistances(m.R_BW * (p_WC - p_WB), &front, &back);
      if (front - rho > m.shell_max + kMargin || back + rho < m.shell_min - kMargin) return true;
    }
  }
  return false;
}

void CostModel::PlaceBases(const double* x, Workspace* ws) const {
  for (size_t r = 0; r < robots_.size(); ++r) {
    ws->X_WB[r].linear() = robots_[r].R_BW.transpose();
    ws->X_WB[r].translation() = Vector3(x[2 * r], x[2 * r + 1], robots_[r].z);
    ws->X_WB[r].makeAffine();
  }
}

double CostModel::FootprintViolation(const Workspace* ws, int* failures) const {
  double violation = 0.0;
  for (size_t a = 0; a < robots_.size(); ++a) {
    for (size_t b = a + 1; b < robots_.size(); ++b) {
      const double need = robots_[a].footprint + robots_[b].footprint;
      if (!(need > 0.0)) continue;
      const double apart =
          (ws->X_WB[a].translation().head<2>() - ws->X_WB[b].translation().head<2>()).norm();
      if (apart >= need) continue;
      ++*failures;
      violation += (need - apart) / need;
    }
  }
  return violation;
}

void CostModel::EvaluateSlot(int slot_index, double roll, Workspace* ws, bool record) const {
  const Scene& scene = *scene_;
  const Weights& w = scene.weights;
  const double max_condition = scene.verification.max_condition_number;
  const SlotModel& slot = slots_[slot_index];
  const RobotModel& m = robots_[slot.robot];
  const Robot& robot = *m.robot;
  const int points = static_cast<int>(slot.s.size());
  const Vector3& p_WE = p_WE_[slot.trajectory];
  const Vector3 p_WB = ws->X_WB[slot.robot].translation();
  // The same inputs as last time: the slot's results are still in *ws (a pure function of them).
  std::array<double, 3>& inputs = ws->slot_inputs[slot_index];
  if (!record && inputs[0] == p_WB.x() && inputs[1] == p_WB.y() && inputs[2] == roll) return;
  inputs = {p_WB.x(), p_WB.y(), roll};
  // R_WT is the same at every point of the axis (the roll reference only depends on the axis).
  const Isometry3 X_WT_entry = ToolPose(p_WE, d_W_[slot.trajectory], p_WB, roll);
  const Matrix3 R_BT = m.R_BW * X_WT_entry.linear();
  const Vector3 delta_W = p_WG_[slot.trajectory] - p_WE;

  for (int j = 0; j < points; ++j) {
    Isometry3& X_BT = ws->X_BT[j];
    X_BT.linear() = R_BT;
    X_BT.translation() = m.R_BW * (p_WE + slot.s[j] * delta_W - p_WB);
    X_BT.makeAffine();
    InverseKinematics(robot, X_BT, ws->ik_options, &ws->ik[j]);
    ws->raw[j].fill(-1);
    const auto& solutions = ws->ik[j].solutions;
    for (size_t k = 0; k < solutions.size(); ++k) {
      const int b = solutions[k].branch.index();
      if (ws->raw[j][b] < 0) ws->raw[j][b] = static_cast<int>(k);
    }
  }

  // Candidate branches: limits and turns, continuity, violation measure.
  std::array<bool, kBranches> valid{};
  std::array<double, kBranches> branch_violation;
  branch_violation.fill(std::numeric_limits<double>::infinity());
  double least_violation = std::numeric_limits<double>::infinity();
  for (int b = 0; b < kBranches; ++b) {
    if (!m.automatic && b != m.fixed_branch) continue;
    bool ok = true;
    double v = 0.0;
    bool have_previous = false;
    JointVector previous = m.mid;
    for (int j = 0; j < points; ++j) {
      const int k = ws->raw[j][b];
      if (k < 0) {
        ok = false;
        // Outside the shell: how far. Inside (a branch-specific or orientation limit): a
        // constant and a gentle pull towards the middle of the shell, so that the measure has
        // a slope everywhere.
        double from_shoulder = 0.0;
        const double outside = m.ShellDistance(ws->X_BT[j] * m.p_TJ5, &from_shoulder);
        const double middle = 0.5 * (m.shell_min + m.shell_max);
        v += outside + kMissingBranchViolation +
             kShellPull * std::abs(from_shoulder - middle) / (m.shell_max - m.shell_min);
        continue;
      }
      const JointVector& raw = ws->ik[j].solutions[k].q;
      JointVector& q = ws->q[j][b];
      double excess = 0.0;
      for (int i = 0; i < kNumJoints; ++i) {
        excess += SelectTurn(raw[i], m.usable_lower[i], m.usable_upper[i], m.wide[i], previous[i],
                             m.mid[i], &q[i]);
      }
      if (excess > 0.0) ok = false, v += excess;
      if (have_previous) {
        const double step = (q - previous).cwiseAbs().maxCoeff();
        if (step > kMaxJointStep) ok = false, v += step - kMaxJointStep;
      }
      previous = q;
      have_previous = true;
    }
    valid[b] = ok;
    branch_violation[b] = v;
    least_violation = std::min(least_violation, v);
  }

  // Among valid branches, the best k1 * mean(c) + k2 * mean(phi_pose). phi first (cheap), then
  // c only while the bound k1 * 1 + k2 * mean(phi) can still beat the best so far.
  std::array<double, kBranches> phi_mean{};
  for (int b = 0; b < kBranches; ++b) {
    if (!valid[b]) continue;
    double sum = 0.0;
    for (int j = 0; j < points; ++j) {
      ws->phi[j][b] =
          PoseJointLimitAvoidance(JointLimitCoefficients(ws->q[j][b], m.mid, m.half_range));
      sum += ws->phi[j][b];
    }
    phi_mean[b] = sum / points;
  }
  std::array<int, kBranches> order;
  int candidates = 0;
  for (int b = 0; b < kBranches; ++b) {
    if (valid[b]) order[candidates++] = b;
  }
  // Insertion sort by phi (stable; std::stable_sort would allocate a buffer).
  for (int o = 1; o < candidates; ++o) {
    const int b = order[o];
    int k = o;
    for (; k > 0 && phi_mean[order[k - 1]] > phi_mean[b]; --k) order[k] = order[k - 1];
    order[k] = b;
  }
  for (int j = 0; j < points; ++j) ws->c[j].fill(-1.0);
  int best = -1;
  double best_score = std::numeric_limits<double>::infinity();
  for (int o = 0; o < candidates; ++o) {
    const int b = order[o];
    const double bound = w.k1 * 1.0 + w.k2 * phi_mean[b];
    if (best >= 0 && bound > best_score) continue;
    double c_sum = 0.0, singular_violation = 0.0;
    for (int j = 0; j < points; ++j) {
      const int partner = b ^ 1;  // same shoulder and elbow, other wrist
      if (m.flip_invariant && ws->c[j][partner] >= 0.0) {
        ws->c[j][b] = ws->c[j][partner];
        ws->p_BJ5[j][b] = ws->p_BJ5[j][partner];
      } else {
        ForwardKinematics(robot, ws->q[j][b], &ws->state);
        ws->c[j][b] = std::min(PoseConditionNumber(ws->state, m.L), kConditionCap);
        ws->p_BJ5[j][b] = ws->state.p_BJ[4];
      }
      if (ws->c[j][b] > max_condition) {
        singular_violation += std::log(ws->c[j][b] / max_condition);
      }
      c_sum += ws->c[j][b];
    }
    if (singular_violation > 0.0) {
      // Too close to a singularity for the execution check: not usable.
      valid[b] = false;
      branch_violation[b] = kMissingBranchViolation + singular_violation;
      continue;
    }
    const double score = w.k1 * c_sum / points + w.k2 * phi_mean[b];
    if (best < 0 || score < best_score || (score == best_score && b < best)) {
      best_score = score, best = b;
    }
  }
  if (best < 0) {
    least_violation = std::numeric_limits<double>::infinity();
    for (int b = 0; b < kBranches; ++b) {
      least_violation = std::min(least_violation, branch_violation[b]);
    }
  }

  ws->slot_ok[slot_index] = best >= 0;
  ws->slot_branch[slot_index] = best;
  ws->slot_violation[slot_index] = best >= 0 ? 0.0 : least_violation;
  for (int j = 0; j < points; ++j) {
    const int pose = slot.first_pose + j;
    ws->pose_reachable[pose] = best >= 0;
    ws->pose_branch[pose] = best;
    if (best >= 0) {
      ws->pose_q[pose] = ws->q[j][best];
      ws->pose_c[pose] = ws->c[j][best];
      ws->pose_phi[pose] = ws->phi[j][best];
      // Off the entry, p_J5 is only computed when c is (k1 > 0 or recording); e needs the entry.
      ws->pose_p_WJ5[pose] = ws->X_WB[slot.robot] * ws->p_BJ5[j][best];
    }
  }
  if (record && best < 0) {
    ws->slot_failure[slot_index] = DescribeFailure(slot, *ws, valid, branch_violation);
  }
}

void CostModel::EvaluateInto(const double* x, Workspace* ws, bool record, double bound) const {
  const Scene& scene = *scene_;
  const Weights& w = scene.weights;
  const int n = static_cast<int>(robots_.size());
  CostBreakdown& out = ws->breakdown;
  PlaceBases(x, ws);

  int failures = 0;
  double violation = 0.0;
  for (size_t slot_index = 0; slot_index < slots_.size(); ++slot_index) {
    EvaluateSlot(static_cast<int>(slot_index), x[slots_[slot_index].roll_index], ws, record);
    if (!ws->slot_ok[slot_index]) {
      ++failures;
      violation += ws->slot_violation[slot_index];
    }
  }
  violation += FootprintViolation(ws, &failures);

  out.c.assign(n, 0.0);
  out.phi.assign(n, 0.0);
  out.e = 0.0;
  out.clearance = 0.0;
  if (failures > 0) {
    out.feasible = false;
    out.Q = infeasible_offset_ + kPerFailure * failures + kPerViolation * violation;
    if (!std::isfinite(out.Q)) out.Q = std::numeric_limits<double>::max();
    return;
  }
  out.feasible = true;
  const int T = static_cast<int>(scene.trajectories.size());
  for (int r = 0; r < n; ++r) {
    JointLimitAccumulator phi;
    double c_sum = 0.0;
    int count = 0;
    const RobotModel& m = robots_[r];
    for (int i = 0; i < T; ++i) {
      const SlotModel& slot = slots_[r * T + i];
      for (size_t j = 0; j < slot.s.size(); ++j) {
        const int pose = slot.first_pose + static_cast<int>(j);
        c_sum += ws->pose_c[pose];
        phi.Add(JointLimitCoefficients(ws->pose_q[pose], m.mid, m.half_range));
        ++count;
      }
    }
    out.c[r] = c_sum / count;
    out.phi[r] = phi.Value();
  }
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      double sum = 0.0;
      for (int i = 0; i < T; ++i) {
        const Vector3& p_a = ws->pose_p_WJ5[slots_[a * T + i].first_pose];
        const Vector3& p_b = ws->pose_p_WJ5[slots_[b * T + i].first_pose];
        sum += 1.0 / std::max((p_a - p_b).norm(), kMinSeparation);
      }
      out.e += sum / T;
    }
  }
  out.Q = Objective(w, out.c.data(), out.phi.data(), n, out.e);
  if (clearance_ && w.k_clearance > 0.0) {
    int count = 0;
    for (const SlotModel& slot : slots_) FillSolutions(slot, ws, &count);
    out.Q = AddClearance(out.Q, count, 1.0, bound, ws, &out.clearance);
  }
}

double CostModel::EvaluateTrajectory(int trajectory, const double* x, Workspace* ws) const {
  return EvaluateTrajectory(trajectory, x, ws, kNoLimit);
}

double CostModel::EvaluateTrajectory(int trajectory, const double* x, Workspace* ws,
                                     double bound) const {
  const Scene& scene = *scene_;
  const Weights& w = scene.weights;
  const int n = static_cast<int>(robots_.size());
  const int T = static_cast<int>(scene.trajectories.size());
  PlaceBases(x, ws);
  int failures = 0;
  double violation = 0.0;
  for (int r = 0; r < n; ++r) {
    const int slot_index = r * T + trajectory;
    EvaluateSlot(slot_index, x[slots_[slot_index].roll_index], ws, false);
    if (!ws->slot_ok[slot_index]) {
      ++failures;
      violation += ws->slot_violation[slot_index];
    }
  }
  violation += FootprintViolation(ws, &failures);
  if (failures > 0) {
    const double Q = infeasible_offset_ + kPerFailure * failures + kPerViolation * violation;
    return std::isfinite(Q) ? Q : std::numeric_limits<double>::max();
  }
  for (int r = 0; r < n; ++r) {
    const RobotModel& m = robots_[r];
    const SlotModel& slot = slots_[r * T + trajectory];
    JointLimitAccumulator phi;
    double c_sum = 0.0;
    for (size_t j = 0; j < slot.s.size(); ++j) {
      const int pose = slot.first_pose + static_cast<int>(j);
      c_sum += ws->pose_c[pose];
      phi.Add(JointLimitCoefficients(ws->pose_q[pose], m.mid, m.half_range));
    }
    ws->trajectory_c[r] = c_sum / static_cast<double>(slot.s.size());
    ws->trajectory_phi[r] = phi.Value();
  }
  double e = 0.0;
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const Vector3& p_a = ws->pose_p_WJ5[slots_[a * T + trajectory].first_pose];
      const Vector3& p_b = ws->pose_p_WJ5[slots_[b * T + trajectory].first_pose];
      e += 1.0 / std::max((p_a - p_b).norm(), kMinSeparation);
    }
  }
  double Q = Objective(w, ws->trajectory_c.data(), ws->trajectory_phi.data(), n, e);
  if (clearance_ && w.k_clearance > 0.0) {
    int count = 0;
    for (int r = 0; r < n; ++r) FillSolutions(slots_[r * T + trajectory], ws, &count);
    // The term is the mean over trajectories: this one alone is T times its share.
    double penalty = 0.0;
    Q = AddClearance(Q, count, T, bound, ws, &penalty);
  }
  return Q;
}

double CostModel::TablePenalty(int trajectory, double limit, const ClearancePairs& pairs,
                               Workspace* ws, bool* contact) const {
  const int n = static_cast<int>(robots_.size());
  const int T = static_cast<int>(scene_->trajectories.size());
  int count = 0;
  for (int r = 0; r < n; ++r) {
    for (int i = 0; i < T; ++i) {
      if (trajectory >= 0 && i != trajectory) continue;
      FillTableSolutions(r * T + i, ws->digits[r], ws, &count);
    }
  }
  return SolutionsPenalty(count, limit, pairs, ws, contact);
}

void CostModel::FillTableSolutions(int slot_index, int k, Workspace* ws, int* count) const {
  const SlotModel& slot = slots_[slot_index];
  const size_t first = static_cast<size_t>(slot_index * ws->table_grid + k) * ws->max_points;
  for (size_t j = 0; j < slot.s.size(); ++j) {
    PoseSolution& solution = ws->solutions[(*count)++];
    solution.robot = slot.robot;
    solution.trajectory = slot.trajectory;
    solution.s = slot.s[j];
    solution.q = ws->table_q[first + j];
  }
}

double CostModel::SolutionsPenalty(int count, double limit, const ClearancePairs& pairs,
                                   Workspace* ws, bool* contact) const {
  ClearanceQuery query{scene_, ws->X_WB.data(), ws->solutions.data(), count, limit, pairs, contact};
  const double penalty = clearance_->Penalty(query, ws->clearance_scratch.get());
  return penalty >= 0.0 ? penalty : 0.0;  // NaN or negative: the term is off for this call.
}

double CostModel::SelectGridRolls(double* x, int grid, Workspace* ws) const {
  const Scene& scene = *scene_;
  const Weights& w = scene.weights;
  const int n = static_cast<int>(robots_.size());
  const int T = static_cast<int>(scene.trajectories.size());
  const int S = static_cast<int>(slots_.size());
  const int P = ws->max_points;
  const bool per_robot = scene.options.roll == RollMode::kPerRobot;
  const bool clearance = clearance_ && w.k_clearance > 0.0;
  if (grid < 1 || T == 0) return Evaluate(x, ws);
  if (ws->table_grid != grid) {
    ws->table.resize(static_cast<size_t>(S) * grid);
    ws->table_q.resize(static_cast<size_t>(S) * grid * P);
    ws->robot_c.resize(static_cast<size_t>(n) * grid);
    ws->robot_phi.resize(static_cast<size_t>(n) * grid);
    ws->robot_violation.resize(static_cast<size_t>(n) * grid);
    ws->robot_failures.resize(static_cast<size_t>(n) * grid);
    ws->robot_own.resize(static_cast<size_t>(n) * grid);
    ws->table_grid = grid;
    ws->table_base.assign(S, {kNaN, kNaN});
  }
  auto grid_roll = [grid](int k) { return -kPi + 2.0 * kPi * k / grid; };

  // The table: each pair at each grid roll.
  PlaceBases(x, ws);
  int base_failures = 0;
  const double base_violation = FootprintViolation(ws, &base_failures);
  for (int slot_index = 0; slot_index < S; ++slot_index) {
    const SlotModel& slot = slots_[slot_index];
    const RobotModel& m = robots_[slot.robot];
    const int points = static_cast<int>(slot.s.size());
    const Vector3 p_WB = ws->X_WB[slot.robot].translation();
    std::array<double, 2>& base = ws->table_base[slot_index];
    if (base[0] == p_WB.x() && base[1] == p_WB.y()) continue;
    base = {p_WB.x(), p_WB.y()};
    for (int k = 0; k < grid; ++k) {
      EvaluateSlot(slot_index, grid_roll(k), ws, false);
      const int index = slot_index * grid + k;
      Workspace::RollEntry& entry = ws->table[index];
      entry.ok = ws->slot_ok[slot_index];
      entry.violation = ws->slot_violation[slot_index];
      if (!entry.ok) continue;
      JointLimitAccumulator phi;
      double c_sum = 0.0;
      for (int j = 0; j < points; ++j) {
        const int pose = slot.first_pose + j;
        c_sum += ws->pose_c[pose];
        phi.Add(JointLimitCoefficients(ws->pose_q[pose], m.mid, m.half_range));
        ws->table_q[static_cast<size_t>(index) * P + j] = ws->pose_q[pose];
      }
      entry.c = c_sum / points;
      entry.phi = phi.Value();
      entry.p_WJ5 = ws->pose_p_WJ5[slot.first_pose];
      entry.own = -1.0;  // Computed when needed (own_penalty, own_touching).
      entry.own_touching = -1.0;
      entry.own_contact = false;
    }
  }
  // The clearance penalty of a pair's robot with itself and the environment at grid roll k (in
  // Q's units): it depends on that robot's roll only. A guide holds its pose through every
  // insertion pose, where Q counts these pairs again each time.
  auto own_query = [&](int slot_index, int k, bool* contact) {
    int count = 0;
    FillTableSolutions(slot_index, k, ws, &count);
    const int robot = slots_[slot_index].robot;
    return SolutionsPenalty(count, kNoLimit, ClearancePairs{ClearancePairs::Kind::kOwn, robot}, ws,
                            contact) *
           (robots_[robot].guide ? insertion_points_ : 1);
  };
  auto own_penalty = [&](int slot_index, int k) {
    Workspace::RollEntry& entry = ws->table[slot_index * grid + k];
    if (entry.own < 0.0) entry.own = own_query(slot_index, k, nullptr);
    return entry.own;
  };
  // Its lower bound that skips penetration depths (ClearanceQuery::contact); exact, and then
  // also own_penalty's value, when the entry has no contact. Sets *contact when it has one.
  auto own_touching = [&](int slot_index, int k, bool* contact) {
    Workspace::RollEntry& entry = ws->table[slot_index * grid + k];
    if (entry.own_touching < 0.0) {
      entry.own_contact = false;
      // Known exactly: the bound is the value.
      entry.own_touching =
          entry.own >= 0.0 ? entry.own : own_query(slot_index, k, &entry.own_contact);
      if (!entry.own_contact) entry.own = entry.own_touching;
    }
    *contact = *contact || entry.own_contact;
    return entry.own_touching;
  };

  // Per robot (per-robot rolls): its terms of Q at each grid roll, over all its pairs.
  if (per_robot) {
    for (int r = 0; r < n; ++r) {
      const RobotModel& m = robots_[r];
      for (int k = 0; k < grid; ++k) {
        JointLimitAccumulator phi;
        double c_sum = 0.0, violation = 0.0;
        int failures = 0, count = 0;
        for (int i = 0; i < T; ++i) {
          const int slot_index = r * T + i;
          const Workspace::RollEntry& entry = ws->table[slot_index * grid + k];
          if (!entry.ok) {
            ++failures, violation += entry.violation;
            continue;
          }
          const int points = static_cast<int>(slots_[slot_index].s.size());
          c_sum += entry.c * points;
          count += points;
          for (int j = 0; j < points; ++j) {
            phi.Add(JointLimitCoefficients(
                ws->table_q[static_cast<size_t>(slot_index * grid + k) * P + j], m.mid,
                m.half_range));
          }
        }
        ws->robot_failures[r * grid + k] = failures;
        ws->robot_violation[r * grid + k] = violation;
        ws->robot_c[r * grid + k] = count > 0 ? c_sum / count : 0.0;
        ws->robot_phi[r * grid + k] = phi.Value();
        ws->robot_own[r * grid + k] = -1.0;
      }
    }
  }

  // Score of the combination ws->digits for trajectory i (-1: all, per-robot rolls), clearance
  // term excluded; *feasible tells whether it is feasible.
  auto partial_score = [&](int i, bool* feasible) {
    int failures = base_failures;
    double violation = base_violation;
    if (per_robot) {
      for (int r = 0; r < n; ++r) {
        failures += ws->robot_failures[r * grid + ws->digits[r]];
        violation += ws->robot_violation[r * grid + ws->digits[r]];
        ws->combo_c[r] = ws->robot_c[r * grid + ws->digits[r]];
        ws->combo_phi[r] = ws->robot_phi[r * grid + ws->digits[r]];
      }
    } else {
      for (int r = 0; r < n; ++r) {
        const Workspace::RollEntry& entry = ws->table[(r * T + i) * grid + ws->digits[r]];
        if (!entry.ok) ++failures, violation += entry.violation;
        ws->combo_c[r] = entry.c;
        ws->combo_phi[r] = entry.phi;
      }
    }
    *feasible = failures == 0;
    if (failures > 0) {
      const double Q = infeasible_offset_ + kPerFailure * failures + kPerViolation * violation;
      return std::isfinite(Q) ? Q : std::numeric_limits<double>::max();
    }
    double e = 0.0;
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        if (per_robot) {
          double sum = 0.0;
          for (int t = 0; t < T; ++t) {
            const Vector3& p_a = ws->table[(a * T + t) * grid + ws->digits[a]].p_WJ5;
            const Vector3& p_b = ws->table[(b * T + t) * grid + ws->digits[b]].p_WJ5;
            sum += 1.0 / std::max((p_a - p_b).norm(), kMinSeparation);
          }
          e += sum / T;
        } else {
          const Vector3& p_a = ws->table[(a * T + i) * grid + ws->digits[a]].p_WJ5;
          const Vector3& p_b = ws->table[(b * T + i) * grid + ws->digits[b]].p_WJ5;
          e += 1.0 / std::max((p_a - p_b).norm(), kMinSeparation);
        }
      }
    }
    return Objective(w, ws->combo_c.data(), ws->combo_phi.data(), n, e);
  };
  // The clearance term of a combination, as Q_i (i >= 0) or Q (-1) weighs it, from the sum of
  // its own penalties and of its pairs between robots.
  const double scale = per_robot ? 1.0 : T;
  auto clearance_term = [&](double penalty) {
    return w.k_clearance * std::min(scale * penalty, kClearanceCap);
  };
  // The pairs between robots for the combination in ws->digits, exact when the score can still
  // beat `best` (`rest`: the score without them).
  auto between_robots = [&](int i, double own, double rest, double best) {
    if (n < 2) return 0.0;
    const double limit = (best - rest) / (w.k_clearance * scale) - own;
    return TablePenalty(i, limit, ClearancePairs{ClearancePairs::Kind::kBetweenRobots, -1}, ws);
  };
  // Sum of the robots' own penalties for the combination in ws->digits.
  auto combination_own = [&](int i) {
    double own = 0.0;
    for (int r = 0; r < n; ++r) {
      const int k = ws->digits[r];
      if (per_robot) {
        double& sum = ws->robot_own[r * grid + k];
        if (sum < 0.0) {
          sum = 0.0;
          for (int t = 0; t < T; ++t) sum += own_penalty(r * T + t, k);
        }
        own += sum;
      } else {
        own += own_penalty(r * T + i, k);
      }
    }
    return own;
  };
  auto decode = [&](long code) {
    for (int r = 0; r < n; ++r) ws->digits[r] = static_cast<int>(code % grid), code /= grid;
  };
  long combinations = 1;
  for (int r = 0; r < n && combinations <= kMaxRollCombinations; ++r) combinations *= grid;

  // Best combination for trajectory i (or all): exhaustive, or coordinate sweeps when too many.
  // Leaves it in ws->digits; returns its score.
  auto best_combination = [&](int i) {
    double best_Q = std::numeric_limits<double>::infinity();
    long best_code = 0;
    bool feasible = false;
    if (combinations <= kMaxRollCombinations) {
      // Branch and bound: in increasing order of the score without the clearance term, the
      // robots' own penalties first (cached), then the pairs between robots.
      ws->combinations.clear();
      for (long code = 0; code < combinations; ++code) {
        decode(code);
        const double Q = partial_score(i, &feasible);
        if (feasible && clearance) {
          ws->combinations.emplace_back(Q, static_cast<int>(code));
        } else if (Q < best_Q) {
          best_Q = Q, best_code = code;
        }
      }
      // Taken in increasing order from a min-heap, as far as needed: the search stops once the
      // rest of the score reaches the best, mostly long before the last combination, so that
      // sorting them all would order many never looked at. The (score, code) pairs are
      // distinct, so the order is the sorted one.
      std::vector<std::pair<double, int>>& heap = ws->combinations;
      const auto later = std::greater<std::pair<double, int>>();
      std::make_heap(heap.begin(), heap.end(), later);
      auto pop_least = [&] {
        std::pop_heap(heap.begin(), heap.end(), later);
        const std::pair<double, int> least = heap.back();
        heap.pop_back();
        return least;
      };
      // The decoded combination scored exactly (penetration depths included) when it can still
      // win; kept when it does.
      auto score_exactly = [&](double rest, long code) {
        const double own = combination_own(i);
        if (rest + clearance_term(own) >= best_Q) return;
        const double Q = rest + clearance_term(own + between_robots(i, own, rest, best_Q));
        if (Q < best_Q || (Q == best_Q && code < best_code)) best_Q = Q, best_code = code;
      };
      if (per_robot) {
        while (!heap.empty()) {
          const auto [rest, code] = pop_least();
          if (rest >= best_Q) break;
          decode(code);
          score_exactly(rest, code);
        }
        decode(best_code);
        return best_Q;
      }
      // Per-trajectory rolls: penetration depths (the dear query) only for a combination that
      // can still win. Its clearance is first bounded from below with contacts as touching; a
      // combination with a contact waits (deferred, with that bound) until the others have set
      // a best score, which its bound then almost always reaches.
      ws->deferred.clear();
      while (!heap.empty()) {
        const auto [rest, code] = pop_least();
        if (rest >= best_Q) break;
        decode(code);
        bool contact = false;
        double own = 0.0;
        for (int r = 0; r < n; ++r) own += own_touching(r * T + i, ws->digits[r], &contact);
        if (rest + clearance_term(own) >= best_Q) continue;
        if (contact) {
          ws->deferred.emplace_back(rest + clearance_term(own), static_cast<int>(code));
          continue;
        }
        double Q;
        if (best_Q < std::numeric_limits<double>::infinity() || n < 2) {
          Q = rest + clearance_term(own + between_robots(i, own, rest, best_Q));
        } else {
          const double between = TablePenalty(
              i, kNoLimit, ClearancePairs{ClearancePairs::Kind::kBetweenRobots, -1}, ws, &contact);
          Q = rest + clearance_term(own + between);
          if (contact) {
            ws->deferred.emplace_back(Q, static_cast<int>(code));
            continue;
          }
        }
        if (Q < best_Q || (Q == best_Q && code < best_code)) best_Q = Q, best_code = code;
      }
      std::sort(ws->deferred.begin(), ws->deferred.end());
      for (const auto& [bound, code] : ws->deferred) {
        if (bound >= best_Q) break;
        decode(code);
        score_exactly(partial_score(i, &feasible), code);
      }
      decode(best_code);
      return best_Q;
    }
    // Coordinate sweeps from the all-zero-roll combination.
    std::vector<int>& digits = ws->digits;
    std::fill(digits.begin(), digits.end(), grid / 2);
    auto full_score = [&] {
      const double Q = partial_score(i, &feasible);
      if (!feasible || !clearance) return Q;
      const double own = combination_own(i);
      return Q + clearance_term(own + between_robots(i, own, Q, best_Q));
    };
    best_Q = full_score();
    for (int sweep = 0; sweep < 3; ++sweep) {
      bool improved = false;
      for (int r = 0; r < n; ++r) {
        const int kept = digits[r];
        int best_k = kept;
        for (int k = 0; k < grid; ++k) {
          if (k == kept) continue;
          digits[r] = k;
          const double Q = full_score();
          if (Q < best_Q) best_Q = Q, best_k = k, improved = true;
        }
        digits[r] = best_k;
      }
      if (!improved) break;
    }
    return best_Q;
  };

  if (per_robot) {
    const double Q = best_combination(-1);
    for (int r = 0; r < n; ++r) x[2 * n + r] = grid_roll(ws->digits[r]);
    return Q;
  }
  double total = 0.0;
  for (int i = 0; i < T; ++i) {
    total += best_combination(i);
    for (int r = 0; r < n; ++r) x[slots_[r * T + i].roll_index] = grid_roll(ws->digits[r]);
  }
  return total / T;
}

void CostModel::FillSolutions(const SlotModel& slot, Workspace* ws, int* count) const {
  for (size_t j = 0; j < slot.s.size(); ++j) {
    PoseSolution& solution = ws->solutions[(*count)++];
    solution.robot = slot.robot;
    solution.trajectory = slot.trajectory;
    solution.s = slot.s[j];
    solution.q = ws->pose_q[slot.first_pose + static_cast<int>(j)];
  }
}

std::string CostModel::DescribeFailure(const SlotModel& slot, const Workspace& ws,
                                       const std::array<bool, 8>& valid,
                                       const std::array<double, 8>& violation) const {
  (void)valid;
  const RobotModel& m = robots_[slot.robot];
  const Robot& robot = *m.robot;
  const std::string who = fmt::format("robot '{}'", scene_->robots[slot.robot].name);
  const int points = static_cast<int>(slot.s.size());
  auto where = [&](int j) {
    return j == 0 ? std::string("the entry")
                  : (j == points - 1 ? std::string("the target")
                                     : fmt::format("s = {:.2f} of the insertion", slot.s[j]));
  };
  // No solution on any branch at some point: out of reach.
  for (int j = 0; j < points; ++j) {
    if (!ws.ik[j].solutions.empty()) continue;
    double d = 0.0;
    const double outside = m.ShellDistance(ws.X_BT[j] * m.p_TJ5, &d);
    if (outside > 0.0 && d > m.shell_max) {
      return fmt::format(
          "{} cannot reach {}: no IK solution, the wrist centre is {:.3f} m beyond "
          "its reach ({:.3f} m from the shoulder, reach {:.3f} m)",
          who, where(j), d - m.shell_max, d, m.shell_max);
    }
    return fmt::format(
        "{} cannot reach {}: no IK solution (wrist centre {:.3f} m from the "
        "shoulder)",
        who, where(j), d);
  }
  int best = -1;
  for (int b = 0; b < kBranches; ++b) {
    if (std::isfinite(violation[b]) && (best < 0 || violation[b] < violation[best])) best = b;
  }
  const std::string posture = m.automatic ? std::string("on every IK branch; closest is ")
                                          : std::string("with the fixed posture ");
  if (best < 0) return fmt::format("{}: no IK branch can be used", who);
  const std::string branch = ToString(IkBranch::FromIndex(best));
  JointVector previous = m.mid;
  for (int j = 0; j < points; ++j) {
    const int k = ws.raw[j][best];
    if (k < 0) {
      return fmt::format("{} has no {} solution at {} ({}{})", who, branch, where(j), posture,
                         branch);
    }
    const JointVector& q = ws.q[j][best];
    for (int i = 0; i < kNumJoints; ++i) {
      if (q[i] < m.usable_lower[i] - 1e-9 || q[i] > m.usable_upper[i] + 1e-9) {
        return fmt::format(
            "{}: joint '{}' would need {:.1f} deg at {}, outside its limits "
            "[{:.1f}, {:.1f}] deg less the {:.1f} deg margin ({}{})",
            who, robot.joint(i).name, RadToDeg(q[i]), where(j), RadToDeg(m.lower[i]),
            RadToDeg(m.upper[i]), RadToDeg(m.usable_lower[i] - m.lower[i]), posture, branch);
      }
    }
    if (j > 0) {
      int worst = 0;
      const JointVector step = (q - previous).cwiseAbs();
      step.maxCoeff(&worst);
      if (step[worst] > kMaxJointStep) {
        return fmt::format(
            "{}: not continuous along the insertion, joint '{}' jumps {:.1f} deg "
            "before {} ({}{})",
            who, robot.joint(worst).name, RadToDeg(step[worst]), where(j), posture, branch);
      }
    }
    previous = q;
  }
  for (int j = 0; j < points; ++j) {
    const double c = ws.c[j][best];
    if (c > scene_->verification.max_condition_number) {
      return fmt::format(
          "{}: condition number {:.1f} at {} exceeds the limit {:.1f}, too close "
          "to a singularity ({}{})",
          who, c, where(j), scene_->verification.max_condition_number, posture, branch);
    }
  }
  return fmt::format("{}: no usable IK branch", who);
}

CostBreakdown CostModel::Evaluate(const Placement& placement,
                                  std::vector<TrajectoryRecord>* trajectories) const {
  const std::vector<double> x = Pack(placement);
  WorkspacePtr ws = MakeWorkspace();
  EvaluateInto(x.data(), ws.get(), true);
  CostBreakdown breakdown = ws->breakdown;
  const Scene& scene = *scene_;
  if (clearance_ && scene.weights.k_clearance > 0.0)
    breakdown.clearance_limits = clearance_->Limits();
  const int n = static_cast<int>(robots_.size());
  const int T = static_cast<int>(scene.trajectories.size());

  std::vector<std::string> reasons;
  if (const std::string overlap = BasesOverlap(scene, placement); !overlap.empty())
    reasons.push_back(overlap);
  std::vector<TrajectoryRecord> records(T);
  for (int i = 0; i < T; ++i) {
    TrajectoryRecord& record = records[i];
    record.name = scene.trajectories[i].name;
    record.reachable = true;
    for (int r = 0; r < n; ++r) {
      const SlotModel& slot = slots_[r * T + i];
      const bool ok = ws->slot_ok[r * T + i];
      if (!ok) {
        record.reachable = false;
        const std::string why = ws->slot_failure[r * T + i];
        record.failure += (record.failure.empty() ? "" : "; ") + why;
        reasons.push_back(fmt::format("trajectory {}: {}", record.name, why));
      }
      for (size_t j = 0; j < slot.s.size(); ++j) {
        const int pose = slot.first_pose + static_cast<int>(j);
        PoseRecord p;
        p.robot = r;
        p.s = slot.s[j];
        p.at_entry = j == 0;
        p.reachable = ok;
        if (ok) {
          p.q = ws->pose_q[pose];
          p.branch = IkBranch::FromIndex(ws->pose_branch[pose]);
          p.condition_number = ws->pose_c[pose];
          p.phi = ws->pose_phi[pose];
          p.p_WJ5 = ws->pose_p_WJ5[pose];
        }
        record.poses.push_back(p);
      }
    }
    record.j5_distance = 0.0;
    if (record.reachable && n >= 2) {
      double smallest = std::numeric_limits<double>::infinity();
      for (int a = 0; a < n; ++a) {
        for (int b = a + 1; b < n; ++b) {
          const Vector3& p_a = ws->pose_p_WJ5[slots_[a * T + i].first_pose];
          const Vector3& p_b = ws->pose_p_WJ5[slots_[b * T + i].first_pose];
          smallest = std::min(smallest, (p_a - p_b).norm());
        }
      }
      record.j5_distance = smallest;
    }
  }
  breakdown.infeasible_reason.clear();
  for (const std::string& reason : reasons) {
    breakdown.infeasible_reason += (breakdown.infeasible_reason.empty() ? "" : "; ") + reason;
  }
  if (trajectories != nullptr) *trajectories = std::move(records);
  return breakdown;
}

}  // namespace roboplace::planner

namespace roboplace::planner {

PlanResult EvaluateScenePlacement(const Scene& scene, const Placement& placement) {
  // The same Q as Plan(): with the FCL clearance term when the scene weights it.
  const CostModel model(scene,
                        scene.weights.k_clearance > 0.0 ? MakeClearanceTerm(scene) : nullptr);
  PlanResult result;
  result.placement = placement;
  result.cost = model.Evaluate(placement, &result.trajectories);
  result.status = result.cost.feasible ? PlanStatus::kFeasible : PlanStatus::kInfeasible;
  result.reason = result.cost.infeasible_reason;
  result.solver.name = "evaluate";
  result.solver.evaluations = 1;
  return result;
}

}  // namespace roboplace::planner
