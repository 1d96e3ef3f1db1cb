// Collision geometry of robot links, tools and the environment.
//
// Shapes follow URDF: a box is centred on its frame with full edge lengths `size`; a cylinder
// and a capsule run along their local z axis, centred, with total length `length` (for the
// capsule, the length of the segment between the two hemisphere centres); a mesh holds
// triangles in its own frame, already scaled, in metres. Each placed shape carries the pose of
// its frame S in the frame of the body that owns it (X_LS for a link L).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "roboplace/core/pose.h"

namespace roboplace {

/// A triangle mesh, in metres, in its own frame.
struct TriangleMesh {
  std::vector<Vector3> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::string source;  ///< File it was read from, for messages.
};

enum class ShapeKind { kBox, kCylinder, kSphere, kCapsule, kMesh };
const char* ToString(ShapeKind kind);

struct Shape {
  ShapeKind kind = ShapeKind::kSphere;
  Vector3 size = Vector3::Zero();  ///< kBox: full edge lengths, metres.
  double radius = 0.0;             ///< kCylinder, kSphere, kCapsule, metres.
  double length = 0.0;             ///< kCylinder, kCapsule, metres, along local z.
  std::shared_ptr<const TriangleMesh> mesh;  ///< kMesh only; scaled, metres.
};

/// A shape placed in the frame of the body that owns it.
struct PlacedShape {
  Shape shape;
  Isometry3 X_LS = Isometry3::Identity();  ///< Shape frame S in the owner's frame L.
};

/// Loads a triangle mesh (STL, and whatever else assimp reads) and scales it.
/// Throws std::runtime_error naming the file when it is missing or unreadable.
TriangleMesh LoadTriangleMesh(const std::string& path, const Vector3& scale);

/// Radius of the smallest origin-centred sphere (in the owner frame) enclosing the shape,
/// used for cheap broad-phase bounds and drawing.
double BoundingRadius(const PlacedShape& placed);

}  // namespace roboplace
