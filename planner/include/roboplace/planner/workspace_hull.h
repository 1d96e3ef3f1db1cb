// Reachable workspace hulls and the floor regions they give, for initial guesses and reports.
//
// The wrist centre (joint-5 origin) of a robot is sampled by forward kinematics over its joint
// ranges (fixed seed) and wrapped in a 3D convex hull (CGAL, in the base frame B). A base at
// height z with the scene's yaw can serve a pose only if that pose's wrist centre lies in the
// hull placed at the base; for the wrist point w this confines the base to the slice at height z
// of the reflected hull w - R_z(yaw) H, a convex polygon. (With the tool mounted across the flange
// the wrist centre lies on a circle about the tool axis, where the roll puts it; each hull face
// is then kept only where it cuts off the whole circle.) Intersecting these over every pose a
// robot must take (all trajectories, entry to target) and its bounds gives the robot's floor
// region in W: a necessary condition (the hull ignores the orientation limits and fills the
// small hole around the shoulder), cheap and good for starts. CGAL stays inside the .cc file.
#pragma once

#include <random>
#include <vector>

#include "roboplace/core/robot.h"
#include "roboplace/planner/scene.h"

namespace roboplace::planner {

/// A convex polytope in the robot's base frame: { p : normal_f . p <= offset_f for every f }.
struct WristHull {
  std::vector<Vector3> vertices;  ///< Hull vertices, B.
  std::vector<Vector3> normals;   ///< Unit outward face normals, B.
  std::vector<double> offsets;    ///< Face plane offsets, m.
  int samples = 0;                ///< FK samples it was built from.
  bool Contains(const Vector3& p_B, double tolerance = 0.0) const;
};

struct WorkspaceHullOptions {
  int samples = 8000;  ///< FK samples of the wrist centre per robot.
  unsigned seed = 7;   ///< Fixed: the hull is a deterministic function of the robot.
};

/// Convex hull of the sampled joint-5 origins of `robot`, in its base frame.
WristHull ComputeWristHull(const Robot& robot, const WorkspaceHullOptions& options = {});

/// A convex polygon on the floor (W, counter-clockwise); empty when no base position works.
struct FloorRegion {
  int robot = 0;
  std::vector<Vector2> polygon;
  bool empty() const { return polygon.size() < 3; }
  double Area() const;
  Vector2 Centroid() const;
  bool Contains(const Vector2& p_W) const;
  /// Uniform sample inside (rejection in the bounding box, two UniformReal draws per try: y,
  /// then x); the centroid after 1000 misses.
  Vector2 Sample(std::mt19937_64& rng) const;
};

/// The floor region of every robot of the scene (in scene order), from which each of its wrist
/// points is inside its hull, clipped to the robot's bounds.
std::vector<FloorRegion> ComputeFloorRegions(const Scene& scene,
                                             const WorkspaceHullOptions& options = {});

/// Same with hulls already computed (one per robot, scene order).
std::vector<FloorRegion> ComputeFloorRegions(const Scene& scene,
                                             const std::vector<WristHull>& hulls);

}  // namespace roboplace::planner
