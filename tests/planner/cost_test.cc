// The objective Q: finite everywhere and pointing back to feasibility, equal to an independent
// recomputation of eqs. 1-9 from the poses it reports, the IK-branch rule, determinism, no heap
// allocation per evaluation, N robots, and the clearance extension point.
#include "roboplace/planner/cost.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <random>
#include <set>
#include <string>
#include <utility>

#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/optimizer.h"
#include "test_support.h"

// Counts heap allocations of the whole test binary (for the no-allocation test).
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// The nothrow form too (std::stable_sort's buffer uses it): every new this binary's deletes free
// must come from malloc.
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  ++g_allocations;
  return std::malloc(size == 0 ? 1 : size);
}
// Not inlined: inlined into a caller that allocated with the operator new above, GCC would pair
// that new with this free() and warn (-Wmismatched-new-delete), though both replace the global
// pair and match.
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }

namespace roboplace::planner {
namespace {

using ::testing::HasSubstr;

// The paper's setting on the shipped phantom, robots and tools: one roll per robot (6 variables:
// guide x, y, instrument x, y, guide roll, instrument roll), no clearance term. A test scene, so
// that these tests do not change whenever the shipped default is tuned.
const Scene& PaperScene() {
  static const Scene scene =
      LoadScene(testing::SourcePath("tests/planner/data/dual_kr6_per_robot.yaml"));
  return scene;
}

// A feasible point of the paper scene: Plan(PaperScene()) (solver auto, 8 starts, seed 1) gives
// guide (-0.249, -0.700) roll 0.610 rad, instrument (-0.193, 0.670) roll 0.790 rad, Q 2.777;
// rounded. IsFeasibleAndBelowTheOffsetAtAGoodPlacement checks that it still is feasible.
std::vector<double> FeasiblePoint() { return {-0.25, -0.70, -0.19, 0.67, 0.61, 0.79}; }

TEST(CostModel, IsFeasibleAndBelowTheOffsetAtAGoodPlacement) {
  const CostModel model(PaperScene());
  auto ws = model.MakeWorkspace();
  const double Q = model.Evaluate(FeasiblePoint().data(), ws.get());
  EXPECT_TRUE(model.LastBreakdown(*ws).feasible);
  EXPECT_GT(Q, 0.0);
  EXPECT_LT(Q, model.infeasible_offset());
  EXPECT_EQ(model.num_variables(), 6);
  EXPECT_EQ(model.num_poses(), 30);  // guide at 10 entries, instrument at 10 entries + 10 targets
}

TEST(CostModel, StaysFiniteOnInfeasibleVariables) {
  const CostModel model(PaperScene());
  auto ws = model.MakeWorkspace();
  std::mt19937 rng{42};
  std::uniform_real_distribution<double> far(-20.0, 20.0), roll(-100.0, 100.0);
  int infeasible = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<double> x = {far(rng), far(rng), far(rng), far(rng), roll(rng), roll(rng)};
    if (trial % 3 == 0) x = {1e6, -1e6, 1e9, 3.0, 1e4, -1e4};
    const double Q = model.Evaluate(x.data(), ws.get());
    ASSERT_TRUE(std::isfinite(Q)) << "trial " << trial;
    if (!model.LastBreakdown(*ws).feasible) {
      ++infeasible;
      EXPECT_GE(Q, model.infeasible_offset());
    } else {
      EXPECT_LT(Q, model.infeasible_offset());
    }
  }
  EXPECT_GT(infeasible, 250);
}

TEST(CostModel, PointsBackTowardsFeasibility) {
  // The instrument walked away from its good position along +y: Q grows with the distance once
  // the trajectories leave its reach, and never jumps back down.
  const CostModel model(PaperScene());
  auto ws = model.MakeWorkspace();
  std::vector<double> x = FeasiblePoint();
  double previous = model.Evaluate(x.data(), ws.get());
  int increases = 0;
  for (double y = x[3] + 0.05; y <= 2.5; y += 0.05) {
    x[3] = y;
    const double Q = model.Evaluate(x.data(), ws.get());
    if (model.LastBreakdown(*ws).feasible) continue;
    EXPECT_GE(Q, previous - 1e-9) << "y = " << y;
    increases += Q > previous + 1e-6;
    previous = Q;
  }
  EXPECT_GT(increases, 20);
  // And a far-away pair of robots has a larger Q than a nearer infeasible one.
  const std::vector<double> near = {0.1, -1.2, 0.0, 1.2, 0.0, 0.0};
  const std::vector<double> far = {0.1, -3.0, 0.0, 3.0, 0.0, 0.0};
  const double Q_near = model.Evaluate(near.data(), ws.get());
  const double Q_far = model.Evaluate(far.data(), ws.get());
  EXPECT_GT(Q_far, Q_near);
}

// The clearance term of Q recomputed from the plan's poses with a CollisionWorld of its own: per
// trajectory, at each insertion point s, every robot at its last pose at or before s (the guides
// hold their entry pose), the hinge penalty of collision_world.h; the mean over trajectories.
double RecomputedClearance(const Scene& scene, const PlanResult& plan) {
  CollisionWorld world(scene);
  const int n = static_cast<int>(scene.robots.size());
  std::vector<Isometry3> X_WB;
  for (int r = 0; r < n; ++r) X_WB.push_back(BasePose(scene, plan.placement, r));
  double total = 0.0;
  for (const TrajectoryRecord& t : plan.trajectories) {
    std::set<double> samples;
    for (const PoseRecord& pose : t.poses) {
      if (scene.robots[pose.robot].role == RobotRole::kInsert) samples.insert(pose.s);
    }
    if (samples.empty()) samples.insert(0.0);
    for (const double s : samples) {
      std::vector<JointVector> q(n, JointVector::Zero());
      std::vector<double> at(n, -1.0);
      for (const PoseRecord& pose : t.poses) {
        if (pose.s <= s && pose.s > at[pose.robot]) at[pose.robot] = pose.s, q[pose.robot] = pose.q;
      }
      // Every checked pair within the margin, by brute force: ((m_p - d) / m)^2, where m_p is
      // the margin or the plan's limit of that pair (the arm's build keeps it closer).
      const double m = scene.weights.clearance_margin;
      for (int r = 0; r < n; ++r) world.SetConfiguration(r, X_WB[r], q[r]);
      for (const auto& [a, b] : world.CheckedPairs()) {
        double m_p = m;
        for (const PairLimit& limit : plan.cost.clearance_limits) {
          if ((limit.body_a == a && limit.body_b == b) ||
              (limit.body_a == b && limit.body_b == a)) {
            m_p = std::min(m, limit.distance);
          }
        }
        const double d = world.Distance(a, b);
        if (d < m_p) total += ((m_p - d) / m) * ((m_p - d) / m);
      }
    }
  }
  return total / static_cast<double>(plan.trajectories.size());
}

TEST(CostModel, EqualsAnIndependentRecomputationFromItsPoses) {
  // The paper scene (one roll per robot, no clearance term) and the shipped scenes (one roll per
  // trajectory, the FCL clearance term on).
  for (const std::string& path : {testing::SourcePath("tests/planner/data/dual_kr6_per_robot.yaml"),
                                  testing::DataPath("scenes/phantom_dual_kr6.yaml"),
                                  testing::DataPath("scenes/three_robots.yaml"),
                                  testing::DataPath("scenes/phantom_kr6_ur5.yaml")}) {
    SCOPED_TRACE(path);
    Scene scene = LoadScene(path);
    // The recomputation needs a feasible plan, not the best one: two starts, no hops.
    scene.options.starts = 2;
    PlannerSettings settings;
    settings.hops = false;
    const PlanResult plan = Plan(scene, settings);
    ASSERT_EQ(plan.status, PlanStatus::kFeasible) << plan.reason;
    const int n = static_cast<int>(scene.robots.size());
    const int T = static_cast<int>(scene.trajectories.size());
    std::vector<double> c_sum(n, 0.0);
    std::vector<int> count(n, 0);
    std::vector<std::vector<double>> k(n);
    std::vector<std::vector<Vector3>> entry_j5(n, std::vector<Vector3>(T));
    for (int i = 0; i < T; ++i) {
      const TrajectoryRecord& t = plan.trajectories[i];
      const Vector3 p_WE = scene.X_WP * scene.trajectories[i].p_PE;
      const Vector3 p_WG = scene.X_WP * scene.trajectories[i].p_PG;
      for (const PoseRecord& pose : t.poses) {
        const SceneRobot& sr = scene.robots[pose.robot];
        const Robot& robot = *sr.robot;
        const Isometry3 X_WB = BasePose(scene, plan.placement, pose.robot);
        KinematicState state;
        ForwardKinematics(robot, pose.q, &state);
        // The configuration puts the TCP on the trajectory with z along it, rolled as planned.
        const Isometry3 X_WT = X_WB * state.X_BT;
        const Vector3 p = p_WE + pose.s * (p_WG - p_WE);
        const Isometry3 expected = ToolPose(p, (p_WG - p_WE).normalized(), X_WB.translation(),
                                            plan.placement.RollAt(pose.robot, i));
        EXPECT_NEAR((X_WT.matrix() - expected.matrix()).norm(), 0.0, 1e-8);
        EXPECT_TRUE(robot.WithinLimits(pose.q, 0.0));
        const double c =
            ConditionNumber(NormalizedJacobian(TcpJacobian(state), sr.characteristic_length));
        EXPECT_NEAR(pose.condition_number, c, 1e-9 * c);
        EXPECT_NEAR((pose.p_WJ5 - X_WB * state.p_BJ[4]).norm(), 0.0, 1e-12);
        c_sum[pose.robot] += c;
        ++count[pose.robot];
        for (int j = 0; j < 6; ++j) {
          const double lo = robot.joint(j).limits.lower, hi = robot.joint(j).limits.upper;
          const double dq = pose.q[j] - 0.5 * (lo + hi), dq_max = 0.5 * (hi - lo);
          k[pose.robot].push_back((dq / dq_max) * (dq / dq_max));
        }
        if (pose.at_entry) entry_j5[pose.robot][i] = pose.p_WJ5;
      }
    }
    double Q = 0.0;
    for (int r = 0; r < n; ++r) {
      const double c_r = c_sum[r] / count[r];
      double mean = 0.0, var = 0.0;
      for (double v : k[r]) mean += v;
      mean /= k[r].size();
      for (double v : k[r]) var += (v - mean) * (v - mean);
      const double phi_r = mean + std::sqrt(var / k[r].size());
      EXPECT_NEAR(plan.cost.c[r], c_r, 1e-10 * c_r);
      EXPECT_NEAR(plan.cost.phi[r], phi_r, 1e-12);
      Q += scene.weights.k1 * c_r + scene.weights.k2 * phi_r;
    }
    double e = 0.0;
    for (int a = 0; a < n; ++a) {
      for (int b = a + 1; b < n; ++b) {
        double sum = 0.0;
        for (int i = 0; i < T; ++i) sum += 1.0 / (entry_j5[a][i] - entry_j5[b][i]).norm();
        e += sum / T;
      }
    }
    EXPECT_NEAR(plan.cost.e, e, 1e-10 * e);
    Q += scene.weights.k3 * e;
    if (scene.weights.k_clearance > 0.0) {
      // The UR5 (instrument here) keeps its base and upper arm 10 mm apart, counted below
      // halfway between the check's 5 mm and those 10 mm; the KR6 has no such pair.
      if (path.find("kr6_ur5") != std::string::npos) {
        ASSERT_EQ(plan.cost.clearance_limits.size(), 1u);
        EXPECT_EQ(plan.cost.clearance_limits[0].body_a, "instrument/base_link");
        EXPECT_EQ(plan.cost.clearance_limits[0].body_b, "instrument/upper_arm_link");
        EXPECT_NEAR(plan.cost.clearance_limits[0].distance, 0.0075, 1e-4);
      } else if (path.find("dual_kr6") != std::string::npos) {
        EXPECT_TRUE(plan.cost.clearance_limits.empty());
      }
      const double clearance = RecomputedClearance(scene, plan);
      EXPECT_NEAR(plan.cost.clearance, clearance, 1e-9 * std::max(1.0, clearance));
      Q += scene.weights.k_clearance * clearance;
    } else {
      EXPECT_EQ(plan.cost.clearance, 0.0);
    }
    EXPECT_NEAR(plan.cost.Q, Q, 1e-10 * Q);
  }
}

TEST(CostModel, PicksTheBestBranchAndTheTurnNearestMidRange) {
  // The guide robot has one pose per trajectory: its branch must minimise k1 c + k2 phi among
  // every IK solution (all branches and 2 pi copies) inside the limits less the margin.
  const Scene& scene = PaperScene();
  const CostModel model(scene);
  const Placement placement = Unpack(scene, FeasiblePoint().data());
  std::vector<TrajectoryRecord> records;
  model.Evaluate(placement, &records);
  const SceneRobot& guide = scene.robots[0];
  const Robot& robot = *guide.robot;
  const Isometry3 X_WB = BasePose(scene, placement, 0);
  const double margin = scene.verification.joint_margin;
  for (size_t i = 0; i < scene.trajectories.size(); ++i) {
    const PoseRecord& chosen = records[i].poses[0];
    ASSERT_EQ(chosen.robot, 0);
    const Vector3 p_WE = scene.X_WP * scene.trajectories[i].p_PE;
    const Vector3 d = (scene.X_WP * scene.trajectories[i].p_PG - p_WE).normalized();
    const Isometry3 X_BT =
        X_WB.inverse() * ToolPose(p_WE, d, X_WB.translation(), placement.RollAt(0, i));
    IkResult ik;
    InverseKinematics(robot, X_BT, IkOptions{}, &ik);
    auto score = [&](const JointVector& q) {
      KinematicState state;
      ForwardKinematics(robot, q, &state);
      const double c =
          ConditionNumber(NormalizedJacobian(TcpJacobian(state), guide.characteristic_length));
      JointVector k;
      for (int j = 0; j < 6; ++j) {
        const double lo = robot.joint(j).limits.lower, hi = robot.joint(j).limits.upper;
        k[j] = std::pow((q[j] - 0.5 * (lo + hi)) / (0.5 * (hi - lo)), 2);
      }
      const double mean = k.mean();
      const double phi = mean + std::sqrt((k.array() - mean).square().mean());
      return scene.weights.k1 * c + scene.weights.k2 * phi;
    };
    const double chosen_score = score(chosen.q);
    int usable = 0;
    for (const IkSolution& s : ik.solutions) {
      if (!robot.WithinLimits(s.q, -margin)) continue;
      ++usable;
      EXPECT_LE(chosen_score, score(s.q) + 1e-12) << records[i].name << " " << ToString(s.branch);
    }
    EXPECT_GE(usable, 1);
  }
}

TEST(CostModel, HonoursAFixedPosture) {
  Scene scene = PaperScene();
  scene.robots[1].posture.automatic = false;
  scene.robots[1].posture.branch = IkBranch::FromIndex(1);  // front/up/flip
  const CostModel model(scene);
  std::vector<TrajectoryRecord> records;
  const CostBreakdown b = model.Evaluate(Unpack(scene, FeasiblePoint().data()), &records);
  int checked = 0;
  for (const TrajectoryRecord& t : records) {
    for (const PoseRecord& p : t.poses) {
      if (p.robot == 1 && p.reachable) {
        EXPECT_EQ(p.branch.index(), 1);
        ++checked;
      }
    }
  }
  if (!b.feasible) {
    EXPECT_THAT(b.infeasible_reason, HasSubstr("with the fixed posture"));
  }
  EXPECT_TRUE(checked > 0 || !b.feasible);
}

TEST(CostModel, IsAPureFunctionOfTheVariables) {
  const CostModel model(PaperScene());
  auto a = model.MakeWorkspace(), b = model.MakeWorkspace();
  const std::vector<double> x1 = FeasiblePoint();
  std::vector<double> x2 = x1;
  x2[0] += 0.05, x2[5] += 0.4;
  const double Q1 = model.Evaluate(x1.data(), a.get());
  model.Evaluate(x2.data(), a.get());
  model.Evaluate(std::vector<double>{5, 5, 5, 5, 0, 0}.data(), a.get());
  EXPECT_EQ(model.Evaluate(x1.data(), a.get()), Q1);  // bit for bit
  EXPECT_EQ(model.Evaluate(x1.data(), b.get()), Q1);
  const CostModel other(PaperScene());
  auto c = other.MakeWorkspace();
  EXPECT_EQ(other.Evaluate(x1.data(), c.get()), Q1);
}

TEST(CostModel, DoesNotAllocateAfterWarmUp) {
  const CostModel model(PaperScene());
  auto ws = model.MakeWorkspace();
  std::vector<double> x = FeasiblePoint();
  const std::vector<double> infeasible = {3, 3, 3, 3, 0, 0};
  model.Evaluate(x.data(), ws.get());
  model.Evaluate(infeasible.data(), ws.get());
  const long before = g_allocations.load();
  for (int i = 0; i < 20; ++i) {
    x[0] += 1e-4;
    model.Evaluate(x.data(), ws.get());
    model.Evaluate(infeasible.data(), ws.get());
  }
  EXPECT_EQ(g_allocations.load(), before);
}

TEST(CostModel, SamplesTheInsertionWhenAsked) {
  Scene scene = PaperScene();
  scene.options.insertion_samples = 3;
  const CostModel model(scene);
  EXPECT_EQ(model.num_poses(), 10 + 10 * 5);
  std::vector<TrajectoryRecord> records;
  model.Evaluate(Unpack(scene, FeasiblePoint().data()), &records);
  ASSERT_EQ(records[0].poses.size(), 6u);
  EXPECT_DOUBLE_EQ(records[0].poses[2].s, 0.25);
  EXPECT_DOUBLE_EQ(records[0].poses[5].s, 1.0);
}

TEST(CostModel, KeepsTheWristCentreFixedInTheToolFrame) {
  const Scene& scene = PaperScene();
  const CostModel model(scene);
  std::mt19937 rng{42};
  for (int r = 0; r < 2; ++r) {
    const Robot& robot = *scene.robots[r].robot;
    for (int trial = 0; trial < 10; ++trial) {
      KinematicState state;
      ForwardKinematics(robot, testing::RandomJoints(robot, rng), &state);
      EXPECT_NEAR((state.X_BT.inverse() * state.p_BJ[4] - model.p_TJ5(r)).norm(), 0.0, 1e-12);
    }
  }
  // The guide tube is mounted across the flange: its wrist centre is off the trajectory axis.
  EXPECT_GT(model.p_TJ5(0).head<2>().norm(), 0.1);
}

// CannotReach may only flag bases from which no roll reaches every trajectory: every Q there,
// at every roll of that robot, is infeasible. It must also flag most of what is out of reach,
// or the hops would score those cells in full.
TEST(CostModel, CannotReachOnlyWhereNoRollReachesEveryTrajectory) {
  // Each scene with a feasible placement of its bases (FeasiblePoint(); the KR6 + UR5 plan's,
  // rounded).
  const std::vector<std::pair<std::string, std::array<double, 4>>> cases = {
      {testing::SourcePath("tests/planner/data/dual_kr6_per_robot.yaml"),
       {-0.25, -0.70, -0.19, 0.67}},
      {testing::DataPath("scenes/phantom_kr6_ur5.yaml"), {-0.41, -0.48, -0.09, 0.73}}};
  for (const auto& [path, bases] : cases) {
    SCOPED_TRACE(path);
    const Scene scene = LoadScene(path);
    const CostModel model(scene);
    auto ws = model.MakeWorkspace();
    const int n = model.num_robots();
    const int rolls_per_robot = (model.num_variables() - 2 * n) / n;
    std::mt19937 rng{7};
    std::uniform_real_distribution<double> on_floor(-1.6, 1.6);
    for (int r = 0; r < n; ++r) {
      int flagged = 0, infeasible_everywhere = 0;
      for (int trial = 0; trial < 120; ++trial) {
        std::vector<double> x(model.num_variables(), 0.0);
        std::copy(bases.begin(), bases.end(), x.begin());
        x[2 * r] = on_floor(rng), x[2 * r + 1] = on_floor(rng);
        const bool cannot = model.CannotReach(x.data(), r);
        bool all_infeasible = true;
        for (int k = 0; k < 36; ++k) {
          for (int j = 0; j < rolls_per_robot; ++j) {
            x[2 * n + r * rolls_per_robot + j] = -kPi + 2.0 * kPi * k / 36;
          }
          all_infeasible =
              all_infeasible && model.Evaluate(x.data(), ws.get()) >= model.infeasible_offset();
        }
        if (cannot) {
          EXPECT_TRUE(all_infeasible) << "base " << x[2 * r] << ", " << x[2 * r + 1];
        }
        flagged += cannot;
        infeasible_everywhere += all_infeasible;
      }
      // Most of the 3.2 m box is beyond a 0.9 m arm's reach of the phantom; not all of it.
      EXPECT_GT(flagged, 60) << "robot " << r;
      EXPECT_LT(flagged, 110) << "robot " << r;
      EXPECT_GE(infeasible_everywhere, flagged) << "robot " << r;
    }
    std::vector<double> x(model.num_variables(), 0.0);
    std::copy(bases.begin(), bases.end(), x.begin());
    for (int r = 0; r < n; ++r) EXPECT_FALSE(model.CannotReach(x.data(), r)) << "robot " << r;
  }
}

// ShortfallEverywhere names a trajectory no base of the floor region reaches: CannotReach then
// holds at every base of the region, and the shortfall is a lower bound of each one's. It names
// none of a shipped scene's, which all have placements.
TEST(CostModel, ShortfallEverywhereOnlyWhereNoBaseOfTheRegionReaches) {
  Scene scene = LoadScene(testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  {
    const CostModel model(scene);
    for (int r = 0; r < model.num_robots(); ++r) {
      for (int i = 0; i < static_cast<int>(scene.trajectories.size()); ++i) {
        EXPECT_EQ(model.ShortfallEverywhere(r, i), 0.0) << scene.trajectories[i].name;
      }
    }
  }
  // A trajectory 2.5 m out along the patient's x: beyond both arms from their floor regions.
  scene.trajectories.push_back({"FAR", Vector3(2.5, 0.0, 0.5), Vector3(2.5, 0.0, 0.45)});
  const CostModel model(scene);
  const int far = static_cast<int>(scene.trajectories.size()) - 1;
  std::mt19937 rng{3};
  for (int r = 0; r < model.num_robots(); ++r) {
    const double shortfall = model.ShortfallEverywhere(r, far);
    EXPECT_GT(shortfall, 0.5) << "robot " << r;
    EXPECT_EQ(model.ShortfallEverywhere(r, 0), 0.0);
    const Bounds& b = scene.RobotBounds(r);
    std::uniform_real_distribution<double> x(b.x_min, b.x_max), y(b.y_min, b.y_max);
    for (int trial = 0; trial < 50; ++trial) {
      std::vector<double> v(model.num_variables(), 0.0);
      for (int k = 0; k < model.num_robots(); ++k) {
        const Bounds& bk = scene.RobotBounds(k);
        v[2 * k] = 0.5 * (bk.x_min + bk.x_max), v[2 * k + 1] = 0.5 * (bk.y_min + bk.y_max);
      }
      v[2 * r] = x(rng), v[2 * r + 1] = y(rng);
      EXPECT_TRUE(model.CannotReach(v.data(), r)) << "base " << v[2 * r] << ", " << v[2 * r + 1];
    }
  }
  // The plan's reason names it first.
  scene.options.starts = 2;
  const PlanResult plan = Plan(scene);
  EXPECT_EQ(plan.status, PlanStatus::kInfeasible);
  EXPECT_THAT(plan.reason, ::testing::StartsWith("trajectory FAR: out of reach of robot 'guide' "
                                                 "from anywhere in its floor region"));
}

class ConstantClearance : public ClearanceTerm {
 public:
  double Penalty(const ClearanceQuery& query, Scratch*) const override {
    calls_ += query.num_poses > 0;
    return 0.5;
  }
  mutable std::atomic<int> calls_{0};
};

TEST(CostModel, AddsTheClearanceTermThroughItsExtensionPoint) {
  Scene scene = PaperScene();
  const double base = [&] {
    const CostModel model(scene);
    auto ws = model.MakeWorkspace();
    return model.Evaluate(FeasiblePoint().data(), ws.get());
  }();
  scene.weights.k_clearance = 2.0;
  auto term = std::make_shared<ConstantClearance>();
  const CostModel model(scene, term);
  auto ws = model.MakeWorkspace();
  EXPECT_NEAR(model.Evaluate(FeasiblePoint().data(), ws.get()), base + 1.0, 1e-12);
  EXPECT_DOUBLE_EQ(model.LastBreakdown(*ws).clearance, 0.5);
  EXPECT_EQ(term->calls_.load(), 1);
  // Infeasible variables do not call it.
  model.Evaluate(std::vector<double>{5, 5, 5, 5, 0, 0}.data(), ws.get());
  EXPECT_EQ(term->calls_.load(), 1);
}

TEST(CostModel, NamesTheTrajectoryAndRobotThatFail) {
  const Scene& scene = PaperScene();
  const CostModel model(scene);
  std::vector<TrajectoryRecord> records;
  // The guide where it works, the instrument far away: out of reach everywhere.
  std::vector<double> x = FeasiblePoint();
  x[3] = 1.2;
  const CostBreakdown b = model.Evaluate(Unpack(scene, x.data()), &records);
  ASSERT_FALSE(b.feasible);
  EXPECT_THAT(b.infeasible_reason, HasSubstr("trajectory T1: robot 'instrument' cannot reach"));
  EXPECT_THAT(b.infeasible_reason, HasSubstr("beyond its reach"));
  EXPECT_FALSE(records[0].reachable);
  EXPECT_THAT(records[0].failure, HasSubstr("robot 'instrument'"));
}

// `roboplace evaluate` of a plan's own placement must report the plan's Q, the clearance term
// included when the scene weights it (the shipped default does).
TEST(EvaluateScenePlacement, ReproducesThePlansCostWithTheClearanceTerm) {
  const Scene scene = LoadScene(testing::DataPath("scenes/phantom_dual_kr6.yaml"));
  ASSERT_GT(scene.weights.k_clearance, 0.0);
  const PlanResult plan = Plan(scene);
  const PlanResult evaluation = EvaluateScenePlacement(scene, plan.placement);
  EXPECT_EQ(evaluation.status, plan.status);
  EXPECT_NEAR(evaluation.cost.clearance, plan.cost.clearance, 1e-12);
  EXPECT_NEAR(evaluation.cost.Q, plan.cost.Q, 1e-12 * plan.cost.Q);
}

TEST(EvaluateScenePlacement, ReportsAWhatIf) {
  const Scene& scene = PaperScene();
  const PlanResult result = EvaluateScenePlacement(scene, Unpack(scene, FeasiblePoint().data()));
  EXPECT_EQ(result.status, PlanStatus::kFeasible);
  EXPECT_EQ(result.trajectories.size(), 10u);
  EXPECT_GT(result.trajectories[0].j5_distance, 0.05);
  EXPECT_EQ(result.solver.name, "evaluate");
}

}  // namespace
}  // namespace roboplace::planner
