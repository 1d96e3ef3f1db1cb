// The clearance penalty of a world, and the cost's clearance term (FclClearanceTerm): each
// trajectory's poses in worlds of their own, mesh links as their hulls or bounding polytopes.
#include "collision/world_impl.h"

namespace roboplace::planner {

namespace {

// One pair's share of the clearance penalty at distance d: ((m - d) / margin)^2 below m, the
// margin or the pair's structural reach when that is less.
double PairPenalty(double margin, const CheckedPair& pair, double d) {
  const double m = std::min(margin, pair.reach);
  if (d >= m) return 0.0;
  const double shortfall = (m - d) / margin;
  return shortfall * shortfall;
}

}  // namespace

double ClearancePenalty(const CollisionWorld& world, double margin) {
  return ClearancePenalty(world, margin, kInfinity);
}

double ClearancePenalty(const CollisionWorld& world, double margin, double limit,
                        const ClearancePairs& pairs) {
  if (!(margin > 0.0)) return 0.0;
  double penalty = 0.0;
  const bool exact = limit == kInfinity;
  bool contact = false;
  // Straight on the pair list: this runs inside the cost, so no names are built.
  const auto& checked = world.impl_->pairs;
  world.impl_->ForEachBelow(
      margin,
      [&](int p, double d) {
        penalty += PairPenalty(margin, checked[p], d);
        contact = contact || d <= 0.0;
        return exact || penalty <= limit;
      },
      exact, pairs, /*within_reach=*/true);
  // A contact counted as touching leaves the sum short of its depth: exact again if it matters.
  if (!exact && contact && penalty <= limit)
    return ClearancePenalty(world, margin, kInfinity, pairs);
  return penalty;
}

double TouchingClearancePenalty(const CollisionWorld& world, double margin,
                                const ClearancePairs& pairs, bool* contact) {
  if (!(margin > 0.0)) return 0.0;
  double penalty = 0.0;
  const auto& checked = world.impl_->pairs;
  world.impl_->ForEachBelow(
      margin,
      [&](int p, double d) {
        penalty += PairPenalty(margin, checked[p], d);
        if (d <= 0.0) *contact = true;
      },
      false, pairs, /*within_reach=*/true);
  return penalty;
}

double ClearancePenalty(CollisionWorld* world, const std::vector<Isometry3>& X_WB,
                        const std::vector<JointVector>& q, double margin) {
  for (int r = 0; r < world->num_robots(); ++r) world->SetConfiguration(r, X_WB.at(r), q.at(r));
  return ClearancePenalty(*world, margin);
}

namespace {

MeshGeometry WorldMeshes(PlanOptions::ClearanceMeshes meshes) {
  switch (meshes) {
    case PlanOptions::ClearanceMeshes::kExact:
      return MeshGeometry::kExact;
    case PlanOptions::ClearanceMeshes::kCover:
      return MeshGeometry::kConvexCover;
    case PlanOptions::ClearanceMeshes::kHull:
      break;
  }
  return MeshGeometry::kConvexHull;
}

class FclClearanceTerm final : public ClearanceTerm {
 public:
  // Mesh links as their convex hulls (or covers): GJK instead of a BVH traversal in every
  // evaluation, and never more clearance than the meshes have (the verification measures the
  // meshes).
  explicit FclClearanceTerm(const Scene& scene)
      : prototype_(scene, WorldMeshes(scene.options.clearance_meshes)) {
    limits_ = prototype_.LimitStructuralPairs(scene.weights.clearance_margin,
                                              scene.verification.clearance_margin,
                                              kStructuralConfigurations);
  }

  std::vector<PairLimit> Limits() const override { return limits_; }

  struct Worlds final : Scratch {
    // [trajectory] -> (s, world) for each insertion pose the cost evaluates there.
    std::vector<std::vector<std::pair<double, CollisionWorld>>> by_trajectory;
    std::vector<std::vector<const PoseSolution*>> poses;  // [trajectory], reused.
    std::vector<double> samples;                          // Reused.
    std::vector<const PoseSolution*> held;                // [robot] its pose in the first world.
    // What this thread's worlds measured between one robot's own bodies (ShareOwnPairMemo).
    std::shared_ptr<OwnPairMemo> memo = CollisionWorld::MakeOwnPairMemo();
  };

  std::unique_ptr<Scratch> MakeScratch() const override { return std::make_unique<Worlds>(); }

  double Penalty(const ClearanceQuery& query, Scratch* scratch) const override {
    const Scene& scene = *query.scene;
    auto* worlds = static_cast<Worlds*>(scratch);
    const int trajectories = static_cast<int>(scene.trajectories.size());
    if (trajectories == 0) return 0.0;
    worlds->by_trajectory.resize(trajectories);
    worlds->poses.resize(trajectories);
    for (auto& poses : worlds->poses) poses.clear();
    for (int k = 0; k < query.num_poses; ++k) {
      const PoseSolution& pose = query.poses[k];
      if (pose.trajectory >= 0 && pose.trajectory < trajectories) {
        worlds->poses[pose.trajectory].push_back(&pose);
      }
    }
    const double margin = scene.weights.clearance_margin;
    double total = 0.0;
    for (int i = 0; i < trajectories; ++i) {
      const auto& poses = worlds->poses[i];
      if (poses.empty()) continue;  // Not in this query (a one-trajectory evaluation).
      // The insertion poses along this trajectory; the guides hold their entry pose.
      worlds->samples.clear();
      for (const PoseSolution* pose : poses) {
        if (scene.robots[pose->robot].role == RobotRole::kInsert) {
          worlds->samples.push_back(pose->s);
        }
      }
      if (worlds->samples.empty()) worlds->samples.push_back(0.0);
      std::sort(worlds->samples.begin(), worlds->samples.end());
      worlds->samples.erase(std::unique(worlds->samples.begin(), worlds->samples.end()),
                            worlds->samples.end());
      // Every world of the trajectory made first: `first` must not move.
      for (const double s : worlds->samples) WorldAt(worlds, i, s);
      const CollisionWorld* first = nullptr;
      worlds->held.assign(prototype_.num_robots(), nullptr);
      for (const double s : worlds->samples) {
        CollisionWorld& world = WorldAt(worlds, i, s);
        for (int r = 0; r < world.num_robots(); ++r) {
          // Robot r's pose at s: its last pose on the trajectory at or before s.
          const PoseSolution* at = nullptr;
          for (const PoseSolution* pose : poses) {
            if (pose->robot == r && pose->s <= s && (at == nullptr || pose->s > at->s)) at = pose;
          }
          if (at == nullptr) continue;
          // A robot holding the pose it has in the first sample's world (a guide): copied from
          // there with its own pairs, which are not measured again.
          if (first != nullptr && worlds->held[r] == at) {
            world.CopyRobotPlacement(r, *first);
          } else {
            world.SetConfiguration(r, query.X_WB[r], at->q);
          }
          if (first == nullptr) worlds->held[r] = at;
        }
        if (first == nullptr) first = &world;
        if (query.contact != nullptr) {
          total += TouchingClearancePenalty(world, margin, query.pairs, query.contact);
          continue;
        }
        // The limit is on the mean over trajectories.
        total += ClearancePenalty(world, margin, query.limit * trajectories - total, query.pairs);
        if (total / trajectories > query.limit) return total / trajectories;
      }
    }
    return total / trajectories;
  }

 private:
  CollisionWorld& WorldAt(Worlds* worlds, int trajectory, double s) const {
    auto& list = worlds->by_trajectory[trajectory];
    for (auto& [at, world] : list) {
      if (at == s) return world;
    }
    CollisionWorld& world = list.emplace_back(s, prototype_.Clone()).second;
    world.ShareOwnPairMemo(worlds->memo);
    return world;
  }

  CollisionWorld prototype_;
  std::vector<PairLimit> limits_;
};

}  // namespace

std::shared_ptr<const ClearanceTerm> MakeClearanceTerm(const Scene& scene) {
  return std::make_shared<FclClearanceTerm>(scene);
}

}  // namespace roboplace::planner
