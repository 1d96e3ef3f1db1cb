// The collision world's GJK against distances computed another way: a point's distance to a
// hull face by face, two polytopes' distance as the least over their vertex-face and edge-edge
// pairs, and closed forms for boxes, spheres and cylinders.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "collision/geometry.h"
#include "collision/mesh_hull.h"
#include "collision/shapes.h"

namespace roboplace::planner::collision {
namespace {

// The hull of `count` points spread in an ellipsoid of the given half axes.
TriangleMesh RandomHull(std::mt19937* random, int count, const Vector3& half) {
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  TriangleMesh points;
  for (int i = 0; i < count; ++i) {
    Vector3 x(normal(*random), normal(*random), normal(*random));
    x = x.normalized() * std::cbrt(unit(*random));
    points.vertices.push_back(x.cwiseProduct(half));
  }
  return ConvexHull(points);
}

Matrix3 RandomRotation(std::mt19937* random) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return Eigen::Quaterniond(normal(*random), normal(*random), normal(*random), normal(*random))
      .normalized()
      .toRotationMatrix();
}

struct PlacedHull {
  TriangleMesh hull;
  std::vector<fcl::Vector3d> vertices;
  HullAdjacency adjacency;
  Matrix3 R_WS = Matrix3::Identity();
  Vector3 p_WS = Vector3::Zero();

  ConvexCore Core() const {
    ConvexCore core;
    core.kind = ConvexCore::Kind::kVertices;
    core.vertices = &vertices;
    core.adjacency = &adjacency;
    core.R_WS = R_WS;
    core.p_WS = p_WS;
    return core;
  }
  // The hull in W.
  TriangleMesh InWorld() const {
    TriangleMesh placed = hull;
    for (Vector3& v : placed.vertices) v = R_WS * v + p_WS;
    return placed;
  }
};

PlacedHull MakePlacedHull(std::mt19937* random, int count, const Vector3& half,
                          const Vector3& p_WS) {
  PlacedHull placed;
  placed.hull = RandomHull(random, count, half);
  placed.vertices.assign(placed.hull.vertices.begin(), placed.hull.vertices.end());
  placed.adjacency = MakeAdjacency(placed.hull);
  placed.R_WS = RandomRotation(random);
  placed.p_WS = p_WS;
  return placed;
}

// The distance of two disjoint convex polytopes: the least over every vertex of one against the
// other solid and every edge pair (the closest points lie on a vertex-face or an edge-edge pair).
double PolytopeDistance(const TriangleMesh& a, const TriangleMesh& b) {
  double best = kInfinity;
  for (const Vector3& v : a.vertices) best = std::min(best, DistanceToConvex(b, v));
  for (const Vector3& v : b.vertices) best = std::min(best, DistanceToConvex(a, v));
  for (const auto& ta : a.triangles) {
    for (int i = 0; i < 3; ++i) {
      for (const auto& tb : b.triangles) {
        for (int j = 0; j < 3; ++j) {
          best = std::min(best, SegmentDistance(a.vertices[ta[i]], a.vertices[ta[(i + 1) % 3]],
                                                b.vertices[tb[j]], b.vertices[tb[(j + 1) % 3]]));
        }
      }
    }
  }
  return best;
}

TEST(HullAdjacency, ClimbsToTheSameFurthestValueAsAPassOverEveryVertex) {
  std::mt19937 random(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int hull_index = 0; hull_index < 10; ++hull_index) {
    const PlacedHull placed =
        MakePlacedHull(&random, 400, Vector3(0.1, 0.05, 0.3), Vector3::Zero());
    for (int k = 0; k < 200; ++k) {
      const Vector3 d(normal(random), normal(random), normal(random));
      const int climbed = FurthestVertex(placed.vertices, &placed.adjacency, nullptr, d);
      const int scanned = FurthestVertex(placed.vertices, nullptr, nullptr, d);
      EXPECT_DOUBLE_EQ(d.dot(placed.vertices[climbed]), d.dot(placed.vertices[scanned]));
      // From any vertex too.
      const int from = k % static_cast<int>(placed.vertices.size());
      EXPECT_DOUBLE_EQ(d.dot(placed.vertices[FurthestVertex(placed.vertices, &placed.adjacency,
                                                            nullptr, d, from)]),
                       d.dot(placed.vertices[scanned]));
    }
  }
}

TEST(Gjk, MeasuresAPointAgainstAHullAsItsDistanceFaceByFace) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> offset(-0.6, 0.6);
  int outside = 0;
  for (int k = 0; k < 300; ++k) {
    const PlacedHull placed = MakePlacedHull(&random, 60, Vector3(0.2, 0.1, 0.15), Vector3::Zero());
    ConvexCore point;
    point.p_WS = Vector3(offset(random), offset(random), offset(random));
    point.margin = k % 2 == 0 ? 0.0 : 0.02;  // A point, and a sphere of 20 mm.
    const double exact = DistanceToConvex(placed.InWorld(), point.p_WS) - point.margin;
    const ConvexDistance gjk = GjkDistance(placed.Core(), point, point.p_WS - placed.p_WS);
    if (exact <= 1e-6) {
      EXPECT_FALSE(gjk.separated) << k;
      continue;
    }
    ++outside;
    ASSERT_TRUE(gjk.separated) << k;
    EXPECT_NEAR(gjk.upper, exact, 1e-8) << k;
    EXPECT_LE(gjk.lower, exact + 1e-12) << k;
    EXPECT_GE(gjk.upper, exact - 1e-12) << k;
    EXPECT_NEAR((gjk.p_WA - gjk.p_WB).norm(), gjk.upper, 1e-12) << k;
    EXPECT_NEAR(DistanceToConvex(placed.InWorld(), gjk.p_WA), 0.0, 1e-9) << k;
  }
  EXPECT_GT(outside, 150);
}

TEST(Gjk, MeasuresTwoHullsAsTheirClosestVertexFaceOrEdgePair) {
  std::mt19937 random(13);
  std::uniform_real_distribution<double> offset(-0.5, 0.5);
  int apart = 0;
  for (int k = 0; k < 150; ++k) {
    const PlacedHull a = MakePlacedHull(&random, 40, Vector3(0.2, 0.1, 0.15), Vector3::Zero());
    const PlacedHull b = MakePlacedHull(&random, 40, Vector3(0.1, 0.25, 0.1),
                                        Vector3(offset(random), offset(random), offset(random)));
    const ConvexDistance gjk = GjkDistance(a.Core(), b.Core(), b.p_WS - a.p_WS);
    const TriangleMesh wa = a.InWorld(), wb = b.InWorld();
    const double exact = PolytopeDistance(wa, wb);
    if (!gjk.separated) {
      // Touching or overlapping: some vertex of one lies inside the other or the pair is
      // within a rounding error.
      EXPECT_LT(exact, 1e-6) << k;
      continue;
    }
    ++apart;
    EXPECT_NEAR(gjk.upper, exact, 1e-8) << k;
    EXPECT_LE(gjk.lower, exact + 1e-12) << k;
    EXPECT_NEAR(DistanceToConvex(wa, gjk.p_WA), 0.0, 1e-9) << k;
    EXPECT_NEAR(DistanceToConvex(wb, gjk.p_WB), 0.0, 1e-9) << k;
  }
  EXPECT_GT(apart, 50);
}

// Asked to stop once its lower bound reaches `enough`, GJK's bounds still hold: the lower one is
// at most the distance, and where the distance is below `enough` it is still measured closely.
TEST(Gjk, StopsWhereItsLowerBoundIsEnoughWithBoundsThatHold) {
  std::mt19937 random(29);
  std::uniform_real_distribution<double> offset(-0.5, 0.5);
  std::uniform_real_distribution<double> fraction(0.5, 1.5);
  int enough = 0, below = 0;
  for (int k = 0; k < 150; ++k) {
    const PlacedHull a = MakePlacedHull(&random, 40, Vector3(0.2, 0.1, 0.15), Vector3::Zero());
    const PlacedHull b = MakePlacedHull(&random, 40, Vector3(0.1, 0.25, 0.1),
                                        Vector3(offset(random), offset(random), offset(random)));
    // (Overlapping hulls need not have a vertex inside the other: GJK tells them apart.)
    const ConvexDistance full = GjkDistance(a.Core(), b.Core(), b.p_WS - a.p_WS);
    if (!full.separated) continue;
    const double exact = PolytopeDistance(a.InWorld(), b.InWorld());
    ASSERT_NEAR(full.upper, exact, 1e-8) << k;
    const double limit = fraction(random) * exact;
    const ConvexDistance gjk = GjkDistance(a.Core(), b.Core(), b.p_WS - a.p_WS, 1e-6, 64, limit);
    ASSERT_TRUE(gjk.separated) << k;
    EXPECT_LE(gjk.lower, exact + 1e-12) << k;
    EXPECT_GE(gjk.upper, exact - 1e-9) << k;
    if (limit <= exact) {
      ++enough;
      EXPECT_TRUE(gjk.lower >= limit || gjk.upper - gjk.lower <= 1e-6) << k;
    } else {
      ++below;
      EXPECT_NEAR(gjk.lower, exact, 1e-6) << k;
    }
  }
  EXPECT_GT(enough, 30);
  EXPECT_GT(below, 30);
}

TEST(Gjk, MeasuresBoxesSpheresCapsulesAndCylindersAsTheirClosedForms) {
  // Two boxes apart along x and y: the distance of their nearest edges.
  ConvexCore box;
  box.kind = ConvexCore::Kind::kBox;
  box.half = Vector3(0.1, 0.2, 0.3);
  ConvexCore other = box;
  other.p_WS = Vector3(0.25, 0.5, 0.1);  // Gaps 0.05 and 0.1.
  ConvexDistance gjk = GjkDistance(box, other, other.p_WS);
  ASSERT_TRUE(gjk.separated);
  EXPECT_NEAR(gjk.upper, std::hypot(0.05, 0.1), 1e-9);
  EXPECT_NEAR(gjk.lower, std::hypot(0.05, 0.1), 1e-9);

  // A sphere of 0.05 against a cylinder (radius 0.1, half length 0.2) tilted about x: beside
  // it, and beyond its rim.
  ConvexCore cylinder;
  cylinder.kind = ConvexCore::Kind::kCylinder;
  cylinder.half = Vector3(0.1, 0.0, 0.2);
  cylinder.R_WS = Eigen::AngleAxisd(0.3, Vector3::UnitX()).toRotationMatrix();
  ConvexCore sphere;
  sphere.margin = 0.05;
  sphere.p_WS = cylinder.R_WS * Vector3(0.3, 0.0, 0.1);
  gjk = GjkDistance(cylinder, sphere, sphere.p_WS);
  ASSERT_TRUE(gjk.separated);
  EXPECT_NEAR(gjk.upper, 0.3 - 0.1 - 0.05, 1e-9);
  sphere.p_WS = cylinder.R_WS * Vector3(0.0, 0.4, 0.5);  // Rim at (0, 0.1, 0.2).
  gjk = GjkDistance(cylinder, sphere, sphere.p_WS);
  ASSERT_TRUE(gjk.separated);
  EXPECT_NEAR(gjk.upper, std::hypot(0.3, 0.3) - 0.05, 1e-7);
  EXPECT_LE(gjk.lower, gjk.upper);

  // Two capsules (radius 0.02, half length 0.1) crossed at right angles, 0.3 apart along z.
  ConvexCore capsule;
  capsule.kind = ConvexCore::Kind::kSegment;
  capsule.half = Vector3(0.0, 0.0, 0.1);
  capsule.margin = 0.02;
  ConvexCore crossed = capsule;
  crossed.R_WS = Eigen::AngleAxisd(M_PI / 2, Vector3::UnitY()).toRotationMatrix();
  crossed.p_WS = Vector3(0.0, 0.3, 0.0);
  gjk = GjkDistance(capsule, crossed, crossed.p_WS);
  ASSERT_TRUE(gjk.separated);
  EXPECT_NEAR(gjk.upper, 0.3 - 0.04, 1e-9);
  EXPECT_NEAR((gjk.p_WB - gjk.p_WA).norm(), gjk.upper, 1e-12);

  // Overlapping boxes: not separated.
  other.p_WS = Vector3(0.15, 0.1, 0.0);
  EXPECT_FALSE(GjkDistance(box, other, other.p_WS).separated);
  // A sphere whose margin reaches a box: not separated.
  sphere = ConvexCore();
  sphere.margin = 0.06;
  sphere.p_WS = Vector3(0.15, 0.0, 0.0);
  EXPECT_FALSE(GjkDistance(box, sphere, sphere.p_WS).separated);
}

// A mesh that is not convex: an L of two boxes' surfaces (0.3 x 0.1 x 0.1 and 0.1 x 0.1 x 0.3).
TriangleMesh LMesh() {
  TriangleMesh mesh;
  const auto add_box = [&mesh](const Vector3& lo, const Vector3& hi) {
    const int first = static_cast<int>(mesh.vertices.size());
    for (int k = 0; k < 8; ++k) {
      mesh.vertices.emplace_back(k & 1 ? hi.x() : lo.x(), k & 2 ? hi.y() : lo.y(),
                                 k & 4 ? hi.z() : lo.z());
    }
    constexpr std::array<std::array<int, 3>, 12> kFaces = {{{0, 2, 1},
                                                            {1, 2, 3},
                                                            {4, 5, 6},
                                                            {5, 7, 6},
                                                            {0, 1, 4},
                                                            {1, 5, 4},
                                                            {2, 6, 3},
                                                            {3, 6, 7},
                                                            {0, 4, 2},
                                                            {2, 4, 6},
                                                            {1, 3, 5},
                                                            {3, 7, 5}}};
    for (const auto& f : kFaces)
      mesh.triangles.push_back({first + f[0], first + f[1], first + f[2]});
  };
  add_box(Vector3(0.0, 0.0, 0.0), Vector3(0.3, 0.1, 0.1));
  add_box(Vector3(0.0, 0.0, 0.1), Vector3(0.1, 0.1, 0.4));
  return mesh;
}

// A random hull of 50 points beside the L mesh: the mesh turned at random about W's origin
// (X_WM), the hull turned at random and moved by up to `offset` along each axis (X_WS).
struct HullBesideMesh {
  HullBesideMesh(std::mt19937* random, std::uniform_real_distribution<double>* offset)
      : hull(RandomHull(random, 50, Vector3(0.08, 0.05, 0.12))),
        vertices(hull.vertices.begin(), hull.vertices.end()),
        adjacency(MakeAdjacency(hull)) {
    X_WM.linear() = RandomRotation(random);
    X_WS.linear() = RandomRotation(random);
    X_WS.translation() = Vector3((*offset)(*random), (*offset)(*random), (*offset)(*random));
  }
  // The hull as GJK measures it, placed at X_WS.
  ConvexCore Core() const {
    ConvexCore core;
    core.kind = ConvexCore::Kind::kVertices;
    core.vertices = &vertices;
    core.adjacency = &adjacency;
    core.R_WS = X_WS.linear();
    core.p_WS = X_WS.translation();
    return core;
  }
  TriangleMesh hull;
  std::vector<fcl::Vector3d> vertices;
  HullAdjacency adjacency;
  fcl::Transform3d X_WM = fcl::Transform3d::Identity();
  fcl::Transform3d X_WS = fcl::Transform3d::Identity();
};

// A BVH mesh against a convex shape with the triangles measured by GJK, against FCL measuring
// the same mesh against the shape's own surface as a second BVH (exact triangle pairs): equal
// where they are apart.
TEST(TriangleGjkSolver, MeasuresAMeshAgainstAHullAsFclsTrianglePairsDo) {
  std::mt19937 random(17);
  std::uniform_real_distribution<double> offset(-0.45, 0.45);
  const TriangleMesh l_mesh = LMesh();
  const std::shared_ptr<fcl::CollisionGeometryd> bvh = MakeMesh(l_mesh);
  int apart = 0;
  for (int k = 0; k < 60; ++k) {
    const HullBesideMesh pose(&random, &offset);
    const fcl::Transform3d& X_WM = pose.X_WM;
    const fcl::Transform3d& X_WS = pose.X_WS;
    const std::shared_ptr<fcl::Convexd> convex = MakeConvexHull(pose.hull);
    const std::shared_ptr<fcl::CollisionGeometryd> hull_surface = MakeMesh(pose.hull);

    TriangleGjkSolver solver;
    solver.shape = pose.Core();
    fcl::DistanceRequestd request;
    fcl::DistanceResultd ours;
    TraverseMeshAgainstConvex<fcl::Convexd>(*bvh, X_WM, *convex, X_WS, solver, request, &ours);

    fcl::CollisionObjectd mesh_object(bvh, X_WM), surface_object(hull_surface, X_WS);
    fcl::DistanceResultd theirs;
    fcl::distance(&mesh_object, &surface_object, request, theirs);
    if (theirs.min_distance <= 1e-6) continue;  // Touching, or the hull inside the L's box.
    ++apart;
    EXPECT_NEAR(ours.min_distance, theirs.min_distance, 1e-8) << k;
  }
  EXPECT_GT(apart, 20);
}

// The descent of a BVH mesh against a convex shape, against FCL measuring the same mesh against
// the shape's surface as a second BVH (exact triangle pairs): equal where they are apart; below a
// cap, nothing found where the distance is at least the cap, and the distance where it is less.
TEST(MeshConvexDescent, MeasuresAMeshAgainstAHullAsFclsTrianglePairsDo) {
  std::mt19937 random(23);
  std::uniform_real_distribution<double> offset(-0.45, 0.45);
  const TriangleMesh l_mesh = LMesh();
  const auto bvh = std::static_pointer_cast<fcl::BVHModel<fcl::OBBRSSd>>(MakeMesh(l_mesh));
  int apart = 0, capped = 0;
  for (int k = 0; k < 80; ++k) {
    const HullBesideMesh pose(&random, &offset);
    const fcl::Transform3d& X_WM = pose.X_WM;
    const fcl::Transform3d& X_WS = pose.X_WS;
    const std::shared_ptr<fcl::CollisionGeometryd> hull_surface = MakeMesh(pose.hull);
    const ConvexCore shape = pose.Core();
    double radius = 0.0;  // (About S's origin.)
    for (const Vector3& v : pose.hull.vertices) radius = std::max(radius, v.norm());

    fcl::CollisionObjectd mesh_object(bvh, X_WM), surface_object(hull_surface, X_WS);
    fcl::DistanceRequestd request;
    fcl::DistanceResultd theirs;
    fcl::distance(&mesh_object, &surface_object, request, theirs);
    if (theirs.min_distance <= 1e-6) continue;  // Touching, or the hull inside the L's box.
    ++apart;
    double best = kInfinity;
    Vector3 p_WM, p_WS;
    MeshConvexDescent descent(*bvh, X_WM, shape, X_WS.translation(), radius);
    ASSERT_TRUE(descent.Run(&best, &p_WM, &p_WS)) << k;
    EXPECT_NEAR(best, theirs.min_distance, 1e-8) << k;
    EXPECT_NEAR((p_WM - p_WS).norm(), best, 1e-8) << k;

    // Below a cap.
    const double cap = theirs.min_distance * (k % 2 == 0 ? 0.9 : 1.1);
    double below = cap;
    MeshConvexDescent capped_descent(*bvh, X_WM, shape, X_WS.translation(), radius);
    ASSERT_TRUE(capped_descent.Run(&below, &p_WM, &p_WS)) << k;
    if (k % 2 == 0) {
      EXPECT_EQ(below, cap) << k;
    } else {
      ++capped;
      EXPECT_NEAR(below, theirs.min_distance, 1e-8) << k;
    }
  }
  EXPECT_GT(apart, 20);
  EXPECT_GT(capped, 10);
}

}  // namespace
}  // namespace roboplace::planner::collision
