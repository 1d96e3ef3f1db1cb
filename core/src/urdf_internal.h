// The URDF loader's parts (private to core/): the raw XML checks and the urdfdom parse
// (urdf_parse.cc), a link's collision geometry with its meshes (urdf_collision.cc), and the small
// conversions they share. urdf_loader.cc builds the chain from them.
#pragma once

#include <urdf_model/model.h>
#include <urdf_world/types.h>

#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "roboplace/core/geometry.h"
#include "roboplace/core/pose.h"
#include "roboplace/core/urdf_loader.h"

namespace roboplace::internal {

/// The names joined with `separator`.
std::string JoinNames(const std::vector<std::string>& names, const char* separator = ", ");

/// A urdfdom pose as a rigid transform.
Isometry3 ToIsometry(const urdf::Pose& pose);

/// Checks what urdfdom would reject without saying where, or accept silently (bad numbers,
/// origins, names); throws std::runtime_error naming `source`, the element and the text.
void CheckRawUrdfXml(const std::string& xml, const std::string& source);

/// Parses the URDF with urdfdom, its console messages captured into the exception's message.
urdf::ModelInterfaceSharedPtr ParseWithUrdfdom(const std::string& xml, const std::string& source);

/// Reads the collision geometry of links: primitives checked, meshes resolved (package://,
/// file://, paths relative to the URDF) and loaded once per file and scale.
class CollisionReader {
 public:
  CollisionReader(const std::string& source, const RobotLoadOptions& options);

  /// The link's collision shapes in its frame; meshes are skipped with kinematics_only.
  std::vector<PlacedShape> Read(const urdf::Link& link);

 private:
  [[noreturn]] void Fail(const std::string& what) const;
  std::shared_ptr<const TriangleMesh> LoadMesh(const urdf::Mesh& mesh, const std::string& where);
  std::filesystem::path ResolveMesh(const std::string& uri, const std::string& where) const;

  const std::string& source_;
  const RobotLoadOptions& options_;
  std::filesystem::path urdf_dir_;
  std::map<std::string, std::shared_ptr<const TriangleMesh>> meshes_;
};

}  // namespace roboplace::internal
