// The collision world of a scene: every robot link and tool and every environment object as FCL
// bodies, with the pairs to check and the smallest clearance between them.
//
// Built once per scene (the FCL geometry, mesh BVHs and the pair list are made in the
// constructor); afterwards only poses change. Bodies are named "ROBOT/LINK" for each robot link
// that carries collision geometry, "ROBOT/tool" for each tool with geometry, and by their own
// name for environment objects. Body indices run robots first (in scene order, links in
// Robot::links() order, then the tool), then the environment.
//
// Pairs skipped (docs/verification.md): environment-environment (they never move); within one
// robot, links whose attachment frames are equal or consecutive along the chain (parent-child
// links, links sharing a frame, the base-fixed links against link_1; the tool rides on the tip
// link's frame L_6); and every pair listed in Scene::allowed_contacts. Everything else is
// checked: robot-robot, robot-environment (the base-fixed links against the table too) and the
// non-adjacent self pairs.
//
// Distances are signed: positive is the gap, negative the penetration depth of primitive pairs
// (for meshes, the depth of the deepest contact FCL reports, or 0). A mesh that is its own
// convex hull is measured as that hull (exactly, a solid); any other mesh by FCL's BVH, with its
// hull as a bound first and a point-inside test where the BVH sees two surfaces apart while the
// hulls overlap (a body wholly inside a mesh is a contact). docs/verification.md#distances.
//
// A cheap broad phase runs first: each body carries a bounding sphere, pairs whose spheres are
// farther apart than the best distance found so far are never sent to FCL, pair distances are
// cached until one of the two bodies moves (so a guide robot held still is queried once), and
// after a move the last distance less the bodies' largest motion, and the gap along the last
// closest-point direction, are certified lower bounds that skip most pairs between nearby poses.
// Queries are const but update that cache: one world per thread.
//
// Usage:
//   CollisionWorld world(scene);                       // throws on a bad allowed-contact name
//   world.SetConfiguration(0, X_WB0, q0);
//   world.SetConfiguration(1, X_WB1, q1);
//   ClearanceRecord c = world.MinimumClearance();      // c.distance, c.body_a, c.body_b
#pragma once

#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "roboplace/core/kinematics.h"
#include "roboplace/core/pose.h"
#include "roboplace/planner/clearance_term.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/verification.h"

namespace roboplace::planner {

/// Checks that every name in scene.allowed_contacts is "ROBOT/LINK" (a link of that robot),
/// "ROBOT/tool" or an environment object. Throws std::runtime_error naming the scene file, the
/// entry and the bad name, with the names that would have been valid.
void ValidateAllowedContacts(const Scene& scene);

/// What the cost's worlds of one thread share of their measurements between one robot's own
/// bodies (opaque; CollisionWorld::ShareOwnPairMemo).
struct OwnPairMemo;

/// Counters of the work done by queries, to check and tune the broad phase.
struct CollisionStatistics {
  long pair_queries = 0;   ///< Body pairs considered by the queries.
  long pruned = 0;         ///< Skipped by the bounding spheres.
  long cache_hits = 0;     ///< Answered from the cache (neither body moved).
  long shape_queries = 0;  ///< Shape-pair distance queries.
  /// Of those, convex pairs apart answered by the world's own GJK (certified), without FCL.
  long gjk_answers = 0;
  /// Convex pairs whose first distance its witness points did not certify, so FCL's other GJK
  /// solver was asked (CertifiedDistance in collision_world.cc), and those neither certified.
  long second_solver = 0;
  long uncertified = 0;
  /// Shape pairs FCL threw on (a degenerate contact), answered by their bounding spheres.
  long fcl_failures = 0;
  /// Shape pairs found apart by FCL's BVH distance with one wholly inside the other (a mesh is
  /// a surface to FCL), answered as a contact.
  long enclosed = 0;
};

/// How a world represents mesh shapes: exactly (a BVH of their triangles, for the verification)
/// or by their convex hulls (fcl::Convex, GJK on the hull instead of a triangle traversal, and a
/// hull contains its mesh, so every distance is at most the exact one; for the cost's clearance
/// term).
/// kConvexCover: as kConvexHull, but a mesh that is not convex and whose hull lies loose on it
/// by the convex pieces of its cover (each piece a shape of the body): closer to the mesh than
/// its hull, and likewise never more clearance than the mesh.
enum class MeshGeometry { kExact, kConvexHull, kConvexCover };

class CollisionWorld {
 public:
  /// Builds every body and the checked pair list. Throws std::runtime_error on an unknown
  /// allowed-contact name (see ValidateAllowedContacts) or a shape FCL cannot represent.
  /// Until SetConfiguration is called, robot r stands at W's origin with q = 0.
  explicit CollisionWorld(const Scene& scene, MeshGeometry meshes = MeshGeometry::kExact);
  ~CollisionWorld();
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  /// A world with the same bodies, pairs and poses that shares the immutable FCL geometry (mesh
  /// BVHs are not rebuilt); its poses and cache are its own. For one world per thread.
  CollisionWorld Clone() const;

  int num_robots() const;
  int num_bodies() const;
  const std::string& body_name(int body) const;
  /// Index of the body with this name; -1 when there is none.
  int FindBody(const std::string& name) const;
  /// Number of body pairs the clearance queries consider (after filtering).
  int num_checked_pairs() const;
  /// Whether the pair is checked (false when skipped as adjacent, allowed, or static).
  /// Throws std::invalid_argument naming an unknown body.
  bool IsPairChecked(const std::string& body_a, const std::string& body_b) const;
  /// Every checked pair by name, in index order.
  std::vector<std::pair<std::string, std::string>> CheckedPairs() const;

  /// Places robot r: base pose X_WB in W, joint positions q (rad). Cheap when nothing changed.
  void SetConfiguration(int robot, const Isometry3& X_WB, const JointVector& q);
  /// Same with forward kinematics already computed by the caller (state.q must be its q).
  void SetConfiguration(int robot, const Isometry3& X_WB, const KinematicState& state);
  /// Places robot r as it is in `from`, a clone of the same world (Clone), with the distances
  /// already measured there between its own bodies and with the environment: they are not
  /// measured again. Throws std::invalid_argument when the worlds are not clones of one world.
  void CopyRobotPlacement(int robot, const CollisionWorld& from);
  /// Moves the environment object `name` to the pose X_WS in W (its shape frame, as
  /// EnvironmentObject::shape.X_LS). Throws std::invalid_argument naming an unknown object or a
  /// robot body.
  void SetObjectPose(const std::string& name, const Isometry3& X_WS);

  /// Smallest signed distance over the checked pairs, with the two body names (s left 0).
  /// Distance +infinity and empty names when no pair is checked.
  ClearanceRecord MinimumClearance() const;
  /// MinimumClearance() where it is below `cap`; otherwise distance `cap` and empty names (no
  /// pair comes closer). Pairs and BVH traversals that cannot come below `cap` are skipped: for
  /// a caller that only needs to know whether a pose beats a clearance it has. Then *at_least
  /// (when given) is a lower bound of MinimumClearance(), at least `cap`: what the skipped pairs
  /// were found to be at least (mesh triangles are measured 20 mm past the cap, so a clearance
  /// less than 20 mm above it is usually found exactly); below the cap, the clearance itself.
  ClearanceRecord MinimumClearanceBelow(double cap, double* at_least = nullptr) const;
  /// A lower bound of MinimumClearance() for the price of a convex query per close pair: a mesh
  /// that is not its own convex hull is measured as that hull, a hull of many vertices as a
  /// polytope of few that contains it. *exact (when given) says whether the value is
  /// MinimumClearance() itself (always, in a world of primitives). The verification asks this at
  /// each sample and the exact value only where it matters. With `covers`, a mesh with a convex
  /// cover is measured by its pieces where its hull comes close: tighter, and dearer. With a
  /// `cap`, only a bound below it is sought, as MinimumClearanceBelow: distance `cap` and empty
  /// names when no pair's bound comes below it.
  ClearanceRecord MinimumClearanceBound(bool* exact = nullptr, bool covers = false,
                                        double cap = std::numeric_limits<double>::infinity()) const;
  /// Every checked pair closer than `threshold` (m), nearest first.
  std::vector<ClearanceRecord> ClearancesBelow(double threshold) const;
  /// Signed distance (m) between two named bodies at the current poses, whether or not the pair
  /// is checked. Throws std::invalid_argument naming an unknown body.
  double Distance(const std::string& body_a, const std::string& body_b) const;

  /// For the clearance penalty: the most each pair of one robot's own bodies is ever apart,
  /// over `configurations` joint positions spread inside the limits (a fixed sequence, at
  /// W's origin). A pair kept closer than `margin` everywhere (the UR5's base and upper arm, 10 mm
  /// at every q) is the arm's build, not a clearance a placement can improve: from then on it is
  /// penalised only below halfway between `check_margin` (the verification's clearance margin)
  /// and that most, or below that most when it is not above `check_margin`. A pair the build
  /// holds near its most (the UR5's wrists, 13.9 to 14.9 mm) then never counts; one the arm can
  /// fold into contact still does, before the check would fail it. Returns those pairs with the
  /// distance they are penalised below. Leaves every robot at W's origin with q = 0; distances
  /// and verification are not affected.
  std::vector<PairLimit> LimitStructuralPairs(double margin, double check_margin,
                                              int configurations);

  const CollisionStatistics& statistics() const;

  /// A memo for ShareOwnPairMemo, empty.
  static std::shared_ptr<OwnPairMemo> MakeOwnPairMemo();
  /// From now on the clearance penalty (ClearancePenalty, TouchingClearancePenalty) of this world
  /// also skips a pair of one robot's own bodies whose frames are two joints apart (link 2 and
  /// link 4, link 4 and the tool) where what any world sharing `memo` measured at nearby joint
  /// angles proves it clear: the distance depends on the pair's relative pose alone, and that
  /// measurement less how far the bodies moved against each other since is a lower bound. The
  /// penalty is the same; only FCL calls are saved. The worlds sharing a memo must be clones of
  /// one world, used by one thread. Null: none (the default).
  void ShareOwnPairMemo(std::shared_ptr<OwnPairMemo> memo);

 private:
  friend double ClearancePenalty(const CollisionWorld& world, double margin, double limit,
                                 const ClearancePairs& pairs);
  friend double TouchingClearancePenalty(const CollisionWorld& world, double margin,
                                         const ClearancePairs& pairs, bool* contact);
  struct Impl;
  explicit CollisionWorld(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// Clearance term of the cost, for the current poses of `world`: the sum over checked pairs of
/// (max(0, margin - d) / margin)^2. Zero when every pair is at least `margin` (m, > 0) apart,
/// C1 in the distances, grows quadratically with the penetration; never NaN.
double ClearancePenalty(const CollisionWorld& world, double margin);

/// Same when only "is it above `limit`?" matters: once the sum passes `limit` the rest is skipped,
/// and a pair in contact counts as touching (its depth, an expensive query, is not computed), so
/// the value returned is exact when it is at most `limit` and otherwise some value above it.
double ClearancePenalty(const CollisionWorld& world, double margin, double limit,
                        const ClearancePairs& pairs = {});

/// A lower bound of ClearancePenalty(world, margin) over `pairs` that never computes a penetration
/// depth: a pair in contact counts as touching (distance 0) and sets *contact. Without a contact
/// it equals the exact penalty, bit for bit.
double TouchingClearancePenalty(const CollisionWorld& world, double margin,
                                const ClearancePairs& pairs, bool* contact);

/// Same after placing every robot: X_WB[r] and q[r] for r = 0..num_robots-1.
double ClearancePenalty(CollisionWorld* world, const std::vector<Isometry3>& X_WB,
                        const std::vector<JointVector>& q, double margin);

/// The clearance term of Q for CostModel / PlannerSettings::clearance (cost.h), built on the
/// scene's collision world (built here once; each optimizer thread's scratch clones it). For each
/// trajectory and each insertion pose the cost evaluates (entry, optional samples, target), with
/// the guides at the entry, it adds ClearancePenalty at weights.clearance_margin; the sum is
/// divided by the number of trajectories. Each (trajectory, pose) keeps its own world, so
/// successive evaluations move the bodies a little and the cache prunes most pairs.
/// Throws like the CollisionWorld constructor.
std::shared_ptr<const ClearanceTerm> MakeClearanceTerm(const Scene& scene);

}  // namespace roboplace::planner
