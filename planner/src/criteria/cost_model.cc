// The cost model Q: its construction, and one evaluation: IK, branch choice and the criteria of
// every robot-trajectory pair, then Q with its clearance term.
#include "criteria/cost_model.h"

#include "roboplace/planner/cost.h"

namespace roboplace::planner {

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

double CostModel::ShortfallEverywhere(int robot, int trajectory) const {
  const RobotModel& m = robots_[robot];
  if (!m.wrist_centre_fixed) return 0.0;
  // Joint 1's axis vertical in W: the shoulder's distance from a point then depends on the base
  // through the horizontal distance of the point from the axis only.
  const Vector3 axis_W = m.R_BW.transpose() * m.axis;
  if (std::abs(std::abs(axis_W.z()) - 1.0) > 1e-9) return 0.0;
  constexpr double kMargin = 0.02;  // As CannotReach's.
  const Bounds& bounds = scene_->RobotBounds(robot);
  const Vector3 p_W_axis = m.R_BW.transpose() * m.axis_point;  // Axis point from the base, in W.
  const double along = m.p_TJ5.z();
  const double rho = std::hypot(m.p_TJ5.x(), m.p_TJ5.y());
  const int T = static_cast<int>(p_WE_.size());
  const SlotModel& slot = slots_[robot * T + trajectory];
  double least = std::numeric_limits<double>::infinity();
  for (const double s : slot.s) {
    const Vector3 p_WC =
        p_WE_[trajectory] + s * (p_WG_[trajectory] - p_WE_[trajectory]) + along * d_W_[trajectory];
    // The point's nearest horizontal distance from joint 1's axis over the floor region.
    const double px = p_WC.x() - p_W_axis.x(), py = p_WC.y() - p_W_axis.y();
    const double dx = std::max({bounds.x_min - px, 0.0, px - bounds.x_max});
    const double dy = std::max({bounds.y_min - py, 0.0, py - bounds.y_max});
    const double horizontal = std::hypot(dx, dy);
    const double h = axis_W.z() * (p_WC.z() - m.z - p_W_axis.z());
    const double front =
        std::hypot(std::max(0.0, horizontal - m.shoulder_radius), h - m.shoulder_height);
    const double shortfall = front - rho - m.shell_max - kMargin;
    if (!(shortfall > 0.0)) return 0.0;
    least = std::min(least, shortfall);
  }
  return least;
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
  std::array<double, kBranches> branch_violation{};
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
  std::array<int, kBranches> order{};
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

}  // namespace roboplace::planner
