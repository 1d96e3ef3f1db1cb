// `roboplace robot info|fk|ik`: inspect a robot loaded from its URDF.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <array>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "cli.h"
#include "json_util.h"
#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/random.h"
#include "roboplace/core/urdf_loader.h"

namespace roboplace::app {
namespace {

using nlohmann::json;

struct RobotOptions {
  std::string urdf;
  std::string base;
  std::string tip;
  std::string tool;
  std::vector<std::string> package_paths;
  bool kinematics_only = false;
  bool json = false;
  std::string batch;
  std::vector<double> q;
  bool degrees = false;
  std::vector<double> pose;
};

void AddCommonOptions(CLI::App* cmd, RobotOptions* o) {
  cmd->add_option("urdf", o->urdf, "URDF file of the robot")->required();
  cmd->add_option("--base", o->base, "Base link of the chain (default: the root link)");
  cmd->add_option("--tip", o->tip, "Tip link of the chain (default: tool0, else the single leaf)");
  cmd->add_option("--tool", o->tool, "Tool YAML file (TCP and geometry, tip-link frame)");
  cmd->add_option("--package-path", o->package_paths,
                  "Folder holding ROS packages for package:// (repeatable; ROS_PACKAGE_PATH too)");
  cmd->add_flag("--kinematics-only", o->kinematics_only, "Do not load collision meshes");
  cmd->add_flag("--json", o->json, "Print JSON instead of text");
}

Robot LoadFromOptions(const RobotOptions& o) {
  RobotLoadOptions load;
  load.base_link = o.base;
  load.tip_link = o.tip;
  load.package_paths = o.package_paths;
  load.kinematics_only = o.kinematics_only;
  load.tool_file = o.tool;
  return LoadRobotFromUrdf(o.urdf, load);
}

json JointsJson(const JointVector& q) { return json(std::vector<double>(q.data(), q.data() + 6)); }

std::vector<double> ToDegrees(const JointVector& q) {
  std::vector<double> d(6);
  for (int k = 0; k < 6; ++k) d[k] = RadToDeg(q[k]);
  return d;
}

struct Reach {
  double max_distance = 0.0;    ///< m, TCP from the base origin.
  double max_horizontal = 0.0;  ///< m, TCP from joint 1's axis.
  double min_z = 0.0, max_z = 0.0;
};

Reach SampleReach(const Robot& robot) {
  std::mt19937 rng(42);
  KinematicState state;
  Reach reach;
  reach.min_z = 1e9;
  reach.max_z = -1e9;
  for (int i = 0; i < 20000; ++i) {
    JointVector q;
    for (int k = 0; k < 6; ++k) {
      q[k] = UniformReal(rng, robot.joint(k).limits.lower, robot.joint(k).limits.upper);
    }
    ForwardKinematics(robot, q, &state);
    const Vector3 p = state.X_BT.translation();
    const Vector3 w1 = state.w_BJ[0];
    const Vector3 from_axis = (p - state.p_BJ[0]) - w1 * w1.dot(p - state.p_BJ[0]);
    reach.max_distance = std::max(reach.max_distance, p.norm());
    reach.max_horizontal = std::max(reach.max_horizontal, from_axis.norm());
    reach.min_z = std::min(reach.min_z, p.z());
    reach.max_z = std::max(reach.max_z, p.z());
  }
  return reach;
}

json IkModelJson(const IkModel& m) {
  json j = {
      {"kind", ToString(m.kind)}, {"verification_error", m.verification_error}, {"note", m.note}};
  if (m.kind == IkKind::kOpw) {
    j["opw"] = {{"a1", m.opw.a1}, {"a2", m.opw.a2}, {"b", m.opw.b},  {"c1", m.opw.c1},
                {"c2", m.opw.c2}, {"c3", m.opw.c3}, {"c4", m.opw.c4}};
  } else if (m.kind == IkKind::kUr) {
    j["ur"] = {{"d", m.ur.d}, {"a", m.ur.a}, {"alpha", m.ur.alpha}};
  }
  if (m.kind != IkKind::kNumeric) {
    std::vector<double> offsets_deg(6);
    for (int k = 0; k < 6; ++k) offsets_deg[k] = RadToDeg(m.offsets[k]);
    j["offsets_deg"] = offsets_deg;
    j["signs"] = m.signs;
  }
  return j;
}

int RunInfo(const RobotOptions& o, const Io& io) {
  const Robot robot = LoadFromOptions(o);
  const CharacteristicLength L = ComputeCharacteristicLength(robot);
  const Reach reach = SampleReach(robot);
  if (o.json) {
    json joints = json::array();
    for (const ChainJoint& joint : robot.joints()) {
      joints.push_back({{"name", joint.name},
                        {"axis", {joint.axis.x(), joint.axis.y(), joint.axis.z()}},
                        {"lower_deg", RadToDeg(joint.limits.lower)},
                        {"upper_deg", RadToDeg(joint.limits.upper)},
                        {"velocity_deg_s", RadToDeg(joint.limits.velocity)},
                        {"continuous", joint.continuous}});
    }
    json links = json::array();
    for (const ChainLink& link : robot.links()) {
      links.push_back(
          {{"name", link.name}, {"frame", link.frame}, {"shapes", link.collision.size()}});
    }
    const json out = {
        {"name", robot.name()},
        {"source", robot.source()},
        {"base_link", robot.base_link()},
        {"tip_link", robot.tip_link()},
        {"joints", joints},
        {"links", links},
        {"tool", {{"name", robot.tool().name}, {"X_FT", MatrixJson(robot.tool().X_FT.matrix())}}},
        {"ik", IkModelJson(robot.ik_model())},
        {"characteristic_length",
         {{"L", L.length}, {"q_deg", ToDegrees(L.q)}, {"condition_number", L.condition_number}}},
        {"reach",
         {{"max_distance", reach.max_distance},
          {"max_horizontal", reach.max_horizontal},
          {"min_z", reach.min_z},
          {"max_z", reach.max_z}}}};
    *io.out << DumpJson(out) << "\n";
    return kExitOk;
  }
  std::ostream& out = *io.out;
  out << fmt::format("robot      {}\nsource     {}\nchain      {} -> {}\n", robot.name(),
                     robot.source(), robot.base_link(), robot.tip_link());
  out << fmt::format("\n{:<4}{:<20}{:>22}{:>12}{:>12}{:>12}\n", "#", "joint", "axis", "min deg",
                     "max deg", "vel deg/s");
  for (int k = 0; k < kNumJoints; ++k) {
    const ChainJoint& j = robot.joint(k);
    out << fmt::format("{:<4}{:<20}{:>22}{:>12.1f}{:>12.1f}{:>12.1f}\n", k + 1, j.name,
                       fmt::format("({:.3f} {:.3f} {:.3f})", j.axis.x(), j.axis.y(), j.axis.z()),
                       RadToDeg(j.limits.lower), RadToDeg(j.limits.upper),
                       RadToDeg(j.limits.velocity));
  }
  int shapes = 0;
  for (const ChainLink& link : robot.links()) shapes += static_cast<int>(link.collision.size());
  out << fmt::format("\nlinks      {} ({} collision shapes)\n", robot.links().size(), shapes);
  out << fmt::format("tool       {} (TCP {:.4f} {:.4f} {:.4f} m in {})\n", robot.tool().name,
                     robot.tool().X_FT.translation().x(), robot.tool().X_FT.translation().y(),
                     robot.tool().X_FT.translation().z(), robot.tip_link());
  const IkModel& m = robot.ik_model();
  out << fmt::format("\nIK         {} (verified to {:.1e}){}\n", ToString(m.kind),
                     m.verification_error, m.note.empty() ? "" : "  " + m.note);
  if (m.kind == IkKind::kOpw) {
    out << fmt::format(
        "  a1 {:.4f}  a2 {:.4f}  b {:.4f}  c1 {:.4f}  c2 {:.4f}  c3 {:.4f}  c4 {:.4f} m\n",
        m.opw.a1, m.opw.a2, m.opw.b, m.opw.c1, m.opw.c2, m.opw.c3, m.opw.c4);
  } else if (m.kind == IkKind::kUr) {
    out << fmt::format("  d     {:.5f}\n  a     {:.5f}\n  alpha {:.5f}\n", fmt::join(m.ur.d, " "),
                       fmt::join(m.ur.a, " "), fmt::join(m.ur.alpha, " "));
  }
  if (m.kind != IkKind::kNumeric) {
    std::vector<double> offsets_deg(6);
    for (int k = 0; k < 6; ++k) offsets_deg[k] = RadToDeg(m.offsets[k]);
    out << fmt::format("  offsets {:.1f} deg\n  signs   {}\n", fmt::join(offsets_deg, " "),
                       fmt::join(m.signs, " "));
  }
  out << fmt::format("\ncharacteristic length L = {:.4f} m (cond {:.4f} at q = {:.1f} deg)\n",
                     L.length, L.condition_number, fmt::join(ToDegrees(L.q), " "));
  out << fmt::format(
      "reach      {:.3f} m from the base origin, {:.3f} m from axis 1, z {:.3f} .. {:.3f} m\n",
      reach.max_distance, reach.max_horizontal, reach.min_z, reach.max_z);
  return kExitOk;
}

JointVector ParseJointsJson(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 6) {
    throw std::runtime_error(where + ": q: expected an array of 6 numbers, got " + value.dump());
  }
  JointVector q;
  for (int k = 0; k < 6; ++k) {
    if (!value[k].is_number() || !std::isfinite(value[k].get<double>())) {
      throw std::runtime_error(where + ": q[" + std::to_string(k) +
                               "]: not a finite number: " + value[k].dump());
    }
    q[k] = value[k].get<double>();
  }
  return q;
}

json FkJson(const Robot& robot, const JointVector& q) {
  KinematicState state;
  ForwardKinematics(robot, q, &state);
  const Jacobian J = TcpJacobian(state);
  json p_BJ = json::array();
  for (const Vector3& p : state.p_BJ) p_BJ.push_back({p.x(), p.y(), p.z()});
  return {{"q", JointsJson(q)},
          {"X_BT", MatrixJson(state.X_BT.matrix())},
          {"J", MatrixJson(J)},
          {"p_BJ", p_BJ}};
}

Isometry3 ParsePoseMatrix(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != 4) {
    throw std::runtime_error(where + ": X_BT: expected a 4x4 array, got " + value.dump());
  }
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    if (!value[r].is_array() || value[r].size() != 4) {
      throw std::runtime_error(where + ": X_BT[" + std::to_string(r) +
                               "]: expected 4 numbers, got " + value[r].dump());
    }
    for (int c = 0; c < 4; ++c) {
      const json& v = value[r][c];
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        throw std::runtime_error(where + ": X_BT[" + std::to_string(r) + "][" + std::to_string(c) +
                                 "]: not a finite number: " + v.dump());
      }
      M(r, c) = v.get<double>();
    }
  }
  const Matrix3 R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Matrix3::Identity()).norm() > 1e-6 || R.determinant() < 0 ||
      (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12) {
    throw std::runtime_error(where +
                             ": X_BT: not a rigid transform (rotation not orthonormal or "
                             "last row not 0 0 0 1)");
  }
  Isometry3 X = Isometry3::Identity();
  // Re-orthonormalise so that rounding in the input does not reach the solver.
  X.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  X.translation() = M.topRightCorner<3, 1>();
  return X;
}

json IkJson(const IkResult& result) {
  json solutions = json::array();
  for (const IkSolution& s : result.solutions) {
    solutions.push_back({{"q", JointsJson(s.q)}, {"branch", ToString(s.branch)}});
  }
  return {{"solutions", solutions}, {"singular", result.singular}, {"numeric", result.numeric}};
}

/// Runs `handle` on each non-empty JSON line of the batch input; names the line on errors.
template <typename Handle>
void ForEachBatchLine(const std::string& batch, Handle handle) {
  std::ifstream file;
  std::istream* in = &std::cin;
  const std::string name = batch == "-" ? std::string("stdin") : batch;
  if (batch != "-") {
    file.open(batch);
    if (!file) throw std::runtime_error(batch + ": file not found or unreadable");
    in = &file;
  }
  std::string line;
  int number = 0;
  while (std::getline(*in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::string where = name + ":" + std::to_string(number);
    json value;
    try {
      value = json::parse(line);
    } catch (const json::parse_error& e) {
      throw std::runtime_error(where + ": not valid JSON: " + e.what());
    }
    if (!value.is_object()) throw std::runtime_error(where + ": expected a JSON object");
    handle(value, where);
  }
}

int RunFk(const RobotOptions& o, const Io& io) {
  const Robot robot = LoadFromOptions(o);
  if (!o.batch.empty()) {
    ForEachBatchLine(o.batch, [&](const json& value, const std::string& where) {
      if (!value.contains("q")) throw std::runtime_error(where + ": missing key \"q\"");
      *io.out << FkJson(robot, ParseJointsJson(value["q"], where)).dump() << "\n";
    });
    return kExitOk;
  }
  if (o.q.size() != 6) {
    throw std::runtime_error(fmt::format("--q: expected 6 joint values, got {}", o.q.size()));
  }
  JointVector q;
  for (int k = 0; k < 6; ++k) {
    if (!std::isfinite(o.q[k]))
      throw std::runtime_error(fmt::format("--q: value {} is not finite", k + 1));
    q[k] = o.degrees ? DegToRad(o.q[k]) : o.q[k];
  }
  const json fk = FkJson(robot, q);
  if (o.json) {
    *io.out << DumpJson(fk) << "\n";
    return kExitOk;
  }
  KinematicState state;
  ForwardKinematics(robot, q, &state);
  const Vector3 p = state.X_BT.translation();
  const Vector3 rpy = RpyFromRotation(state.X_BT.linear());
  const Eigen::Quaterniond quat(state.X_BT.linear());
  std::ostream& out = *io.out;
  out << fmt::format("q (deg)    {:.4f}\n", fmt::join(ToDegrees(q), " "));
  out << fmt::format("p_BT (m)   {:.6f} {:.6f} {:.6f}\n", p.x(), p.y(), p.z());
  out << fmt::format("rpy (deg)  {:.4f} {:.4f} {:.4f}\n", RadToDeg(rpy.x()), RadToDeg(rpy.y()),
                     RadToDeg(rpy.z()));
  out << fmt::format("quat wxyz  {:.8f} {:.8f} {:.8f} {:.8f}\n", quat.w(), quat.x(), quat.y(),
                     quat.z());
  out << "X_BT\n";
  for (int r = 0; r < 4; ++r) {
    out << fmt::format("  {:12.8f} {:12.8f} {:12.8f} {:12.8f}\n", state.X_BT.matrix()(r, 0),
                       state.X_BT.matrix()(r, 1), state.X_BT.matrix()(r, 2),
                       state.X_BT.matrix()(r, 3));
  }
  out << "joint origins p_BJ (m)\n";
  for (int k = 0; k < 6; ++k) {
    out << fmt::format("  J{} {:10.6f} {:10.6f} {:10.6f}\n", k + 1, state.p_BJ[k].x(),
                       state.p_BJ[k].y(), state.p_BJ[k].z());
  }
  const Jacobian J = TcpJacobian(state);
  out << "J (about the TCP, base frame, linear rows first)\n";
  for (int r = 0; r < 6; ++r) {
    const std::array<double, 6> row{J(r, 0), J(r, 1), J(r, 2), J(r, 3), J(r, 4), J(r, 5)};
    out << fmt::format("  {:10.6f}\n", fmt::join(row, " "));
  }
  return kExitOk;
}

int RunIk(const RobotOptions& o, const Io& io) {
  const Robot robot = LoadFromOptions(o);
  IkResult result;
  if (!o.batch.empty()) {
    ForEachBatchLine(o.batch, [&](const json& value, const std::string& where) {
      if (!value.contains("X_BT")) throw std::runtime_error(where + ": missing key \"X_BT\"");
      InverseKinematics(robot, ParsePoseMatrix(value["X_BT"], where), {}, &result);
      *io.out << IkJson(result).dump() << "\n";
    });
    return kExitOk;
  }
  if (o.pose.size() != 7) {
    throw std::runtime_error(
        fmt::format("--pose: expected X Y Z QW QX QY QZ (7 values), got {}", o.pose.size()));
  }
  for (int i = 0; i < 7; ++i) {
    if (!std::isfinite(o.pose[i])) {
      throw std::runtime_error(fmt::format("--pose: value {} is not finite", i + 1));
    }
  }
  Eigen::Quaterniond quat(o.pose[3], o.pose[4], o.pose[5], o.pose[6]);
  if (quat.norm() < 1e-9) throw std::runtime_error("--pose: the quaternion is zero");
  quat.normalize();
  Isometry3 X_BT = Isometry3::Identity();
  X_BT.linear() = quat.toRotationMatrix();
  X_BT.translation() = Vector3(o.pose[0], o.pose[1], o.pose[2]);
  InverseKinematics(robot, X_BT, {}, &result);
  if (o.json) {
    *io.out << DumpJson(IkJson(result)) << "\n";
  } else if (result.solutions.empty()) {
    *io.out << "unreachable: no joint solution inside the limits for this pose\n";
  } else {
    *io.out << fmt::format("{} solution(s){}{}\n", result.solutions.size(),
                           result.singular ? " (singular pose)" : "",
                           result.numeric ? " (numeric fallback)" : "");
    *io.out << fmt::format("{:<20}{}\n", "branch", "q (deg)");
    for (const IkSolution& s : result.solutions) {
      *io.out << fmt::format("{:<20}{:9.3f}\n", ToString(s.branch), fmt::join(ToDegrees(s.q), " "));
    }
  }
  return result.solutions.empty() ? kExitNegative : kExitOk;
}

}  // namespace

void SetupRobotCommand(CLI::App& app, CommandRunner* runner) {
  CLI::App* robot = app.add_subcommand("robot", "Inspect a robot: chain, limits, IK, FK");
  robot->require_subcommand(1);
  auto options = std::make_shared<RobotOptions>();

  CLI::App* info = robot->add_subcommand("info", "Chain, limits, IK kind and parameters, L, reach");
  AddCommonOptions(info, options.get());
  info->callback(
      [runner, options] { *runner = [options](const Io& io) { return RunInfo(*options, io); }; });

  CLI::App* fk =
      robot->add_subcommand("fk", "Forward kinematics: TCP pose, Jacobian, joint origins");
  AddCommonOptions(fk, options.get());
  fk->add_option("--q", options->q, "Six joint values (radians, or degrees with --deg)")
      ->expected(6);
  fk->add_flag("--deg", options->degrees, "--q is in degrees");
  fk->add_option("--batch", options->batch, "JSON lines {\"q\":[6]} from FILE or - (stdin)");
  fk->callback(
      [runner, options] { *runner = [options](const Io& io) { return RunFk(*options, io); }; });

  CLI::App* ik = robot->add_subcommand("ik", "Inverse kinematics: every solution with its branch");
  AddCommonOptions(ik, options.get());
  ik->add_option("--pose", options->pose, "TCP pose X Y Z QW QX QY QZ (m, unit quaternion)")
      ->expected(7);
  ik->add_option("--batch", options->batch, "JSON lines {\"X_BT\":[[4x4]]} from FILE or - (stdin)");
  ik->callback(
      [runner, options] { *runner = [options](const Io& io) { return RunIk(*options, io); }; });
}

}  // namespace roboplace::app
