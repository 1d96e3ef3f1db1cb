// Tests of the plan report: a golden file, escaping, the Content-Security-Policy, no NaN or
// infinity in the output, size, missing optional data, bad input, and a headless Chromium
// render when Chromium is installed.
//
// The fixture is built in code: two KR6 R900 sixx arms (the vendor's kinematics, simple capsule
// and cylinder collision shapes of our own) around a phantom head, poses solved here by damped
// least squares, criteria computed from them, and hand-written verification, convergence and
// dexterity data.
//
// Golden file: tests/report/golden/plan_report.html. After an intended change of the report,
// regenerate it with
//   ROBOPLACE_UPDATE_GOLDEN=1 ./roboplace_report_tests --gtest_filter='PlanReport.MatchesGolden*'
// and review the diff (open the file in a browser) before committing it.
// ROBOPLACE_REPORT_SCREENSHOT=/path/shot.png keeps the Chromium screenshot, and
// ROBOPLACE_REPORT_KEEP=/some/folder keeps the page drawn with the vendor meshes.
#include "roboplace/report/report.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <regex>
#include <string>
#include <vector>

#include "roboplace/core/conditioning.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/urdf_loader.h"
#include "roboplace/planner/placement.h"
#include "test_support.h"

namespace roboplace::report {
namespace {

namespace fs = std::filesystem;
using planner::PlanResult;
using planner::PoseRecord;
using planner::Scene;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

PlacedShape Placed(Shape shape, const Vector3& xyz, const Vector3& rpy_deg = Vector3::Zero()) {
  return {std::move(shape), MakePose(xyz, rpy_deg * kPi / 180.0)};
}
Shape Box(double x, double y, double z) {
  Shape s;
  s.kind = ShapeKind::kBox;
  s.size = {x, y, z};
  return s;
}
Shape Cylinder(double radius, double length) {
  Shape s;
  s.kind = ShapeKind::kCylinder;
  s.radius = radius;
  s.length = length;
  return s;
}
Shape Capsule(double radius, double length) {
  Shape s = Cylinder(radius, length);
  s.kind = ShapeKind::kCapsule;
  return s;
}
Shape Sphere(double radius) {
  Shape s;
  s.kind = ShapeKind::kSphere;
  s.radius = radius;
  return s;
}

Tool GuideTube() {
  Tool tool;
  tool.name = "guide tube";
  // The tube stands off the flange axis, so that the roll moves joint 5 (paper, Fig. 1).
  tool.X_FT = MakePose({0.06, 0, 0.15}, Vector3::Zero());
  tool.geometry = {Placed(Box(0.10, 0.05, 0.04), {0.03, 0, 0.02}),
                   Placed(Cylinder(0.012, 0.11), {0.06, 0, 0.095})};
  return tool;
}

Tool Drill() {
  Tool tool;
  tool.name = "drill";
  tool.X_FT = MakePose({-0.04, 0, 0.26}, Vector3::Zero());
  tool.geometry = {Placed(Box(0.08, 0.05, 0.03), {-0.02, 0, 0.015}),
                   Placed(Cylinder(0.03, 0.10), {-0.04, 0, 0.08}),
                   Placed(Cylinder(0.0025, 0.13), {-0.04, 0, 0.195})};
  return tool;
}

// KR6 R900 sixx chain as in the vendor URDF (its published kinematics), with primitive shapes.
std::shared_ptr<const Robot> MakeKr6(const std::string& name, Tool tool) {
  const double d = kPi / 180.0;
  const Vector3 offsets[6] = {{0, 0, 0.400}, {0.025, 0, 0}, {0.455, 0, 0},
                              {0, 0, 0.035}, {0.420, 0, 0}, {0.080, 0, 0}};
  const Vector3 axes[6] = {{0, 0, -1}, {0, 1, 0}, {0, 1, 0}, {-1, 0, 0}, {0, 1, 0}, {-1, 0, 0}};
  const double lower[6] = {-170, -190, -120, -185, -120, -350};
  const double upper[6] = {170, 45, 156, 185, 120, 350};
  std::array<ChainJoint, kNumJoints> joints;
  for (int k = 0; k < kNumJoints; ++k) {
    joints[k].name = "joint_a" + std::to_string(k + 1);
    joints[k].X_PJ = MakePose(offsets[k], Vector3::Zero());
    joints[k].axis = axes[k];
    joints[k].limits = {lower[k] * d, upper[k] * d, DegToRad(300)};
  }
  std::vector<ChainLink> links = {
      {"base_link", 0, Isometry3::Identity(), {Placed(Box(0.30, 0.25, 0.18), {-0.03, 0, 0.09})}},
      {"link_1", 1, Isometry3::Identity(), {Placed(Cylinder(0.10, 0.20), {0, 0, -0.10})}},
      {"link_2",
       2,
       Isometry3::Identity(),
       {Placed(Capsule(0.065, 0.455), {0.2275, 0, 0}, {0, 90, 0})}},
      {"link_3", 3, Isometry3::Identity(), {Placed(Cylinder(0.07, 0.16), {0, 0, 0}, {90, 0, 0})}},
      {"link_4", 4, Isometry3::Identity(), {Placed(Capsule(0.05, 0.30), {0.20, 0, 0}, {0, 90, 0})}},
      {"link_5", 5, Isometry3::Identity(), {Placed(Cylinder(0.045, 0.11), {0, 0, 0}, {90, 0, 0})}},
      {"link_6",
       6,
       Isometry3::Identity(),
       {Placed(Cylinder(0.035, 0.02), {-0.01, 0, 0}, {0, 90, 0})}},
  };
  const Isometry3 X_L6F = MakePose(Vector3::Zero(), {0, kPi / 2, 0});
  return std::make_shared<const Robot>(name, "base_link", "tool0", joints, X_L6F, links,
                                       std::move(tool), "kr6r900sixx (test fixture)");
}

// Damped least squares on the TCP pose from a grid of seeds; the first solution inside the
// limits (each joint shifted by 2 pi when that brings it inside).
bool SolveIk(const Robot& robot, const Isometry3& X_BT, JointVector* q_out) {
  const double d = kPi / 180.0;
  for (const double q1 : {0.0, -40.0, 40.0, -80.0, 80.0}) {
    for (const double q5 : {50.0, -50.0}) {
      for (const double q23 : {0.0, 1.0}) {
        JointVector q;
        q << q1 * d, (q23 == 0.0 ? -80 : -50) * d, (q23 == 0.0 ? 100 : 40) * d, 0, q5 * d, 0;
        KinematicState state;
        double err = kInf;
        for (int it = 0; it < 600; ++it) {
          ForwardKinematics(robot, q, &state);
          Eigen::Matrix<double, 6, 1> e;
          e.head<3>() = X_BT.translation() - state.X_BT.translation();
          Vector3 w = Vector3::Zero();
          for (int c = 0; c < 3; ++c) w += state.X_BT.linear().col(c).cross(X_BT.linear().col(c));
          e.tail<3>() = 0.5 * w;
          err = e.norm();
          if (err < 1e-12) break;
          const Jacobian J = TcpJacobian(state);
          const Jacobian A = J * J.transpose() + 1e-6 * Jacobian::Identity();
          JointVector dq = J.transpose() * A.ldlt().solve(e);
          const double n = dq.norm();
          if (n > 0.2) dq *= 0.2 / n;
          q += dq;
        }
        if (err > 1e-9) continue;
        for (int k = 0; k < kNumJoints; ++k) {
          const JointLimits& lim = robot.joint(k).limits;
          q[k] = WrapToPi(q[k]);
          if (q[k] < lim.lower) q[k] += 2 * kPi;
          if (q[k] > lim.upper) q[k] -= 2 * kPi;
        }
        if (robot.WithinLimits(q)) {
          *q_out = q;
          return true;
        }
      }
    }
  }
  return false;
}

// Joint-limit term of one or more poses: mean + population std of k (paper eq. 3-4).
double Phi(const Robot& robot, const std::vector<JointVector>& qs) {
  std::vector<double> k;
  for (const JointVector& q : qs) {
    for (int j = 0; j < kNumJoints; ++j) {
      const JointLimits& lim = robot.joint(j).limits;
      const double mid = 0.5 * (lim.lower + lim.upper), half = 0.5 * (lim.upper - lim.lower);
      k.push_back(std::pow((q[j] - mid) / half, 2));
    }
  }
  double mean = 0.0, var = 0.0;
  for (const double v : k) mean += v;
  mean /= k.size();
  for (const double v : k) var += (v - mean) * (v - mean);
  return mean + std::sqrt(var / k.size());
}

double MinJointMargin(const Robot& robot, const JointVector& q) {
  double m = kInf;
  for (int j = 0; j < kNumJoints; ++j) {
    m = std::min({m, q[j] - robot.joint(j).limits.lower, robot.joint(j).limits.upper - q[j]});
  }
  return m;
}

TriangleMesh LampMesh() {
  TriangleMesh mesh;
  mesh.source = "lamp (octahedron)";
  mesh.vertices = {{0.18, 0, 0},  {-0.18, 0, 0}, {0, 0.18, 0},
                   {0, -0.18, 0}, {0, 0, 0.08},  {0, 0, -0.08}};
  mesh.triangles = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                    {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return mesh;
}

Scene MakeScene(int num_trajectories) {
  Scene scene;
  scene.name = "Phantom A, dual arm (test fixture)";
  scene.source = "scenes/phantom_fixture.yaml";
  planner::SceneRobot guide;
  guide.name = "guide";
  guide.urdf_path = "robots/kuka_kr6r900sixx.urdf";
  guide.tool_path = "tools/guide_tube.yaml";
  guide.role = planner::RobotRole::kGuide;
  guide.base_z = 0.70;
  guide.base_yaw = DegToRad(40);
  guide.robot = MakeKr6("kr6r900sixx", GuideTube());
  guide.characteristic_length = 0.512;
  planner::SceneRobot instrument = guide;
  instrument.name = "instrument";
  instrument.tool_path = "tools/drill.yaml";
  instrument.role = planner::RobotRole::kInsert;
  instrument.base_yaw = DegToRad(-40);
  instrument.robot = MakeKr6("kr6r900sixx", Drill());
  instrument.characteristic_length = 0.547;
  scene.robots = {guide, instrument};
  scene.X_WP = MakePose({0, 0, 1.10}, {0, 0, DegToRad(15)});

  // Entries on the upper back of a 90 mm phantom, targets inside it.
  const Vector3 directions[10] = {
      {-0.3, -0.2, 1.0}, {-0.5, 0.3, 0.8},  {-0.2, 0.5, 0.9}, {-0.7, -0.4, 0.6}, {-0.1, 0.0, 1.0},
      {-0.6, 0.1, 0.8},  {-0.4, -0.5, 0.8}, {-0.3, 0.6, 0.7}, {-0.8, 0.0, 0.6},  {-0.2, -0.3, 0.9}};
  const double depths[10] = {0.035, 0.060, 0.080, 0.045, 0.110, 0.025, 0.070, 0.050, 0.040, 0.095};
  for (int i = 0; i < num_trajectories; ++i) {
    const Vector3 u = directions[i % 10].normalized();
    planner::Trajectory t;
    t.name = "T" + std::to_string(i + 1);
    t.p_PE = 0.09 * u;
    t.p_PG = t.p_PE - depths[i % 10] * u + Vector3(0.004, -0.003, 0.0);
    scene.trajectories.push_back(t);
  }
  scene.weights = {0.1, 0.6, 0.3, 0.0, 0.02};
  scene.bounds = {-1.2, 0.6, -1.1, 1.1};

  planner::EnvironmentObject head{"head", Placed(Sphere(0.09), {0, 0, 1.10})};
  planner::EnvironmentObject table{"table", Placed(Box(1.9, 0.55, 0.06), {1.05, 0, 0.97})};
  planner::EnvironmentObject frame{"head frame", Placed(Cylinder(0.13, 0.03), {0, 0, 0.995})};
  Shape lamp_shape;
  lamp_shape.kind = ShapeKind::kMesh;
  lamp_shape.mesh = std::make_shared<const TriangleMesh>(LampMesh());
  planner::EnvironmentObject lamp{"lamp", Placed(lamp_shape, {0.6, 0.7, 1.75}, {0, 0, 20})};
  scene.environment = {head, table, frame, lamp};
  scene.allowed_contacts = {
      {"guide/tool", "head"}, {"instrument/tool", "head"}, {"instrument/tool", "guide/tool"}};
  scene.input_checksums = {
      {"scenes/phantom_fixture.yaml",
       "3f1c2a9e0b7d4c5e8f6a1b2c3d4e5f60718293a4b5c6d7e8f90a1b2c3d4e5f60"},
      {"robots/kuka_kr6r900sixx.urdf",
       "a94a8fe5ccb19ba61c4c0873d391e987982fbbd3a94a8fe5ccb19ba61c4c0873"},
      {"tools/guide_tube.yaml", "0c1d2e3f405162738495a6b7c8d9eafb0c1d2e3f405162738495a6b7c8d9eafb"},
      {"tools/drill.yaml", "ffeeddccbbaa99887766554433221100ffeeddccbbaa99887766554433221100"}};
  return scene;
}

// A plan for the fixture: the placement, every pose solved, the criteria computed from them,
// and verification, convergence and robustness records written by hand.
PlanResult MakePlan(const Scene& scene) {
  PlanResult plan;
  plan.status = planner::PlanStatus::kFeasible;
  plan.placement.base_xy = {{-0.50, -0.40}, {-0.48, 0.42}};
  plan.placement.roll = {{DegToRad(-60)}, {DegToRad(50)}};
  const int n = static_cast<int>(scene.trajectories.size());
  std::vector<std::vector<double>> conds(2);
  std::vector<std::vector<JointVector>> qs(2);
  double e_sum = 0.0;
  planner::VerificationResult verification;
  for (int i = 0; i < n; ++i) {
    const planner::Trajectory& t = scene.trajectories[i];
    const Vector3 p_WE = scene.X_WP * t.p_PE, p_WG = scene.X_WP * t.p_PG;
    const Vector3 d_W = (p_WG - p_WE).normalized();
    planner::TrajectoryRecord record;
    record.name = t.name;
    record.reachable = true;
    planner::TrajectoryCheck check;
    check.name = t.name;
    check.ok = true;
    Vector3 j5[2];
    for (int r = 0; r < 2; ++r) {
      const Robot& robot = *scene.robots[r].robot;
      const Isometry3 X_WB = planner::BasePose(scene, plan.placement, r);
      std::vector<double> samples = {0.0};
      if (scene.robots[r].role == planner::RobotRole::kInsert) {
        if (i == 1) samples.push_back(0.5);
        samples.push_back(1.0);
      }
      for (const double s : samples) {
        const Vector3 p_WQ = p_WE + s * (p_WG - p_WE);
        const Isometry3 X_WT =
            planner::ToolPose(p_WQ, d_W, X_WB.translation(), plan.placement.RollAt(r, i));
        PoseRecord pose;
        pose.robot = r;
        pose.at_entry = s == 0.0;
        pose.s = s;
        pose.reachable = SolveIk(robot, X_WB.inverse() * X_WT, &pose.q);
        EXPECT_TRUE(pose.reachable) << t.name << " robot " << r << " s " << s;
        pose.branch = IkBranch{true, true, pose.q[4] < 0.0};
        KinematicState state;
        ForwardKinematics(robot, pose.q, &state);
        pose.condition_number = ConditionNumber(
            NormalizedJacobian(TcpJacobian(state), scene.robots[r].characteristic_length));
        pose.phi = Phi(robot, {pose.q});
        pose.p_WJ5 = X_WB * state.p_BJ[4];
        if (s == 0.0) j5[r] = pose.p_WJ5;
        conds[r].push_back(pose.condition_number);
        qs[r].push_back(pose.q);
        check.worst_condition_number =
            std::max(check.worst_condition_number, pose.condition_number);
        const double margin = MinJointMargin(robot, pose.q);
        check.min_joint_margin =
            record.poses.empty() ? margin : std::min(check.min_joint_margin, margin);
        record.poses.push_back(pose);
      }
    }
    record.j5_distance = (j5[0] - j5[1]).norm();
    e_sum += 1.0 / record.j5_distance;
    plan.trajectories.push_back(record);

    // Clearance along the insertion, one sample per millimetre.
    const double length = (p_WG - p_WE).norm();
    const int steps = std::max(1, static_cast<int>(std::ceil(length / 0.001)));
    check.min_clearance.distance = kInf;
    for (int k = 0; k <= steps; ++k) {
      const double s = static_cast<double>(k) / steps;
      const double c =
          0.012 + 0.001 * (i % 7) + 0.030 * (1.0 - s) * (1.0 - s) + 0.003 * std::sin(9.0 * s + i);
      check.clearance_profile.emplace_back(s, c);
      if (c < check.min_clearance.distance) check.min_clearance = {c, "", "", s};
    }
    check.min_clearance.body_a = i % 2 == 0 ? "guide/link_5" : "instrument/link_4";
    check.min_clearance.body_b = i % 2 == 0 ? "instrument/link_5" : "table";
    check.j5_distance = record.j5_distance * 0.98;
    verification.trajectories.push_back(check);
  }
  for (int r = 0; r < 2; ++r) {
    double c = 0.0;
    for (const double v : conds[r]) c += v;
    plan.cost.c.push_back(c / conds[r].size());
    plan.cost.phi.push_back(Phi(*scene.robots[r].robot, qs[r]));
  }
  plan.cost.e = e_sum / n;
  plan.cost.Q = scene.weights.k1 * (plan.cost.c[0] + plan.cost.c[1]) +
                scene.weights.k2 * (plan.cost.phi[0] + plan.cost.phi[1]) +
                scene.weights.k3 * plan.cost.e;
  plan.cost.feasible = true;

  verification.execution_rate = 1.0;
  verification.min_clearance = verification.trajectories[0].min_clearance;
  for (const auto& check : verification.trajectories) {
    if (check.min_clearance.distance < verification.min_clearance.distance) {
      verification.min_clearance = check.min_clearance;
    }
  }
  planner::RobustnessResult robustness;
  robustness.samples = 32;
  robustness.executable_fraction = 29.0 / 32.0;
  robustness.worst_min_clearance = 0.0031;
  robustness.translation = 0.002;
  robustness.rotation = DegToRad(2.0);
  robustness.worst_failure = "T3: clearance 3.1 mm < 5.0 mm between instrument/link_4 and table";
  verification.robustness = robustness;
  plan.verification = verification;

  plan.solver.name = "auto (CGAL starts + Nelder-Mead)";
  plan.solver.starts = 8;
  plan.solver.evaluations = 1843;
  plan.solver.seconds = 0.217;
  // Best-so-far: infeasible starts first (large penalty), then the descent to Q.
  plan.solver.history = {{1, 1250.0}, {4, 830.5}, {9, 102.0}, {17, 6.4}};
  for (int k = 0; k < 24; ++k) {
    const int evaluation = 30 + k * k * 3;
    plan.solver.history.emplace_back(evaluation, plan.cost.Q + 3.0 * std::exp(-0.35 * k));
  }
  plan.solver.history.emplace_back(1700, plan.cost.Q);
  return plan;
}

std::vector<Heatmap> MakeHeatmaps(const Scene& scene, const PlanResult& plan, int cells) {
  std::vector<Heatmap> maps;
  const Vector3 p_WP = scene.X_WP.translation();
  for (int r = 0; r < 2; ++r) {
    Heatmap map;
    map.title = "Q with the other robot held";
    map.robot = r;
    map.chosen = plan.placement.base_xy[r];
    map.nx = map.ny = cells;
    map.dx = map.dy = 0.9 / (cells - 1);
    map.x0 = map.chosen.x() - 0.45;
    map.y0 = map.chosen.y() - 0.45;
    for (int iy = 0; iy < map.ny; ++iy) {
      for (int ix = 0; ix < map.nx; ++ix) {
        const Vector2 p(map.x0 + ix * map.dx, map.y0 + iy * map.dy);
        const double rho = std::hypot(p.x() - p_WP.x(), p.y() - p_WP.y());
        const double v = plan.cost.Q + 2.5 * (p - map.chosen).squaredNorm() +
                         0.05 * std::sin(8.0 * p.x()) * std::cos(6.0 * p.y());
        map.values.push_back(rho < 0.42 || rho > 1.02 ? kNaN : v);
      }
    }
    maps.push_back(std::move(map));
  }
  return maps;
}

std::vector<std::vector<std::vector<Vector2>>> MakeRegions(const Scene& scene) {
  std::vector<std::vector<std::vector<Vector2>>> regions(2);
  const Vector3 p_WP = scene.X_WP.translation();
  for (int r = 0; r < 2; ++r) {
    const double centre = r == 0 ? DegToRad(-140) : DegToRad(140);
    std::vector<Vector2> polygon;
    for (int k = 0; k <= 8; ++k) {
      const double a = centre - 0.5 + k / 8.0;
      polygon.emplace_back(p_WP.x() + 0.95 * std::cos(a), p_WP.y() + 0.95 * std::sin(a));
    }
    for (int k = 8; k >= 0; --k) {
      const double a = centre - 0.5 + k / 8.0;
      polygon.emplace_back(p_WP.x() + 0.50 * std::cos(a), p_WP.y() + 0.50 * std::sin(a));
    }
    regions[r].push_back(polygon);
  }
  return regions;
}

struct Fixture {
  Scene scene;
  PlanResult plan;
  ReportInput input;
};

std::unique_ptr<Fixture> MakeFixture(int num_trajectories = 4, int cells = 31) {
  auto f = std::make_unique<Fixture>();
  f->scene = MakeScene(num_trajectories);
  f->plan = MakePlan(f->scene);
  f->input.scene = &f->scene;
  f->input.plan = &f->plan;
  f->input.workspace_regions = MakeRegions(f->scene);
  f->input.dexterity = MakeHeatmaps(f->scene, f->plan, cells);
  f->input.version = "0.1.0";
  f->input.generated_by = "roboplace plan scenes/phantom_fixture.yaml --report plan.html";
  return f;
}

// True when the text contains "nan" or "inf"/"infinity" as a word (any case).
bool HasNonFiniteWord(const std::string& html) {
  static const std::regex pattern("(^|[^A-Za-z])(nan|inf|infinity)([^A-Za-z]|$)",
                                  std::regex::icase);
  return std::regex_search(html, pattern);
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

TEST(PlanReport, MatchesGoldenFileByteForByte) {
  const auto f = MakeFixture();
  const std::string html = RenderPlanReport(f->input);
  const std::string golden = testing::SourcePath("tests/report/golden/plan_report.html");
  const char* update = std::getenv("ROBOPLACE_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    fs::create_directories(fs::path(golden).parent_path());
    testing::WriteFile(golden, html);
    GTEST_SKIP() << "golden file rewritten: " << golden;
  }
  ASSERT_TRUE(fs::exists(golden)) << "missing " << golden
                                  << "; create it with ROBOPLACE_UPDATE_GOLDEN=1";
  const std::string expected = testing::ReadFile(golden);
  if (html != expected) {
    size_t k = 0;
    while (k < html.size() && k < expected.size() && html[k] == expected[k]) ++k;
    FAIL() << "report differs from " << golden << " at byte " << k << ": got \""
           << html.substr(k, 80) << "\", expected \"" << expected.substr(k, 80)
           << "\". If the change is intended, rerun with ROBOPLACE_UPDATE_GOLDEN=1.";
  }
}

TEST(PlanReport, IsDeterministic) {
  const auto a = MakeFixture();
  const auto b = MakeFixture();
  EXPECT_EQ(RenderPlanReport(a->input), RenderPlanReport(b->input));
  EXPECT_EQ(RenderPlanReport(a->input), RenderPlanReport(a->input));
}

TEST(PlanReport, ContainsEverySection) {
  const auto f = MakeFixture();
  const std::string html = RenderPlanReport(f->input);
  for (const char* id : {"summary", "top-view", "trajectories", "convergence", "clearance",
                         "dexterity", "robustness", "traceability"}) {
    EXPECT_NE(html.find(std::string("<section id=\"") + id + "\""), std::string::npos) << id;
  }
  for (const auto& t : f->scene.trajectories) {
    EXPECT_NE(html.find("<h3>" + t.name + " "), std::string::npos) << t.name;
  }
  EXPECT_EQ(html.find("Not computed"), std::string::npos);
  // Numbers a reader compares with the plan JSON.
  char q_text[32];
  std::snprintf(q_text, sizeof q_text, "%.4f", f->plan.cost.Q);
  EXPECT_NE(html.find(q_text), std::string::npos) << q_text;
  EXPECT_NE(html.find(f->scene.input_checksums.begin()->second), std::string::npos);
  EXPECT_NE(html.find("29 of 32"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,iVBORw0KGgo"), std::string::npos);
}

TEST(PlanReport, EscapesEveryUserString) {
  auto f = MakeFixture(2, 11);
  f->scene.name = "<script>alert(1)</script>";
  f->scene.robots[0].name = "\"><img src=x onerror=alert(2)>";
  f->scene.trajectories[0].name = "T&1 <b>bold</b>";
  f->plan.trajectories[0].name = f->scene.trajectories[0].name;
  f->plan.verification->trajectories[0].name = f->scene.trajectories[0].name;
  f->plan.verification->trajectories[0].min_clearance.body_a = "<svg onload=alert(3)>";
  f->scene.environment[0].name = "</text><script>alert(4)</script>";
  f->scene.input_checksums["<iframe src=//evil>"] = "<b>";
  f->input.generated_by = "roboplace plan '<script>' \"x\"";
  f->input.version = "<i>1</i>";
  f->input.dexterity[0].title = "<style>body{display:none}</style>";
  const std::string html = RenderPlanReport(f->input);
  const std::string lower = Lower(html);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_EQ(lower.find("<script"), std::string::npos);
  EXPECT_EQ(lower.find("<img"), std::string::npos);
  EXPECT_EQ(lower.find("<iframe"), std::string::npos);
  EXPECT_EQ(lower.find("<svg onload"), std::string::npos);
  EXPECT_EQ(lower.find("<i>1</i>"), std::string::npos);
  EXPECT_EQ(lower.find("<b>bold"), std::string::npos);
  // Only the page's own <style> element.
  size_t styles = 0;
  for (size_t k = lower.find("<style"); k != std::string::npos; k = lower.find("<style", k + 1)) {
    ++styles;
  }
  EXPECT_EQ(styles, 1u);
  EXPECT_NE(html.find("T&amp;1 &lt;b&gt;bold&lt;/b&gt;"), std::string::npos);
}

TEST(PlanReport, HtmlEscapeHandlesSpecialCharacters) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
  EXPECT_EQ(HtmlEscape(std::string("x\0y", 3)), "x&#xFFFD;y");
  EXPECT_EQ(HtmlEscape("tab\tnew\nline µ°"), "tab\tnew\nline µ°");
}

TEST(PlanReport, CarriesAContentSecurityPolicyAndNoExternalReferences) {
  const auto f = MakeFixture();
  const std::string html = RenderPlanReport(f->input);
  EXPECT_NE(html.find("<meta http-equiv=\"Content-Security-Policy\" content=\"default-src "
                      "'none'; style-src 'unsafe-inline'; img-src data:\">"),
            std::string::npos);
  // The CSP must come before anything that could load.
  EXPECT_LT(html.find("Content-Security-Policy"), html.find("<style>"));
  std::string stripped = html;
  const std::string xmlns = "xmlns=\"http://www.w3.org/2000/svg\"";
  for (size_t k = stripped.find(xmlns); k != std::string::npos; k = stripped.find(xmlns)) {
    stripped.erase(k, xmlns.size());
  }
  const std::string lower = Lower(stripped);
  for (const char* forbidden : {"http:", "https:", "<script", "<link", "<iframe", "@import",
                                " src=", "javascript:", "<object", "<embed"}) {
    EXPECT_EQ(lower.find(forbidden), std::string::npos) << forbidden;
  }
  // url(...) only to ids in the page; href only to anchors and data: images.
  for (size_t k = lower.find("url("); k != std::string::npos; k = lower.find("url(", k + 1)) {
    EXPECT_EQ(lower.substr(k, 5), "url(#") << lower.substr(k, 40);
  }
  for (size_t k = lower.find("href=\""); k != std::string::npos; k = lower.find("href=\"", k + 1)) {
    const std::string target = lower.substr(k + 6, 11);
    EXPECT_TRUE(target.rfind("#", 0) == 0 || target == "data:image/") << target;
  }
}

TEST(PlanReport, NeverPrintsNanOrInfinity) {
  auto f = MakeFixture(3, 9);
  PlanResult& plan = f->plan;
  plan.cost.Q = kNaN;
  plan.cost.c = {kInf, kNaN};
  plan.cost.phi = {kNaN, -kInf};
  plan.cost.e = kInf;
  plan.solver.seconds = kNaN;
  plan.solver.history = {{1, kNaN}, {2, kInf}, {3, 1.0}, {4, kNaN}};
  plan.placement.roll[0][0] = kNaN;
  plan.trajectories[0].j5_distance = kNaN;
  plan.trajectories[0].poses[0].condition_number = kInf;
  plan.trajectories[0].poses[0].phi = kNaN;
  plan.trajectories[0].poses[1].q[2] = kNaN;
  plan.trajectories[1].poses[0].p_WJ5 = Vector3::Constant(kNaN);
  auto& v = *plan.verification;
  v.execution_rate = kNaN;
  v.min_clearance.distance = -kInf;
  v.trajectories[0].clearance_profile = {{0.0, kNaN}, {0.5, kInf}, {1.0, 0.01}};
  v.trajectories[1].clearance_profile = {{kNaN, kNaN}};
  v.trajectories[1].ok = false;
  v.trajectories[1].failure = "collision";
  v.trajectories[1].failure_s = kNaN;
  v.trajectories[2].worst_condition_number = kInf;
  v.trajectories[2].min_joint_margin = kNaN;
  v.robustness->executable_fraction = kNaN;
  v.robustness->worst_min_clearance = kInf;
  for (double& x : f->input.dexterity[0].values) x = kNaN;
  f->input.dexterity[1].values[3] = kInf;
  f->input.dexterity[1].chosen = Vector2(kNaN, kNaN);
  f->input.workspace_regions[0][0][2] = Vector2(kNaN, 0.0);
  f->scene.X_WP.translation().x() = 0.0;
  std::string html;
  ASSERT_NO_THROW(html = RenderPlanReport(f->input));
  EXPECT_FALSE(HasNonFiniteWord(html));

  // Also with the robots placed at a NaN base: nothing drawable, still no NaN text.
  plan.placement.base_xy[1] = Vector2(kNaN, kInf);
  ASSERT_NO_THROW(html = RenderPlanReport(f->input));
  EXPECT_FALSE(HasNonFiniteWord(html));
}

TEST(PlanReport, StaysUnderTwoMegabytesForTenTrajectories) {
  const auto f = MakeFixture(10, 81);
  const std::string html = RenderPlanReport(f->input);
  ::testing::Test::RecordProperty("report_bytes", static_cast<int>(html.size()));
  std::printf("report with 10 trajectories and two 81 x 81 maps: %zu bytes\n", html.size());
  EXPECT_LT(html.size(), 2u * 1024 * 1024);
}

TEST(PlanReport, SaysNotComputedForMissingOptionalData) {
  auto f = MakeFixture(2, 11);
  f->plan.verification.reset();
  f->plan.solver.history.clear();
  f->input.dexterity.clear();
  f->input.workspace_regions.clear();
  f->scene.input_checksums.clear();
  const std::string html = RenderPlanReport(f->input);
  EXPECT_NE(html.find("Not computed: verification was not run"), std::string::npos);
  EXPECT_NE(html.find("Not computed: the solver recorded no convergence history"),
            std::string::npos);
  EXPECT_NE(html.find("Not computed: no dexterity map"), std::string::npos);
  EXPECT_NE(html.find("Not computed: the plan was not re-checked"), std::string::npos);
  EXPECT_NE(html.find("Workspace regions for the initial guesses: not computed"),
            std::string::npos);
  EXPECT_NE(html.find("NOT VERIFIED"), std::string::npos);
}

TEST(PlanReport, ShowsFailuresAndTheInfeasibleReason) {
  auto f = MakeFixture(3, 11);
  f->plan.status = planner::PlanStatus::kInfeasible;
  f->plan.reason = "verification failed: T2 collision";
  auto& check = f->plan.verification->trajectories[1];
  check.ok = false;
  check.failure = "collision";
  check.detail = "instrument/link_4 and table at 0.4 mm";
  check.failure_s = 0.62;
  check.min_clearance = {-0.0004, "instrument/link_4", "table", 0.62};
  f->plan.verification->execution_rate = 2.0 / 3.0;
  auto& pose = f->plan.trajectories[2].poses[0];
  pose.reachable = false;
  const std::string html = RenderPlanReport(f->input);
  EXPECT_NE(html.find("INFEASIBLE"), std::string::npos);
  EXPECT_NE(html.find("verification failed: T2 collision"), std::string::npos);
  EXPECT_NE(html.find("instrument/link_4 and table at 0.4 mm"), std::string::npos);
  EXPECT_NE(html.find("2 of 3 trajectories"), std::string::npos);
  EXPECT_NE(html.find("NO IK SOLUTION"), std::string::npos);
  // The colliding link and the table are outlined.
  EXPECT_NE(html.find("class=\"hit\""), std::string::npos);
  EXPECT_FALSE(HasNonFiniteWord(html));
}

TEST(PlanReport, RendersASingleRobotScene) {
  auto f = MakeFixture(2, 11);
  f->scene.robots.resize(1);
  f->plan.placement.base_xy.resize(1);
  f->plan.placement.roll.resize(1);
  for (auto& t : f->plan.trajectories) {
    std::erase_if(t.poses, [](const PoseRecord& p) { return p.robot != 0; });
  }
  f->plan.cost.c.resize(1);
  f->plan.cost.phi.resize(1);
  f->input.dexterity.resize(1);
  f->input.workspace_regions.resize(1);
  const std::string html = RenderPlanReport(f->input);
  EXPECT_NE(html.find("J5 distance (one robot)"), std::string::npos);
  EXPECT_FALSE(HasNonFiniteWord(html));
}

TEST(PlanReport, RejectsMissingOrInconsistentInput) {
  auto f = MakeFixture(1, 5);
  ReportInput input = f->input;
  input.plan = nullptr;
  EXPECT_THROW(RenderPlanReport(input), std::invalid_argument);
  input = f->input;
  input.scene = nullptr;
  EXPECT_THROW(RenderPlanReport(input), std::invalid_argument);
  f->plan.placement.base_xy.pop_back();
  try {
    RenderPlanReport(f->input);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1 base(s) but the scene"), std::string::npos) << e.what();
  }
  f->plan.placement.base_xy.emplace_back(0.0, 0.0);
  f->input.dexterity[0].values.pop_back();
  EXPECT_THROW(RenderPlanReport(f->input), std::invalid_argument);
}

TEST(PlanReport, ConvertsPlannerDexterityMapsAndFloorRegions) {
  const auto f = MakeFixture(1, 5);
  planner::DexterityMap map;
  map.robot = 1;
  map.nx = 3;
  map.ny = 2;
  map.x_min = -1.0;
  map.x_max = 0.0;
  map.y_min = 0.2;
  map.y_max = 0.6;
  map.value = planner::DexterityValue::kMeanConditionNumber;
  map.values = {1, 2, 3, 4, 5, 6};
  map.feasible = {1, 1, 0, 1, 1, 1};
  const Heatmap heatmap = HeatmapFromDexterityMap(f->scene, f->plan.placement, map);
  EXPECT_EQ(heatmap.robot, 1);
  EXPECT_DOUBLE_EQ(heatmap.x0, -1.0);
  EXPECT_DOUBLE_EQ(heatmap.dx, 0.5);
  EXPECT_DOUBLE_EQ(heatmap.dy, 0.4);
  EXPECT_TRUE(std::isnan(heatmap.values[2]));
  EXPECT_DOUBLE_EQ(heatmap.values[5], 6.0);
  EXPECT_EQ(heatmap.chosen, f->plan.placement.base_xy[1]);
  EXPECT_EQ(heatmap.title, "mean condition number c of instrument");

  planner::FloorRegion region;
  region.robot = 1;
  region.polygon = {{0, 0}, {1, 0}, {0, 1}};
  planner::FloorRegion empty;
  empty.robot = 0;
  const auto regions = WorkspaceRegions(f->scene, {region, empty});
  ASSERT_EQ(regions.size(), 2u);
  EXPECT_TRUE(regions[0].empty());
  ASSERT_EQ(regions[1].size(), 1u);
  EXPECT_EQ(regions[1][0].size(), 3u);
}

// The vendor's KR6 URDF with its collision meshes (../shared/vendor-urdf, skipped when absent):
// mesh links are drawn as the hulls of their projected vertices; the page stays small and quick.
TEST(PlanReport, DrawsVendorCollisionMeshes) {
  const std::string dir = testing::VendorUrdfDir();
  if (dir.empty()) GTEST_SKIP() << "../shared/vendor-urdf not present";
  RobotLoadOptions options;
  options.package_paths = {dir};
  const Robot vendor = LoadRobotFromUrdf(dir + "/kuka_kr6_support/urdf/kr6r900sixx.urdf", options);
  size_t meshes = 0;
  for (const ChainLink& link : vendor.links()) {
    for (const PlacedShape& shape : link.collision) meshes += shape.shape.kind == ShapeKind::kMesh;
  }
  ASSERT_GT(meshes, 0u);
  auto f = MakeFixture(10, 41);
  // Same kinematics as the fixture's arm, so the fixture's joint angles still hold.
  f->scene.robots[0].robot = std::make_shared<const Robot>(vendor.WithTool(GuideTube()));
  f->scene.robots[1].robot = std::make_shared<const Robot>(vendor.WithTool(Drill()));
  const auto start = std::chrono::steady_clock::now();
  const std::string html = RenderPlanReport(f->input);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("report with vendor meshes, 10 trajectories: %zu bytes in %.2f s\n", html.size(),
              seconds);
  EXPECT_LT(html.size(), 2u * 1024 * 1024);
  EXPECT_FALSE(HasNonFiniteWord(html));
  EXPECT_NE(html.find("class=\"r0 lk\""), std::string::npos);
  if (const char* keep = std::getenv("ROBOPLACE_REPORT_KEEP")) {
    testing::WriteFile(std::string(keep) + "/plan_report_vendor_meshes.html", html);
  }
}

// Opens the report in headless Chromium (Debian's package) and checks it renders without
// console errors: a CSP violation logs "Refused to ...", a script error "Uncaught ...".
TEST(PlanReport, RendersInHeadlessChromiumWithoutConsoleErrors) {
  const std::string chromium = "/usr/bin/chromium";
  if (!fs::exists(chromium)) GTEST_SKIP() << chromium << " not installed";
  const auto f = MakeFixture();
  const std::string dir = testing::MakeTempDir();
  const std::string page = dir + "/plan.html", shot = dir + "/shot.png";
  testing::WriteFile(page, RenderPlanReport(f->input));
  const std::string command =
      "HOME='" + dir + "' timeout 180 " + chromium +
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run"
      " --disable-background-networking --disable-component-update --disable-sync"
      " --enable-logging=stderr --v=0 --user-data-dir='" +
      dir + "/profile' --screenshot='" + shot + "' --window-size=1200,3000 'file://" + page +
      "' >'" + dir + "/out.txt' 2>'" + dir + "/err.txt'";
  const int status = std::system(command.c_str());
  const std::string err = testing::ReadFile(dir + "/err.txt");
  ASSERT_EQ(status, 0) << err;
  ASSERT_TRUE(fs::exists(shot)) << err;
  EXPECT_GT(fs::file_size(shot), 10000u);
  EXPECT_EQ(err.find("Uncaught"), std::string::npos) << err;
  EXPECT_EQ(err.find("Refused to"), std::string::npos) << err;
  EXPECT_EQ(err.find("Content Security Policy"), std::string::npos) << err;
  if (const char* keep = std::getenv("ROBOPLACE_REPORT_SCREENSHOT")) {
    fs::copy_file(shot, keep, fs::copy_options::overwrite_existing);
  }
}

}  // namespace
}  // namespace roboplace::report
