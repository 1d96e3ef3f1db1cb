#include "roboplace/planner/collision_world.h"

#include <fcl/fcl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <tuple>

#include "collision/mesh_hull.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/urdf_loader.h"
#include "test_support.h"

namespace roboplace::planner {
namespace {

constexpr double kInfinityForTest = std::numeric_limits<double>::infinity();

using ::testing::HasSubstr;

Shape Sphere(double radius) {
  Shape shape;
  shape.kind = ShapeKind::kSphere;
  shape.radius = radius;
  return shape;
}

Shape Box(double x, double y, double z) {
  Shape shape;
  shape.kind = ShapeKind::kBox;
  shape.size = Vector3(x, y, z);
  return shape;
}

// A cylinder or capsule along its local z.
Shape Round(ShapeKind kind, double radius, double length) {
  Shape shape;
  shape.kind = kind;
  shape.radius = radius;
  shape.length = length;
  return shape;
}
Shape Cylinder(double radius, double length) { return Round(ShapeKind::kCylinder, radius, length); }
Shape Capsule(double radius, double length) { return Round(ShapeKind::kCapsule, radius, length); }

// A closed triangulated box of full edge lengths `size`, centred on its frame.
Shape MeshBox(const Vector3& size) {
  auto mesh = std::make_shared<TriangleMesh>();
  for (int i = 0; i < 8; ++i) {
    mesh->vertices.push_back(
        0.5 * Vector3(i & 1 ? 1 : -1, i & 2 ? 1 : -1, i & 4 ? 1 : -1).cwiseProduct(size));
  }
  mesh->triangles = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                     {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  mesh->source = "box built in code";
  Shape shape;
  shape.kind = ShapeKind::kMesh;
  shape.mesh = mesh;
  return shape;
}

Isometry3 At(double x, double y, double z, const Vector3& rpy = Vector3::Zero()) {
  return MakePose(Vector3(x, y, z), rpy);
}

EnvironmentObject Object(const std::string& name, const Shape& shape, const Isometry3& X_WS) {
  return EnvironmentObject{name, PlacedShape{shape, X_WS}};
}

// The shipped KR6 R900 with a shipped tool, loaded once per tool file.
std::shared_ptr<const Robot> Kr6(const std::string& tool) {
  static std::map<std::string, std::shared_ptr<const Robot>> cache;
  auto& robot = cache[tool];
  if (!robot) {
    RobotLoadOptions options;
    options.tool_file = roboplace::testing::DataPath("tools/" + tool);
    robot = std::make_shared<const Robot>(
        LoadRobotFromUrdf(roboplace::testing::DataPath("robots/kuka_kr6r900sixx.urdf"), options));
  }
  return robot;
}

SceneRobot Member(const std::string& name, std::shared_ptr<const Robot> robot) {
  SceneRobot member;
  member.name = name;
  member.robot = std::move(robot);
  return member;
}

Isometry3 BaseAt(double x, double y, double yaw) { return At(x, y, 0.0, Vector3(0.0, 0.0, yaw)); }

// --- Distances of hand-placed primitives against analytic values. -----------------------------

TEST(CollisionWorld, SphereSphereDistanceIsAnalytic) {
  Scene scene;
  scene.environment = {Object("a", Sphere(0.1), At(0, 0, 0)),
                       Object("b", Sphere(0.05), At(0.3, 0.1, -0.2))};
  const CollisionWorld world(scene);
  EXPECT_NEAR(world.Distance("a", "b"), std::sqrt(0.09 + 0.01 + 0.04) - 0.15, 1e-6);
}

TEST(CollisionWorld, BoxSphereDistanceIsAnalyticOnAFaceAndAtACorner) {
  Scene scene;
  // A box of half sizes (0.1, 0.2, 0.3) turned 90 deg about z: half sizes (0.2, 0.1, 0.3) in W.
  scene.environment = {Object("box", Box(0.2, 0.4, 0.6), At(1, 0, 0, Vector3(0, 0, kPi / 2))),
                       Object("face", Sphere(0.05), At(1.0, 0.5, 0.1)),
                       Object("corner", Sphere(0.05), At(1.5, 0.4, 0.7))};
  const CollisionWorld world(scene);
  EXPECT_NEAR(world.Distance("box", "face"), 0.5 - 0.1 - 0.05, 1e-6);
  EXPECT_NEAR(world.Distance("box", "corner"), Vector3(0.3, 0.3, 0.4).norm() - 0.05, 1e-6);
}

TEST(CollisionWorld, CapsuleCapsuleDistanceIsAnalyticForSkewAndEndToEndAxes) {
  Scene scene;
  // a: axis along z, z in [-0.2, 0.2]; b: axis along x (pitch 90 deg) at y = 0.2, z = 0.1;
  // c: along z, z in [0.3, 0.7], offset 0.1 in x, so the nearest points are the two ends.
  scene.environment = {Object("a", Capsule(0.03, 0.4), At(0, 0, 0)),
                       Object("b", Capsule(0.02, 0.3), At(0, 0.2, 0.1, Vector3(0, kPi / 2, 0))),
                       Object("c", Capsule(0.02, 0.4), At(0.1, 0, 0.5))};
  const CollisionWorld world(scene);
  EXPECT_NEAR(world.Distance("a", "b"), 0.2 - 0.05, 1e-6);
  EXPECT_NEAR(world.Distance("a", "c"), std::sqrt(0.01 + 0.01) - 0.05, 1e-6);
}

TEST(CollisionWorld, OverlappingPrimitivesGiveTheirPenetrationDepth) {
  Scene scene;
  scene.environment = {Object("a", Sphere(0.1), At(0, 0, 0)),
                       Object("b", Sphere(0.1), At(0.15, 0, 0)),
                       Object("box", Box(0.2, 0.2, 0.2), At(0, 0, -0.15))};
  const CollisionWorld world(scene);
  EXPECT_NEAR(world.Distance("a", "b"), -0.05, 1e-4);
  // Sphere a reaches 0.1 below its centre, the box top is at -0.05: depth 0.05.
  EXPECT_NEAR(world.Distance("a", "box"), -0.05, 1e-4);
}

// Two UR5 shoulders (cylinders r 60 mm, 114 mm long) on the same axis, turned differently about
// it: FCL's EPA (its signed distance) throws on the degenerate polytope. The answer is a contact at
// least as deep as the true one (114 mm: out along the axis), from FCL's collision query, with no
// failure to fall back from.
TEST(CollisionWorld, CoaxialEqualCylindersAreAContactNotAnFclError) {
  // The poses FCL printed with its exception, digit for digit.
  auto turned = [](double c, double s) {
    Isometry3 X_WS = Isometry3::Identity();
    X_WS.linear() << c, -s, 0, s, c, 0, 0, 0, 1;
    X_WS.translation() = Vector3(0, 0, 0.99715900000000001757);
    return X_WS;
  };
  Scene scene;
  scene.environment = {
      Object("a", Cylinder(0.06, 0.114), turned(-0.82569376723710852239, 0.56411860698419769022)),
      Object("b", Cylinder(0.06, 0.114), turned(-0.90512690391620787, 0.42514149151436603224))};
  const CollisionWorld world(scene);
  double distance = 0.0;
  ASSERT_NO_THROW(distance = world.Distance("a", "b"));
  EXPECT_TRUE(std::isfinite(distance));
  EXPECT_LE(distance, -0.114 + 1e-4);
  EXPECT_GE(distance, -2.0 * std::hypot(0.06, 0.057) - 1e-12);  // The spheres' overlap at most.
  EXPECT_EQ(world.statistics().fcl_failures, 0);
}

// A UR5's base cylinder (r 60 mm, 40 mm long) standing exactly on the table top: FCL 0.7's EPA
// asserted (isOutsidePolytopeFace), which aborted the plan of a scene whose cart was at table
// height. Touching, the pair is a contact of about no depth, not a SIGABRT.
TEST(CollisionWorld, ACylinderStandingOnABoxIsAContactNotAnFclAssertion) {
  Scene scene;
  scene.environment = {
      Object("base", Cylinder(0.06, 0.04),
             At(0.33333333333333326, 0.33333333333333326, 0.92, Vector3(0, 0, kPi / 4))),
      Object("table", Box(1.9, 0.55, 0.06), At(1.06, 0, 0.87))};
  const CollisionWorld world(scene);
  double distance = 1.0;
  ASSERT_NO_THROW(distance = world.Distance("base", "table"));
  EXPECT_LE(distance, 0.0);
  EXPECT_GE(distance, -1e-3);
  EXPECT_EQ(world.statistics().fcl_failures, 0);
  // Lifted 1 mm, FCL answers itself, exactly.
  CollisionWorld lifted(scene);
  lifted.SetObjectPose("base",
                       At(0.33333333333333326, 0.33333333333333326, 0.921, Vector3(0, 0, kPi / 4)));
  EXPECT_NEAR(lifted.Distance("base", "table"), 0.001, 1e-9);
  EXPECT_EQ(lifted.statistics().fcl_failures, 0);
}

// Two long parallel cylinders of radius r with axes s apart overlap by 2 r - s. Deep (an arm
// through another), the depth comes to 0.1 mm, in few EPA steps (FCL's default tolerance takes
// milliseconds per pair there); shallow, to FCL's default tolerance.
TEST(CollisionWorld, PenetrationOfCurvedSurfacesIsExactWhenShallowAndToATenthOfAMmWhenDeep) {
  Scene scene;
  const Vector3 along_x(0, kPi / 2, 0);
  scene.environment = {Object("a", Cylinder(0.05, 0.6), At(0, 0, 0, along_x)),
                       Object("deep", Cylinder(0.05, 0.6), At(0, 0.03, 0.01, along_x)),
                       Object("shallow", Cylinder(0.05, 0.6), At(0, 0.0985, 0, along_x))};
  const CollisionWorld world(scene);
  EXPECT_NEAR(world.Distance("a", "deep"), std::hypot(0.03, 0.01) - 0.1, 1e-4);
  EXPECT_LT(world.Distance("a", "deep"), -0.05);
  EXPECT_NEAR(world.Distance("a", "shallow"), 0.0985 - 0.1, 2e-6);
}

// --- Distances of convex primitives against separating-axis duality. ----------------------------
//
// For two disjoint convex shapes the distance is the largest gap between their projections onto
// a line, over all directions u: -h_b(-u) - h_a(u) with h the support function. The reference
// below maximises that gap over the sphere of directions (a dense spiral of starts, then a pattern
// search), with support functions written here from the shapes' definitions: it shares nothing
// with FCL's GJK or with the world's certificate.

struct ConvexForTest {
  Shape shape;
  Isometry3 X_WS;
};

double SupportForTest(const ConvexForTest& convex, const Vector3& u) {
  const Vector3 u_S = convex.X_WS.linear().transpose() * u;
  const double centre = u.dot(convex.X_WS.translation());
  const Shape& shape = convex.shape;
  if (shape.kind == ShapeKind::kBox) return centre + 0.5 * shape.size.dot(u_S.cwiseAbs());
  // A cylinder along its z: the farther cap, then the rim point farthest along u.
  const double along = u_S.z();
  return centre + 0.5 * shape.length * std::abs(along) +
         shape.radius * std::sqrt(std::max(0.0, 1.0 - along * along));
}

double GapForTest(const ConvexForTest& a, const ConvexForTest& b, const Vector3& u) {
  return -SupportForTest(b, -u) - SupportForTest(a, u);
}

double SeparatingAxisDistance(const ConvexForTest& a, const ConvexForTest& b) {
  Vector3 best_u = (b.X_WS.translation() - a.X_WS.translation()).normalized();
  double best = GapForTest(a, b, best_u);
  constexpr int kDirections = 4000;  // A Fibonacci spiral over the sphere.
  for (int i = 0; i < kDirections; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / kDirections;
    const double phi = i * kPi * (3.0 - std::sqrt(5.0));
    const double rho = std::sqrt(1.0 - z * z);
    const Vector3 u(rho * std::cos(phi), rho * std::sin(phi), z);
    const double gap = GapForTest(a, b, u);
    if (gap > best) {
      best = gap;
      best_u = u;
    }
  }
  // Pattern search over the tangent plane, its poll turned at every step: the gap is concave
  // and homogeneous in u (a convex problem over the unit ball), but not smooth, and a fixed poll
  // stalls on its ridges.
  constexpr int kPoll = 16;
  int turn = 0;
  for (double step = 0.05; step > 1e-10;) {
    const Vector3 e1 = best_u.unitOrthogonal();
    const Vector3 e2 = best_u.cross(e1);
    bool improved = false;
    for (int k = 0; k < kPoll; ++k) {
      const double theta = 2.0 * kPi * k / kPoll + 0.618 * ++turn;
      const Vector3 u =
          (best_u + step * (std::cos(theta) * e1 + std::sin(theta) * e2)).normalized();
      const double gap = GapForTest(a, b, u);
      if (gap > best) {
        best = gap;
        best_u = u;
        improved = true;
      }
    }
    if (!improved) step *= 0.7;
  }
  return best;
}

double WorldDistance(const ConvexForTest& a, const ConvexForTest& b) {
  Scene scene;
  scene.environment = {Object("a", a.shape, a.X_WS), Object("b", b.shape, b.X_WS)};
  return CollisionWorld(scene).Distance("a", "b");
}

Isometry3 PoseFromRows(const std::array<double, 12>& rows) {
  Isometry3 X = Isometry3::Identity();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 4; ++j) X.matrix()(i, j) = rows[4 * i + j];
  }
  return X;
}

// Two cylinders met in a plan (a KR6's link 4 and a drill): FCL 0.7's libccd GJK answers 61.8 mm,
// 42 mm more than they are apart; its other solver answers right here but overstates a cylinder
// and a box elsewhere. The world's answers are certified by their witness points.
TEST(CollisionWorld, MeasuresTwoCylindersWhereFclsGjkOverstatesTheirDistance) {
  const ConvexForTest link{
      Cylinder(0.06, 0.24),
      PoseFromRows({-0.781582182790922, -0.608600129739293, 0.136876490403188, -0.22496389751675,
                    -0.492434955706337, 0.736648370843841, 0.463526689772674, -0.19742471998202,
                    -0.382932247195605, 0.294881433485444, -0.875447219564545, 1.2481922137763})};
  const ConvexForTest drill{
      Cylinder(0.03, 0.11),
      PoseFromRows({0.740035794109772, 0.367561570492943, 0.563245519585448, -0.218277537506558,
                    0.174199704854433, -0.913629032889322, 0.367336974847824, -0.144898969490341,
                    0.649616414713289, -0.173725306615024, -0.740147303971694, 1.38194345467165})};
  const double reference = SeparatingAxisDistance(link, drill);
  EXPECT_NEAR(reference, 0.0198, 0.0005);
  EXPECT_NEAR(WorldDistance(link, drill), reference, 1e-4);
}

TEST(CollisionWorld, DistancesOfRandomBoxesAndCylindersMatchTheLargestSeparatingGap) {
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<double> size(0.02, 0.3), offset(-0.35, 0.35), angle(-kPi, kPi);
  auto random_shape = [&](int kind) {
    ConvexForTest convex;
    convex.shape = kind == 0 ? Box(size(rng), size(rng), size(rng))
                             : Cylinder(0.3 * size(rng) + 0.01, size(rng));
    convex.X_WS =
        At(offset(rng), offset(rng), offset(rng), Vector3(angle(rng), angle(rng), angle(rng)));
    return convex;
  };
  int separated = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const ConvexForTest a = random_shape(trial % 2);
    const ConvexForTest b = random_shape((trial / 2) % 2);
    const double reference = SeparatingAxisDistance(a, b);
    if (reference < 1e-3) continue;  // Touching or overlapping: the depth is tested elsewhere.
    ++separated;
    EXPECT_NEAR(WorldDistance(a, b), reference, 1e-4) << "trial " << trial;
  }
  EXPECT_GT(separated, 100);
}

TEST(CollisionWorld, MeshAgainstPrimitiveMatchesTheBoxItTriangulates) {
  Scene scene;
  const Isometry3 X_WM = At(0.2, -0.1, 0.3, Vector3(0.3, -0.2, 0.5));
  scene.environment = {Object("mesh", MeshBox(Vector3(0.2, 0.3, 0.1)), X_WM),
                       Object("box", Box(0.2, 0.3, 0.1), X_WM),
                       Object("far", Capsule(0.02, 0.2), At(0.7, 0.2, 0.4, Vector3(1, 0, 0))),
                       Object("touching", Sphere(0.05), X_WM * At(0.1, 0, 0))};
  const CollisionWorld world(scene);
  const double box_distance = world.Distance("box", "far");
  EXPECT_GT(box_distance, 0.05);
  EXPECT_NEAR(world.Distance("mesh", "far"), box_distance, 1e-6);
  EXPECT_LE(world.Distance("mesh", "touching"), 0.0);
}

// Two boxes of edge `size` as one mesh, their centres `gap` + size apart along x: concave as a
// whole.
Shape TwoBoxMesh(double size, double gap) {
  Shape shape = MeshBox(Vector3::Constant(size));
  auto mesh = std::make_shared<TriangleMesh>(*shape.mesh);
  const int n = static_cast<int>(mesh->vertices.size());
  for (int i = 0; i < n; ++i)
    mesh->vertices.push_back(mesh->vertices[i] + Vector3(size + gap, 0, 0));
  const size_t triangles = mesh->triangles.size();
  for (size_t t = 0; t < triangles; ++t) {
    const auto& tri = mesh->triangles[t];
    mesh->triangles.push_back({tri[0] + n, tri[1] + n, tri[2] + n});
  }
  shape.mesh = mesh;
  return shape;
}

TEST(ConvexHull, OfABoxIsTheBoxAndOfTwoBoxesSpansTheGap) {
  const TriangleMesh box = *MeshBox(Vector3(0.2, 0.3, 0.1)).mesh;
  const TriangleMesh box_hull = ConvexHull(box);
  EXPECT_EQ(box_hull.vertices.size(), 8u);
  EXPECT_EQ(box_hull.triangles.size(), 12u);
  const TriangleMesh pair_hull = ConvexHull(*TwoBoxMesh(0.1, 0.2).mesh);
  EXPECT_EQ(pair_hull.vertices.size(), 8u);  // The outer corners only.
  for (const Vector3& v : pair_hull.vertices) {
    EXPECT_TRUE(std::abs(v.x() + 0.05) < 1e-12 || std::abs(v.x() - 0.35) < 1e-12) << v.x();
  }
  // No solid: returned as it is.
  TriangleMesh flat;
  flat.vertices = {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(0, 1, 0), Vector3(1, 1, 0)};
  flat.triangles = {{0, 1, 2}, {1, 3, 2}};
  EXPECT_EQ(ConvexHull(flat).vertices.size(), 4u);
  EXPECT_EQ(ConvexHull(flat).triangles, flat.triangles);
  EXPECT_THROW(ConvexHull(TriangleMesh{}), std::invalid_argument);
}

// A hull's vertex and triangle order is a function of its points alone (CGAL's own follows memory
// addresses): vertices in lexicographic order, each triangle from its least vertex, triangles
// sorted; and the same made on other threads, where the addresses differ.
TEST(ConvexHull, ListsItsVerticesAndTrianglesInAnOrderOfTheirOwn) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coordinate(-0.1, 0.1);
  TriangleMesh cloud;
  for (int i = 0; i < 300; ++i)
    cloud.vertices.emplace_back(coordinate(rng), coordinate(rng), coordinate(rng));
  for (int i = 0; i + 2 < 300; i += 3) cloud.triangles.push_back({i, i + 1, i + 2});
  const TriangleMesh hull = ConvexHull(cloud);
  ASSERT_GT(hull.vertices.size(), 20u);
  for (std::size_t i = 1; i < hull.vertices.size(); ++i) {
    const Vector3& a = hull.vertices[i - 1];
    const Vector3& b = hull.vertices[i];
    EXPECT_TRUE(std::tie(a.x(), a.y(), a.z()) < std::tie(b.x(), b.y(), b.z())) << i;
  }
  for (const auto& t : hull.triangles) EXPECT_LT(t[0], std::min(t[1], t[2]));
  EXPECT_TRUE(std::is_sorted(hull.triangles.begin(), hull.triangles.end()));
  // Outward still: every vertex on the inner side of every face.
  for (const auto& t : hull.triangles) {
    const Vector3& a = hull.vertices[t[0]];
    const Vector3 n = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a);
    for (const Vector3& v : hull.vertices) EXPECT_LE(n.dot(v - a), 1e-15);
  }
  std::vector<TriangleMesh> made(4);
  std::vector<std::thread> threads;
  for (TriangleMesh& m : made) threads.emplace_back([&m, &cloud] { m = ConvexHull(cloud); });
  for (std::thread& t : threads) t.join();
  for (const TriangleMesh& m : made) {
    EXPECT_EQ(m.vertices, hull.vertices);
    EXPECT_EQ(m.triangles, hull.triangles);
  }
}

TEST(CollisionWorld, SeesAMeshAsItsConvexHullOnRequest) {
  Scene scene;
  // A ball in the 20 cm gap between two 10 cm boxes of one mesh: 5 cm from each box, inside
  // the hull; and a ball 10 cm beyond the pair's end, where hull and mesh agree.
  scene.environment = {Object("pair", TwoBoxMesh(0.1, 0.2), At(0, 0, 0.5)),
                       Object("inside", Sphere(0.05), At(0.15, 0, 0.5)),
                       Object("beyond", Sphere(0.05), At(0.5, 0, 0.5))};
  const CollisionWorld exact(scene);
  const CollisionWorld hull(scene, MeshGeometry::kConvexHull);
  EXPECT_NEAR(exact.Distance("pair", "inside"), 0.05, 1e-6);
  // Into the hull: 0.1 m deep (FCL's collision query alone says 0.26 m, along a diagonal; the
  // hull frame's axes give the depth).
  EXPECT_NEAR(hull.Distance("pair", "inside"), -0.1, 1e-9);
  EXPECT_NEAR(exact.Distance("pair", "beyond"), 0.1, 1e-6);
  EXPECT_NEAR(hull.Distance("pair", "beyond"), 0.1, 1e-6);
  // Its clones keep the hulls.
  EXPECT_NEAR(hull.Clone().Distance("pair", "inside"), hull.Distance("pair", "inside"), 1e-12);
}

TEST(ConvexHull, TellsAMeshThatIsItsOwnHullFromOneThatIsNot) {
  const TriangleMesh box = *MeshBox(Vector3(0.2, 0.3, 0.1)).mesh;
  EXPECT_TRUE(IsOwnConvexHull(box, ConvexHull(box)));
  const TriangleMesh pair = *TwoBoxMesh(0.1, 0.2).mesh;
  EXPECT_FALSE(IsOwnConvexHull(pair, ConvexHull(pair)));
  // Open (a face missing) or with a face twice: the surface is not the hull's.
  TriangleMesh open = box;
  open.triangles.pop_back();
  EXPECT_FALSE(IsOwnConvexHull(open, ConvexHull(open)));
  TriangleMesh doubled = box;
  doubled.triangles.push_back(box.triangles.front());
  EXPECT_FALSE(IsOwnConvexHull(doubled, ConvexHull(doubled)));
}

// Whether conv(outer's vertices) contains `inner`: along every face normal of either mesh and
// along 2000 random directions, inner's support is at most outer's (to 1e-9 m). (Supports, not
// face planes: a sliver face's computed normal is rounding's, its plane no test of anything.)
::testing::AssertionResult Contains(const TriangleMesh& outer, const TriangleMesh& inner) {
  auto support = [](const TriangleMesh& mesh, const Vector3& u) {
    double most = -std::numeric_limits<double>::infinity();
    for (const Vector3& v : mesh.vertices) most = std::max(most, u.dot(v));
    return most;
  };
  std::vector<Vector3> directions;
  for (const TriangleMesh* mesh : {&outer, &inner}) {
    for (const auto& t : mesh->triangles) {
      const Vector3& a = mesh->vertices[t[0]];
      const Vector3 n = (mesh->vertices[t[1]] - a).cross(mesh->vertices[t[2]] - a);
      if (n.norm() > 0.0) directions.push_back(n.normalized());
    }
  }
  std::mt19937 rng(5);
  std::normal_distribution<double> gauss;
  for (int k = 0; k < 2000; ++k) {
    directions.push_back(Vector3(gauss(rng), gauss(rng), gauss(rng)).normalized());
  }
  for (const Vector3& u : directions) {
    const double excess = support(inner, u) - support(outer, u);
    if (excess > 1e-9) {
      return ::testing::AssertionFailure()
             << "along " << u.transpose() << " the inner mesh reaches " << excess << " m further";
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(BoundingPolytope, OfABoxIsTheBoxAndOfASphereContainsItWithinTheTolerance) {
  const TriangleMesh box = ConvexHull(*MeshBox(Vector3(0.2, 0.3, 0.1)).mesh);
  const BoundingPolytope of_box = MakeBoundingPolytope(box, 1e-3, 100);
  ASSERT_FALSE(of_box.polytope.triangles.empty());
  EXPECT_TRUE(Contains(of_box.polytope, box));
  EXPECT_EQ(of_box.polytope.vertices.size(), 8u);  // The face directions are among the 26.
  EXPECT_LT(of_box.looseness, 1e-9);

  // A sphere of radius 0.1 tessellated finely: no few planes fit it, so the rounds add
  // directions until the tolerance is met, and the vertices stay few.
  TriangleMesh points;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
    const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
    points.vertices.push_back(0.1 * Vector3(r * std::cos(phi), r * std::sin(phi), z));
  }
  const TriangleMesh sphere = ConvexHull(points);
  const BoundingPolytope of_sphere = MakeBoundingPolytope(sphere, 2e-3, 400);
  ASSERT_FALSE(of_sphere.polytope.triangles.empty());
  EXPECT_TRUE(Contains(of_sphere.polytope, sphere));
  EXPECT_LE(of_sphere.looseness, 2e-3);
  EXPECT_LT(of_sphere.polytope.vertices.size(), sphere.vertices.size() / 2);
  // With too few directions allowed, it still contains the hull, and says how loosely.
  const BoundingPolytope coarse = MakeBoundingPolytope(sphere, 1e-6, 26);
  EXPECT_TRUE(Contains(coarse.polytope, sphere));
  EXPECT_GT(coarse.looseness, 2e-3);
  EXPECT_LT(coarse.looseness, 0.1 * (std::sqrt(3.0) - 1.0) + 1e-9);  // At most the cube's corner.
}

TEST(BoundingPolytope, ContainsEveryVendorCollisionMeshHullWithFewVertices) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  RobotLoadOptions options;
  options.package_paths = {vendor};
  int meshes = 0;
  for (const char* urdf :
       {"/kuka_kr6_support/urdf/kr6r900sixx.urdf", "/kuka_kr6_support/urdf/kr6r700sixx.urdf",
        "/ur_description/urdf/ur5.urdf"}) {
    const Robot robot = LoadRobotFromUrdf(vendor + urdf, options);
    for (const ChainLink& link : robot.links()) {
      for (const PlacedShape& placed : link.collision) {
        if (placed.shape.kind != ShapeKind::kMesh) continue;
        const TriangleMesh hull = ConvexHull(*placed.shape.mesh);
        const BoundingPolytope outer = MakeBoundingPolytope(hull, 1e-3, 120);
        ASSERT_FALSE(outer.polytope.triangles.empty()) << placed.shape.mesh->source;
        EXPECT_TRUE(Contains(outer.polytope, hull)) << placed.shape.mesh->source;
        // Within a few millimetres with at most 120 planes, and far fewer vertices than a big hull.
        EXPECT_LT(outer.looseness, 5e-3) << placed.shape.mesh->source;
        EXPECT_LE(outer.polytope.vertices.size(), 240u) << placed.shape.mesh->source;
        if (hull.vertices.size() > 1000) {
          EXPECT_LT(outer.polytope.vertices.size(), hull.vertices.size() / 4)
              << placed.shape.mesh->source;
        }
        ++meshes;
      }
    }
  }
  EXPECT_GT(meshes, 10);
}

// How far p lies outside the convex hull `hull` (its face planes but slivers'; negative inside).
double OutsideHull(const TriangleMesh& hull, const Vector3& p) {
  double most = -std::numeric_limits<double>::infinity();
  for (const auto& t : hull.triangles) {
    const Vector3& a = hull.vertices[t[0]];
    const Vector3 n = (hull.vertices[t[1]] - a).cross(hull.vertices[t[2]] - a);
    // (A sliver's normal is rounding: its plane says nothing.)
    if (n.norm() > 1e-8) most = std::max(most, n.normalized().dot(p - a));
  }
  return most;
}

// Whether every triangle of `mesh` (its corners, edge midpoints and centroid) lies in a piece.
::testing::AssertionResult Covers(const std::vector<TriangleMesh>& pieces,
                                  const TriangleMesh& mesh) {
  for (const auto& t : mesh.triangles) {
    const Vector3& a = mesh.vertices[t[0]];
    const Vector3& b = mesh.vertices[t[1]];
    const Vector3& c = mesh.vertices[t[2]];
    for (const Vector3& p : {a, b, c, Vector3(0.5 * (a + b)), Vector3(0.5 * (b + c)),
                             Vector3(0.5 * (c + a)), Vector3((a + b + c) / 3.0)}) {
      double least = std::numeric_limits<double>::infinity();
      for (const TriangleMesh& piece : pieces) least = std::min(least, OutsideHull(piece, p));
      if (least > 1e-9) {
        return ::testing::AssertionFailure()
               << "(" << p.transpose() << ") lies " << least << " m outside every piece";
      }
    }
  }
  return ::testing::AssertionSuccess();
}

TEST(ConvexCover, OfTwoBoxesIsTheTwoBoxes) {
  TriangleMesh blocks;
  for (const double side : {-1.0, 1.0}) {
    const Shape block = MeshBox(Vector3(0.1, 0.1, 0.1));
    const int first = static_cast<int>(blocks.vertices.size());
    for (const Vector3& v : block.mesh->vertices) {
      blocks.vertices.push_back(v + Vector3(0.0, side * 0.3, 0.0));
    }
    for (const auto& t : block.mesh->triangles) {
      blocks.triangles.push_back({t[0] + first, t[1] + first, t[2] + first});
    }
  }
  // The hull spans the 0.5 m gap: its faces there lie 5 cm and more off the boxes.
  const ConvexCover hull = MakeConvexCover(blocks, 1e-3, 1);
  ASSERT_EQ(hull.pieces.size(), 1u);
  EXPECT_GT(hull.looseness, 0.04);
  const ConvexCover cover = MakeConvexCover(blocks, 1e-3, 8);
  ASSERT_EQ(cover.pieces.size(), 2u);
  EXPECT_LT(cover.looseness, 1e-9);
  EXPECT_TRUE(Covers(cover.pieces, blocks));
  for (const TriangleMesh& piece : cover.pieces) EXPECT_EQ(piece.vertices.size(), 8u);
}

TEST(ConvexCover, CoversEveryVendorMeshThatIsNotConvexAndLiesCloserThanItsHull) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  RobotLoadOptions options;
  options.package_paths = {vendor};
  int meshes = 0;
  for (const char* urdf :
       {"/kuka_kr6_support/urdf/kr6r900sixx.urdf", "/ur_description/urdf/ur5.urdf"}) {
    const Robot robot = LoadRobotFromUrdf(vendor + urdf, options);
    for (const ChainLink& link : robot.links()) {
      for (const PlacedShape& placed : link.collision) {
        const TriangleMesh& mesh = *placed.shape.mesh;
        if (IsOwnConvexHull(mesh, ConvexHull(mesh))) continue;
        const ConvexCover hull = MakeConvexCover(mesh, 5e-3, 1);
        const ConvexCover cover = MakeConvexCover(mesh, 5e-3, 8);
        ASSERT_FALSE(cover.pieces.empty()) << mesh.source;
        EXPECT_LE(cover.pieces.size(), 8u) << mesh.source;
        EXPECT_TRUE(Covers(cover.pieces, mesh)) << mesh.source;
        EXPECT_LE(cover.looseness, hull.looseness) << mesh.source;
        // The loose hulls of the KR6's link 2 (49 mm) and the UR5's arms (35-37 mm) come within
        // about a centimetre.
        if (hull.looseness > 0.03) {
          EXPECT_LT(cover.looseness, 0.4 * hull.looseness) << mesh.source;
        }
        ++meshes;
      }
    }
  }
  EXPECT_GE(meshes, 9);
}

TEST(CollisionWorld, MeasuresAConvexMeshAsASolidAndFindsABodyWhollyInsideAConcaveOne) {
  Scene scene;
  // The concave pair of 10 cm boxes (x from -0.05 to 0.35, a gap from 0.05 to 0.15), a convex
  // mesh box, and small bodies wholly inside them, touching no surface.
  scene.environment = {
      Object("pair", TwoBoxMesh(0.1, 0.1), At(0, 0, 0.5)),
      Object("cube", MeshBox(Vector3::Constant(0.1)), At(1, 0, 0.5)),
      Object("ball_in_pair", Sphere(0.02), At(0, 0, 0.5)),
      Object("mesh_in_pair", TwoBoxMesh(0.01, 0.01), At(0.21, 0.01, 0.49)),
      Object("ball_in_cube", Sphere(0.02), At(1, 0, 0.5)),
      Object("ball_in_gap", Sphere(0.02), At(0.1, 0, 0.5)),
  };
  const CollisionWorld world(scene);
  EXPECT_LE(world.Distance("pair", "ball_in_pair"), 0.0);
  EXPECT_LE(world.Distance("pair", "mesh_in_pair"), 0.0);
  EXPECT_LE(world.Distance("cube", "ball_in_cube"), 0.0);
  // Inside the hull but not the mesh: 3 cm from either box.
  EXPECT_NEAR(world.Distance("pair", "ball_in_gap"), 0.03, 1e-6);
  EXPECT_GE(world.statistics().enclosed, 2);
}

// Two robots at the table: the primitive KR6 and the concave pair of boxes beside its arm.
Scene RobotBesideConcaveMesh() {
  Scene scene;
  scene.robots = {Member("arm", Kr6("drill.yaml"))};
  scene.environment = {Object("pair", TwoBoxMesh(0.1, 0.3), At(0.45, -0.1, 0.45)),
                       Object("table", Box(0.6, 0.4, 0.05), At(0.6, 0.35, 0.4))};
  return scene;
}

TEST(CollisionWorld, BoundsTheSmallestClearanceFromBelowExactlyWhereNoConcaveMeshDecides) {
  const Scene scene = RobotBesideConcaveMesh();
  CollisionWorld world(scene);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  int inexact = 0;
  for (int k = 0; k < 200; ++k) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = angle(rng);
    world.SetConfiguration(0, Isometry3::Identity(), q);
    bool exact = false;
    const ClearanceRecord bound = world.MinimumClearanceBound(&exact);
    CollisionWorld fresh(scene);
    fresh.SetConfiguration(0, Isometry3::Identity(), q);
    const ClearanceRecord truth = fresh.MinimumClearance();
    // (To the precision of a convex distance: certified to 1e-4 m, mostly far better.)
    ASSERT_LE(bound.distance, truth.distance + 1e-4) << k;
    if (exact) {
      EXPECT_NEAR(bound.distance, truth.distance, 1e-4) << k;
    } else {
      ++inexact;
      EXPECT_TRUE(bound.body_a == "pair" || bound.body_b == "pair") << k;
    }
    EXPECT_NEAR(world.MinimumClearance().distance, truth.distance, 1e-4) << k;
  }
  EXPECT_GT(inexact, 0);
}

// With a cap, the bound query answers as without one where its bound is below the cap, and the cap
// with no pair otherwise; then the exact clearance is at least the cap.
TEST(CollisionWorld, BoundsTheSmallestClearanceOnlyBelowACap) {
  const Scene scene = RobotBesideConcaveMesh();
  CollisionWorld world(scene);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  std::uniform_real_distribution<double> cap_at(0.0, 0.3);
  int below = 0, above = 0;
  for (int k = 0; k < 200; ++k) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = angle(rng);
    const double cap = cap_at(rng);
    world.SetConfiguration(0, Isometry3::Identity(), q);
    bool exact = false;
    const ClearanceRecord capped = world.MinimumClearanceBound(&exact, /*covers=*/true, cap);
    CollisionWorld fresh(scene);
    fresh.SetConfiguration(0, Isometry3::Identity(), q);
    const ClearanceRecord bound = fresh.MinimumClearanceBound(nullptr, /*covers=*/true);
    const double truth = fresh.MinimumClearance().distance;
    if (bound.distance < cap) {
      ++below;
      EXPECT_FALSE(capped.body_a.empty()) << k;
      EXPECT_LE(capped.distance, truth + 1e-4) << k;
      EXPECT_LT(capped.distance, cap) << k;
    } else {
      ++above;
      EXPECT_TRUE(capped.body_a.empty()) << k;
      EXPECT_EQ(capped.distance, cap) << k;
      EXPECT_GE(truth, cap - 1e-4) << k;
    }
  }
  EXPECT_GT(below, 10);
  EXPECT_GT(above, 10);
}

// Where no pair comes below the cap, the query still says what it found the pairs to be at least:
// never above the exact clearance, never below the cap, and the exact clearance where the closest
// pair was measured (its triangles are measured 20 mm past the cap).
TEST(CollisionWorld, SaysWhatThePairsAreAtLeastWhereNoneComesBelowTheCap) {
  const Scene scene = RobotBesideConcaveMesh();
  CollisionWorld world(scene);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  int above_cap = 0, exactly = 0;
  for (int k = 0; k < 200; ++k) {
    JointVector q;
    for (int i = 0; i < kNumJoints; ++i) q[i] = angle(rng);
    world.SetConfiguration(0, Isometry3::Identity(), q);
    CollisionWorld fresh(scene);
    fresh.SetConfiguration(0, Isometry3::Identity(), q);
    const double truth = fresh.MinimumClearance().distance;
    for (const double cap : {0.01, 0.03, 0.08}) {
      double at_least = -1.0;
      const ClearanceRecord below = world.MinimumClearanceBelow(cap, &at_least);
      if (!below.body_a.empty()) {
        EXPECT_EQ(at_least, below.distance) << k;
        continue;
      }
      EXPECT_GE(at_least, cap) << k;
      ASSERT_LE(at_least, truth + 1e-9) << k << " cap " << cap;
      if (at_least > cap) ++above_cap;
      if (std::abs(at_least - truth) <= 1e-9) ++exactly;
    }
  }
  EXPECT_GT(above_cap, 0);
  EXPECT_GT(exactly, 0);
}

// A world that has measured many nearby poses answers as a fresh one does: the bounds that skip
// pairs after small moves (last distance less the motion, the last closest-point direction) are
// certified.
TEST(CollisionWorld, AnswersAsAFreshWorldAfterManySmallMovesOfTwoRobots) {
  Scene scene = RobotBesideConcaveMesh();
  scene.robots.push_back(Member("other", Kr6("guide_tube.yaml")));
  CollisionWorld world(scene);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> step(-0.02, 0.02);
  JointVector q0, q1;
  q0 << 0.3, -0.4, 0.6, 0.2, 0.8, -0.3;
  q1 << -0.5, -0.2, 0.3, -0.4, 0.5, 0.6;
  Vector3 base1(0.9, 0.2, 0.0);
  for (int k = 0; k < 300; ++k) {
    for (int i = 0; i < kNumJoints; ++i) {
      q0[i] += step(rng);
      q1[i] += step(rng);
    }
    base1.x() += 0.2 * step(rng);
    const Isometry3 X_WB1 = At(base1.x(), base1.y(), 0.0, Vector3(0, 0, 3.0));
    world.SetConfiguration(0, Isometry3::Identity(), q0);
    world.SetConfiguration(1, X_WB1, q1);
    CollisionWorld fresh(scene);
    fresh.SetConfiguration(0, Isometry3::Identity(), q0);
    fresh.SetConfiguration(1, X_WB1, q1);
    ASSERT_NEAR(world.MinimumClearance().distance, fresh.MinimumClearance().distance, 1e-12) << k;
    ASSERT_NEAR(ClearancePenalty(world, 0.05), ClearancePenalty(fresh, 0.05), 1e-12) << k;
    bool exact = false;
    ASSERT_LE(world.MinimumClearanceBound(&exact).distance,
              fresh.MinimumClearance().distance + 1e-12)
        << k;
  }
  EXPECT_GT(world.statistics().pruned, 0);
}

// --- Which pairs are checked. ------------------------------------------------------------------

TEST(CollisionWorld, NamesBodiesByRobotAndLinkAndNeverChecksTheEnvironmentAgainstItself) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml"))};
  scene.environment = {Object("head", Sphere(0.09), At(0.6, 0, 1.1)),
                       Object("table", Box(1.9, 0.55, 0.06), At(1.0, 0, 0.97))};
  const CollisionWorld world(scene);
  // Seven links with geometry, the tool and two objects.
  EXPECT_EQ(world.num_bodies(), 10);
  EXPECT_GE(world.FindBody("guide/link_3"), 0);
  EXPECT_GE(world.FindBody("guide/tool"), 0);
  EXPECT_EQ(world.FindBody("guide/flange"), -1);  // No geometry, no body.
  EXPECT_FALSE(world.IsPairChecked("head", "table"));
  EXPECT_TRUE(world.IsPairChecked("guide/base_link", "table"));
  EXPECT_TRUE(world.IsPairChecked("guide/tool", "head"));
  EXPECT_THROW(world.IsPairChecked("guide/link_9", "head"), std::invalid_argument);
}

TEST(CollisionWorld, SkipsAdjacentLinksOfARobotAndChecksTheRest) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml")), Member("instrument", Kr6("drill.yaml"))};
  const CollisionWorld world(scene);
  for (const auto& [a, b] :
       std::vector<std::pair<std::string, std::string>>{{"base_link", "link_1"},
                                                        {"link_1", "link_2"},
                                                        {"link_3", "link_4"},
                                                        {"link_5", "link_6"},
                                                        {"link_5", "tool"},
                                                        {"link_6", "tool"}}) {
    EXPECT_FALSE(world.IsPairChecked("guide/" + a, "guide/" + b)) << a << " " << b;
  }
  for (const auto& [a, b] :
       std::vector<std::pair<std::string, std::string>>{{"base_link", "link_2"},
                                                        {"link_1", "link_3"},
                                                        {"link_2", "link_4"},
                                                        {"link_4", "link_6"},
                                                        {"link_4", "tool"},
                                                        {"base_link", "tool"}}) {
    EXPECT_TRUE(world.IsPairChecked("guide/" + a, "guide/" + b)) << a << " " << b;
  }
  // Between robots every pair is checked, adjacent or not.
  EXPECT_TRUE(world.IsPairChecked("guide/link_1", "instrument/link_2"));
  EXPECT_TRUE(world.IsPairChecked("guide/base_link", "instrument/base_link"));
  EXPECT_TRUE(world.IsPairChecked("guide/tool", "instrument/tool"));
  // 8 bodies per robot on frames 0, 1, ..., 6, 6: 28 pairs each, 8 of them adjacent; 64 between
  // the robots.
  EXPECT_EQ(world.num_checked_pairs(), 2 * (28 - 8) + 64);
}

TEST(CollisionWorld, HonoursAllowedContacts) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml")), Member("instrument", Kr6("drill.yaml"))};
  // The head sits on the guide's tool tip at q = 0.
  const Isometry3 X_WT = TcpPose(*scene.robots[0].robot, JointVector::Zero());
  scene.environment = {Object("head", Sphere(0.05), X_WT * At(0, 0, 0.04))};
  {
    CollisionWorld world(scene);
    world.SetConfiguration(1, BaseAt(0, 3, 0), JointVector::Zero());
    const ClearanceRecord touching = world.MinimumClearance();
    EXPECT_LT(touching.distance, 0.0);
    EXPECT_EQ(touching.body_a, "guide/tool");
    EXPECT_EQ(touching.body_b, "head");
  }
  scene.allowed_contacts = {{"head", "guide/tool"}, {"instrument/tool", "guide/tool"}};
  CollisionWorld world(scene);
  world.SetConfiguration(1, BaseAt(0, 3, 0), JointVector::Zero());
  EXPECT_FALSE(world.IsPairChecked("guide/tool", "head"));
  EXPECT_FALSE(world.IsPairChecked("instrument/tool", "guide/tool"));
  EXPECT_TRUE(world.IsPairChecked("instrument/tool", "head"));
  const ClearanceRecord record = world.MinimumClearance();
  // The allowed pair is skipped; the head is still checked against the rest of the guide (the
  // tool is mounted across the flange, so the wrist is the next-nearest body, a few cm away).
  EXPECT_GT(record.distance, 0.0);
  EXPECT_NE(record.body_a, "guide/tool");
  EXPECT_EQ(record.body_b, "head");
  EXPECT_LT(world.Distance("guide/tool", "head"), 0.0);  // Still measurable on demand.
}

TEST(CollisionWorld, RejectsUnknownAllowedContactNamesPrecisely) {
  Scene scene;
  scene.source = "scenes/demo.yaml";
  scene.robots = {Member("guide", Kr6("guide_tube.yaml"))};
  scene.environment = {Object("head", Sphere(0.09), At(0.6, 0, 1.1))};
  const auto message = [&](std::pair<std::string, std::string> contact) -> std::string {
    scene.allowed_contacts = {{"guide/tool", "head"}, contact};
    try {
      CollisionWorld world(scene);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no exception";
  };
  EXPECT_THAT(message({"head", "guide/link_9"}),
              HasSubstr("scenes/demo.yaml: allowed_contacts[1][1]: unknown body 'guide/link_9': "
                        "robot 'guide' has no link 'link_9' (links: base_link, link_1,"));
  EXPECT_THAT(message({"gide/tool", "head"}),
              HasSubstr("scenes/demo.yaml: allowed_contacts[1][0]: unknown body 'gide/tool': no "
                        "robot 'gide' (robots: guide)"));
  EXPECT_THAT(message({"guide/tool", "lamp"}),
              HasSubstr("allowed_contacts[1][1]: unknown body 'lamp': no environment object "
                        "'lamp' (environment: head;"));
  // A link without geometry is a valid name (nothing to skip).
  EXPECT_EQ(message({"guide/flange", "head"}), "no exception");
}

// --- Collisions found and named. ---------------------------------------------------------------

TEST(CollisionWorld, ReportsTheLinkThatHitsTheTableByName) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml"))};
  // At q = 0 the upper arm (radius 0.07 about z = 0.4) runs along x from 0.025 to 0.48; its
  // lower side is at z = 0.33. A block under its middle, top face at z = 0.34.
  scene.environment = {Object("block", Box(0.2, 0.2, 0.14), At(0.3, 0, 0.27))};
  CollisionWorld world(scene);
  const ClearanceRecord record = world.MinimumClearance();
  EXPECT_EQ(record.body_a, "guide/link_2");
  EXPECT_EQ(record.body_b, "block");
  EXPECT_NEAR(record.distance, -0.01, 1e-4);
  // Lower the block by 3 cm: a 2 cm gap, still to the upper arm.
  scene.environment[0].shape.X_LS = At(0.3, 0, 0.24);
  const ClearanceRecord gap = CollisionWorld(scene).MinimumClearance();
  EXPECT_EQ(gap.body_a, "guide/link_2");
  EXPECT_NEAR(gap.distance, 0.02, 1e-4);
}

TEST(CollisionWorld, MovesAnEnvironmentObjectInPlace) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml"))};
  scene.environment = {Object("block", Box(0.2, 0.2, 0.14), At(0.3, 0, 0.27))};
  CollisionWorld world(scene);
  EXPECT_NEAR(world.MinimumClearance().distance, -0.01, 1e-4);
  // The same 3 cm lower as a world rebuilt with the block there (previous test): the cached
  // distances of its pairs are not reused.
  world.SetObjectPose("block", At(0.3, 0, 0.24));
  const ClearanceRecord gap = world.MinimumClearance();
  EXPECT_EQ(gap.body_b, "block");
  EXPECT_NEAR(gap.distance, 0.02, 1e-4);
  EXPECT_THROW(world.SetObjectPose("table", At(0, 0, 0)), std::invalid_argument);
  EXPECT_THROW(world.SetObjectPose("guide/link_2", At(0, 0, 0)), std::invalid_argument);
}

TEST(CollisionWorld, ReportsTwoToolsMeetingTipToTipByName) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml")), Member("instrument", Kr6("drill.yaml"))};
  CollisionWorld world(scene);
  // Both arms stretched along x with the wrist bent by -90 deg (q5): the flange then faces up
  // and the tools, mounted across it, point along their base's x axis. The instrument faces the
  // guide (yaw 180 deg), raised so that the two tool axes coincide.
  JointVector q = JointVector::Zero();
  q[4] = -kPi / 2;
  const Isometry3 X_BT_guide = TcpPose(*scene.robots[0].robot, q);
  const Isometry3 X_BT_drill = TcpPose(*scene.robots[1].robot, q);
  ASSERT_TRUE(X_BT_guide.linear().col(2).isApprox(Vector3::UnitX(), 1e-12));
  ASSERT_TRUE(X_BT_drill.linear().col(2).isApprox(Vector3::UnitX(), 1e-12));
  ASSERT_NEAR(X_BT_guide.translation().y(), 0.0, 1e-12);
  const auto facing = [&](double gap) {
    return At(X_BT_guide.translation().x() + X_BT_drill.translation().x() + gap, 0.0,
              X_BT_guide.translation().z() - X_BT_drill.translation().z(), Vector3(0, 0, kPi));
  };
  world.SetConfiguration(0, Isometry3::Identity(), q);
  world.SetConfiguration(1, facing(-0.01), q);  // Tips 1 cm into each other.
  const ClearanceRecord record = world.MinimumClearance();
  EXPECT_EQ(record.body_a, "guide/tool");
  EXPECT_EQ(record.body_b, "instrument/tool");
  EXPECT_LT(record.distance, 0.0);
  EXPECT_GT(record.distance, -0.011);
  world.SetConfiguration(1, facing(0.04), q);  // 4 cm apart.
  const ClearanceRecord apart = world.MinimumClearance();
  EXPECT_EQ(apart.body_a, "guide/tool");
  EXPECT_EQ(apart.body_b, "instrument/tool");
  EXPECT_NEAR(apart.distance, 0.04, 1e-5);
}

// Guide and instrument KR6s with a head (sphere) and a table (box).
Scene TwoArmsAtAHeadAndTable() {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml")), Member("instrument", Kr6("drill.yaml"))};
  scene.environment = {Object("head", Sphere(0.09), At(0.5, 0, 0.6)),
                       Object("table", Box(1.9, 0.55, 0.06), At(0.5, 0, 0.3))};
  return scene;
}

TEST(CollisionWorld, MinimumClearanceEqualsBruteForceOverTheCheckedPairs) {
  const Scene scene = TwoArmsAtAHeadAndTable();
  CollisionWorld world(scene);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> spread(-0.3, 0.3);
  long pruned_before = 0;
  for (int trial = 0; trial < 40; ++trial) {
    world.SetConfiguration(0, BaseAt(spread(rng), -0.6 + spread(rng), kPi / 2),
                           roboplace::testing::RandomJoints(*scene.robots[0].robot, rng));
    world.SetConfiguration(1, BaseAt(1.0 + spread(rng), 0.6 + spread(rng), -kPi / 2),
                           roboplace::testing::RandomJoints(*scene.robots[1].robot, rng));
    double brute = std::numeric_limits<double>::infinity();
    std::pair<std::string, std::string> nearest;
    for (const auto& [a, b] : world.CheckedPairs()) {
      const double d = world.Distance(a, b);
      if (d < brute) {
        brute = d;
        nearest = {a, b};
      }
    }
    pruned_before = world.statistics().pruned;
    const ClearanceRecord record = world.MinimumClearance();
    EXPECT_NEAR(record.distance, brute, 1e-9) << "trial " << trial;
    EXPECT_EQ(record.body_a, nearest.first) << "trial " << trial;
    EXPECT_EQ(record.body_b, nearest.second) << "trial " << trial;
  }
  // The broad phase must have skipped far pairs in the last query.
  EXPECT_GT(world.statistics().pruned, pruned_before);
}

// The same pairs in the same order, with bit-identical distances.
void ExpectSameRecords(const std::vector<ClearanceRecord>& actual,
                       const std::vector<ClearanceRecord>& expected, const std::string& context) {
  ASSERT_EQ(actual.size(), expected.size()) << context;
  for (std::size_t k = 0; k < actual.size(); ++k) {
    EXPECT_EQ(actual[k].body_a, expected[k].body_a) << context << ", record " << k;
    EXPECT_EQ(actual[k].body_b, expected[k].body_b) << context << ", record " << k;
    EXPECT_EQ(actual[k].distance, expected[k].distance) << context << ", record " << k;
  }
}

// A world keeps the distances it measured and prunes pairs by bounds: after any sequence of small
// moves it must list the pairs within the margin, with their distances, exactly as a world that
// never saw the earlier placements.
TEST(CollisionWorld, ListsThePairsWithinAMarginAsAFreshWorldDoesAfterSmallMoves) {
  const Scene scene = TwoArmsAtAHeadAndTable();
  CollisionWorld walker(scene);
  const CollisionWorld prototype = walker.Clone();
  std::mt19937 rng(11);
  std::normal_distribution<double> joint(0.0, 0.02), metres(0.0, 0.003);
  const Isometry3 X_WB0 = BaseAt(0.0, -0.55, kPi / 2), X_WB1 = BaseAt(0.7, 0.45, -kPi / 2);
  JointVector q0, q1;
  q0 << 0.3, -1.2, 1.6, 0.2, 0.9, 0.1;
  q1 << -0.4, -1.3, 1.5, -0.3, 1.0, 0.5;
  Vector3 offset = Vector3::Zero();
  long pruned = 0;
  std::size_t within = 0;
  for (int step = 0; step < 400; ++step) {
    for (int i = 0; i < kNumJoints; ++i) q0[i] += joint(rng), q1[i] += joint(rng);
    offset += Vector3(metres(rng), metres(rng), 0.0);
    const Isometry3 X_WB1_now = Isometry3(Eigen::Translation3d(offset)) * X_WB1;
    walker.SetConfiguration(0, X_WB0, q0);
    walker.SetConfiguration(1, X_WB1_now, q1);
    CollisionWorld fresh = prototype.Clone();
    fresh.SetConfiguration(0, X_WB0, q0);
    fresh.SetConfiguration(1, X_WB1_now, q1);
    const long pruned_before = walker.statistics().pruned;
    const std::vector<ClearanceRecord> walked = walker.ClearancesBelow(0.08);
    pruned += walker.statistics().pruned - pruned_before;
    const std::vector<ClearanceRecord> measured = fresh.ClearancesBelow(0.08);
    ExpectSameRecords(walked, measured, "step " + std::to_string(step));
    within += walked.size();
  }
  EXPECT_GT(within, 400u);  // The walk keeps pairs inside the margin,
  EXPECT_GT(pruned, 0);     // and pairs outside it are pruned.
}

// Two blocks as one mesh, a gap between them: its hull spans the gap, so the hull's distance to
// a body in the gap is no bound; its convex cover is the two blocks. The arm's tool sits in the
// gap, clear of both blocks; as it creeps, every answer is the one a fresh world gives, and the
// walking world, which keeps what it measured less the motion since, asks FCL no more than a
// fresh one does.
TEST(CollisionWorld, BoundsAMeshWhoseHullSpansAGapByItsCoverAndKeepsItsLastDistance) {
  JointVector q = JointVector::Zero();
  q << 0.0, -0.6, 0.9, 0.0, 0.8, 0.0;
  const auto robot = Kr6("drill.yaml");
  KinematicState state;
  ForwardKinematics(*robot, q, &state);
  const Vector3 p_WF = state.X_BF.translation();  // Base at W's origin.
  auto blocks = std::make_shared<TriangleMesh>();
  for (const double side : {-1.0, 1.0}) {
    const Shape block = MeshBox(Vector3(0.1, 0.1, 0.1));
    const int first = static_cast<int>(blocks->vertices.size());
    for (const Vector3& v : block.mesh->vertices) {
      blocks->vertices.push_back(v + Vector3(0.0, side * 0.3, 0.0));
    }
    for (const auto& t : block.mesh->triangles) {
      blocks->triangles.push_back({t[0] + first, t[1] + first, t[2] + first});
    }
  }
  blocks->source = "two blocks built in code";
  Shape gap;
  gap.kind = ShapeKind::kMesh;
  gap.mesh = blocks;
  Scene scene;
  scene.robots = {Member("arm", robot)};
  scene.environment = {Object("blocks", gap, At(p_WF.x(), p_WF.y(), p_WF.z()))};
  CollisionWorld walker(scene);
  const CollisionWorld prototype = walker.Clone();
  const double threshold = 0.02;
  long walker_queries = 0, fresh_queries = 0;
  for (int step = 0; step < 20; ++step) {
    q[5] += 0.002;
    q[3] += 0.001;
    walker.SetConfiguration(0, Isometry3::Identity(), q);
    CollisionWorld fresh = prototype.Clone();
    fresh.SetConfiguration(0, Isometry3::Identity(), q);
    const long walker_before = walker.statistics().shape_queries;
    const long fresh_before = fresh.statistics().shape_queries;
    const ClearanceRecord walked = walker.MinimumClearanceBelow(threshold);
    const ClearanceRecord measured = fresh.MinimumClearanceBelow(threshold);
    if (step > 0) walker_queries += walker.statistics().shape_queries - walker_before;
    fresh_queries += fresh.statistics().shape_queries - fresh_before;
    EXPECT_EQ(walked.body_a, measured.body_a) << "step " << step;
    EXPECT_EQ(walked.distance, measured.distance) << "step " << step;
    ExpectSameRecords(walker.ClearancesBelow(threshold), fresh.ClearancesBelow(threshold),
                      "step " + std::to_string(step));
  }
  // The tool and the flange are in the gap, within its hull, clear of the blocks.
  CollisionWorld placed = prototype.Clone();
  placed.SetConfiguration(0, Isometry3::Identity(), q);
  EXPECT_GT(placed.Distance("arm/tool", "blocks"), threshold);
  EXPECT_LE(walker_queries, fresh_queries);
}

// A query below a threshold measures pairs only up to it (a pair it finds farther is kept as
// "at least the threshold"): later queries at a larger threshold and the minimum clearance must
// still answer exactly what a fresh world answers.
TEST(CollisionWorld, AnswersExactlyAfterAQueryThatMeasuredPairsOnlyUpToItsThreshold) {
  const Scene scene = TwoArmsAtAHeadAndTable();
  CollisionWorld walker(scene);
  const CollisionWorld prototype = walker.Clone();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> spread(-0.3, 0.3);
  int clear_of_the_threshold = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Isometry3 X_WB0 = BaseAt(spread(rng), -0.6 + spread(rng), kPi / 2);
    const Isometry3 X_WB1 = BaseAt(1.0 + spread(rng), 0.6 + spread(rng), -kPi / 2);
    const JointVector q0 = roboplace::testing::RandomJoints(*scene.robots[0].robot, rng);
    const JointVector q1 = roboplace::testing::RandomJoints(*scene.robots[1].robot, rng);
    walker.SetConfiguration(0, X_WB0, q0);
    walker.SetConfiguration(1, X_WB1, q1);
    CollisionWorld fresh = prototype.Clone();
    fresh.SetConfiguration(0, X_WB0, q0);
    fresh.SetConfiguration(1, X_WB1, q1);
    const std::string context = "trial " + std::to_string(trial);
    ExpectSameRecords(walker.ClearancesBelow(0.02), fresh.Clone().ClearancesBelow(0.02), context);
    const ClearanceRecord nearest = walker.MinimumClearance();
    const ClearanceRecord expected = fresh.MinimumClearance();
    EXPECT_EQ(nearest.distance, expected.distance) << context;
    EXPECT_EQ(nearest.body_a, expected.body_a) << context;
    EXPECT_EQ(nearest.body_b, expected.body_b) << context;
    ExpectSameRecords(walker.ClearancesBelow(0.08), fresh.ClearancesBelow(0.08), context);
    if (expected.distance > 0.02) ++clear_of_the_threshold;
  }
  // Enough placements whose every pair is beyond the first query's threshold.
  EXPECT_GT(clear_of_the_threshold, 5);
}

TEST(CollisionWorld, QueriesAgainOnlyThePairsOfBodiesThatMoved) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml")), Member("instrument", Kr6("drill.yaml"))};
  CollisionWorld world(scene);
  world.SetConfiguration(1, BaseAt(0.3, 0.9, -kPi / 2), JointVector::Zero());
  (void)world.ClearancesBelow(10.0);  // Every pair computed and cached.
  const long fcl_before = world.statistics().shape_queries;
  (void)world.ClearancesBelow(10.0);
  EXPECT_EQ(world.statistics().shape_queries, fcl_before);  // Nothing moved: all from the cache.
  JointVector q = JointVector::Zero();
  q[0] = 0.2;
  world.SetConfiguration(1, BaseAt(0.3, 0.9, -kPi / 2), q);
  const std::vector<ClearanceRecord> moved = world.ClearancesBelow(10.0);
  // Guide self pairs (15) stay cached; the instrument's base_link stays put too.
  EXPECT_GT(world.statistics().shape_queries, fcl_before);
  EXPECT_EQ(moved.size(), static_cast<std::size_t>(world.num_checked_pairs()));
  // The cached answers are the true distances.
  for (const ClearanceRecord& record : moved) {
    EXPECT_NEAR(record.distance, world.Distance(record.body_a, record.body_b), 1e-12);
  }
}

TEST(CollisionWorld, CopiesARobotPlacementWithTheDistancesMeasuredThere) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml")), Member("instrument", Kr6("drill.yaml"))};
  scene.environment = {Object("table", Box(1.9, 0.55, 0.06), At(0.5, 0, 0.3))};
  CollisionWorld first(scene);
  CollisionWorld second = first.Clone();
  CollisionWorld fresh = first.Clone();
  std::mt19937 rng(3);
  const Isometry3 X_WB0 = BaseAt(0.0, -0.6, kPi / 2);
  const JointVector q0 = roboplace::testing::RandomJoints(*scene.robots[0].robot, rng);
  first.SetConfiguration(0, X_WB0, q0);
  first.SetConfiguration(1, BaseAt(1.0, 0.6, -kPi / 2), JointVector::Zero());
  (void)first.ClearancesBelow(10.0);  // Every pair measured there.
  const Isometry3 X_WB1 = BaseAt(0.9, 0.5, -kPi / 2);
  const JointVector q1 = roboplace::testing::RandomJoints(*scene.robots[1].robot, rng);
  second.CopyRobotPlacement(0, first);
  second.SetConfiguration(1, X_WB1, q1);
  fresh.SetConfiguration(0, X_WB0, q0);
  fresh.SetConfiguration(1, X_WB1, q1);
  const long second_before = second.statistics().shape_queries;
  const long fresh_before = fresh.statistics().shape_queries;
  const std::vector<ClearanceRecord> copied = second.ClearancesBelow(10.0);
  const std::vector<ClearanceRecord> measured = fresh.ClearancesBelow(10.0);
  // The same answers, the guide's own pairs not measured again.
  ExpectSameRecords(copied, measured, "copied placement");
  EXPECT_LT(second.statistics().shape_queries - second_before,
            fresh.statistics().shape_queries - fresh_before);
  // Placed again the same way: nothing to do; a world of another scene is refused.
  second.CopyRobotPlacement(0, first);
  Scene other = scene;
  other.environment.clear();
  const CollisionWorld stranger(other);
  EXPECT_THROW(second.CopyRobotPlacement(0, stranger), std::invalid_argument);
}

// A mesh whose hull has many vertices carries a bounding polytope in an exact world (the bound
// tier a mesh pair is measured on first): a copied placement moves it with the mesh, so pairs
// below a threshold are the ones a world placed directly finds.
TEST(CollisionWorld, CopiesARobotPlacementWithItsMeshesBoundingPolytopes) {
  // A dented ball of 2000 vertices on the flange, beyond the hull size that gets a polytope.
  auto ball = std::make_shared<TriangleMesh>();
  {
    TriangleMesh points;
    const int n = 2000;
    for (int i = 0; i < n; ++i) {
      const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z);
      const double phi = i * std::numbers::pi * (3.0 - std::sqrt(5.0));
      points.vertices.push_back(0.06 * Vector3(r * std::cos(phi), r * std::sin(phi), z));
    }
    *ball = ConvexHull(points);
    ball->vertices[0] *= 0.5;  // A dent: not its own hull, so measured as a BVH.
    ball->source = "ball built in code";
  }
  ASSERT_GT(ball->vertices.size(), 256u);
  ASSERT_FALSE(IsOwnConvexHull(*ball, ConvexHull(*ball)));
  Tool tool = Kr6("guide_tube.yaml")->tool();
  Shape shape;
  shape.kind = ShapeKind::kMesh;
  shape.mesh = ball;
  tool.geometry.push_back(PlacedShape{shape, At(0.0, 0.0, 0.15)});
  const auto balled = std::make_shared<const Robot>(Kr6("guide_tube.yaml")->WithTool(tool));
  const Isometry3 X_WB0 = BaseAt(0.0, -0.6, kPi / 2);
  JointVector q0 = JointVector::Zero();
  q0[1] = -0.4, q0[2] = 0.3, q0[4] = 0.5;
  KinematicState state;
  ForwardKinematics(*balled, q0, &state);
  const Vector3 p_WC = X_WB0 * (state.X_BF * Vector3(0.0, 0.0, 0.15));  // The ball's centre.

  Scene scene;
  scene.robots = {Member("guide", balled), Member("instrument", Kr6("drill.yaml"))};
  // A block beside the ball, far from where the ball is before any placement.
  scene.environment = {
      Object("block", Box(0.1, 0.1, 0.1), At(p_WC.x() + 0.15, p_WC.y(), p_WC.z()))};
  CollisionWorld first(scene);
  CollisionWorld second = first.Clone();
  CollisionWorld fresh = first.Clone();
  first.SetConfiguration(0, X_WB0, q0);
  first.SetConfiguration(1, BaseAt(1.2, 0.8, -kPi / 2), JointVector::Zero());
  (void)first.ClearancesBelow(10.0);
  const Isometry3 X_WB1 = BaseAt(1.1, 0.7, -kPi / 2);
  second.CopyRobotPlacement(0, first);
  second.SetConfiguration(1, X_WB1, JointVector::Zero());
  fresh.SetConfiguration(0, X_WB0, q0);
  fresh.SetConfiguration(1, X_WB1, JointVector::Zero());
  // The block moved closer in both: its pair with the ball is measured again, on the bound tier
  // first.
  const Isometry3 X_WS = At(p_WC.x() + 0.13, p_WC.y(), p_WC.z());
  second.SetObjectPose("block", X_WS);
  fresh.SetObjectPose("block", X_WS);
  const std::vector<ClearanceRecord> measured = fresh.ClearancesBelow(0.3);
  bool ball_near_block = false;
  for (const ClearanceRecord& record : measured) {
    ball_near_block = ball_near_block ||
                      (record.body_a == "guide/tool" && record.body_b == "block") ||
                      (record.body_a == "block" && record.body_b == "guide/tool");
  }
  ASSERT_TRUE(ball_near_block);
  ExpectSameRecords(second.ClearancesBelow(0.3), measured, "copied placement with a polytope");
}

TEST(CollisionWorld, PrunesALinkAboveABoxOnTheBoxsFaceNormalWithoutAnFclQuery) {
  // The upper arm 3 cm above a block: their bounding capsules overlap (the block's is 12 cm
  // round), the block's top face says 3 cm. Below a 2 cm threshold the pair needs no query.
  Scene bare;
  bare.robots = {Member("guide", Kr6("guide_tube.yaml"))};
  Scene with_block = bare;
  with_block.environment = {Object("block", Box(0.2, 0.2, 0.14), At(0.3, 0, 0.27 - 0.04))};
  CollisionWorld world(with_block), alone(bare);
  ASSERT_NEAR(world.Distance("guide/link_2", "block"), 0.03, 1e-4);
  const long with_before = world.statistics().shape_queries;
  const long alone_before = alone.statistics().shape_queries;
  EXPECT_EQ(ClearancePenalty(world, 0.02), ClearancePenalty(alone, 0.02));
  EXPECT_EQ(world.statistics().shape_queries - with_before,
            alone.statistics().shape_queries - alone_before);
  // At a 5 cm threshold it is measured, and found.
  bool found = false;
  for (const ClearanceRecord& record : world.ClearancesBelow(0.05)) {
    found = found || (record.body_a == "guide/link_2" && record.body_b == "block");
  }
  EXPECT_TRUE(found);
}

// --- The clearance term of the cost. -----------------------------------------------------------

TEST(ClearancePenalty, IsZeroBeyondTheMarginAndAQuadraticHingeInside) {
  Scene scene;
  scene.robots = {Member("guide", Kr6("guide_tube.yaml"))};
  scene.environment = {Object("block", Box(0.2, 0.2, 0.14), At(0.3, 0, 0.27 - 0.04))};
  CollisionWorld world(scene);
  const double margin = 0.05;
  // Upper arm 3 cm above the block, the next-nearest body (the elbow) farther.
  const double d = world.MinimumClearance().distance;
  ASSERT_NEAR(d, 0.03, 1e-4);
  double expected = 0.0;
  for (const ClearanceRecord& record : world.ClearancesBelow(margin)) {
    expected += std::pow((margin - record.distance) / margin, 2);
  }
  EXPECT_GE(expected, std::pow((margin - d) / margin, 2));
  EXPECT_DOUBLE_EQ(ClearancePenalty(world, margin), expected);
  EXPECT_EQ(ClearancePenalty(world, 0.02), 0.0);
  EXPECT_EQ(ClearancePenalty(world, 0.0), 0.0);
  // Deeper is worse, and placing through the convenience overload gives the same value.
  const double far = ClearancePenalty(&world, {Isometry3::Identity()}, {JointVector::Zero()}, 0.1);
  const double near = ClearancePenalty(&world, {At(0, 0, -0.05)}, {JointVector::Zero()}, 0.1);
  EXPECT_GT(near, far);
  EXPECT_TRUE(std::isfinite(near));
}

// The UR5's base and upper arm are 10 mm apart at every q: the penalty stops counting them
// against a 20 mm margin once LimitStructuralPairs has found that, and counts them only below
// halfway between the check's 5 mm and those 10 mm; the KR6 has no such pair. Distances and every
// other pair are unchanged.
TEST(ClearancePenalty, LeavesOutWhatTheArmsOwnBuildKeepsWithinTheMargin) {
  RobotLoadOptions options;
  options.tool_file = roboplace::testing::DataPath("tools/drill.yaml");
  Scene scene;
  scene.robots = {Member("ur5", std::make_shared<const Robot>(LoadRobotFromUrdf(
                                    roboplace::testing::DataPath("robots/ur5.urdf"), options))),
                  Member("kr6", Kr6("guide_tube.yaml"))};
  const double margin = 0.02;
  CollisionWorld world(scene);
  const std::vector<Isometry3> X_WB = {BaseAt(0, 0, 0), BaseAt(3, 0, 0)};
  const JointVector q = (JointVector() << 0.3, -1.2, 1.4, -1.0, 1.2, 0.4).finished();
  const double before = ClearancePenalty(&world, X_WB, {q, q}, margin);
  const double base_to_arm = world.Distance("ur5/base_link", "ur5/upper_arm_link");
  ASSERT_NEAR(base_to_arm, 0.010, 1e-3);
  ASSERT_GT(before, 0.0);

  // A check margin at or above the most the pair is apart leaves that most.
  for (const double check_margin : {0.012, 0.0}) {
    CollisionWorld other = world.Clone();
    const std::vector<PairLimit> at = other.LimitStructuralPairs(margin, check_margin, 256);
    ASSERT_EQ(at.size(), 1u);
    EXPECT_NEAR(at[0].distance, check_margin > base_to_arm ? base_to_arm : 0.5 * base_to_arm, 1e-4);
  }
  const std::vector<PairLimit> limited = world.LimitStructuralPairs(margin, 0.005, 256);
  ASSERT_EQ(limited.size(), 1u);
  EXPECT_EQ(limited[0].body_a + " " + limited[0].body_b, "ur5/base_link ur5/upper_arm_link");
  EXPECT_NEAR(limited[0].distance, 0.5 * (0.005 + base_to_arm), 1e-4);
  const double after = ClearancePenalty(&world, X_WB, {q, q}, margin);
  EXPECT_EQ(world.Distance("ur5/base_link", "ur5/upper_arm_link"), base_to_arm);
  // What the pair contributed before is gone.
  const double pair_before = std::pow((margin - base_to_arm) / margin, 2);
  EXPECT_NEAR(before - after, pair_before, 1e-9);
  EXPECT_GE(after, 0.0);
  // A clone penalises the same way.
  CollisionWorld clone = world.Clone();
  EXPECT_EQ(ClearancePenalty(&clone, X_WB, {q, q}, margin), after);
}

// Worlds sharing an own-pair memo penalise exactly as fresh worlds do, at other bases and joint
// angles near those measured in another world, and measure fewer of each robot's own pairs: a
// pair two joints apart depends on those two joints alone.
TEST(ClearancePenalty, SkipsOwnPairsByWhatAnotherWorldOfTheMemoMeasuredAtNearbyAngles) {
  const Scene scene = TwoArmsAtAHeadAndTable();
  const CollisionWorld prototype(scene, MeshGeometry::kConvexHull);
  const std::shared_ptr<OwnPairMemo> memo = CollisionWorld::MakeOwnPairMemo();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> spread(-0.2, 0.2), nudge(-0.01, 0.01);
  const double margin = 0.015;  // Some own pairs of the KR6 come within it, most do not.
  long shared_queries = 0, fresh_queries = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const JointVector q0 = roboplace::testing::RandomJoints(*scene.robots[0].robot, rng);
    const JointVector q1 = roboplace::testing::RandomJoints(*scene.robots[1].robot, rng);
    // The first world measures; the second, elsewhere on the floor at angles a little off.
    CollisionWorld first = prototype.Clone(), second = prototype.Clone();
    first.ShareOwnPairMemo(memo);
    second.ShareOwnPairMemo(memo);
    first.SetConfiguration(0, BaseAt(spread(rng), -0.6, kPi / 2), q0);
    first.SetConfiguration(1, BaseAt(1.0, 0.6 + spread(rng), -kPi / 2), q1);
    for (const int r : {0, 1}) {
      ClearancePenalty(first, margin, kInfinityForTest, {ClearancePairs::Kind::kOwn, r});
    }
    JointVector p0 = q0, p1 = q1;
    for (int i = 0; i < kNumJoints; ++i) {
      p0[i] += nudge(rng);
      p1[i] += nudge(rng);
    }
    const Isometry3 X_WB0 = BaseAt(spread(rng), -0.7, kPi / 3);
    const Isometry3 X_WB1 = BaseAt(1.1, 0.5 + spread(rng), -kPi / 3);
    second.SetConfiguration(0, X_WB0, p0);
    second.SetConfiguration(1, X_WB1, p1);
    CollisionWorld fresh = prototype.Clone();
    fresh.SetConfiguration(0, X_WB0, p0);
    fresh.SetConfiguration(1, X_WB1, p1);
    const long second_before = second.statistics().shape_queries;
    const long fresh_before = fresh.statistics().shape_queries;
    for (const ClearancePairs pairs : {ClearancePairs{ClearancePairs::Kind::kOwn, 0},
                                       ClearancePairs{ClearancePairs::Kind::kOwn, 1}}) {
      ASSERT_EQ(ClearancePenalty(second, margin, kInfinityForTest, pairs),
                ClearancePenalty(fresh, margin, kInfinityForTest, pairs))
          << "trial " << trial;
    }
    shared_queries += second.statistics().shape_queries - second_before;
    fresh_queries += fresh.statistics().shape_queries - fresh_before;
    ASSERT_EQ(ClearancePenalty(second, margin), ClearancePenalty(fresh, margin)) << trial;
  }
  EXPECT_GT(fresh_queries, 0);
  EXPECT_LT(shared_queries, fresh_queries);
}

// The guide (robot 0) and the instrument (robot 1) of TwoArmsAtAHeadAndTable facing each other
// across the table, their bases `spread` off their places, at random joint positions.
void PlaceGuideAndInstrumentAtRandom(const Scene& scene,
                                     std::uniform_real_distribution<double>& spread,
                                     std::mt19937& rng, CollisionWorld* world) {
  world->SetConfiguration(0, BaseAt(spread(rng), -0.5 + spread(rng), kPi / 2),
                          roboplace::testing::RandomJoints(*scene.robots[0].robot, rng));
  world->SetConfiguration(1, BaseAt(0.6 + spread(rng), 0.5 + spread(rng), -kPi / 2),
                          roboplace::testing::RandomJoints(*scene.robots[1].robot, rng));
}

TEST(ClearancePenalty, SplitsIntoEachRobotsOwnPairsAndThePairsBetweenRobots) {
  const Scene scene = TwoArmsAtAHeadAndTable();
  CollisionWorld world(scene);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> spread(-0.2, 0.2);
  const double margin = 0.05;
  using Kind = ClearancePairs::Kind;
  int colliding = 0;
  for (int trial = 0; trial < 30; ++trial) {
    PlaceGuideAndInstrumentAtRandom(scene, spread, rng, &world);
    const double all = ClearancePenalty(world, margin);
    const double own0 = ClearancePenalty(world, margin, kInfinityForTest, {Kind::kOwn, 0});
    const double own1 = ClearancePenalty(world, margin, kInfinityForTest, {Kind::kOwn, 1});
    const double between =
        ClearancePenalty(world, margin, kInfinityForTest, {Kind::kBetweenRobots, -1});
    EXPECT_NEAR(own0 + own1 + between, all, 1e-12 * (1.0 + all)) << "trial " << trial;
    colliding += world.MinimumClearance().distance < 0.0;
    // Bounded: exact at or below the limit, above it otherwise (a contact's depth skipped).
    for (const double limit : {0.0, 0.5 * all, all, 2.0 * all + 1.0}) {
      const double bounded = ClearancePenalty(world, margin, limit);
      if (all <= limit) {
        EXPECT_NEAR(bounded, all, 1e-12 * (1.0 + all)) << "trial " << trial;
      } else {
        EXPECT_GT(bounded, limit) << "trial " << trial;
      }
    }
  }
  EXPECT_GT(colliding, 0);  // The bounded path met contacts.
}

// With three robots, the pairs between robots split into those of each pair of robots.
TEST(ClearancePenalty, SplitsThePairsBetweenRobotsIntoEachPairOfRobots) {
  Scene scene = TwoArmsAtAHeadAndTable();
  scene.robots.push_back(Member("assistant", Kr6("guide_tube.yaml")));
  CollisionWorld world(scene);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> spread(-0.15, 0.15);
  const double margin = 0.3;
  using Kind = ClearancePairs::Kind;
  int close = 0;
  for (int trial = 0; trial < 30; ++trial) {
    PlaceGuideAndInstrumentAtRandom(scene, spread, rng, &world);
    world.SetConfiguration(2, BaseAt(0.1 + spread(rng), 0.1 + spread(rng), 0.0),
                           roboplace::testing::RandomJoints(*scene.robots[2].robot, rng));
    const double between =
        ClearancePenalty(world, margin, kInfinityForTest, {Kind::kBetweenRobots, -1});
    double sum = 0.0;
    for (int a = 0; a < 3; ++a) {
      for (int b = a + 1; b < 3; ++b) {
        sum += ClearancePenalty(world, margin, kInfinityForTest, {Kind::kBetween, a, b});
      }
    }
    EXPECT_NEAR(sum, between, 1e-12 * (1.0 + between)) << "trial " << trial;
    close += between > 0.0;
  }
  EXPECT_GT(close, 0);
}

TEST(TouchingClearancePenalty, IsALowerBoundExactWithoutContactAndFlagsContacts) {
  const Scene scene = TwoArmsAtAHeadAndTable();
  CollisionWorld world(scene);
  CollisionWorld fresh = world.Clone();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> spread(-0.2, 0.2);
  const double margin = 0.05;
  int contacts = 0, clear = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const Isometry3 X_WB0 = BaseAt(spread(rng), -0.5 + spread(rng), kPi / 2);
    const Isometry3 X_WB1 = BaseAt(0.6 + spread(rng), 0.5 + spread(rng), -kPi / 2);
    const JointVector q0 = roboplace::testing::RandomJoints(*scene.robots[0].robot, rng);
    const JointVector q1 = roboplace::testing::RandomJoints(*scene.robots[1].robot, rng);
    for (CollisionWorld* w : {&world, &fresh}) {
      w->SetConfiguration(0, X_WB0, q0);
      w->SetConfiguration(1, X_WB1, q1);
    }
    const double exact = ClearancePenalty(fresh, margin);
    bool contact = false;
    const double touching = TouchingClearancePenalty(world, margin, {}, &contact);
    EXPECT_LE(touching, exact) << "trial " << trial;
    EXPECT_EQ(contact, fresh.MinimumClearance().distance <= 0.0) << "trial " << trial;
    if (contact) {
      ++contacts;
      EXPECT_GE(touching, 1.0) << "trial " << trial;  // (m - 0)^2 / m^2 for each contact at least
    } else {
      ++clear;
      EXPECT_EQ(touching, exact) << "trial " << trial;  // bit for bit
    }
  }
  EXPECT_GT(contacts, 0);
  EXPECT_GT(clear, 0);
}

// --- The vendor meshes. ------------------------------------------------------------------------

// The ROS-Industrial KR6 R900 with its collision meshes from `vendor`, with `tool_file` (none
// when empty).
std::shared_ptr<const Robot> VendorKr6(const std::string& vendor,
                                       const std::string& tool_file = "") {
  RobotLoadOptions options;
  options.package_paths = {vendor};
  options.tool_file = tool_file;
  return std::make_shared<const Robot>(
      LoadRobotFromUrdf(vendor + "/kuka_kr6_support/urdf/kr6r900sixx.urdf", options));
}

// Two vendor KR6 R900, "a" and "b", both at W's origin until placed, and a table top.
Scene TwoVendorKr6AndATable(const std::string& vendor) {
  auto robot = VendorKr6(vendor);
  Scene scene;
  scene.robots = {Member("a", robot), Member("b", robot)};
  scene.environment = {Object("table", Box(1.0, 0.5, 0.05), At(0.7, 0.0, 0.55))};
  return scene;
}

TEST(CollisionWorld, UsesTheVendorCollisionMeshesWhenPresent) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  auto robot = VendorKr6(vendor, roboplace::testing::DataPath("tools/guide_tube.yaml"));
  Scene scene;
  scene.robots = {Member("guide", robot)};
  scene.environment = {Object("block", Box(0.2, 0.2, 0.14), At(0.3, 0, 0.24 - 0.05))};
  CollisionWorld world(scene);
  int meshes = 0;
  for (const ChainLink& link : robot->links()) {
    for (const PlacedShape& placed : link.collision)
      meshes += placed.shape.kind == ShapeKind::kMesh;
  }
  EXPECT_EQ(meshes, 7);
  // The real upper arm hangs above the block as the primitive one does, a few cm clear.
  const ClearanceRecord record = world.MinimumClearance();
  EXPECT_EQ(record.body_a, "guide/link_2");
  EXPECT_GT(record.distance, 0.0);
  EXPECT_LT(record.distance, 0.15);
  // Raised into the arm, the mesh pair reports contact.
  scene.environment[0].shape.X_LS = At(0.3, 0, 0.33);
  EXPECT_LE(CollisionWorld(scene).MinimumClearance().distance, 0.0);
}

// Two vendor KR6 R900 moved in small steps, as the verification samples an insertion: every
// distance as a fresh world measures it, the bound never above it, and the bound exact when no
// concave mesh (link 2, link 4) is the closest.
TEST(CollisionWorld, VendorMeshesGiveFreshDistancesAfterSmallMovesAndBoundsBelowThem) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  const Scene scene = TwoVendorKr6AndATable(vendor);
  CollisionWorld world(scene);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> step(-0.01, 0.01);
  JointVector qa, qb;
  qa << 0.4, -0.6, 0.5, 0.3, 0.9, 0.1;
  qb << -0.3, -0.5, 0.4, -0.2, 0.7, -0.4;
  const Isometry3 X_WBb = At(1.1, 0.2, 0.0, Vector3(0, 0, 3.0));
  for (int k = 0; k < 60; ++k) {
    for (int i = 0; i < kNumJoints; ++i) {
      qa[i] += step(rng);
      qb[i] += step(rng);
    }
    world.SetConfiguration(0, Isometry3::Identity(), qa);
    world.SetConfiguration(1, X_WBb, qb);
    CollisionWorld fresh(scene);
    fresh.SetConfiguration(0, Isometry3::Identity(), qa);
    fresh.SetConfiguration(1, X_WBb, qb);
    const ClearanceRecord truth = fresh.MinimumClearance();
    ASSERT_NEAR(world.MinimumClearance().distance, truth.distance, 1e-12) << k;
    ASSERT_NEAR(ClearancePenalty(world, 0.05), ClearancePenalty(fresh, 0.05), 1e-12) << k;
    bool exact = false;
    const ClearanceRecord bound = world.MinimumClearanceBound(&exact);
    ASSERT_LE(bound.distance, truth.distance + 1e-12) << k;
    if (exact) {
      EXPECT_NEAR(bound.distance, truth.distance, 1e-9) << k;
    }
  }
}

// The cost's worlds of two vendor KR6 R900 at random poses: the cover world's clearances lie
// between the hull world's and the meshes', and above the hull's where the hull is loose (link 2
// and link 4 are not convex).
TEST(CollisionWorld, VendorCoverWorldLiesBetweenTheHullsAndTheMeshes) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  const Scene scene = TwoVendorKr6AndATable(vendor);
  CollisionWorld exact(scene);
  CollisionWorld hull(scene, MeshGeometry::kConvexHull);
  CollisionWorld cover(scene, MeshGeometry::kConvexCover);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-1.2, 1.2);
  const Isometry3 X_WBb = At(1.0, 0.3, 0.0, Vector3(0, 0, 3.0));
  int tighter = 0;
  for (int k = 0; k < 40; ++k) {
    JointVector qa, qb;
    for (int i = 0; i < kNumJoints; ++i) {
      qa[i] = angle(rng);
      qb[i] = angle(rng);
    }
    for (CollisionWorld* world : {&exact, &hull, &cover}) {
      world->SetConfiguration(0, Isometry3::Identity(), qa);
      world->SetConfiguration(1, X_WBb, qb);
    }
    const double in_meshes = exact.MinimumClearance().distance;
    const double in_hulls = hull.MinimumClearance().distance;
    const double in_covers = cover.MinimumClearance().distance;
    if (in_meshes <= 0.0) continue;
    // (The bounding polytopes of both lie within a millimetre outside the hulls.)
    EXPECT_LE(in_covers, in_meshes + 1e-9) << k;
    EXPECT_GE(in_covers, in_hulls - 2e-3) << k;
    tighter += in_covers > in_hulls + 1e-3;
  }
  EXPECT_GT(tighter, 0);
}

// The distance of every checked pair of two vendor KR6 R900 (own pairs and between them), as the
// world measures it through its bounds, caches and convex covers, against FCL's own distance of
// the two meshes' triangles (BVH against BVH, nothing skipped) at the same poses: a bound that
// skipped a closer pair would show as a distance above the triangles'.
TEST(CollisionWorld, VendorMeshDistancesAgreeWithFclsOnTheTrianglesAlone) {
  const std::string vendor = roboplace::testing::VendorUrdfDir();
  if (vendor.empty()) GTEST_SKIP() << "no ../shared/vendor-urdf";
  auto robot = VendorKr6(vendor);
  Scene scene;
  scene.robots = {Member("a", robot), Member("b", robot)};
  CollisionWorld world(scene);
  // Each link's mesh as FCL's BVH, in the link frame.
  std::map<std::string, std::pair<int, std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>>>> links;
  std::map<std::string, Isometry3> X_LS;
  for (int i = 0; i < static_cast<int>(robot->links().size()); ++i) {
    const ChainLink& link = robot->links()[i];
    if (link.collision.empty()) continue;
    ASSERT_EQ(link.collision.size(), 1u) << link.name;
    const TriangleMesh& mesh = *link.collision[0].shape.mesh;
    auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
    std::vector<fcl::Vector3d> vertices(mesh.vertices.begin(), mesh.vertices.end());
    std::vector<fcl::Triangle> triangles;
    for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    model->beginModel();
    model->addSubModel(vertices, triangles);
    model->endModel();
    links[link.name] = {i, model};
    X_LS[link.name] = link.collision[0].X_LS;
  }
  std::mt19937 rng(11);
  const std::array<Isometry3, 2> X_WB = {Isometry3::Identity(),
                                         At(0.9, 0.1, 0.0, Vector3(0, 0, 3.0))};
  int compared = 0, nearest_compared = 0;
  for (int trial = 0; trial < 6; ++trial) {
    std::array<KinematicState, 2> states;
    for (int r = 0; r < 2; ++r) {
      ForwardKinematics(*robot, roboplace::testing::RandomJoints(*robot, rng), &states[r]);
      world.SetConfiguration(r, X_WB[r], states[r]);
    }
    const auto pose = [&](const std::string& body) {
      const int r = body.starts_with("a/") ? 0 : 1;
      const std::string name = body.substr(2);
      const Isometry3 X_WS = X_WB[r] * states[r].X_BL[links.at(name).first] * X_LS.at(name);
      return fcl::CollisionObjectd(links.at(name).second, X_WS.linear(), X_WS.translation());
    };
    // Below a threshold (ForEachBelow: bounds and covers prune at it) and the nearest pair
    // (Nearest: pairs back in its queue at their cover's bound).
    const double threshold = 0.25;
    std::map<std::pair<std::string, std::string>, double> below;
    for (const ClearanceRecord& record : world.ClearancesBelow(threshold)) {
      below[{record.body_a, record.body_b}] = record.distance;
    }
    const ClearanceRecord nearest = world.MinimumClearance();
    double least = std::numeric_limits<double>::infinity();
    bool all_links = true;  // Every pair a link pair and apart: the nearest is comparable.
    for (const auto& [a, b] : world.CheckedPairs()) {
      if (!links.contains(a.substr(2)) || !links.contains(b.substr(2))) {  // (Tools.)
        all_links = false;
        continue;
      }
      fcl::DistanceRequestd request;
      fcl::DistanceResultd result;
      const fcl::CollisionObjectd object_a = pose(a), object_b = pose(b);
      fcl::distance(&object_a, &object_b, request, result);
      const double truth = result.min_distance;
      if (!(truth > 1e-6)) {  // Touching: FCL's BVH distance has no depth.
        all_links = false;
        continue;
      }
      least = std::min(least, truth);
      const std::string where = a + " - " + b + ", trial " + std::to_string(trial);
      // A convex mesh's distance is GJK's on its hull, certified within 0.1 mm above the truth
      // (CertifiedDistance); a BVH mesh's is FCL's own: never below the triangles' distance.
      const double measured = world.Distance(a, b);
      EXPECT_GE(measured, truth - 1e-9) << where;
      EXPECT_LE(measured, truth + 1e-4) << where;
      const auto it = below.find({a, b});
      if (truth < threshold - 1e-4) {
        ASSERT_NE(it, below.end())
            << where << ": " << truth << " m, not listed below " << threshold;
        EXPECT_NEAR(it->second, measured, 1e-9) << where;
      } else if (truth > threshold + 1e-4) {
        EXPECT_EQ(it, below.end()) << where;
      }
      ++compared;
    }
    if (all_links) {
      ++nearest_compared;
      EXPECT_GE(nearest.distance, least - 1e-9) << "trial " << trial;
      EXPECT_LE(nearest.distance, least + 1e-4) << "trial " << trial;
    }
  }
  EXPECT_GT(compared, 50);
  EXPECT_GT(nearest_compared, 0);
}

}  // namespace
}  // namespace roboplace::planner
