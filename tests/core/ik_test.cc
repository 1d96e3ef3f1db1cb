// Inverse kinematics: detection and derivation of the closed-form models from the URDFs, the
// FK -> IK -> FK round trip on every branch of every OPW and UR robot in data/ and in the vendor
// folder, singular and unreachable poses, the numeric fallback, tools, labels and allocation.
#include "roboplace/core/ik.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <ostream>
#include <random>
#include <stdexcept>

#include "roboplace/core/kinematics.h"
#include "roboplace/core/urdf_loader.h"
#include "test_support.h"

// Counting allocator for the no-allocation test: forwards to malloc/free, counts while enabled.
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) ++g_allocations;
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
// Not inlined: inlined into a caller that allocated with the operator new above, GCC would pair
// that new with this free() and warn (-Wmismatched-new-delete), though both replace the global
// pair and match.
[[gnu::noinline]] void operator delete(void* p) noexcept { std::free(p); }
[[gnu::noinline]] void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace roboplace {
namespace {

namespace fs = std::filesystem;
using testing::DataPath;
using testing::RandomJoints;
using testing::VendorUrdfDir;

struct RobotCase {
  std::string name;
  std::string path;
  bool vendor = false;
  IkKind kind = IkKind::kOpw;
};

IkKind ExpectedKind(const std::string& stem) {
  return stem.rfind("ur", 0) == 0 ? IkKind::kUr : IkKind::kOpw;
}

// Every robot of data/robots (all are OPW or UR arms) and the vendor URDFs when present.
std::vector<RobotCase> ClosedFormRobots() {
  std::vector<RobotCase> cases;
  for (const auto& entry : fs::directory_iterator(DataPath("robots"))) {
    if (entry.path().extension() != ".urdf") continue;
    const std::string stem = entry.path().stem().string();
    cases.push_back({"data/" + stem, entry.path().string(), false, ExpectedKind(stem)});
  }
  std::sort(cases.begin(), cases.end(),
            [](const RobotCase& a, const RobotCase& b) { return a.name < b.name; });
  const std::string vendor = VendorUrdfDir();
  if (!vendor.empty()) {
    for (const char* file :
         {"kuka_kr6_support/urdf/kr6r900sixx.urdf", "kuka_kr6_support/urdf/kr6r700sixx.urdf",
          "ur_description/urdf/ur5.urdf", "ur_description/urdf/ur5e.urdf",
          "no_meshes/irb120_3_58.urdf", "no_meshes/irb1200_5_90.urdf",
          "no_meshes/irb1200_7_70.urdf", "no_meshes/tx2_60.urdf"}) {
      const std::string stem = fs::path(file).stem().string();
      cases.push_back({"vendor/" + stem, vendor + "/" + file, true, ExpectedKind(stem)});
    }
  }
  return cases;
}

void PrintTo(const RobotCase& c, std::ostream* os) { *os << c.name; }

Robot LoadCase(const RobotCase& c) {
  RobotLoadOptions options;
  if (c.vendor) {
    options.package_paths = {VendorUrdfDir()};
    options.kinematics_only = c.path.find("no_meshes") != std::string::npos;
  }
  return LoadRobotFromUrdf(c.path, options);
}

double PositionError(const Isometry3& a, const Isometry3& b) {
  return (a.translation() - b.translation()).norm();
}

double RotationError(const Isometry3& a, const Isometry3& b) {
  return Eigen::AngleAxisd(Matrix3(a.linear().transpose() * b.linear())).angle();
}

double WrappedDistance(const JointVector& a, const JointVector& b) {
  double d = 0.0;
  for (int k = 0; k < kNumJoints; ++k) d = std::max(d, std::abs(WrapToPi(a[k] - b[k])));
  return d;
}

double ClosestWrapped(const IkResult& result, const JointVector& q) {
  double best = INFINITY;
  for (const IkSolution& s : result.solutions) best = std::min(best, WrappedDistance(s.q, q));
  return best;
}

double ClosestExact(const IkResult& result, const JointVector& q) {
  double best = INFINITY;
  for (const IkSolution& s : result.solutions)
    best = std::min(best, (s.q - q).cwiseAbs().maxCoeff());
  return best;
}

// Canonical angles theta -> URDF joint angles q of a closed-form model.
JointVector JointsFromCanonical(const IkModel& m, const std::array<double, 6>& theta) {
  JointVector q;
  for (int k = 0; k < kNumJoints; ++k) q[k] = WrapToPi(m.signs[k] * (theta[k] - m.offsets[k]));
  return q;
}

void ExpectSolutionsReproduce(const Robot& robot, const Isometry3& X_BT, const IkResult& result,
                              double tolerance, const std::string& what) {
  for (const IkSolution& s : result.solutions) {
    ASSERT_TRUE(s.q.allFinite()) << what;
    const Isometry3 X = TcpPose(robot, s.q);
    EXPECT_LT(PositionError(X, X_BT), tolerance) << what << " q = " << s.q.transpose();
    EXPECT_LT(RotationError(X, X_BT), tolerance) << what << " q = " << s.q.transpose();
    EXPECT_TRUE(robot.WithinLimits(s.q, 1e-9)) << what << " q = " << s.q.transpose();
  }
}

void PrintModel(const std::string& name, const IkModel& m) {
  std::printf("%-24s %-7s", name.c_str(), ToString(m.kind));
  if (m.kind == IkKind::kOpw) {
    std::printf(" a1 %.4f a2 %.4f b %.4f c1 %.4f c2 %.4f c3 %.4f c4 %.4f", m.opw.a1, m.opw.a2,
                m.opw.b, m.opw.c1, m.opw.c2, m.opw.c3, m.opw.c4);
  } else if (m.kind == IkKind::kUr) {
    std::printf(" d %.5f %.5f %.5f %.5f a2 %.5f a3 %.5f", m.ur.d[0], m.ur.d[3], m.ur.d[4],
                m.ur.d[5], m.ur.a[1], m.ur.a[2]);
  }
  std::printf("\n%33s offsets(deg)", "");
  for (double o : m.offsets) std::printf(" %.3f", RadToDeg(o) + 0.0);
  std::printf(" signs");
  for (double s : m.signs) std::printf(" %+.0f", s);
  std::printf(" model_error %.1e verification_error %.1e\n", m.model_error, m.verification_error);
}

class ClosedFormRobot : public ::testing::TestWithParam<RobotCase> {};

TEST_P(ClosedFormRobot, DetectsTheKindAndVerifiesTheModel) {
  const Robot robot = LoadCase(GetParam());
  const IkModel& m = robot.ik_model();
  PrintModel(GetParam().name, m);
  EXPECT_EQ(m.kind, GetParam().kind) << m.note;
  EXPECT_LE(m.verification_error, 1e-12) << m.note;
  EXPECT_FALSE(m.note.empty());
  // The model is a pure function of the chain: deriving it again gives the same numbers.
  const IkModel again = DeriveIkModel(robot);
  EXPECT_EQ(again.kind, m.kind);
  EXPECT_TRUE(again.X_BC.isApprox(m.X_BC, 0.0));
  EXPECT_EQ(again.offsets, m.offsets);
}

TEST_P(ClosedFormRobot, RoundTripsRandomConfigurationsOnEveryBranch) {
  const Robot robot = LoadCase(GetParam());
  ASSERT_EQ(robot.ik_model().kind, GetParam().kind) << robot.ik_model().note;
  std::mt19937 rng{42};
  IkOptions base_options;
  base_options.all_turns = false;
  IkResult base, all;
  double worst_position = 0.0, worst_rotation = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const JointVector q = RandomJoints(robot, rng);
    const Isometry3 X_BT = TcpPose(robot, q);
    InverseKinematics(robot, X_BT, base_options, &base);
    InverseKinematics(robot, X_BT, {}, &all);
    ASSERT_FALSE(base.numeric);
    ASSERT_LE(base.solutions.size(), 8u);
    // q itself is among the solutions: wrapped among the base ones, exactly among the copies.
    ASSERT_LT(ClosestWrapped(base, q), 1e-8) << "q = " << q.transpose();
    ASSERT_LT(ClosestExact(all, q), 1e-8) << "q = " << q.transpose();
    for (const IkResult* result : {&base, &all}) {
      for (size_t s = 0; s < result->solutions.size(); ++s) {
        const IkSolution& solution = result->solutions[s];
        ASSERT_TRUE(solution.q.allFinite());
        ASSERT_TRUE(robot.WithinLimits(solution.q, 1e-9)) << solution.q.transpose();
        const Isometry3 X = TcpPose(robot, solution.q);
        worst_position = std::max(worst_position, PositionError(X, X_BT));
        worst_rotation = std::max(worst_rotation, RotationError(X, X_BT));
        if (s > 0) {
          // Ordered by branch index, then by copies (lexicographic in q).
          const IkSolution& previous = result->solutions[s - 1];
          ASSERT_LE(previous.branch.index(), solution.branch.index());
          if (previous.branch.index() == solution.branch.index()) {
            ASSERT_TRUE(std::lexicographical_compare(previous.q.begin(), previous.q.end(),
                                                     solution.q.begin(), solution.q.end()));
          }
        }
      }
    }
    // Distinct labels among the base solutions; every base solution is among the copies.
    for (size_t a = 0; a < base.solutions.size(); ++a) {
      for (size_t b = a + 1; b < base.solutions.size(); ++b) {
        ASSERT_NE(base.solutions[a].branch.index(), base.solutions[b].branch.index());
      }
      bool found = false;
      for (const IkSolution& copy : all.solutions) {
        found = found || ((copy.q - base.solutions[a].q).cwiseAbs().maxCoeff() == 0.0 &&
                          copy.branch == base.solutions[a].branch);
      }
      ASSERT_TRUE(found);
    }
  }
  EXPECT_LT(worst_position, 1e-10);
  EXPECT_LT(worst_rotation, 1e-10);
  std::printf("%s: worst position error %.2e m, rotation error %.2e rad\n", GetParam().name.c_str(),
              worst_position, worst_rotation);
}

TEST_P(ClosedFormRobot, LabelsBranchesByTheDocumentedGeometry) {
  // Independent reading of the rules in ik.h from the FK frames and the model's canonical frame.
  const Robot robot = LoadCase(GetParam());
  const IkModel& m = robot.ik_model();
  ASSERT_NE(m.kind, IkKind::kNumeric);
  const Vector3 up = m.X_BC.linear().col(2);
  const Vector3 p_axis1 = m.X_BC.translation();
  std::mt19937 rng{42};
  IkResult result;
  IkOptions options;
  options.all_turns = false;
  int checked = 0;
  for (int i = 0; i < 300; ++i) {
    InverseKinematics(robot, TcpPose(robot, RandomJoints(robot, rng)), options, &result);
    for (const IkSolution& s : result.solutions) {
      KinematicState state;
      ForwardKinematics(robot, s.q, &state);
      // Arm plane direction: C's forward axis (+x for OPW, -x for UR's DH frame) turned by joint 1.
      const double theta1 = m.signs[0] * s.q[0] + m.offsets[0];
      const Vector3 x_C = m.X_BC.linear().col(0) * (m.kind == IkKind::kOpw ? 1.0 : -1.0);
      const Vector3 y_C = m.X_BC.linear().col(1) * (m.kind == IkKind::kOpw ? 1.0 : -1.0);
      const Vector3 forward = std::cos(theta1) * x_C + std::sin(theta1) * y_C;
      // Shoulder (axis 2), elbow (axis 3) and wrist points; the wrist point is where axes 5
      // and 6 meet (the wrist centre of an OPW arm), projected along the lateral direction.
      const Vector3& S = state.p_BJ[1];
      const Vector3& E = state.p_BJ[2];
      const Vector3 w5 = state.w_BJ[4], w6 = state.w_BJ[5];
      const Vector3 d = state.p_BJ[4] - state.p_BJ[5];
      const double b = w5.dot(w6);
      const double t6 = (w6.dot(d) - b * w5.dot(d)) / (1.0 - b * b);
      const Vector3 P56 = state.p_BJ[5] + t6 * w6;
      const Vector3 W = m.kind == IkKind::kOpw ? P56 : state.p_BJ[3];
      const bool front = (P56 - p_axis1).dot(forward) > 0.0;
      const double bend = (W - S).cross(E - S).dot(forward.cross(up));
      const bool elbow_up = front ? bend > 0.0 : bend < 0.0;
      const bool flip = WrapToPi(m.signs[4] * s.q[4] + m.offsets[4]) < 0.0;
      ASSERT_EQ(s.branch.shoulder_front, front) << ToString(s.branch) << " q " << s.q.transpose();
      ASSERT_EQ(s.branch.elbow_up, elbow_up) << ToString(s.branch) << " q " << s.q.transpose();
      ASSERT_EQ(s.branch.wrist_flip, flip) << ToString(s.branch) << " q " << s.q.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 300);
}

TEST_P(ClosedFormRobot, GivesValidSolutionsAtAWristSingularity) {
  const Robot robot = LoadCase(GetParam());
  const IkModel& m = robot.ik_model();
  std::mt19937 rng{42};
  IkResult result;
  for (int i = 0; i < 50; ++i) {
    JointVector q = RandomJoints(robot, rng);
    q[4] = WrapToPi(m.signs[4] * (0.0 - m.offsets[4]));  // theta5 = 0: axes 4 and 6 aligned
    const Isometry3 X_BT = TcpPose(robot, q);
    InverseKinematics(robot, X_BT, {}, &result);
    ASSERT_FALSE(result.solutions.empty()) << "q = " << q.transpose();
    EXPECT_TRUE(result.singular) << "q = " << q.transpose();
    ExpectSolutionsReproduce(robot, X_BT, result, 1e-10, "wrist singular");
    // The free angle comes from the seed, so the seed's own configuration is found again.
    IkOptions seeded;
    seeded.seed = q;
    InverseKinematics(robot, X_BT, seeded, &result);
    EXPECT_TRUE(result.singular);
    EXPECT_LT(ClosestWrapped(result, q), 1e-8) << "q = " << q.transpose();
    ExpectSolutionsReproduce(robot, X_BT, result, 1e-10, "wrist singular, seeded");
  }
}

TEST_P(ClosedFormRobot, GivesValidSolutionsAtAShoulderSingularity) {
  // Configurations whose wrist point lies on axis 1 (OPW with b = 0), on the cylinder of radius
  // |b| about it (OPW with b != 0), or at the lateral distance d4 from it (UR).
  const Robot robot = LoadCase(GetParam());
  const IkModel& m = robot.ik_model();
  std::mt19937 rng{42};
  std::uniform_real_distribution<double> angle(-1.0, 1.0);
  IkResult result;
  int tested = 0;
  for (int i = 0; i < 50; ++i) {
    std::array<double, 6> theta;
    if (m.kind == IkKind::kOpw) {
      const OpwParameters& p = m.opw;
      const double psi3 = std::atan2(p.a2, p.c3), k = std::hypot(p.a2, p.c3);
      theta[1] = 0.4 * angle(rng);
      // rho = a1 + c2 sin(t2) + k sin(t2 + t3 + psi3) = 0.
      const double s = -(p.a1 + p.c2 * std::sin(theta[1])) / k;
      ASSERT_LE(std::abs(s), 1.0);
      theta[2] = std::asin(s) - theta[1] - psi3;
    } else {
      theta[1] = -kPi / 2;  // upper arm up, forearm up, wrist link horizontal: P5 . x1 = 0
      theta[2] = 0.0;
      theta[3] = kPi / 2;
    }
    theta[0] = 2.0 * angle(rng);
    if (m.kind == IkKind::kOpw) theta[3] = 2.0 * angle(rng);
    theta[4] = 0.3 + 0.5 * std::abs(angle(rng));
    theta[5] = 2.0 * angle(rng);
    const JointVector q = JointsFromCanonical(m, theta);
    if (!robot.WithinLimits(q)) continue;
    ++tested;
    const Isometry3 X_BT = TcpPose(robot, q);
    IkOptions seeded;
    seeded.seed = q;
    InverseKinematics(robot, X_BT, seeded, &result);
    ASSERT_FALSE(result.solutions.empty()) << "q = " << q.transpose();
    EXPECT_TRUE(result.singular) << "q = " << q.transpose();
    // Where the URDF is ideal only to round-off, the polished solution sits at a double root
    // and converges to it only linearly: allow 1e-4 rad along the singular direction then.
    const double q_tolerance = m.refine_iterations > 0 ? 1e-4 : 1e-7;
    EXPECT_LT(ClosestWrapped(result, q), q_tolerance) << "q = " << q.transpose();
    ExpectSolutionsReproduce(robot, X_BT, result, 1e-10, "shoulder singular");
    InverseKinematics(robot, X_BT, {}, &result);
    ASSERT_FALSE(result.solutions.empty());
    ExpectSolutionsReproduce(robot, X_BT, result, 1e-10, "shoulder singular, unseeded");
  }
  EXPECT_GT(tested, 10);
}

TEST_P(ClosedFormRobot, ReturnsNoSolutionForAnUnreachablePose) {
  const Robot robot = LoadCase(GetParam());
  IkResult result;
  for (const Vector3& p : {Vector3(10, 0, 0), Vector3(0, -10, 0.3), Vector3(0, 0, 10)}) {
    Isometry3 X_BT = Isometry3::Identity();
    X_BT.translation() = p;
    InverseKinematics(robot, X_BT, {}, &result);
    EXPECT_TRUE(result.solutions.empty()) << p.transpose();
  }
  Isometry3 X_nan = Isometry3::Identity();
  X_nan.translation().x() = NAN;
  InverseKinematics(robot, X_nan, {}, &result);
  EXPECT_TRUE(result.solutions.empty());
}

TEST_P(ClosedFormRobot, RoundTripsWithANonIdentityTool) {
  const Robot bare = LoadCase(GetParam());
  Tool tool;
  tool.name = "offset probe";
  tool.X_FT = MakePose(Vector3(0.012, -0.021, 0.163), Vector3(0.1, -0.2, 0.3));
  const Robot robot = bare.WithTool(tool);
  ASSERT_EQ(robot.ik_model().kind, bare.ik_model().kind);
  std::mt19937 rng{42};
  IkResult result;
  for (int i = 0; i < 200; ++i) {
    const JointVector q = RandomJoints(robot, rng);
    const Isometry3 X_BT = TcpPose(robot, q);
    InverseKinematics(robot, X_BT, {}, &result);
    ASSERT_LT(ClosestExact(result, q), 1e-8) << "q = " << q.transpose();
    ExpectSolutionsReproduce(robot, X_BT, result, 1e-10, "with tool");
  }
}

std::string CaseName(const ::testing::TestParamInfo<RobotCase>& info) {
  std::string name = info.param.name;
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(AllOpwAndUrRobots, ClosedFormRobot,
                         ::testing::ValuesIn(ClosedFormRobots()), CaseName);

// Published parameters (the OPW tables of the robots' kinematic data). Our offsets follow
// theta = sign * q + offset; the published ones theta = sign * q - offset.
void ExpectOpw(const IkModel& m, const OpwParameters& published,
               const std::array<double, 6>& published_offsets_deg,
               const std::array<double, 6>& published_signs) {
  ASSERT_EQ(m.kind, IkKind::kOpw) << m.note;
  EXPECT_NEAR(m.opw.a1, published.a1, 1e-12);
  EXPECT_NEAR(m.opw.a2, published.a2, 1e-12);
  EXPECT_NEAR(m.opw.b, published.b, 1e-12);
  EXPECT_NEAR(m.opw.c1, published.c1, 1e-12);
  EXPECT_NEAR(m.opw.c2, published.c2, 1e-12);
  EXPECT_NEAR(m.opw.c3, published.c3, 1e-12);
  EXPECT_NEAR(m.opw.c4, published.c4, 1e-12);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(m.offsets[k], -DegToRad(published_offsets_deg[k]), 1e-12) << "joint " << k + 1;
    EXPECT_EQ(m.signs[k], published_signs[k]) << "joint " << k + 1;
  }
  EXPECT_TRUE(m.X_FE.isApprox(Isometry3::Identity(), 1e-12)) << m.X_FE.matrix();
}

void ExpectUr(const IkModel& m, const std::array<double, 6>& d, const std::array<double, 6>& a) {
  ASSERT_EQ(m.kind, IkKind::kUr) << m.note;
  const std::array<double, 6> alpha = {kPi / 2, 0, 0, kPi / 2, -kPi / 2, 0};
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(m.ur.d[k], d[k], 1e-9) << "d" << k + 1;
    EXPECT_NEAR(m.ur.a[k], a[k], 1e-9) << "a" << k + 1;
    EXPECT_EQ(m.ur.alpha[k], alpha[k]) << "alpha" << k + 1;
    EXPECT_NEAR(m.offsets[k], 0.0, 1e-8) << "joint " << k + 1;
    EXPECT_EQ(m.signs[k], 1.0) << "joint " << k + 1;
  }
  EXPECT_TRUE(m.X_FE.isApprox(Isometry3::Identity(), 1e-9)) << m.X_FE.matrix();
}

const OpwParameters kKr6r900{0.025, -0.035, 0.0, 0.400, 0.455, 0.420, 0.080};
const OpwParameters kKr6r700{0.025, -0.035, 0.0, 0.400, 0.315, 0.365, 0.080};
const std::array<double, 6> kKukaOffsetsDeg = {0, -90, 0, 0, 0, 0};
const std::array<double, 6> kKukaSigns = {-1, 1, 1, -1, 1, -1};
const std::array<double, 6> kUr5d = {0.089159, 0, 0, 0.10915, 0.09465, 0.0823};
const std::array<double, 6> kUr5a = {0, -0.425, -0.39225, 0, 0, 0};

TEST(IkModelDerivation, MatchesThePublishedParametersOfTheShippedRobots) {
  ExpectOpw(LoadRobotFromUrdf(DataPath("robots/kuka_kr6r900sixx.urdf")).ik_model(), kKr6r900,
            kKukaOffsetsDeg, kKukaSigns);
  ExpectUr(LoadRobotFromUrdf(DataPath("robots/ur5.urdf")).ik_model(), kUr5d, kUr5a);
  if (fs::exists(DataPath("robots/kuka_kr6r700sixx.urdf"))) {
    ExpectOpw(LoadRobotFromUrdf(DataPath("robots/kuka_kr6r700sixx.urdf")).ik_model(), kKr6r700,
              kKukaOffsetsDeg, kKukaSigns);
  }
  if (fs::exists(DataPath("robots/abb_irb120.urdf"))) {
    ExpectOpw(LoadRobotFromUrdf(DataPath("robots/abb_irb120.urdf")).ik_model(),
              {0, -0.070, 0, 0.290, 0.270, 0.302, 0.072}, {0, 0, -90, 0, 0, 0}, {1, 1, 1, 1, 1, 1});
  }
}

TEST(IkModelDerivation, MatchesThePublishedParametersOfTheVendorUrdfs) {
  const std::string vendor = VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  RobotLoadOptions meshes;
  meshes.package_paths = {vendor};
  RobotLoadOptions bare = meshes;
  bare.kinematics_only = true;
  const auto model = [&](const std::string& file, const RobotLoadOptions& options) {
    return LoadRobotFromUrdf(vendor + "/" + file, options).ik_model();
  };
  ExpectOpw(model("kuka_kr6_support/urdf/kr6r900sixx.urdf", meshes), kKr6r900, kKukaOffsetsDeg,
            kKukaSigns);
  ExpectOpw(model("kuka_kr6_support/urdf/kr6r700sixx.urdf", meshes), kKr6r700, kKukaOffsetsDeg,
            kKukaSigns);
  ExpectOpw(model("no_meshes/irb120_3_58.urdf", bare), {0, -0.070, 0, 0.290, 0.270, 0.302, 0.072},
            {0, 0, -90, 0, 0, 0}, {1, 1, 1, 1, 1, 1});
  ExpectOpw(model("no_meshes/irb1200_5_90.urdf", bare), {0, -0.042, 0, 0.3991, 0.448, 0.451, 0.082},
            {0, 0, -90, 0, 0, 0}, {1, 1, 1, 1, 1, 1});
  ExpectOpw(model("no_meshes/tx2_60.urdf", bare), {0, 0, 0.020, 0.375, 0.290, 0.310, 0.070},
            {0, 0, 0, 0, 0, 0}, {1, 1, 1, 1, 1, 1});
  // The vendor UR files write pi/2 as 1.570796327: the closed form is exact to ~1e-9 only and
  // every solution is polished on the chain.
  const IkModel ur5 = model("ur_description/urdf/ur5.urdf", meshes);
  ExpectUr(ur5, kUr5d, kUr5a);
  EXPECT_GT(ur5.model_error, 1e-12);
  EXPECT_GT(ur5.refine_iterations, 0);
  ExpectUr(model("ur_description/urdf/ur5e.urdf", meshes), {0.1625, 0, 0, 0.1333, 0.0997, 0.0996},
           {0, -0.425, -0.3922, 0, 0, 0});
}

TEST(InverseKinematics, LabelsTheUsualWorkingPosturesAsFrontUpNoflip) {
  // KR6: A2 = -90 deg (upper arm up), A3 = +90 deg (forearm forward), A5 = 45 deg.
  const Robot kr6 = LoadRobotFromUrdf(DataPath("robots/kuka_kr6r900sixx.urdf"));
  const JointVector q_kr6 =
      (JointVector() << 0.3, DegToRad(-90), DegToRad(90), 0.2, DegToRad(45), 0.1).finished();
  // UR5: shoulder lift -90 deg (upper arm up), elbow +90 deg (forearm forward), wrist 2 +90 deg.
  const Robot ur5 = LoadRobotFromUrdf(DataPath("robots/ur5.urdf"));
  const JointVector q_ur5 =
      (JointVector() << 0.3, -kPi / 2, kPi / 2, -kPi / 2, kPi / 2, 0.1).finished();
  IkOptions options;
  options.all_turns = false;
  IkResult result;
  for (const auto& [robot, q] : {std::pair{&kr6, q_kr6}, std::pair{&ur5, q_ur5}}) {
    InverseKinematics(*robot, TcpPose(*robot, q), options, &result);
    bool found = false;
    for (const IkSolution& s : result.solutions) {
      if (WrappedDistance(s.q, q) < 1e-9) {
        found = true;
        EXPECT_EQ(ToString(s.branch), "front/up/noflip") << robot->name();
      }
    }
    EXPECT_TRUE(found) << robot->name();
  }
}

TEST(InverseKinematics, GivesEveryCopyOfWideJointRanges) {
  // UR5: five joints of +-360 deg give 2 copies each (32 per branch) for a generic pose.
  const Robot ur5 = LoadRobotFromUrdf(DataPath("robots/ur5.urdf"));
  const JointVector q = (JointVector() << 0.3, -1.0, 1.2, -0.5, 0.7, 0.1).finished();
  IkResult base, all;
  IkOptions options;
  options.all_turns = false;
  InverseKinematics(ur5, TcpPose(ur5, q), options, &base);
  InverseKinematics(ur5, TcpPose(ur5, q), {}, &all);
  ASSERT_EQ(base.solutions.size(), 8u);
  EXPECT_EQ(all.solutions.size(), 8u * 32u);
}

TEST(InverseKinematics, DoesNotAllocateAfterWarmUp) {
  for (const char* file : {"robots/ur5.urdf", "robots/kuka_kr6r900sixx.urdf"}) {
    const Robot robot = LoadRobotFromUrdf(DataPath(file));
    std::mt19937 rng{42};
    std::vector<Isometry3> poses;
    for (int i = 0; i < 100; ++i) poses.push_back(TcpPose(robot, RandomJoints(robot, rng)));
    IkResult result;
    IkOptions options;
    for (const Isometry3& X_BT : poses) InverseKinematics(robot, X_BT, options, &result);
    g_allocations = 0;
    g_count_allocations = true;
    for (const Isometry3& X_BT : poses) InverseKinematics(robot, X_BT, options, &result);
    options.all_turns = false;
    options.seed = JointVector::Constant(0.1);
    for (const Isometry3& X_BT : poses) InverseKinematics(robot, X_BT, options, &result);
    g_count_allocations = false;
    EXPECT_EQ(g_allocations.load(), 0) << file;
  }
}

// A KR6-like chain whose wrist axis 5 is offset sideways by 3 cm: axes 4, 5, 6 no longer meet.
Robot OffsetWristRobot() {
  const auto joint = [](const char* name, const Vector3& xyz, const Vector3& axis, double limit) {
    ChainJoint j;
    j.name = name;
    j.X_PJ = MakePose(xyz, Vector3::Zero());
    j.axis = axis;
    j.limits = {-limit, limit, 1.0};
    return j;
  };
  std::array<ChainJoint, kNumJoints> joints = {
      joint("j1", {0, 0, 0.400}, {0, 0, -1}, DegToRad(170)),
      joint("j2", {0.025, 0, 0}, {0, 1, 0}, DegToRad(120)),
      joint("j3", {0.455, 0, 0}, {0, 1, 0}, DegToRad(120)),
      joint("j4", {0, 0, 0.035}, {-1, 0, 0}, DegToRad(185)),
      joint("j5", {0.420, 0.030, 0}, {0, 0, 1}, DegToRad(120)),
      joint("j6", {0.080, 0, 0}, {-1, 0, 0}, DegToRad(350)),
  };
  Robot robot("offset_wrist", "base", "tool0", joints, MakePose({0, 0, 0}, {0, kPi / 2, 0}), {},
              Tool{}, "built in ik_test.cc");
  robot.set_ik_model(DeriveIkModel(robot));
  return robot;
}

TEST(InverseKinematics, FallsBackToNumericForANonOpwChain) {
  const Robot robot = OffsetWristRobot();
  const IkModel& m = robot.ik_model();
  ASSERT_EQ(m.kind, IkKind::kNumeric);
  EXPECT_NE(m.note.find("not OPW: axes 4, 5 and 6 do not meet"), std::string::npos) << m.note;
  EXPECT_NE(m.note.find("not UR"), std::string::npos) << m.note;
  std::mt19937 rng{42};
  IkResult result;
  IkOptions options;
  options.all_turns = false;
  int q_found = 0;
  const int trials = 10;
  for (int i = 0; i < trials; ++i) {
    const JointVector q = RandomJoints(robot, rng);
    const Isometry3 X_BT = TcpPose(robot, q);
    InverseKinematics(robot, X_BT, options, &result);
    EXPECT_TRUE(result.numeric);
    ASSERT_FALSE(result.solutions.empty()) << "q = " << q.transpose();
    ExpectSolutionsReproduce(robot, X_BT, result, 1e-8, "numeric");
    if (ClosestWrapped(result, q) < 1e-6) ++q_found;
    for (size_t s = 1; s < result.solutions.size(); ++s) {
      EXPECT_LE(result.solutions[s - 1].branch.index(), result.solutions[s].branch.index());
      EXPECT_GT(WrappedDistance(result.solutions[s - 1].q, result.solutions[s].q), 1e-6);
    }
  }
  EXPECT_GE(q_found, trials - 1);
  std::printf("numeric fallback found the sampled q in %d of %d poses\n", q_found, trials);
}

TEST(InverseKinematics, AgreesWithTheNumericFallbackOnTheShippedRobots) {
  // Completeness: every solution the many-seeded numeric search finds is a closed-form one, and
  // the closed form finds no more than the numeric search (given enough seeds it finds all).
  for (const char* file : {"robots/kuka_kr6r900sixx.urdf", "robots/ur5.urdf"}) {
    const Robot robot = LoadRobotFromUrdf(DataPath(file));
    Robot numeric = robot;
    numeric.set_ik_model(IkModel());
    std::mt19937 rng{42};
    IkOptions options;
    options.all_turns = false;
    IkResult closed, searched;
    int matched = 0, total = 0;
    for (int i = 0; i < 20; ++i) {
      const Isometry3 X_BT = TcpPose(robot, RandomJoints(robot, rng));
      InverseKinematics(robot, X_BT, options, &closed);
      InverseKinematics(numeric, X_BT, options, &searched);
      ASSERT_TRUE(searched.numeric);
      for (const IkSolution& s : searched.solutions) {
        EXPECT_LT(ClosestWrapped(closed, s.q), 1e-6) << file << " numeric q " << s.q.transpose();
        // The numeric labels read the same rules off the chain; for the KR6 they coincide.
        if (std::string(file).find("kuka") != std::string::npos) {
          for (const IkSolution& c : closed.solutions) {
            if (WrappedDistance(c.q, s.q) < 1e-6) {
              EXPECT_EQ(c.branch, s.branch);
            }
          }
        }
      }
      for (const IkSolution& c : closed.solutions) {
        ++total;
        if (ClosestWrapped(searched, c.q) < 1e-6) ++matched;
      }
    }
    EXPECT_GE(matched, total * 9 / 10) << file;
    std::printf("%s: the numeric search found %d of %d closed-form solutions\n", file, matched,
                total);
  }
}

TEST(IkBranch, RoundTripsThroughIndexAndText) {
  for (int i = 0; i < 8; ++i) {
    const IkBranch branch = IkBranch::FromIndex(i);
    EXPECT_EQ(branch.index(), i);
    EXPECT_EQ(ParseIkBranch(ToString(branch)), branch);
  }
  EXPECT_EQ(ToString(IkBranch::FromIndex(0)), "front/up/noflip");
  EXPECT_EQ(ToString(IkBranch::FromIndex(7)), "back/down/flip");
  EXPECT_EQ(ParseIkBranch("flip/back/up").index(), 5);
  EXPECT_EQ(ParseIkBranch(" Down / FRONT / noflip ").index(), 2);
  EXPECT_THROW(IkBranch::FromIndex(8), std::invalid_argument);
  EXPECT_THROW(IkBranch::FromIndex(-1), std::invalid_argument);
  EXPECT_THROW(ParseIkBranch("front/up"), std::invalid_argument);
  EXPECT_THROW(ParseIkBranch("front/back/up"), std::invalid_argument);
  EXPECT_THROW(ParseIkBranch("left/up/flip"), std::invalid_argument);
  try {
    ParseIkBranch("left/up/flip");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"left\""), std::string::npos) << e.what();
  }
  EXPECT_STREQ(ToString(IkKind::kOpw), "opw");
  EXPECT_STREQ(ToString(IkKind::kUr), "ur");
  EXPECT_STREQ(ToString(IkKind::kNumeric), "numeric");
}

}  // namespace
}  // namespace roboplace
