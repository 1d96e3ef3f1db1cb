// Writing a scene back as YAML (SceneToYaml), as the reader reads it.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "input_checks.h"
#include "io/sha256.h"
#include "roboplace/core/conditioning.h"
#include "roboplace/core/urdf_loader.h"
#include "roboplace/planner/scene.h"
#include "yaml_reader.h"

namespace roboplace::planner {
namespace fs = std::filesystem;

namespace {

void EmitVector(YAML::Emitter& out, const Vector3& v) {
  out << YAML::Flow << YAML::BeginSeq << v.x() << v.y() << v.z() << YAML::EndSeq;
}

void EmitPose(YAML::Emitter& out, const Isometry3& X) {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "xyz" << YAML::Value;
  EmitVector(out, X.translation());
  out << YAML::Key << "rpy_deg" << YAML::Value;
  EmitVector(out, RpyFromRotation(X.linear()) * (180.0 / kPi));
  out << YAML::EndMap;
}

void EmitBounds(YAML::Emitter& out, const Bounds& b) {
  out << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "x" << YAML::Value << YAML::Flow << YAML::BeginSeq << b.x_min << b.x_max
      << YAML::EndSeq;
  out << YAML::Key << "y" << YAML::Value << YAML::Flow << YAML::BeginSeq << b.y_min << b.y_max
      << YAML::EndSeq;
  out << YAML::EndMap;
}

}  // namespace

std::string SceneToYaml(const Scene& scene, const std::string& path) {
  fs::path folder = fs::absolute(fs::path(path)).parent_path();
  auto relative = [&](const std::string& file) {
    const fs::path rel = fs::absolute(file).lexically_normal().lexically_relative(folder);
    return rel.empty() ? file : rel.generic_string();
  };
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << scene.name;
  out << YAML::Key << "robots" << YAML::Value << YAML::BeginSeq;
  for (const SceneRobot& robot : scene.robots) {
    out << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << robot.name;
    out << YAML::Key << "urdf" << YAML::Value << relative(robot.urdf_path);
    if (!robot.tool_path.empty()) {
      out << YAML::Key << "tool" << YAML::Value << relative(robot.tool_path);
    }
    out << YAML::Key << "role" << YAML::Value << ToString(robot.role);
    out << YAML::Key << "base" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "z"
        << YAML::Value << robot.base_z << YAML::Key << "yaw_deg" << YAML::Value
        << RadToDeg(robot.base_yaw) << YAML::EndMap;
    if (robot.start) {
      out << YAML::Key << "start" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "x"
          << YAML::Value << robot.start->x() << YAML::Key << "y" << YAML::Value << robot.start->y()
          << YAML::EndMap;
    }
    if (robot.posture.automatic) {
      out << YAML::Key << "posture" << YAML::Value << "auto";
    } else {
      const IkBranch& b = robot.posture.branch;
      out << YAML::Key << "posture" << YAML::Value << YAML::Flow << YAML::BeginMap;
      out << YAML::Key << "shoulder" << YAML::Value << (b.shoulder_front ? "front" : "back");
      out << YAML::Key << "elbow" << YAML::Value << (b.elbow_up ? "up" : "down");
      out << YAML::Key << "wrist" << YAML::Value << (b.wrist_flip ? "flip" : "noflip");
      out << YAML::EndMap;
    }
    if (robot.bounds) {
      out << YAML::Key << "bounds" << YAML::Value;
      EmitBounds(out, *robot.bounds);
    }
    if (!robot.collision_meshes) out << YAML::Key << "collision" << YAML::Value << "primitives";
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "patient" << YAML::Value << YAML::BeginMap << YAML::Key << "X_WP"
      << YAML::Value;
  EmitPose(out, scene.X_WP);
  out << YAML::EndMap;
  out << YAML::Key << "trajectories" << YAML::Value << YAML::BeginSeq;
  for (const Trajectory& t : scene.trajectories) {
    out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << t.name;
    out << YAML::Key << "entry" << YAML::Value;
    EmitVector(out, t.p_PE);
    out << YAML::Key << "target" << YAML::Value;
    EmitVector(out, t.p_PG);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  const Weights& w = scene.weights;
  out << YAML::Key << "weights" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "k1" << YAML::Value << w.k1 << YAML::Key << "k2" << YAML::Value << w.k2;
  out << YAML::Key << "k3" << YAML::Value << w.k3;
  out << YAML::Key << "k_clearance" << YAML::Value << w.k_clearance;
  out << YAML::Key << "clearance_margin" << YAML::Value << w.clearance_margin << YAML::EndMap;
  out << YAML::Key << "bounds" << YAML::Value;
  EmitBounds(out, scene.bounds);
  const PlanOptions& o = scene.options;
  out << YAML::Key << "options" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "solver" << YAML::Value << ToString(o.solver);
  out << YAML::Key << "starts" << YAML::Value << o.starts;
  out << YAML::Key << "seed" << YAML::Value << o.seed;
  out << YAML::Key << "roll" << YAML::Value << ToString(o.roll);
  out << YAML::Key << "threads" << YAML::Value;
  if (o.threads == 0) {
    out << "auto";
  } else {
    out << o.threads;
  }
  out << YAML::Key << "insertion_samples" << YAML::Value << o.insertion_samples;
  out << YAML::Key << "max_evaluations" << YAML::Value << o.max_evaluations;
  out << YAML::Key << "replans" << YAML::Value << o.replans;
  if (o.clearance_meshes != PlanOptions::ClearanceMeshes::kHull) {
    out << YAML::Key << "clearance_meshes" << YAML::Value
        << (o.clearance_meshes == PlanOptions::ClearanceMeshes::kExact ? "exact" : "cover");
  }
  if (o.planning_joint_margin) {
    out << YAML::Key << "planning_joint_margin_deg" << YAML::Value
        << RadToDeg(*o.planning_joint_margin);
  }
  out << YAML::EndMap;
  const VerificationOptions& v = scene.verification;
  out << YAML::Key << "verification" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "step" << YAML::Value << v.step;
  out << YAML::Key << "joint_margin_deg" << YAML::Value << RadToDeg(v.joint_margin);
  out << YAML::Key << "max_joint_step_deg" << YAML::Value << RadToDeg(v.max_joint_step);
  out << YAML::Key << "max_condition_number" << YAML::Value << v.max_condition_number;
  out << YAML::Key << "clearance_margin" << YAML::Value << v.clearance_margin;
  out << YAML::Key << "robustness_samples" << YAML::Value << v.robustness_samples;
  out << YAML::Key << "robustness_translation" << YAML::Value << v.robustness_translation;
  out << YAML::Key << "robustness_rotation_deg" << YAML::Value << RadToDeg(v.robustness_rotation);
  out << YAML::EndMap;
  if (!scene.environment.empty()) {
    out << YAML::Key << "environment" << YAML::Value << YAML::BeginSeq;
    for (const EnvironmentObject& object : scene.environment) {
      const Shape& shape = object.shape.shape;
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "name" << YAML::Value << object.name;
      out << YAML::Key << ToString(shape.kind) << YAML::Value << YAML::Flow << YAML::BeginMap;
      switch (shape.kind) {
        case ShapeKind::kBox:
          out << YAML::Key << "size" << YAML::Value;
          EmitVector(out, shape.size);
          break;
        case ShapeKind::kSphere:
          out << YAML::Key << "radius" << YAML::Value << shape.radius;
          break;
        case ShapeKind::kCylinder:
        case ShapeKind::kCapsule:
          out << YAML::Key << "radius" << YAML::Value << shape.radius << YAML::Key << "length"
              << YAML::Value << shape.length;
          break;
        case ShapeKind::kMesh:
          out << YAML::Key << "file" << YAML::Value << relative(object.mesh_file);
          out << YAML::Key << "scale" << YAML::Value;
          EmitVector(out, object.mesh_scale);
          break;
      }
      out << YAML::EndMap << YAML::Key << "pose" << YAML::Value;
      EmitPose(out, object.shape.X_LS);
      out << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  if (scene.landmark) {
    out << YAML::Key << "landmark" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << scene.landmark->name;
    out << YAML::Key << "xy" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << scene.landmark->p_W.x() << scene.landmark->p_W.y() << YAML::EndSeq << YAML::EndMap;
  }
  if (!scene.allowed_contacts.empty()) {
    out << YAML::Key << "allowed_contacts" << YAML::Value << YAML::BeginSeq;
    for (const auto& [a, b] : scene.allowed_contacts) {
      out << YAML::Flow << YAML::BeginSeq << a << b << YAML::EndSeq;
    }
    out << YAML::EndSeq;
  }
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace roboplace::planner
