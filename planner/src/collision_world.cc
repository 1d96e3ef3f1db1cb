#include "roboplace/planner/collision_world.h"

#include <fcl/fcl.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <set>
#include <stdexcept>
#include <utility>

namespace roboplace::planner {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Below this unsigned FCL distance two shapes are taken to be in contact and the penetration
// depth is computed. FCL's mesh distance returns uninitialised denormals for touching meshes,
// so "<= 0" alone would miss them.
constexpr double kContactDistance = 1e-9;
// Contacts asked of FCL when measuring the penetration of a mesh pair.
constexpr std::size_t kMaxMeshContacts = 16;

std::string JoinNames(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& name : names) out += (out.empty() ? "" : ", ") + name;
  return out.empty() ? "none" : out;
}

std::string SceneSource(const Scene& scene) {
  return scene.source.empty() ? std::string("scene") : scene.source;
}

// Why `name` is not a body name of the scene; "" when it is one.
std::string UnknownBodyReason(const Scene& scene, const std::string& name) {
  const std::size_t slash = name.find('/');
  if (slash == std::string::npos) {
    std::vector<std::string> names;
    for (const EnvironmentObject& object : scene.environment) {
      if (object.name == name) return "";
      names.push_back(object.name);
    }
    return fmt::format(
        "no environment object '{}' (environment: {}; robot bodies are named ROBOT/LINK or "
        "ROBOT/tool)",
        name, JoinNames(names));
  }
  const std::string robot_name = name.substr(0, slash);
  const std::string link_name = name.substr(slash + 1);
  const int r = scene.FindRobot(robot_name);
  if (r < 0) {
    std::vector<std::string> names;
    for (const SceneRobot& robot : scene.robots) names.push_back(robot.name);
    return fmt::format("no robot '{}' (robots: {})", robot_name, JoinNames(names));
  }
  if (link_name == "tool") return "";
  std::vector<std::string> names;
  if (scene.robots[r].robot) {
    for (const ChainLink& link : scene.robots[r].robot->links()) {
      if (link.name == link_name) return "";
      names.push_back(link.name);
    }
  }
  names.emplace_back("tool");
  return fmt::format("robot '{}' has no link '{}' (links: {})", robot_name, link_name,
                     JoinNames(names));
}

std::shared_ptr<fcl::CollisionGeometryd> MakePrimitive(const Shape& shape) {
  switch (shape.kind) {
    case ShapeKind::kBox:
      return std::make_shared<fcl::Boxd>(shape.size.x(), shape.size.y(), shape.size.z());
    case ShapeKind::kCylinder:
      return std::make_shared<fcl::Cylinderd>(shape.radius, shape.length);
    case ShapeKind::kSphere:
      return std::make_shared<fcl::Sphered>(shape.radius);
    case ShapeKind::kCapsule:
      return std::make_shared<fcl::Capsuled>(shape.radius, shape.length);
    case ShapeKind::kMesh:
      break;
  }
  return nullptr;
}

std::shared_ptr<fcl::CollisionGeometryd> MakeMesh(const TriangleMesh& mesh) {
  std::vector<fcl::Vector3d> vertices(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(vertices.size()));
  model->addSubModel(vertices, triangles);
  model->endModel();
  model->computeLocalAABB();
  return model;
}

struct ShapeEntry {
  std::unique_ptr<fcl::CollisionObjectd> object;
  bool is_mesh = false;
  Isometry3 X_LS = Isometry3::Identity();  // Shape frame in the body frame.
  Vector3 p_LC = Vector3::Zero();          // Bounding sphere centre in the body frame.
  double radius = 0.0;                     // Bounding sphere radius.
  Vector3 p_WC = Vector3::Zero();          // Current bounding sphere centre in W.
};

struct Body {
  std::string name;
  int robot = -1;  // -1 for the environment.
  int frame = 0;   // Attachment frame of the robot chain (0 base .. 6 last link); tool: 6.
  Isometry3 X_AL = Isometry3::Identity();  // Body frame in its attachment frame.
  std::vector<ShapeEntry> shapes;
  Vector3 p_LC = Vector3::Zero();
  double radius = 0.0;
  Vector3 p_WC = Vector3::Zero();
  unsigned version = 0;  // Bumped whenever the body moves; keys the pair cache.
};

struct CheckedPair {
  int a = 0;
  int b = 0;
  // Cache of the last distance, valid while both bodies keep these versions; filled by const
  // queries.
  mutable bool cached = false;
  mutable unsigned version_a = 0;
  mutable unsigned version_b = 0;
  mutable double distance = 0.0;
};

struct RobotEntry {
  std::shared_ptr<const Robot> robot;
  int first_body = 0;
  int end_body = 0;
  bool placed = false;
  Isometry3 X_WB = Isometry3::Identity();
  JointVector q = JointVector::Zero();
  KinematicState state;
};

// Bounding sphere (centre in the body frame, radius) of one placed shape.
std::pair<Vector3, double> ShapeSphere(const PlacedShape& placed) {
  if (placed.shape.kind != ShapeKind::kMesh) {
    return {placed.X_LS.translation(),
            BoundingRadius(PlacedShape{placed.shape, Isometry3::Identity()})};
  }
  const TriangleMesh& mesh = *placed.shape.mesh;
  Vector3 lo = Vector3::Constant(kInfinity), hi = Vector3::Constant(-kInfinity);
  for (const Vector3& v : mesh.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const Vector3 p_SC = 0.5 * (lo + hi);
  double radius = 0.0;
  for (const Vector3& v : mesh.vertices) radius = std::max(radius, (v - p_SC).norm());
  return {placed.X_LS * p_SC, radius};
}

}  // namespace

void ValidateAllowedContacts(const Scene& scene) {
  for (std::size_t i = 0; i < scene.allowed_contacts.size(); ++i) {
    const auto& [first, second] = scene.allowed_contacts[i];
    for (int side = 0; side < 2; ++side) {
      const std::string& name = side == 0 ? first : second;
      const std::string reason = UnknownBodyReason(scene, name);
      if (!reason.empty()) {
        throw std::runtime_error(fmt::format("{}: allowed_contacts[{}][{}]: unknown body '{}': {}",
                                             SceneSource(scene), i, side, name, reason));
      }
    }
  }
}

struct CollisionWorld::Impl {
  std::vector<Body> bodies;
  std::vector<RobotEntry> robots;
  std::vector<CheckedPair> pairs;
  std::set<std::pair<int, int>> checked;  // (a < b) of `pairs`, for IsPairChecked.
  std::map<std::string, int> body_index;
  mutable CollisionStatistics statistics;
  // Scratch of MinimumClearance: (lower bound, pair index) of the uncached pairs.
  mutable std::vector<std::pair<double, int>> candidates;

  void AddBody(Body body) {
    if (body.shapes.empty()) return;
    Vector3 lo = Vector3::Constant(kInfinity), hi = Vector3::Constant(-kInfinity);
    for (const ShapeEntry& shape : body.shapes) {
      lo = lo.cwiseMin(shape.p_LC - Vector3::Constant(shape.radius));
      hi = hi.cwiseMax(shape.p_LC + Vector3::Constant(shape.radius));
    }
    body.p_LC = body.shapes.size() == 1 ? body.shapes[0].p_LC : Vector3(0.5 * (lo + hi));
    body.radius = 0.0;
    for (const ShapeEntry& shape : body.shapes) {
      body.radius = std::max(body.radius, (shape.p_LC - body.p_LC).norm() + shape.radius);
    }
    body_index[body.name] = static_cast<int>(bodies.size());
    bodies.push_back(std::move(body));
  }

  ShapeEntry MakeShape(
      const PlacedShape& placed, const std::string& owner,
      std::map<const TriangleMesh*, std::shared_ptr<fcl::CollisionGeometryd>>* meshes) {
    ShapeEntry entry;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    if (placed.shape.kind == ShapeKind::kMesh) {
      if (!placed.shape.mesh || placed.shape.mesh->triangles.empty()) {
        throw std::runtime_error(owner + ": mesh shape without triangles");
      }
      auto& shared = (*meshes)[placed.shape.mesh.get()];
      if (!shared) shared = MakeMesh(*placed.shape.mesh);
      geometry = shared;
      entry.is_mesh = true;
    } else {
      geometry = MakePrimitive(placed.shape);
    }
    entry.object = std::make_unique<fcl::CollisionObjectd>(geometry);
    entry.X_LS = placed.X_LS;
    std::tie(entry.p_LC, entry.radius) = ShapeSphere(placed);
    return entry;
  }

  void PlaceBody(Body* body, const Isometry3& X_WL) {
    for (ShapeEntry& shape : body->shapes) {
      shape.object->setTransform(X_WL * shape.X_LS);
      shape.p_WC = X_WL * shape.p_LC;
    }
    body->p_WC = X_WL * body->p_LC;
    ++body->version;
  }

  void PlaceRobot(int r, const Isometry3& X_WB, const KinematicState& state) {
    RobotEntry& entry = robots[r];
    entry.placed = true;
    entry.X_WB = X_WB;
    entry.q = state.q;
    for (int i = entry.first_body; i < entry.end_body; ++i) {
      Body& body = bodies[i];
      PlaceBody(&body, X_WB * state.X_BL[body.frame] * body.X_AL);
    }
  }

  // Signed distance between two shapes (negative: penetration depth).
  double ShapeDistance(const ShapeEntry& a, const ShapeEntry& b) const {
    ++statistics.fcl_queries;
    // Unsigned first: analytic for many primitive pairs and far cheaper than the signed query.
    fcl::DistanceRequestd request;
    fcl::DistanceResultd result;
    fcl::distance(a.object.get(), b.object.get(), request, result);
    if (result.min_distance > kContactDistance) return result.min_distance;
    if (!a.is_mesh && !b.is_mesh) {
      request.enable_signed_distance = true;
      result.clear();
      fcl::distance(a.object.get(), b.object.get(), request, result);
      return std::min(result.min_distance, 0.0);
    }
    // Signed mesh distance in FCL 0.7 asserts when its own collision query finds no contact, so
    // the depth of a mesh pair is taken from the contacts directly.
    fcl::CollisionRequestd collision_request(kMaxMeshContacts, true);
    fcl::CollisionResultd collision_result;
    fcl::collide(a.object.get(), b.object.get(), collision_request, collision_result);
    double depth = 0.0;
    for (std::size_t i = 0; i < collision_result.numContacts(); ++i) {
      const double d = collision_result.getContact(i).penetration_depth;
      if (std::isfinite(d)) depth = std::max(depth, d);
    }
    return -depth;
  }

  // Exact signed distance between two bodies: the smallest over their shape pairs, skipping
  // shape pairs whose spheres cannot beat the best so far.
  double BodyDistance(int ia, int ib) const {
    const Body& a = bodies[ia];
    const Body& b = bodies[ib];
    double best = kInfinity;
    for (const ShapeEntry& sa : a.shapes) {
      for (const ShapeEntry& sb : b.shapes) {
        if ((sa.p_WC - sb.p_WC).norm() - sa.radius - sb.radius >= best) continue;
        best = std::min(best, ShapeDistance(sa, sb));
      }
    }
    return best;
  }

  bool Cached(const CheckedPair& pair) const {
    return pair.cached && pair.version_a == bodies[pair.a].version &&
           pair.version_b == bodies[pair.b].version;
  }

  double LowerBound(const CheckedPair& pair) const {
    const Body& a = bodies[pair.a];
    const Body& b = bodies[pair.b];
    return (a.p_WC - b.p_WC).norm() - a.radius - b.radius;
  }

  double PairDistance(const CheckedPair& pair) const {
    pair.distance = BodyDistance(pair.a, pair.b);
    pair.cached = true;
    pair.version_a = bodies[pair.a].version;
    pair.version_b = bodies[pair.b].version;
    return pair.distance;
  }

  // Index of the nearest checked pair and its distance; (-1, inf) when there is none.
  std::pair<int, double> Nearest() const {
    statistics.pair_queries += static_cast<long>(pairs.size());
    double best = kInfinity;
    int best_pair = -1;
    candidates.clear();
    for (int p = 0; p < static_cast<int>(pairs.size()); ++p) {
      const CheckedPair& pair = pairs[p];
      if (Cached(pair)) {
        ++statistics.cache_hits;
        if (pair.distance < best) {
          best = pair.distance;
          best_pair = p;
        }
      } else {
        candidates.emplace_back(LowerBound(pair), p);
      }
    }
    std::sort(candidates.begin(), candidates.end());
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const auto [bound, p] = candidates[i];
      if (bound >= best) {
        statistics.pruned += static_cast<long>(candidates.size() - i);
        break;
      }
      const double d = PairDistance(pairs[p]);
      if (d < best) {
        best = d;
        best_pair = p;
      }
    }
    return {best_pair, best};
  }

  // Calls visit(pair index, distance) for every checked pair closer than threshold.
  template <typename Visit>
  void ForEachBelow(double threshold, Visit&& visit) const {
    statistics.pair_queries += static_cast<long>(pairs.size());
    for (int p = 0; p < static_cast<int>(pairs.size()); ++p) {
      const CheckedPair& pair = pairs[p];
      double d;
      if (Cached(pair)) {
        ++statistics.cache_hits;
        d = pair.distance;
      } else if (LowerBound(pair) >= threshold) {
        ++statistics.pruned;
        continue;
      } else {
        d = PairDistance(pair);
      }
      if (d < threshold) visit(p, d);
    }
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

CollisionWorld::CollisionWorld(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  ValidateAllowedContacts(scene);
  Impl& w = *impl_;
  std::map<const TriangleMesh*, std::shared_ptr<fcl::CollisionGeometryd>> meshes;
  w.robots.resize(scene.robots.size());
  for (std::size_t r = 0; r < scene.robots.size(); ++r) {
    const SceneRobot& scene_robot = scene.robots[r];
    if (!scene_robot.robot) {
      throw std::runtime_error(fmt::format("{}: robots[{}] ('{}'): robot model not loaded",
                                           SceneSource(scene), r, scene_robot.name));
    }
    const Robot& robot = *scene_robot.robot;
    RobotEntry& entry = w.robots[r];
    entry.robot = scene_robot.robot;
    entry.first_body = static_cast<int>(w.bodies.size());
    for (const ChainLink& link : robot.links()) {
      Body body;
      body.name = scene_robot.name + "/" + link.name;
      body.robot = static_cast<int>(r);
      body.frame = link.frame;
      body.X_AL = link.X_AL;
      for (const PlacedShape& placed : link.collision) {
        body.shapes.push_back(w.MakeShape(placed, body.name, &meshes));
      }
      w.AddBody(std::move(body));
    }
    Body tool;
    tool.name = scene_robot.name + "/tool";
    tool.robot = static_cast<int>(r);
    tool.frame = kNumJoints;
    tool.X_AL = robot.X_L6F();
    for (const PlacedShape& placed : robot.tool().geometry) {
      tool.shapes.push_back(w.MakeShape(placed, tool.name, &meshes));
    }
    w.AddBody(std::move(tool));
    entry.end_body = static_cast<int>(w.bodies.size());
  }
  for (const EnvironmentObject& object : scene.environment) {
    Body body;
    body.name = object.name;
    body.shapes.push_back(
        w.MakeShape(PlacedShape{object.shape.shape, Isometry3::Identity()}, object.name, &meshes));
    w.AddBody(std::move(body));
    w.PlaceBody(&w.bodies.back(), object.shape.X_LS);
  }

  std::set<std::pair<int, int>> allowed;
  for (const auto& [first, second] : scene.allowed_contacts) {
    // Names already validated; a valid name may still have no body (a link without geometry).
    const int a = FindBody(first);
    const int b = FindBody(second);
    if (a >= 0 && b >= 0) allowed.emplace(std::min(a, b), std::max(a, b));
  }
  const int n = static_cast<int>(w.bodies.size());
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const Body& body_a = w.bodies[a];
      const Body& body_b = w.bodies[b];
      if (body_a.robot < 0 && body_b.robot < 0) continue;
      if (body_a.robot == body_b.robot && std::abs(body_a.frame - body_b.frame) <= 1) continue;
      if (allowed.count({a, b})) continue;
      w.pairs.push_back(CheckedPair{a, b});
      w.checked.emplace(a, b);
    }
  }
  for (int r = 0; r < static_cast<int>(w.robots.size()); ++r) {
    SetConfiguration(r, Isometry3::Identity(), JointVector::Zero());
  }
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

int CollisionWorld::num_robots() const { return static_cast<int>(impl_->robots.size()); }
int CollisionWorld::num_bodies() const { return static_cast<int>(impl_->bodies.size()); }
const std::string& CollisionWorld::body_name(int body) const { return impl_->bodies[body].name; }

int CollisionWorld::FindBody(const std::string& name) const {
  const auto it = impl_->body_index.find(name);
  return it == impl_->body_index.end() ? -1 : it->second;
}

int CollisionWorld::num_checked_pairs() const { return static_cast<int>(impl_->pairs.size()); }

bool CollisionWorld::IsPairChecked(const std::string& body_a, const std::string& body_b) const {
  const int a = impl_->BodyOrThrow(body_a);
  const int b = impl_->BodyOrThrow(body_b);
  return impl_->checked.count({std::min(a, b), std::max(a, b)}) > 0;
}

std::vector<std::pair<std::string, std::string>> CollisionWorld::CheckedPairs() const {
  std::vector<std::pair<std::string, std::string>> names;
  for (const CheckedPair& pair : impl_->pairs) {
    names.emplace_back(impl_->bodies[pair.a].name, impl_->bodies[pair.b].name);
  }
  return names;
}

void CollisionWorld::SetConfiguration(int robot, const Isometry3& X_WB, const JointVector& q) {
  RobotEntry& entry = impl_->robots.at(robot);
  if (entry.placed && entry.q == q && entry.X_WB.matrix() == X_WB.matrix()) return;
  ForwardKinematics(*entry.robot, q, &entry.state);
  impl_->PlaceRobot(robot, X_WB, entry.state);
}

void CollisionWorld::SetConfiguration(int robot, const Isometry3& X_WB,
                                      const KinematicState& state) {
  RobotEntry& entry = impl_->robots.at(robot);
  if (entry.placed && entry.q == state.q && entry.X_WB.matrix() == X_WB.matrix()) return;
  impl_->PlaceRobot(robot, X_WB, state);
}

ClearanceRecord CollisionWorld::MinimumClearance() const {
  const auto [pair, distance] = impl_->Nearest();
  return impl_->Record(pair, distance);
}

std::vector<ClearanceRecord> CollisionWorld::ClearancesBelow(double threshold) const {
  std::vector<ClearanceRecord> records;
  impl_->ForEachBelow(threshold,
                      [&](int pair, double d) { records.push_back(impl_->Record(pair, d)); });
  std::sort(records.begin(), records.end(), [](const ClearanceRecord& x, const ClearanceRecord& y) {
    return x.distance < y.distance;
  });
  return records;
}

double CollisionWorld::Distance(const std::string& body_a, const std::string& body_b) const {
  return impl_->BodyDistance(impl_->BodyOrThrow(body_a), impl_->BodyOrThrow(body_b));
}

const CollisionStatistics& CollisionWorld::statistics() const { return impl_->statistics; }

double ClearancePenalty(const CollisionWorld& world, double margin) {
  if (!(margin > 0.0)) return 0.0;
  double penalty = 0.0;
  // Straight on the pair list: this runs inside the cost, so no names are built.
  world.impl_->ForEachBelow(margin, [&](int, double d) {
    const double shortfall = (margin - d) / margin;
    penalty += shortfall * shortfall;
  });
  return penalty;
}

double ClearancePenalty(CollisionWorld* world, const std::vector<Isometry3>& X_WB,
                        const std::vector<JointVector>& q, double margin) {
  for (int r = 0; r < world->num_robots(); ++r) world->SetConfiguration(r, X_WB.at(r), q.at(r));
  return ClearancePenalty(*world, margin);
}

}  // namespace roboplace::planner
