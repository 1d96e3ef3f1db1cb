// Our kinematics of the KR6 R900 against reference implementations, measured in the same run:
// orocos KDL's forward kinematics, Jacobian and numeric IK, and Eigen's SVD and symmetric
// eigensolver for the condition number of the normalized Jacobian.
//
// The KDL chain is built from the loaded Robot's joint origins and axes (the URDF's), with the
// flange and TCP folded into the last segment: six segments, the shortest chain KDL can have for
// this arm. At start-up the binary checks that KDL's TCP pose and Jacobian equal ours to 1e-9,
// that Eigen's SVD gives our condition number, and that our IK is the closed form; it exits
// with a message otherwise, so that each pair of rows computes the same thing. (The tests
// compare our FK with a KDL chain parsed by urdfdom independently: kinematics_test.cc.)
//
// Inputs are generated once from a fixed seed, outside the timed loops. docs/benchmarks.md gives
// the medians of --benchmark_repetitions=5 --benchmark_report_aggregates_only=true.
#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/chainiksolverpos_nr_jl.hpp>
#include <kdl/chainiksolvervel_pinv.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"
#include "roboplace/core/urdf_loader.h"

namespace roboplace {
namespace {

constexpr int kInputs = 1024;                  // Cycled through by every benchmark (a power of 2).
constexpr double kCharacteristicLength = 0.4;  // m, as in kinematics_bench.cc.
constexpr double kNearSeedRadius = 0.1;        // rad per joint around the solution.
constexpr double kAgreementTolerance = 1e-9;

KDL::Frame ToKdl(const Isometry3& X) {
  KDL::Rotation R;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) R(r, c) = X.linear()(r, c);
  }
  return KDL::Frame(R, KDL::Vector(X.translation().x(), X.translation().y(), X.translation().z()));
}

KDL::JntArray ToKdl(const JointVector& q) {
  KDL::JntArray q_kdl(kNumJoints);
  q_kdl.data = q;
  return q_kdl;
}

// Joint k turns about axis_k through the origin of J_k; KDL wants both in the parent frame and
// the segment's tip at q = 0, which for the last joint is the TCP.
KDL::Chain KdlChain(const Robot& robot) {
  KDL::Chain chain;
  const Isometry3 X_L6T = Compose(robot.X_L6F(), robot.tool().X_FT);
  for (int k = 0; k < kNumJoints; ++k) {
    const ChainJoint& joint = robot.joint(k);
    const KDL::Frame X_PJ = ToKdl(joint.X_PJ);
    const KDL::Vector axis_J(joint.axis.x(), joint.axis.y(), joint.axis.z());
    const KDL::Frame tip = k + 1 < kNumJoints ? X_PJ : X_PJ * ToKdl(X_L6T);
    chain.addSegment(KDL::Segment(
        joint.name, KDL::Joint(joint.name, X_PJ.p, X_PJ.M * axis_J, KDL::Joint::RotAxis), tip));
  }
  return chain;
}

double LargestDifference(const KDL::Frame& X_kdl, const Isometry3& X) {
  double worst = 0.0;
  for (int r = 0; r < 3; ++r) {
    worst = std::max(worst, std::abs(X_kdl.p(r) - X.translation()(r)));
    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(X_kdl.M(r, c) - X.linear()(r, c)));
  }
  return worst;
}

// True when some q_k + 2 pi n lies inside joint k's limits for every k (LMA ignores limits).
bool FitsLimitsUpToTurns(const Robot& robot, const KDL::JntArray& q) {
  for (int k = 0; k < kNumJoints; ++k) {
    const JointLimits& limits = robot.joint(k).limits;
    const double lowest =
        limits.lower + std::fmod(std::fmod(q(k) - limits.lower, 2 * kPi) + 2 * kPi, 2 * kPi);
    if (lowest > limits.upper + 1e-9) return false;
  }
  return true;
}

double SvdConditionNumber(const Eigen::Matrix<double, 6, 1>& sigma) {
  return sigma(5) > 0.0 ? sigma(0) / sigma(5) : std::numeric_limits<double>::infinity();
}

// Everything the benchmarks read, built once.
struct PeerInputs {
  Robot robot;
  KDL::Chain chain;
  KDL::JntArray lower, upper;
  std::vector<JointVector> q;  // Inside the limits, uniform.
  std::vector<KDL::JntArray> q_kdl;
  std::vector<Isometry3> X_BT;  // TCP poses at q.
  std::vector<KDL::Frame> X_BT_kdl;
  std::vector<KDL::JntArray> near_seed;  // q + uniform(-kNearSeedRadius, kNearSeedRadius), clamped.
  std::vector<KDL::JntArray> far_seed;   // Independent uniform configurations.
  std::vector<Jacobian> J_N;             // Normalized TCP Jacobians at q.
};

PeerInputs MakeInputs() {
  PeerInputs in;
  RobotLoadOptions options;
  options.kinematics_only = true;
  in.robot = LoadRobotFromUrdf(
      std::string(ROBOPLACE_SOURCE_DIR) + "/data/robots/kuka_kr6r900sixx.urdf", options);
  in.chain = KdlChain(in.robot);
  in.lower = ToKdl(in.robot.lower_limits());
  in.upper = ToKdl(in.robot.upper_limits());
  std::mt19937 rng(42);
  auto random_joints = [&] {
    JointVector q;
    for (int k = 0; k < kNumJoints; ++k) {
      q[k] = UniformReal(rng, in.robot.joint(k).limits.lower, in.robot.joint(k).limits.upper);
    }
    return q;
  };
  KinematicState state;
  for (int i = 0; i < kInputs; ++i) {
    const JointVector q = random_joints();
    JointVector near = q;
    for (int k = 0; k < kNumJoints; ++k) {
      near[k] = std::clamp(q[k] + UniformReal(rng, -kNearSeedRadius, kNearSeedRadius),
                           in.robot.joint(k).limits.lower, in.robot.joint(k).limits.upper);
    }
    ForwardKinematics(in.robot, q, &state);
    in.q.push_back(q);
    in.q_kdl.push_back(ToKdl(q));
    in.X_BT.push_back(state.X_BT);
    in.X_BT_kdl.push_back(ToKdl(state.X_BT));
    in.near_seed.push_back(ToKdl(near));
    in.far_seed.push_back(ToKdl(random_joints()));
    in.J_N.push_back(NormalizedJacobian(TcpJacobian(state), kCharacteristicLength));
  }
  return in;
}

// "" when KDL and Eigen compute what we compute on the first inputs, else what differs.
std::string CheckAgreement(const PeerInputs& in) {
  KDL::ChainFkSolverPos_recursive fk(in.chain);
  KDL::ChainJntToJacSolver jacobian(in.chain);
  KDL::Jacobian J_kdl(kNumJoints);
  KinematicState state;
  IkResult ik;
  IkOptions ik_options;
  ik_options.all_turns = false;
  for (int i = 0; i < 16; ++i) {
    const std::string at = " at input " + std::to_string(i);
    KDL::Frame X_kdl;
    if (fk.JntToCart(in.q_kdl[i], X_kdl) < 0 || jacobian.JntToJac(in.q_kdl[i], J_kdl) < 0) {
      return "KDL's FK or Jacobian solver failed" + at;
    }
    ForwardKinematics(in.robot, in.q[i], &state);
    const double pose_difference = LargestDifference(X_kdl, state.X_BT);
    if (!(pose_difference <= kAgreementTolerance)) {
      return "KDL's TCP pose differs from ours by " + std::to_string(pose_difference) + at;
    }
    const double jacobian_difference = (J_kdl.data - TcpJacobian(state)).cwiseAbs().maxCoeff();
    if (!(jacobian_difference <= kAgreementTolerance)) {
      return "KDL's Jacobian differs from ours by " + std::to_string(jacobian_difference) + at;
    }
    const double ours = ConditionNumber(in.J_N[i]);
    const double svd = SvdConditionNumber(Eigen::JacobiSVD<Jacobian>(in.J_N[i]).singularValues());
    if (!(std::abs(ours - svd) <= kAgreementTolerance * svd)) {
      return "our condition number " + std::to_string(ours) + " is not JacobiSVD's " +
             std::to_string(svd) + at;
    }
    InverseKinematics(in.robot, in.X_BT[i], ik_options, &ik);
    if (ik.numeric || ik.solutions.empty()) return "our IK is not the closed form or fails" + at;
  }
  return "";
}

void RegisterPeerBenchmarks(const PeerInputs& in) {
  benchmark::RegisterBenchmark("BM_Fk/roboplace", [&in](benchmark::State& bench) {
    KinematicState state;
    size_t i = 0;
    for (auto _ : bench) {
      ForwardKinematics(in.robot, in.q[i++ & (kInputs - 1)], &state);
      benchmark::DoNotOptimize(state.X_BT);
    }
  });
  benchmark::RegisterBenchmark("BM_Fk/kdl", [&in](benchmark::State& bench) {
    KDL::ChainFkSolverPos_recursive fk(in.chain);
    KDL::Frame X_BT;
    size_t i = 0;
    for (auto _ : bench) {
      benchmark::DoNotOptimize(fk.JntToCart(in.q_kdl[i++ & (kInputs - 1)], X_BT));
      benchmark::DoNotOptimize(X_BT);
    }
  });
  benchmark::RegisterBenchmark("BM_FkJacobian/roboplace", [&in](benchmark::State& bench) {
    KinematicState state;
    size_t i = 0;
    for (auto _ : bench) {
      ForwardKinematics(in.robot, in.q[i++ & (kInputs - 1)], &state);
      Jacobian J = TcpJacobian(state);
      benchmark::DoNotOptimize(state.X_BT);
      benchmark::DoNotOptimize(J);
    }
  });
  // KDL's Jacobian solver does not return the pose, so the pair is two calls.
  benchmark::RegisterBenchmark("BM_FkJacobian/kdl", [&in](benchmark::State& bench) {
    KDL::ChainFkSolverPos_recursive fk(in.chain);
    KDL::ChainJntToJacSolver jacobian(in.chain);
    KDL::Frame X_BT;
    KDL::Jacobian J(kNumJoints);
    size_t i = 0;
    for (auto _ : bench) {
      const KDL::JntArray& q = in.q_kdl[i++ & (kInputs - 1)];
      benchmark::DoNotOptimize(fk.JntToCart(q, X_BT));
      benchmark::DoNotOptimize(jacobian.JntToJac(q, J));
      benchmark::DoNotOptimize(X_BT);
      benchmark::DoNotOptimize(J.data.data());
    }
  });

  // Every branch inside the limits, one solution each (no 2 pi copies), for each pose. Counters
  // over all the inputs, after the timed loop: solutions per pose, and the share of poses solved.
  benchmark::RegisterBenchmark("BM_Ik/roboplace_analytic", [&in](benchmark::State& bench) {
    IkOptions options;
    options.all_turns = false;
    IkResult result;
    size_t i = 0;
    for (auto _ : bench) {
      InverseKinematics(in.robot, in.X_BT[i++ & (kInputs - 1)], options, &result);
      benchmark::DoNotOptimize(result.solutions.data());
    }
    double solutions = 0.0, successes = 0.0;
    for (const Isometry3& X_BT : in.X_BT) {
      InverseKinematics(in.robot, X_BT, options, &result);
      solutions += result.solutions.size();
      successes += !result.solutions.empty();
    }
    bench.counters["solutions"] = solutions / kInputs;
    bench.counters["success"] = successes / kInputs;
  });
  // One solution from a seed. Counters over all the inputs, after the timed loop: "success", the
  // share of poses where KDL reports convergence; "in_limits", where moreover the solution (up to
  // 2 pi turns) lies inside the joint limits; "max_err_m", "max_err_rad", the largest position and
  // rotation error of a converged solution.
  auto register_kdl_ik = [&in](const std::string& name, auto make_solver) {
    for (const bool near : {true, false}) {
      const std::string full = name + (near ? "/near_seed" : "/far_seed");
      benchmark::RegisterBenchmark(full.c_str(), [&in, make_solver, near](benchmark::State& bench) {
        auto solver = make_solver(in);
        const std::vector<KDL::JntArray>& seeds = near ? in.near_seed : in.far_seed;
        KDL::JntArray q_out(kNumJoints);
        size_t i = 0;
        for (auto _ : bench) {
          const size_t n = i++ & (kInputs - 1);
          benchmark::DoNotOptimize(solver->CartToJnt(seeds[n], in.X_BT_kdl[n], q_out));
          benchmark::DoNotOptimize(q_out.data.data());
        }
        KDL::ChainFkSolverPos_recursive fk(in.chain);
        double successes = 0.0, in_limits = 0.0, max_err_m = 0.0, max_err_rad = 0.0;
        for (int n = 0; n < kInputs; ++n) {
          if (solver->CartToJnt(seeds[n], in.X_BT_kdl[n], q_out) < 0) continue;
          successes += 1.0;
          in_limits += FitsLimitsUpToTurns(in.robot, q_out);
          KDL::Frame X_BT;
          fk.JntToCart(q_out, X_BT);
          const KDL::Twist error = KDL::diff(in.X_BT_kdl[n], X_BT);
          max_err_m = std::max(max_err_m, error.vel.Norm());
          max_err_rad = std::max(max_err_rad, error.rot.Norm());
        }
        bench.counters["success"] = successes / kInputs;
        bench.counters["in_limits"] = in_limits / kInputs;
        bench.counters["max_err_m"] = max_err_m;
        bench.counters["max_err_rad"] = max_err_rad;
      });
    }
  };
  // KDL's defaults: LMA eps 1e-5 (weighted task space), 500 iterations; NR_JL eps 1e-6, 100
  // iterations, with the pseudo-inverse velocity solver.
  struct LmaSolver {
    explicit LmaSolver(const PeerInputs& in) : lma(in.chain) {}
    int CartToJnt(const KDL::JntArray& q, const KDL::Frame& X, KDL::JntArray& q_out) {
      return lma.CartToJnt(q, X, q_out);
    }
    KDL::ChainIkSolverPos_LMA lma;
  };
  struct NrJlSolver {
    explicit NrJlSolver(const PeerInputs& in)
        : fk(in.chain), velocity(in.chain), nr_jl(in.chain, in.lower, in.upper, fk, velocity) {}
    int CartToJnt(const KDL::JntArray& q, const KDL::Frame& X, KDL::JntArray& q_out) {
      return nr_jl.CartToJnt(q, X, q_out);
    }
    KDL::ChainFkSolverPos_recursive fk;
    KDL::ChainIkSolverVel_pinv velocity;
    KDL::ChainIkSolverPos_NR_JL nr_jl;
  };
  register_kdl_ik("BM_Ik/kdl_lma",
                  [](const PeerInputs& inputs) { return std::make_unique<LmaSolver>(inputs); });
  register_kdl_ik("BM_Ik/kdl_nr_jl",
                  [](const PeerInputs& inputs) { return std::make_unique<NrJlSolver>(inputs); });

  benchmark::RegisterBenchmark("BM_Condition/roboplace", [&in](benchmark::State& bench) {
    size_t i = 0;
    for (auto _ : bench) benchmark::DoNotOptimize(ConditionNumber(in.J_N[i++ & (kInputs - 1)]));
  });
  // Singular values only (no U, V), as a condition number needs.
  benchmark::RegisterBenchmark("BM_Condition/eigen_jacobisvd", [&in](benchmark::State& bench) {
    size_t i = 0;
    for (auto _ : bench) {
      Eigen::JacobiSVD<Jacobian> svd(in.J_N[i++ & (kInputs - 1)]);
      benchmark::DoNotOptimize(SvdConditionNumber(svd.singularValues()));
    }
  });
  // Below 16 columns BDCSVD hands the matrix to JacobiSVD; the row shows its overhead.
  benchmark::RegisterBenchmark("BM_Condition/eigen_bdcsvd", [&in](benchmark::State& bench) {
    size_t i = 0;
    for (auto _ : bench) {
      Eigen::BDCSVD<Jacobian> svd(in.J_N[i++ & (kInputs - 1)]);
      benchmark::DoNotOptimize(SvdConditionNumber(svd.singularValues()));
    }
  });
  // The same Gram matrix J_N^T J_N as ours, by Eigen's symmetric eigensolver.
  benchmark::RegisterBenchmark(
      "BM_Condition/eigen_selfadjoint_gram", [&in](benchmark::State& bench) {
        Eigen::SelfAdjointEigenSolver<Jacobian> eigen;
        size_t i = 0;
        for (auto _ : bench) {
          const Jacobian& J_N = in.J_N[i++ & (kInputs - 1)];
          eigen.compute(J_N.transpose() * J_N, Eigen::EigenvaluesOnly);
          const auto& lambda = eigen.eigenvalues();  // Ascending.
          const double c = lambda(0) > 0.0 ? std::sqrt(lambda(5) / lambda(0))
                                           : std::numeric_limits<double>::infinity();
          benchmark::DoNotOptimize(c);
        }
      });
}

}  // namespace
}  // namespace roboplace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    // Static: the registered benchmarks read it until RunSpecifiedBenchmarks returns.
    static const roboplace::PeerInputs inputs = roboplace::MakeInputs();
    if (const std::string failure = roboplace::CheckAgreement(inputs); !failure.empty()) {
      std::fprintf(stderr, "roboplace_peer_bench: not comparable: %s\n", failure.c_str());
      return 2;
    }
    roboplace::RegisterPeerBenchmarks(inputs);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "roboplace_peer_bench: %s\n", e.what());
    return 2;
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
