// Orthographic projections of the scene for the report (private to report/): collision shapes
// of links, tools and environment objects as projected outlines, and a robot's kinematic
// skeleton, in metres on the view plane.
//
// Views (all in the world frame W, z up):
//   top   - looking down -z:            u = x, v = y, depth = z
//   side  - from -y looking along +y:   u = x, v = z, depth = -y
//   front - from +x looking along -x:   u = y, v = z, depth = x
// A larger depth is nearer the viewer and is painted later.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "roboplace/core/geometry.h"
#include "roboplace/core/pose.h"
#include "roboplace/core/robot.h"
#include "roboplace/planner/scene.h"

namespace roboplace::report::internal {

enum class View { kTop, kSide, kFront };
const char* ViewName(View view);
/// Axis names of the view's horizontal and vertical directions, e.g. "x", "z".
const char* ViewAxisU(View view);
const char* ViewAxisV(View view);

using Vector2 = Eigen::Vector2d;

/// (u, v) of a world point in the view plane.
Vector2 Project(View view, const Vector3& p_W);
/// Depth of a world point along the view direction (larger = nearer the viewer).
double Depth(View view, const Vector3& p_W);

/// Per-render cache of reduced mesh vertex sets: a mesh with many vertices is replaced, for
/// drawing, by its support points along about 600 directions (hull vertices; the projected
/// outline is then within 0.3 % of the mesh's radius), computed once per mesh.
class MeshCache {
 public:
  const std::vector<Vector3>& SupportPoints(const TriangleMesh& mesh);

 private:
  std::map<const TriangleMesh*, std::vector<Vector3>> points_;
};

/// Projected outline (convex hull) of a shape placed at X_WS: exact for boxes and small meshes
/// (their vertices), sampled for spheres, cylinders and capsules, and from the cached support
/// points for large meshes when a cache is given.
std::vector<Vector2> ShapeOutline(const Shape& shape, const Isometry3& X_WS, View view,
                                  MeshCache* cache = nullptr);

/// One filled outline to paint.
struct Body {
  std::vector<Vector2> outline;
  double depth = 0.0;
  std::string css_class;
  std::string name;  ///< Tooltip: "guide/link_3", "table".
};

/// A robot in one configuration, projected.
struct RobotFigure {
  std::vector<Body> bodies;       ///< Link and tool shapes.
  std::vector<Vector2> skeleton;  ///< Base, joint origins J1..J6, flange, TCP.
  Vector2 j5 = Vector2::Zero();   ///< Origin of joint 5.
  Vector2 tcp = Vector2::Zero();
};

/// The robot at q with base pose X_WB; `css_class` is added to every body ("r0 link" etc.).
RobotFigure PoseFigure(const Robot& robot, const std::string& robot_name, const Isometry3& X_WB,
                       const JointVector& q, View view, const std::string& link_class,
                       const std::string& tool_class, MeshCache* cache = nullptr);

/// Only the links attached to the base frame (the robot's footprint), at X_WB.
std::vector<Body> BaseBodies(const Robot& robot, const std::string& robot_name,
                             const Isometry3& X_WB, View view, const std::string& css_class,
                             MeshCache* cache = nullptr);

/// Environment objects of the scene, projected.
std::vector<Body> EnvironmentBodies(const planner::Scene& scene, View view,
                                    MeshCache* cache = nullptr);

/// Outer bound of the distance from the base z axis that the TCP can reach at height z_W
/// (triangle inequality over the chain from joint 2 on); 0 when the height is out of reach.
double ReachRadiusAtHeight(const Robot& robot, const Isometry3& X_WB, double z_W);

/// Axis-aligned bounds of 2-D points, grown by each call.
struct Bounds2 {
  double u_min = 1e300, u_max = -1e300, v_min = 1e300, v_max = -1e300;
  void Add(const Vector2& p);
  void Add(const std::vector<Vector2>& points);
  bool empty() const { return u_min > u_max; }
  void Pad(double margin);
};

}  // namespace roboplace::report::internal
