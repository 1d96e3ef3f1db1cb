// CollisionWorld::Impl (internal): the bodies, the checked pairs and their caches, and the
// queries: bounds first, FCL where a bound does not decide, exact or certified distances.
#pragma once

#include "collision/shapes.h"
#include "roboplace/planner/collision_world.h"

namespace roboplace::planner {

using namespace collision;  // NOLINT(google-build-using-namespace): the world's own parts.

struct CollisionWorld::Impl {
  // How close PieceLowerBound's bound comes to the distance.
  static constexpr double kPieceTolerance = 1e-6;
  std::vector<Body> bodies;
  std::vector<RobotEntry> robots;
  std::vector<CheckedPair> pairs;
  /// Indices into `pairs`, ascending: all of them; [robot] those between its own bodies or with
  /// the environment; those between bodies of two robots.
  std::vector<int> all_pairs;
  std::vector<std::vector<int>> own_pairs;
  std::vector<int> between_pairs;
  /// [a * robots + b] (a < b): those between bodies of robots a and b.
  std::vector<std::vector<int>> between_two;
  std::set<std::pair<int, int>> checked;  // (a < b) of `pairs`, for IsPairChecked.
  std::map<std::string, int> body_index;
  MeshGeometry mesh_geometry = MeshGeometry::kExact;
  mutable CollisionStatistics statistics;
  // Shared by the worlds of one thread (ShareOwnPairMemo); null: none.
  std::shared_ptr<OwnPairMemo> own_pair_memo;
  // Scratch of MinimumClearance: (lower bound, pair index) of the uncached pairs.
  mutable std::vector<std::pair<double, int>> candidates;
  // The direction between the witness points of the last convex distance FCL measured, and of
  // the shape pair nearest in the last BodyDistance (for CheckedPair::axis).
  mutable Vector3 last_witness = Vector3::UnitX();
  mutable bool has_witness = false;
  mutable Vector3 body_witness = Vector3::UnitX();
  mutable bool has_body_witness = false;
  // What the last BodyDistance found the distance to be at least, beyond its cap too (it returns
  // the cap then): RecordMeasured keeps it for the pair's later bounds.
  mutable double body_at_least = 0.0;

  void AddBody(Body body) {
    if (body.shapes.empty()) return;
    Vector3 lo = Vector3::Constant(kInfinity), hi = Vector3::Constant(-kInfinity);
    for (const ShapeEntry& shape : body.shapes) {
      lo = lo.cwiseMin(shape.p_LC - Vector3::Constant(shape.radius));
      hi = hi.cwiseMax(shape.p_LC + Vector3::Constant(shape.radius));
    }
    body.p_LC = body.shapes.size() == 1 ? body.shapes[0].p_LC : Vector3(0.5 * (lo + hi));
    body.p_AC = body.X_AL * body.p_LC;
    body.radius = 0.0;
    for (const ShapeEntry& shape : body.shapes) {
      body.radius = std::max(body.radius, (shape.p_LC - body.p_LC).norm() + shape.radius);
    }
    for (const ShapeEntry& shape : body.shapes) {
      body.bound_is_lower = body.bound_is_lower || shape.is_mesh || shape.outer_object != nullptr;
    }
    body_index[body.name] = static_cast<int>(bodies.size());
    bodies.push_back(std::move(body));
  }

  ShapeEntry MakeShape(const PlacedShape& placed, const std::string& owner) {
    ShapeEntry entry;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    std::vector<CoverPiece> pieces;
    if (placed.shape.kind == ShapeKind::kMesh) {
      if (!placed.shape.mesh || placed.shape.mesh->triangles.empty()) {
        throw std::runtime_error(owner + ": mesh shape without triangles");
      }
      std::lock_guard<std::mutex> lock(MeshCacheMutex());
      MeshGeometryCache& cached = CachedMesh(placed.shape.mesh);
      // A hull is convex: FCL's signed distance handles it. A mesh that is its own hull is
      // measured as that hull, exactly (and as a solid); any other mesh exactly only as a BVH.
      // A hull of many vertices comes with its bounding polytope: the cost's world measures that
      // in its place (within about 1 mm), the verification's world in its bound tier.
      const bool convex_world = mesh_geometry != MeshGeometry::kExact;
      const bool polytope = convex_world && cached.outer;
      const bool hull = convex_world || cached.convex;
      if (polytope) {
        geometry = cached.outer;
        entry.hull_vertices = &cached.outer->getVertices();
        entry.adjacency = cached.outer_adjacency;
      } else if (hull) {
        geometry = cached.hull;
        entry.hull_vertices = &cached.hull->getVertices();
      } else {
        if (!cached.bvh) cached.bvh = MakeMesh(*placed.shape.mesh);
        geometry = cached.bvh;
        entry.is_mesh = true;
        entry.mesh = placed.shape.mesh;
        entry.bound_geometry = cached.hull;
        entry.bound_object = std::make_unique<fcl::CollisionObjectd>(entry.bound_geometry);
        entry.bound_vertices = &cached.hull->getVertices();
        pieces = cached.pieces;
      }
      if (!polytope) {  // The hull's search helpers, and its polytope for the bound tier.
        entry.adjacency = cached.adjacency;
        entry.coarse = cached.coarse;
        if (cached.outer) {
          entry.outer_geometry = cached.outer;
          entry.outer_adjacency = cached.outer_adjacency;
          entry.outer_object = std::make_unique<fcl::CollisionObjectd>(entry.outer_geometry);
        }
      }
    } else {
      geometry = MakePrimitive(placed.shape);
    }
    entry.geometry = geometry;
    entry.object = std::make_unique<fcl::CollisionObjectd>(geometry);
    entry.X_LS = placed.X_LS;
    std::tie(entry.p_LC, entry.radius) = ShapeSphere(placed);
    entry.capsule = ShapeCapsule(placed.shape);
    entry.kind = placed.shape.kind;
    if (entry.kind == ShapeKind::kBox) {
      entry.half = 0.5 * placed.shape.size;
    } else if (entry.kind != ShapeKind::kMesh) {
      entry.half = Vector3(placed.shape.radius, 0.0, 0.5 * placed.shape.length);
    }
    entry.capsule.p_A = placed.X_LS * entry.capsule.p_A;
    entry.capsule.p_B = placed.X_LS * entry.capsule.p_B;
    for (const CoverPiece& piece : pieces) entry.pieces.push_back(MakePiece(piece, placed.X_LS));
    return entry;
  }

  // One piece of a mesh's convex cover as a convex shape of the mesh's body (X_LS: the mesh's
  // frame in the body's).
  static ShapeEntry MakePiece(const CoverPiece& piece, const Isometry3& X_LS) {
    ShapeEntry part;
    part.geometry = piece.hull;
    part.object = std::make_unique<fcl::CollisionObjectd>(part.geometry);
    part.hull_vertices = &piece.hull->getVertices();
    part.adjacency = piece.adjacency;
    part.coarse = piece.coarse;
    part.X_LS = X_LS;
    part.p_LC = X_LS * piece.p_SC;
    part.radius = piece.radius;
    part.capsule = {part.p_LC, part.p_LC, piece.radius};
    return part;
  }

  // The shapes of a placed shape: with kConvexCover, a mesh with a convex cover as its pieces,
  // each a convex shape of the body; else MakeShape's one.
  std::vector<ShapeEntry> MakeShapes(const PlacedShape& placed, const std::string& owner) {
    std::vector<ShapeEntry> shapes;
    shapes.push_back(MakeShape(placed, owner));
    if (mesh_geometry != MeshGeometry::kConvexCover || placed.shape.kind != ShapeKind::kMesh)
      return shapes;
    std::vector<CoverPiece> pieces;
    {
      std::lock_guard<std::mutex> lock(MeshCacheMutex());
      pieces = CachedMesh(placed.shape.mesh).pieces;
    }
    if (pieces.empty()) return shapes;
    shapes.clear();
    for (const CoverPiece& piece : pieces) shapes.push_back(MakePiece(piece, placed.X_LS));
    return shapes;
  }

  // Moves a body; its shapes follow when a query needs them (PlacedShapes).
  void PlaceBody(Body* body, const Isometry3& X_WL) {
    body->X_WL = X_WL;
    body->p_WC = X_WL * body->p_LC;
    body->shapes_placed = false;
    body->version = NewPlacementVersion();
  }

  // The body, its shapes placed where it is.
  const Body& PlacedShapes(int index) const {
    const Body& body = bodies[index];
    if (body.shapes_placed) return body;
    if (body.robot >= 0) {
      body.X_WL = Compose(Compose(robots[body.robot].X_WB, body.X_BA), body.X_AL);
    }
    for (const ShapeEntry& shape : body.shapes) {
      PlaceShape(shape, body.X_WL);
      for (const ShapeEntry& piece : shape.pieces) PlaceShape(piece, body.X_WL);
    }
    body.shapes_placed = true;
    return body;
  }

  static void PlaceShape(const ShapeEntry& shape, const Isometry3& X_WL) {
    const Isometry3 X_WS = Compose(X_WL, shape.X_LS);
    shape.object->setTransform(X_WS);
    if (shape.bound_object) shape.bound_object->setTransform(X_WS);
    if (shape.outer_object) shape.outer_object->setTransform(X_WS);
    shape.R_WS = X_WS.linear();
    shape.p_WS = X_WS.translation();
    shape.p_WC = X_WL * shape.p_LC;
    shape.p_WA = X_WL * shape.capsule.p_A;
    shape.p_WB = X_WL * shape.capsule.p_B;
  }

  void PlaceRobot(int r, const Isometry3& X_WB, const KinematicState& state) {
    RobotEntry& entry = robots[r];
    entry.placed = true;
    entry.X_WB = X_WB;
    entry.q = state.q;
    for (int i = entry.first_body; i < entry.end_body; ++i) {
      Body& body = bodies[i];
      body.X_BA = state.X_BL[body.frame];
      body.p_WC = X_WB * (body.X_BA * body.p_AC);
      body.shapes_placed = false;
      body.version = NewPlacementVersion();
    }
  }

  // Signed distance between two shapes (negative: penetration depth). Without `depth`, a contact
  // returns 0 (the depth is not computed). Where FCL throws, FallbackDistance answers, counted in
  // statistics().fcl_failures. FCL's EPA (the signed distance of convex shapes in contact) throws
  // or fails an assertion, which aborts the process, on degenerate polytopes such as two equal
  // cylinders on one axis or a cylinder standing on a box face: nothing here asks FCL for a
  // signed distance (ContactDepth takes the depth from its collision query instead).
  // With `bound`, BVH meshes are measured as their hulls: a lower bound of the distance (and of
  // minus the penetration depth: a translation that separates the hulls separates the meshes).
  // With a finite `cap`, a BVH mesh's distance is measured only below it (the traversal skips
  // what cannot come closer): a distance of at least `cap` returns `cap`.
  double ShapeDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth = true,
                       bool bound = false, double cap = kInfinity) const {
    try {
      return FclShapeDistance(a, b, with_depth, bound, cap);
    } catch (const std::exception&) {
      ++statistics.fcl_failures;
      return FallbackDistance(a, b, with_depth, bound);
    }
  }

  // ShapeDistance where FCL's distance query failed, on the side of a collision: the bounding
  // spheres' gap when they are apart (at most the distance); else touching (0) or, asked for the
  // depth, ContactDepth (a pair FCL's collision query finds apart is taken as touching), and
  // should that fail too, the spheres' overlap (at least the penetration depth).
  double FallbackDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth,
                          bool bound) const {
    const double overlap = SphereOverlap(a, b);
    if (overlap < -kContactDistance) return -overlap;
    if (!with_depth) return 0.0;
    try {
      return ContactDepth(a, b, bound);
    } catch (const std::exception&) {
      return -std::max(overlap, kContactDistance);
    }
  }

  // ra + rb - |ca - cb| of the shapes' bounding spheres: at least the penetration depth when
  // positive (moving one sphere that far off the other separates them), minus a lower bound of
  // the distance otherwise.
  static double SphereOverlap(const ShapeEntry& a, const ShapeEntry& b) {
    return a.radius + b.radius - (a.p_WC - b.p_WC).norm();
  }

  double FclShapeDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth, bool bound,
                          double cap) const {
    ++statistics.shape_queries;
    const bool convex = bound || (!a.is_mesh && !b.is_mesh);
    // Two convex shapes apart: GJK's own certified answer, where it has one.
    if (convex) {
      const ConvexCore core_a = CoreOf(a, bound), core_b = CoreOf(b, bound);
      if (core_a.Measurable() && core_b.Measurable()) {
        const ConvexDistance gjk = GjkDistance(core_a, core_b, b.p_WC - a.p_WC);
        if (gjk.separated && gjk.upper > kContactDistance &&
            gjk.upper - gjk.lower <= kCertificateTolerance) {
          ++statistics.gjk_answers;
          KeepWitness(gjk);
          return gjk.upper;
        }
      }
    }
    // FCL: the unsigned distance (analytic for many primitive pairs); the depth only for contacts.
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    ClearWitnesses(&result);
    request.enable_nearest_points = convex;
    // FCL's BVH traversal starts from the result's distance and prunes every node not closer.
    if (!convex && cap < kInfinity) result.min_distance = cap;
    if (convex || (a.is_mesh && b.is_mesh) || !MeshConvexDistance(a, b, request, &result))
      fcl::distance(Object(a, bound), Object(b, bound), request, result);
    double distance = result.min_distance;
    if (!convex && distance >= cap) return cap;
    // (The other solver may find the shapes touching: FCL answers -1 then.)
    if (convex && distance > kContactDistance)
      distance = CertifiedDistance(a, b, &request, &result, bound);
    if (convex && distance > kContactDistance) {
      const Vector3 d = result.nearest_points[1] - result.nearest_points[0];
      const double norm = d.norm();
      if (norm > 0.0 && std::isfinite(norm)) {
        last_witness = d / norm;
        has_witness = true;
      }
    }
    if (distance > kContactDistance) return distance;
    if (!with_depth) return 0.0;
    return ContactDepth(a, b, bound);
  }

  // FCL's distance of a BVH mesh and a convex shape (either way round), with the triangles
  // measured by GJK (TriangleGjkSolver); false, measuring nothing, for a shape it cannot take.
  static bool MeshConvexDistance(const ShapeEntry& a, const ShapeEntry& b,
                                 const fcl::DistanceRequestd& request,
                                 fcl::DistanceResultd* result) {
    const ShapeEntry& mesh = a.is_mesh ? a : b;
    const ShapeEntry& other = a.is_mesh ? b : a;
    TriangleGjkSolver solver;
    solver.shape = CoreOf(other, /*bound=*/false);
    if (!solver.shape.Measurable()) return false;
    const fcl::CollisionGeometryd& m = *mesh.geometry;
    const fcl::CollisionGeometryd& o = *other.geometry;
    const fcl::Transform3d& X_WM = mesh.object->getTransform();
    const fcl::Transform3d& X_WO = other.object->getTransform();
    if (m.getNodeType() == fcl::BV_OBBRSS) {
      double best = result->min_distance;
      Vector3 p_WM = Vector3::Zero(), p_WO = Vector3::Zero();
      MeshConvexDescent descent(static_cast<const fcl::BVHModel<fcl::OBBRSSd>&>(m), X_WM,
                                solver.shape, other.p_WC, other.radius);
      if (descent.Run(&best, &p_WM, &p_WO)) {
        if (best < result->min_distance) {
          result->min_distance = best;
          result->nearest_points[0] = a.is_mesh ? p_WM : p_WO;
          result->nearest_points[1] = a.is_mesh ? p_WO : p_WM;
        }
        return true;
      }
      // (A leaf touching or not certified: FCL's traversal measures the pair, from the cap.)
    }
    switch (o.getNodeType()) {
      case fcl::GEOM_CONVEX:
        TraverseMeshAgainstConvex<fcl::Convexd>(m, X_WM, o, X_WO, solver, request, result);
        return true;
      case fcl::GEOM_BOX:
        TraverseMeshAgainstConvex<fcl::Boxd>(m, X_WM, o, X_WO, solver, request, result);
        return true;
      case fcl::GEOM_CYLINDER:
        TraverseMeshAgainstConvex<fcl::Cylinderd>(m, X_WM, o, X_WO, solver, request, result);
        return true;
      case fcl::GEOM_CAPSULE:
        TraverseMeshAgainstConvex<fcl::Capsuled>(m, X_WM, o, X_WO, solver, request, result);
        return true;
      default:
        return false;
    }
  }

  static fcl::CollisionObjectd* Object(const ShapeEntry& shape, bool bound) {
    return bound ? shape.bound_tier_object() : shape.object.get();
  }

  // The exact distance of a shape pair with a BVH mesh, given its bound tier's `hull` distance:
  // FCL's BVH distance, which sees surfaces only, so where it finds them apart while the hulls
  // overlap, one shape may lie wholly inside a mesh: tested with a point of it, and a contact
  // (of at least the gap between the surfaces) when it does.
  double MeshShapeDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth, double hull,
                           double cap) const {
    // (Hulls apart, nothing is inside the other: the BVH's distance, measured below the cap.)
    const double distance =
        ShapeDistance(a, b, with_depth, /*bound=*/false, hull > kContactDistance ? cap : kInfinity);
    if (distance <= kContactDistance || hull > kContactDistance) return distance;
    if (!Inside(a, b) && !Inside(b, a)) return distance;
    ++statistics.enclosed;
    return with_depth ? -distance : 0.0;
  }

  // The bound tier's distance of a shape pair with a BVH mesh: the least over the pieces of the
  // meshes' convex covers (a shape without one as itself) when they are apart and neither shape
  // lies wholly inside the other's mesh (a cover bounds the surface only), else the hulls'.
  // `apart`: the shapes are known apart, so neither is inside the other. Piece pairs bounded at
  // `cap` or more are not measured: a distance of at least `cap` may then be such a bound.
  double MeshBoundDistance(const ShapeEntry& a, const ShapeEntry& b, bool with_depth, bool apart,
                           double cap = kInfinity) const {
    if (a.pieces.empty() && b.pieces.empty()) return ShapeDistance(a, b, with_depth, true);
    const auto parts = [](const ShapeEntry& shape) {
      return shape.pieces.empty() ? std::span<const ShapeEntry>(&shape, 1)
                                  : std::span<const ShapeEntry>(shape.pieces);
    };
    // The piece pairs nearest first by their bounding spheres: the rest is mostly pruned.
    std::array<std::pair<double, std::pair<const ShapeEntry*, const ShapeEntry*>>,
               kCoverPieces * kCoverPieces>
        order;
    std::size_t count = 0;
    for (const ShapeEntry& pa : parts(a)) {
      for (const ShapeEntry& pb : parts(b)) {
        order[count++] = {(pa.p_WC - pb.p_WC).norm() - pa.radius - pb.radius, {&pa, &pb}};
      }
    }
    std::sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(count),
              [](const auto& x, const auto& y) { return x.first < y.first; });
    double least = kInfinity;
    double skipped = kInfinity;  // The least bound of the piece pairs not measured.
    bool witness = false;
    Vector3 direction = Vector3::UnitX();
    for (std::size_t k = 0; k < count; ++k) {
      const double limit = std::min(least, cap);
      if (order[k].first >= limit) {  // (And so are the rest.)
        skipped = std::min(skipped, order[k].first);
        break;
      }
      const auto [pa, pb] = order[k].second;
      const double shapes = ShapeLowerBound(*pa, *pb, limit);
      if (shapes >= limit) {
        skipped = std::min(skipped, shapes);
        continue;
      }
      has_witness = false;
      const double d = PieceLowerBound(*pa, *pb, limit);
      if (d < least) {
        least = d;
        witness = has_witness;
        direction = last_witness;
      }
      if (least <= kContactDistance) return ShapeDistance(a, b, with_depth, true);
    }
    if (!apart && (Inside(a, b) || Inside(b, a))) return ShapeDistance(a, b, with_depth, true);
    has_witness = witness;
    last_witness = direction;
    return std::min(least, skipped);
  }

  // The direction between GJK's witness points, for CheckedPair::axis (last_witness).
  void KeepWitness(const ConvexDistance& gjk) const {
    const Vector3 d = gjk.p_WB - gjk.p_WA;
    if (d.squaredNorm() > 0.0) {
      last_witness = d.normalized();
      has_witness = true;
    }
  }

  // A lower bound of the bound tier's distance of two convex shapes (cover pieces, or a piece and
  // a shape): GJK's own lower bound, which holds wherever it stops (a cover's bound needs no
  // more), run to within 1 um of the distance or until it reaches `limit`. Touching shapes (or
  // ones GJK cannot measure) as ShapeDistance measures them, without their depth.
  double PieceLowerBound(const ShapeEntry& a, const ShapeEntry& b, double limit) const {
    const ConvexCore core_a = CoreOf(a, /*bound=*/true), core_b = CoreOf(b, /*bound=*/true);
    if (core_a.Measurable() && core_b.Measurable()) {
      ++statistics.shape_queries;
      const ConvexDistance gjk =
          GjkDistance(core_a, core_b, b.p_WC - a.p_WC, kPieceTolerance, 64, limit);
      if (gjk.separated && gjk.lower > kContactDistance) {
        ++statistics.gjk_answers;
        KeepWitness(gjk);
        return gjk.lower;
      }
    }
    return ShapeDistance(a, b, /*with_depth=*/false, /*bound=*/true);
  }

  // Whether `shape` may lie wholly inside `other`, when `other` is a BVH mesh (a solid shape
  // enclosing another is a contact to FCL already): not when a point of it lies outside the
  // mesh's bounding sphere, the shape reaches beyond the mesh's hull along the line between
  // their centres or the point lies outside that hull; else whether the point lies inside the
  // mesh.
  static bool Inside(const ShapeEntry& shape, const ShapeEntry& other) {
    if (!other.is_mesh) return false;
    Vector3 p_WQ = shape.p_WS;  // A primitive's centre.
    if (const std::vector<fcl::Vector3d>* vertices = shape.convex_vertices()) {
      p_WQ = shape.R_WS * (*vertices)[0] + shape.p_WS;
    }
    if ((p_WQ - other.p_WC).norm() > other.radius) return false;  // Outside its bounding sphere.
    // Reaching beyond the mesh's hull along the line between their centres: not inside it.
    const Vector3 d = shape.p_WC - other.p_WC;
    const Vector3 u = d.norm() > 0.0 ? Vector3(d.normalized()) : Vector3::UnitX();
    if (ExactSupportAlong(shape, u) > ExactSupportAlong(other, u)) return false;
    // The point outside the mesh's hull (GJK, far cheaper than the rays): not inside it.
    ConvexCore point;
    point.p_WS = p_WQ;
    const ConvexCore hull = CoreOf(other, /*bound=*/false);
    if (hull.Measurable() && GjkDistance(hull, point, p_WQ - other.p_WC, 1e-6).separated)
      return false;
    return PointInsideMesh(*other.mesh, other.R_WS.transpose() * (p_WQ - other.p_WS));
  }

  // Minus the penetration depth of two shapes in contact (0 when FCL's collision query finds
  // them apart: touching). The depth from FCL's collision query (MPR, or an analytic test for
  // some primitive pairs), not from its signed distance: that runs libccd's EPA, which on
  // degenerate polytopes throws, asserts, or never returns (two KR6 link cylinders in a
  // four-robot scene: minutes in one query, no end). MPR's iterations are bounded; its depth is
  // measured along one direction, so it is at least the penetration depth, and so are the
  // bounding spheres' overlap and every projected overlap (LeastOverlap): the smallest of the
  // three. (A contact fails the verification whatever its depth; the clearance term needs a depth
  // that grows with the overlap and points out of it.) FCL 0.7's signed mesh distance asserts
  // when its own collision query finds no contact, too.
  double ContactDepth(const ShapeEntry& a, const ShapeEntry& b, bool bound = false) const {
    fcl::CollisionRequestd collision_request(kMaxContacts, true);
    fcl::CollisionResultd collision_result;
    fcl::collide(Object(a, bound), Object(b, bound), collision_request, collision_result);
    if (!collision_result.isCollision()) return 0.0;
    double depth = 0.0;
    std::array<Vector3, kMaxContacts> normals;
    std::size_t count = 0;
    for (std::size_t i = 0; i < collision_result.numContacts(); ++i) {
      const fcl::Contactd& contact = collision_result.getContact(i);
      if (std::isfinite(contact.penetration_depth))
        depth = std::max(depth, contact.penetration_depth);
      if (contact.normal.allFinite() && count < normals.size()) normals[count++] = contact.normal;
    }
    return -std::min({depth, SphereOverlap(a, b), LeastOverlap(a, b, normals.data(), count)});
  }

  // The distance of two separated convex shapes from FCL's first answer in `result`, certified.
  // FCL 0.7's GJK distance, with either solver, sometimes stops short of the closest points and
  // answers centimetres too much (two cylinders 19.8 mm apart reported at 61.8 mm).
  // Its answer is the distance of two points of the shapes, so an upper bound; the gap along the
  // line through them is a lower bound, equal to it at the closest points. An answer whose gap
  // falls short is asked of the other solver, and the smaller kept; an answer neither certifies
  // is counted (statistics().uncertified) and the smaller one returned.
  double CertifiedDistance(const ShapeEntry& a, const ShapeEntry& b, fcl::DistanceRequestd* request,
                           fcl::DistanceResultd* result, bool bound) const {
    double upper = result->min_distance;
    double lower = WitnessGap(a, b, *result, bound);
    if (upper - lower <= kCertificateTolerance) return upper;
    ++statistics.second_solver;
    request->gjk_solver_type = fcl::GST_INDEP;
    result->clear();
    ClearWitnesses(result);
    fcl::distance(Object(a, bound), Object(b, bound), *request, *result);
    request->gjk_solver_type = fcl::GST_LIBCCD;
    upper = std::min(upper, result->min_distance);
    lower = std::max(lower, WitnessGap(a, b, *result, bound));
    if (upper - lower > kCertificateTolerance) ++statistics.uncertified;
    return upper;
  }

  // Exact signed distance between two bodies: the smallest over their shape pairs, skipping
  // shape pairs whose bounds cannot beat the best so far. Measured up to `cap`: a distance of at
  // least `cap` returns `cap` (shape pairs bounded beyond it are not measured), a smaller one is
  // exact. Without `depth`, bodies in contact give 0 at the first shape pair found touching.
  // With `bound`, the bound tier: BVH meshes as their covers or hulls (a lower bound; exact for
  // bodies without BVH meshes). Exactly, a pair with a BVH mesh is measured on its cover first
  // (MeshBoundDistance) and on the triangles only when that comes within the best so far.
  // With `apart`, the caller knows the bodies apart (a certified lower bound above 0): neither
  // lies inside the other.
  // Without `cover`, a BVH mesh's bound tier is its hull (one convex query, looser).
  double BodyDistance(int ia, int ib, bool depth = true, double cap = kInfinity, bool bound = false,
                      bool apart = false, bool cover = true) const {
    const Body& a = PlacedShapes(ia);
    const Body& b = PlacedShapes(ib);
    double best = cap;
    has_body_witness = false;
    // At least what each shape pair measured or was pruned at: a lower bound beyond the cap too.
    double at_least = kInfinity;
    for (const ShapeEntry& sa : a.shapes) {
      for (const ShapeEntry& sb : b.shapes) {
        const double spheres = ShapeLowerBound(sa, sb, best);
        if (spheres >= best) {
          at_least = std::min(at_least, spheres);
          continue;
        }
        has_witness = false;
        double d = 0.0;
        if (sa.is_mesh || sb.is_mesh) {
          const double hull = cover ? MeshBoundDistance(sa, sb, depth, apart, best)
                                    : ShapeDistance(sa, sb, depth, /*bound=*/true);
          // The triangles measured a little beyond the best: what they find there bounds the
          // pair's next queries after small moves (RecordMeasured).
          d = bound || hull >= best
                  ? hull
                  : MeshShapeDistance(sa, sb, depth, hull, best + kMeasuredBeyond);
        } else {
          d = ShapeDistance(sa, sb, depth, bound);
        }
        at_least = std::min(at_least, d);
        if (d < best) {
          best = d;
          has_body_witness = has_witness;
          body_witness = last_witness;
        }
        if (!depth && best <= 0.0) {
          body_at_least = 0.0;
          return 0.0;
        }
      }
    }
    body_at_least = at_least;
    return best;
  }

  // The pair's cache holds for its bodies' placements (its distance, or a bound with at_least).
  bool Cached(const CheckedPair& pair) const {
    return pair.cached && pair.version_a == bodies[pair.a].version &&
           pair.version_b == bodies[pair.b].version;
  }
  bool CachedExactly(const CheckedPair& pair) const { return Cached(pair) && !pair.at_least; }

  // Cheap lower bound of an uncached pair's distance: the bounding spheres, or the cached distance
  // less how far the bodies moved since, when that is larger.
  double CacheLowerBound(const CheckedPair& pair) const {
    const Body& a = bodies[pair.a];
    const Body& b = bodies[pair.b];
    const double spheres = (a.p_WC - b.p_WC).norm() - a.radius - b.radius;
    if (!pair.cached || !(pair.distance > 0.0)) return spheres;
    // Only a clearance bounds the next one so: a depth is an estimate (ContactDepth), and the
    // comparisons with other pairs' depths need bounds of those estimates, which spheres give.
    const double moved = pair.distance - Motion(pair.a, pair.p_WCa, pair.R_WLa) -
                         Motion(pair.b, pair.p_WCb, pair.R_WLb);
    return moved > 0.0 ? std::max(spheres, moved) : spheres;
  }

  // The last measured lower bound of the pair's clearance less the least of two bounds of how far
  // the bodies moved against each other since: each one's motion in W, or b's in a's frame (a
  // distance does not change when both bodies move as one: the links of an arm whose joints
  // between them barely turn); -inf without one.
  double MeasuredLowerBound(const CheckedPair& pair) const {
    if (!pair.has_measured) return -kInfinity;
    const double apart =
        std::min(Motion(pair.a, pair.measured_p_WCa, pair.measured_R_WLa) +
                     Motion(pair.b, pair.measured_p_WCb, pair.measured_R_WLb),
                 RelativeMotion(pair.a, pair.b, pair.measured_p_WCa, pair.measured_R_WLa,
                                pair.measured_p_WCb, pair.measured_R_WLb));
    return pair.measured_distance - apart;
  }

  // A lower bound of an uncached pair's clearance: CacheLowerBound or MeasuredLowerBound, the
  // larger.
  double LowerBound(const CheckedPair& pair) const {
    return std::max(CacheLowerBound(pair), MeasuredLowerBound(pair));
  }

  // The most any point of body b moved in body a's frame (origin a's sphere centre) since they
  // were at (p_WCa, R_WLa) and (p_WCb, R_WLb): the displacement of b's centre there plus b's
  // radius times |R_ab - R_ab then| (spectral norm, as in Motion), and a rounding allowance.
  double RelativeMotion(int ia, int ib, const Vector3& p_WCa, const Matrix3& R_WLa,
                        const Vector3& p_WCb, const Matrix3& R_WLb) const {
    const Body& a = bodies[ia];
    const Body& b = bodies[ib];
    if (a.version == 0 || b.version == 0) return kInfinity;
    const Matrix3& R_now_a = Rotation(ia);
    const Matrix3& R_now_b = Rotation(ib);
    const Vector3 p_ab_now = R_now_a.transpose() * (b.p_WC - a.p_WC);
    const Vector3 p_ab_then = R_WLa.transpose() * (p_WCb - p_WCa);
    const Matrix3 R_ab_now = R_now_a.transpose() * R_now_b;
    const Matrix3 R_ab_then = R_WLa.transpose() * R_WLb;
    const double turned = (R_ab_now - R_ab_then).norm() * std::numbers::sqrt2 / 2.0;
    return (p_ab_now - p_ab_then).norm() + b.radius * turned + 1e-12;
  }

  // The most any point of a body moved since it was at (sphere centre p_WC, rotation R_WL): the
  // centre's displacement plus the radius times |R - R_then| (spectral norm, at most the
  // Frobenius norm over sqrt(2), which is exact for a rotation), and a rounding allowance.
  double Motion(int index, const Vector3& p_WC, const Matrix3& R_WL) const {
    const Body& body = bodies[index];
    if (body.version == 0) return 0.0;
    const double turned = (Rotation(index) - R_WL).norm() * std::numbers::sqrt2 / 2.0;
    return (body.p_WC - p_WC).norm() + body.radius * turned + 1e-12;
  }

  // The body's rotation in W at its current placement, computed once per placement.
  const Matrix3& Rotation(int index) const {
    const Body& body = bodies[index];
    if (body.rotation_version != body.version) {
      body.R_WL =
          body.robot >= 0
              ? Matrix3(robots[body.robot].X_WB.linear() * body.X_BA.linear() * body.X_AL.linear())
              : Matrix3(body.X_WL.linear());
      body.rotation_version = body.version;
    }
    return body.R_WL;
  }

  // Tighter and dearer: the smallest bound over the shape pairs (ShapeLowerBound); returns as soon
  // as it is below `threshold`, when it cannot prune.
  double ShapesLowerBound(const CheckedPair& pair, double threshold) const {
    const Body& a = PlacedShapes(pair.a);
    const Body& b = PlacedShapes(pair.b);
    if (pair.has_axis) {
      double gap = kInfinity;
      for (const ShapeEntry& sa : a.shapes) {
        for (const ShapeEntry& sb : b.shapes) {
          gap = std::min(gap, GapBoundAlong(sa, sb, pair.axis));
          if (gap < threshold) break;
        }
        if (gap < threshold) break;
      }
      if (gap >= threshold && gap > 0.0) return gap;  // (Depths are estimates: LowerBound.)
    }
    double bound = kInfinity;
    for (const ShapeEntry& sa : a.shapes) {
      for (const ShapeEntry& sb : b.shapes) {
        bound = std::min(bound, ShapeLowerBound(sa, sb, threshold));
        if (bound < threshold) return bound;  // Cannot prune: the rest does not matter.
      }
    }
    return bound;
  }

  void CachePair(const CheckedPair& pair, double distance, bool at_least = false,
                 bool bound_tier = false) const {
    const Body& a = bodies[pair.a];
    const Body& b = bodies[pair.b];
    pair.distance = distance;
    pair.cached = true;
    pair.at_least = at_least || bound_tier;
    pair.bound_tier = bound_tier;
    pair.version_a = a.version;
    pair.version_b = b.version;
    pair.p_WCa = a.p_WC;
    pair.p_WCb = b.p_WC;
    pair.R_WLa = Rotation(pair.a);
    pair.R_WLb = Rotation(pair.b);
    if (!pair.at_least) RecordMeasured(pair, distance);
    if (has_body_witness) {
      pair.axis = body_witness;
      pair.has_axis = true;
      has_body_witness = false;
    }
  }

  // Caches `bound`, a lower bound of the pair's clearance where its bodies are now, unless the
  // cache already holds as much: a later query there starts from it.
  void KeepLowerBound(const CheckedPair& pair, double bound) const {
    if (!Cached(pair)) {
      has_body_witness = false;  // (Not this pair's.)
      CachePair(pair, bound, /*at_least=*/true);
    } else if (pair.at_least && bound > pair.distance) {
      pair.distance = bound;
    }
  }

  // Keeps `distance`, a lower bound of the pair's clearance where its bodies are now, when it
  // beats what the last one kept still says there (MeasuredLowerBound).
  void RecordMeasured(const CheckedPair& pair, double distance) const {
    if (!(distance > 0.0) || !std::isfinite(distance)) return;
    if (pair.has_measured && MeasuredLowerBound(pair) >= distance) return;
    pair.has_measured = true;
    pair.measured_distance = distance;
    pair.measured_p_WCa = bodies[pair.a].p_WC;
    pair.measured_p_WCb = bodies[pair.b].p_WC;
    pair.measured_R_WLa = Rotation(pair.a);
    pair.measured_R_WLb = Rotation(pair.b);
  }

  // The nearest checked pair and its distance; (-1, inf) when there is none. With `bound`, in the
  // bound tier: the distance is a lower bound of the exact smallest clearance (exact unless a BVH
  // mesh's hull gave it), for a caller that only needs the exact value below some threshold.
  // With a `cap`, only a pair closer than it is sought: (-1, cap) when there is none, and then
  // *at_least (when given) is what the search found every pair to be at least: a lower bound of
  // the smallest clearance, at least `cap` (BodyDistance measures the triangles kMeasuredBeyond
  // past it, so often that clearance itself).
  NearestPair Nearest(bool bound = false, double cap = kInfinity, double* at_least = nullptr,
                      bool cover_bound = false) const {
    statistics.pair_queries += static_cast<long>(pairs.size());
    NearestPair best;
    best.distance = cap;
    double least = kInfinity;
    candidates.clear();
    for (int p = 0; p < static_cast<int>(pairs.size()); ++p) {
      const CheckedPair& pair = pairs[p];
      const bool cached = Cached(pair);
      if (cached && (!pair.at_least || (bound && pair.bound_tier))) {
        ++statistics.cache_hits;
        least = std::min(least, pair.distance);
        if (pair.distance < best.distance) best = {p, pair.distance, !pair.at_least};
      } else {
        candidates.emplace_back(LowerBound(pair), p);
      }
    }
    // In increasing order of the bound (the pairs are distinct, so the order is the sorted one),
    // from a min-heap: the search mostly ends after a few, and sorting them all cost more than
    // the search.
    const auto later = std::greater<std::pair<double, int>>();
    std::make_heap(candidates.begin(), candidates.end(), later);
    while (!candidates.empty()) {
      std::pop_heap(candidates.begin(), candidates.end(), later);
      const auto [lower, entry] = candidates.back();
      candidates.pop_back();
      if (lower >= best.distance) {
        statistics.pruned += static_cast<long>(candidates.size() + 1);
        least = std::min(least, lower);  // (The least bound of the pairs left.)
        break;
      }
      // (An entry below 0 is a pair back in the heap with its bound tier's distance.)
      const bool tier_known = entry < 0;
      const int p = tier_known ? -entry - 1 : entry;
      const CheckedPair& pair = pairs[p];
      const bool lower_tier = bodies[pair.a].bound_is_lower || bodies[pair.b].bound_is_lower;
      if (!tier_known) {
        const double shapes = ShapesLowerBound(pair, best.distance);
        if (shapes >= best.distance) {
          ++statistics.pruned;
          least = std::min(least, shapes);
          KeepLowerBound(pair, shapes);
          continue;
        }
        // Exactly, a pair whose bound tier is a lower bound goes back into the heap at that
        // bound: measured exactly only when no other pair's bound is below it then.
        if (!bound && lower_tier) {
          // (Beyond the best so far, what its shape pairs were found to be at least.)
          const double measured = BodyDistance(pair.a, pair.b, /*depth=*/true, best.distance, true,
                                               /*apart=*/lower > kContactDistance);
          const double tier = std::max(lower, measured >= best.distance ? body_at_least : measured);
          CachePair(pair, tier, /*at_least=*/true, /*bound_tier=*/true);
          if (tier >= best.distance) {
            ++statistics.pruned;
            least = std::min(least, tier);
            continue;
          }
          candidates.emplace_back(tier, -p - 1);
          std::push_heap(candidates.begin(), candidates.end(), later);
          continue;
        }
      }
      const bool inexact = bound && lower_tier;
      // Measured only below the best so far: beyond it, a lower bound is all the search needs.
      // (A hull's distance raised to the exact one's bound, both lower bounds of it.)
      // (The bound tier's bound is the hull's: a caller that needs better asks exactly.)
      double d = BodyDistance(pair.a, pair.b, /*depth=*/true, best.distance, inexact,
                              /*apart=*/lower > kContactDistance, /*cover=*/!bound || cover_bound);
      if (inexact) d = std::max(d, lower);
      // Beyond the best, what it was found to be at least (often far more than the best).
      const bool beyond = d >= best.distance;
      CachePair(pair, beyond ? std::max(d, body_at_least) : d, beyond, inexact);
      RecordMeasured(pair, body_at_least);
      least = std::min(least, inexact ? d : std::max(d, body_at_least));
      if (d < best.distance) best = {p, d, !inexact};
    }
    if (at_least != nullptr) *at_least = best.pair < 0 ? std::max(least, cap) : best.distance;
    return best;
  }

  // Calls visit(pair index, distance) for every checked pair closer than threshold, until it
  // returns false. Without `depth`, pairs in contact are visited with distance 0 (not cached).
  template <typename Visit>
  // With `within_reach`, a pair of one robot's own bodies is visited only below its structural
  // reach when that is less than `threshold` (the clearance penalty counts it only there).
  void ForEachBelow(double threshold_all, Visit&& visit, bool depth = true,
                    const ClearancePairs& selection = {}, bool within_reach = false) const {
    const std::vector<int>& selected = SelectedPairs(selection);
    statistics.pair_queries += static_cast<long>(selected.size());
    for (const int p : selected) {
      const CheckedPair& pair = pairs[p];
      // (Just above the reach: a pair touching at a reach of 0 is still visited, for its depth.)
      const double threshold =
          within_reach ? std::min(threshold_all, pair.reach + 1e-6) : threshold_all;
      double d;
      if (Cached(pair) && (!pair.at_least || pair.distance >= threshold)) {
        ++statistics.cache_hits;
        d = pair.distance;
      } else if (LowerBound(pair) >= threshold || MemoLowerBound(pair, threshold) >= threshold ||
                 ShapesLowerBound(pair, threshold) >= threshold) {
        ++statistics.pruned;
        continue;
      } else {
        // Measured only up to the threshold: the visit needs no more.
        d = BodyDistance(pair.a, pair.b, depth, threshold);
        if (d >= threshold) {
          CachePair(pair, threshold, true);
          RecordMeasured(pair, body_at_least);
          Memorize(pair, body_at_least);
        } else if (depth || d > 0.0) {
          CachePair(pair, d);
          Memorize(pair, d);
        }
      }
      if (d >= threshold) continue;
      if constexpr (std::is_same_v<decltype(visit(p, d)), bool>) {
        if (!visit(p, d)) return;
      } else {
        visit(p, d);
      }
    }
  }

  // The memo's key of a pair of one robot's own bodies whose frames are two joints apart, at
  // their current joint angles; false for any other pair, or without a memo.
  bool OwnPairKey(int p, uint64_t* key) const {
    if (!own_pair_memo) return false;
    const CheckedPair& pair = pairs[p];
    const Body& a = bodies[pair.a];
    const Body& b = bodies[pair.b];
    if (a.robot < 0 || a.robot != b.robot || std::abs(a.frame - b.frame) != 2) return false;
    const JointVector& q = robots[a.robot].q;
    const int first = std::min(a.frame, b.frame);
    // Cells offset to stay positive; 20 bits each hold +-1456 turns.
    const auto cell = [&](int joint) {
      return static_cast<uint64_t>(static_cast<int64_t>(std::floor(q[joint] / kOwnPairMemoCell)) +
                                   (1 << 19)) &
             0xfffff;
    };
    *key = (static_cast<uint64_t>(p) << 40) | (cell(first) << 20) | cell(first + 1);
    return true;
  }

  // b's sphere centre from a's and b's rotation, both in a's frame, where the bodies are now.
  void RelativePose(const CheckedPair& pair, Vector3* p_ab, Matrix3* R_ab) const {
    const Matrix3& R_WLa = Rotation(pair.a);
    *p_ab = R_WLa.transpose() * (bodies[pair.b].p_WC - bodies[pair.a].p_WC);
    *R_ab = R_WLa.transpose() * Rotation(pair.b);
  }

  // A lower bound of the pair's clearance from the memo's entries in its cell and the eight
  // around it: each entry's distance less the most any point of b moved in a's frame since
  // (RelativeMotion's bound); -inf without one. Returns once one reaches `threshold`.
  double MemoLowerBound(const CheckedPair& pair, double threshold) const {
    uint64_t key = 0;
    if (!OwnPairKey(static_cast<int>(&pair - pairs.data()), &key)) return -kInfinity;
    Vector3 p_ab;
    Matrix3 R_ab;
    RelativePose(pair, &p_ab, &R_ab);
    const double radius = bodies[pair.b].radius;
    double best = -kInfinity;
    for (const uint64_t di : {0ULL, 1ULL, 0xfffffULL}) {
      for (const uint64_t dj : {0ULL, 1ULL, 0xfffffULL}) {
        // (Cell arithmetic modulo 2^20, as OwnPairKey's.)
        const uint64_t i = (((key >> 20) & 0xfffff) + di) & 0xfffff;
        const uint64_t j = ((key & 0xfffff) + dj) & 0xfffff;
        const auto it = own_pair_memo->entries.find((key & ~0xffffffffffULL) | (i << 20) | j);
        if (it == own_pair_memo->entries.end()) continue;
        const OwnPairMemo::Entry& entry = it->second;
        const double moved = (p_ab - entry.p_ab).norm() +
                             radius * (R_ab - entry.R_ab).norm() * std::numbers::sqrt2 / 2.0 +
                             1e-12;
        best = std::max(best, entry.distance - moved);
        if (best >= threshold) return best;
      }
    }
    return best;
  }

  // Keeps `distance`, a lower bound of the pair's clearance where its bodies are now, in the
  // memo's cell of their joint angles (the latest in a cell replaces the one before). A memo
  // that has grown to kOwnPairMemoEntries starts again empty.
  void Memorize(const CheckedPair& pair, double distance) const {
    if (!(distance > 0.0) || !std::isfinite(distance)) return;
    uint64_t key = 0;
    if (!OwnPairKey(static_cast<int>(&pair - pairs.data()), &key)) return;
    if (own_pair_memo->entries.size() >= kOwnPairMemoEntries) own_pair_memo->entries.clear();
    OwnPairMemo::Entry& entry = own_pair_memo->entries[key];
    entry.distance = distance;
    RelativePose(pair, &entry.p_ab, &entry.R_ab);
  }

  // The pairs of a selection, in index order.
  const std::vector<int>& SelectedPairs(const ClearancePairs& selection) const {
    switch (selection.kind) {
      case ClearancePairs::Kind::kAll:
        break;
      case ClearancePairs::Kind::kOwn:
        return own_pairs.at(selection.robot);
      case ClearancePairs::Kind::kBetweenRobots:
        return between_pairs;
      case ClearancePairs::Kind::kBetween:
        return between_two.at(static_cast<std::size_t>(selection.robot) * robots.size() +
                              selection.other);
    }
    return all_pairs;
  }

  int BodyOrThrow(const std::string& name) const {
    const auto it = body_index.find(name);
    if (it == body_index.end()) {
      std::vector<std::string> names;
      for (const Body& body : bodies) names.push_back(body.name);
      throw std::invalid_argument(
          fmt::format("collision world: unknown body '{}' (bodies: {})", name, JoinNames(names)));
    }
    return it->second;
  }

  ClearanceRecord Record(const NearestPair& nearest) const {
    return Record(nearest.pair, nearest.distance);
  }

  ClearanceRecord Record(int p, double d) const {
    ClearanceRecord record;
    record.distance = d;
    if (p >= 0) {
      record.body_a = bodies[pairs[p].a].name;
      record.body_b = bodies[pairs[p].b].name;
    }
    return record;
  }
};

}  // namespace roboplace::planner
