// CollisionWorld: construction from a scene, placement, the clearance queries, clones.
#include "roboplace/planner/collision_world.h"

#include "collision/world_impl.h"

namespace roboplace::planner {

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

CollisionWorld::CollisionWorld(const Scene& scene, MeshGeometry mesh_geometry)
    : impl_(std::make_unique<Impl>()) {
  ValidateAllowedContacts(scene);
  PrepareMeshes(scene);
  Impl& w = *impl_;
  w.mesh_geometry = mesh_geometry;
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
        for (ShapeEntry& shape : w.MakeShapes(placed, body.name))
          body.shapes.push_back(std::move(shape));
      }
      w.AddBody(std::move(body));
    }
    Body tool;
    tool.name = scene_robot.name + "/tool";
    tool.robot = static_cast<int>(r);
    tool.frame = kNumJoints;
    tool.X_AL = robot.X_L6F();
    for (const PlacedShape& placed : robot.tool().geometry) {
      for (ShapeEntry& shape : w.MakeShapes(placed, tool.name))
        tool.shapes.push_back(std::move(shape));
    }
    w.AddBody(std::move(tool));
    entry.end_body = static_cast<int>(w.bodies.size());
  }
  for (const EnvironmentObject& object : scene.environment) {
    Body body;
    body.name = object.name;
    body.shapes.push_back(
        w.MakeShape(PlacedShape{object.shape.shape, Isometry3::Identity()}, object.name));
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
      CheckedPair& pair = w.pairs.emplace_back();
      pair.a = a;
      pair.b = b;
      w.checked.emplace(a, b);
    }
  }
  w.own_pairs.resize(w.robots.size());
  w.between_two.resize(w.robots.size() * w.robots.size());
  for (int p = 0; p < static_cast<int>(w.pairs.size()); ++p) {
    w.all_pairs.push_back(p);
    const int ra = w.bodies[w.pairs[p].a].robot, rb = w.bodies[w.pairs[p].b].robot;
    if (ra >= 0 && rb >= 0 && ra != rb) {
      w.between_pairs.push_back(p);
      w.between_two[std::min(ra, rb) * w.robots.size() + std::max(ra, rb)].push_back(p);
    } else {
      w.own_pairs[ra >= 0 ? ra : rb].push_back(p);
    }
  }
  for (int r = 0; r < static_cast<int>(w.robots.size()); ++r) {
    SetConfiguration(r, Isometry3::Identity(), JointVector::Zero());
  }
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;
CollisionWorld::CollisionWorld(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

namespace {

// A shape of a clone (CollisionWorld::Clone): its immutable geometry shared, its FCL objects new.
ShapeEntry CloneShape(const ShapeEntry& shape) {
  ShapeEntry shape_twin;
  shape_twin.geometry = shape.geometry;
  shape_twin.object =
      std::make_unique<fcl::CollisionObjectd>(shape.geometry, shape.object->getTransform());
  shape_twin.is_mesh = shape.is_mesh;
  shape_twin.hull_vertices = shape.hull_vertices;
  shape_twin.mesh = shape.mesh;
  shape_twin.bound_geometry = shape.bound_geometry;
  shape_twin.bound_vertices = shape.bound_vertices;
  shape_twin.adjacency = shape.adjacency;
  shape_twin.coarse = shape.coarse;
  if (shape.bound_geometry) {
    shape_twin.bound_object =
        std::make_unique<fcl::CollisionObjectd>(shape.bound_geometry, shape.object->getTransform());
  }
  shape_twin.outer_geometry = shape.outer_geometry;
  shape_twin.outer_adjacency = shape.outer_adjacency;
  if (shape.outer_geometry) {
    shape_twin.outer_object =
        std::make_unique<fcl::CollisionObjectd>(shape.outer_geometry, shape.object->getTransform());
  }
  shape_twin.X_LS = shape.X_LS;
  shape_twin.p_LC = shape.p_LC;
  shape_twin.radius = shape.radius;
  shape_twin.capsule = shape.capsule;
  shape_twin.p_WC = shape.p_WC;
  shape_twin.p_WA = shape.p_WA;
  shape_twin.p_WB = shape.p_WB;
  shape_twin.kind = shape.kind;
  shape_twin.half = shape.half;
  shape_twin.R_WS = shape.R_WS;
  shape_twin.p_WS = shape.p_WS;
  for (const ShapeEntry& piece : shape.pieces) shape_twin.pieces.push_back(CloneShape(piece));
  return shape_twin;
}

// Places `to` (a clone of `from`) where `from` is, its cover's pieces too.
void CopyShapePlacement(const ShapeEntry& from, ShapeEntry* to) {
  const fcl::Transform3d& X_WS = from.object->getTransform();
  to->object->setTransform(X_WS);
  if (to->bound_object) to->bound_object->setTransform(X_WS);
  if (to->outer_object) to->outer_object->setTransform(X_WS);
  to->p_WC = from.p_WC;
  to->p_WA = from.p_WA;
  to->p_WB = from.p_WB;
  to->R_WS = from.R_WS;
  to->p_WS = from.p_WS;
  for (std::size_t k = 0; k < from.pieces.size(); ++k) {
    CopyShapePlacement(from.pieces[k], &to->pieces[k]);
  }
}

}  // namespace

CollisionWorld CollisionWorld::Clone() const {
  auto copy = std::make_unique<Impl>();
  const Impl& w = *impl_;
  for (const Body& body : w.bodies) {
    Body& twin = copy->bodies.emplace_back();
    twin.name = body.name;
    twin.robot = body.robot;
    twin.frame = body.frame;
    twin.X_AL = body.X_AL;
    twin.p_LC = body.p_LC;
    twin.p_AC = body.p_AC;
    twin.X_BA = body.X_BA;
    twin.radius = body.radius;
    twin.p_WC = body.p_WC;
    twin.X_WL = body.X_WL;
    twin.shapes_placed = body.shapes_placed;
    twin.version = body.version;
    twin.bound_is_lower = body.bound_is_lower;
    twin.R_WL = body.R_WL;
    twin.rotation_version = body.rotation_version;
    for (const ShapeEntry& shape : body.shapes) twin.shapes.push_back(CloneShape(shape));
  }
  copy->robots = w.robots;
  copy->body_index = w.body_index;
  copy->mesh_geometry = w.mesh_geometry;
  copy->checked = w.checked;
  copy->all_pairs = w.all_pairs;
  copy->own_pairs = w.own_pairs;
  copy->between_pairs = w.between_pairs;
  copy->between_two = w.between_two;
  for (const CheckedPair& pair : w.pairs) {
    CheckedPair& twin = copy->pairs.emplace_back();
    twin.a = pair.a;
    twin.b = pair.b;
    twin.reach = pair.reach;
  }
  return CollisionWorld(std::move(copy));
}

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

void CollisionWorld::CopyRobotPlacement(int robot, const CollisionWorld& from) {
  Impl& to = *impl_;
  const Impl& source = *from.impl_;
  if (source.bodies.size() != to.bodies.size() || source.pairs.size() != to.pairs.size() ||
      source.robots.size() != to.robots.size()) {
    throw std::invalid_argument("CopyRobotPlacement: the worlds are not clones of one world");
  }
  const RobotEntry& placed = source.robots.at(robot);
  RobotEntry& entry = to.robots.at(robot);
  if (entry.placed && entry.q == placed.q && entry.X_WB.matrix() == placed.X_WB.matrix()) return;
  entry.placed = placed.placed;
  entry.X_WB = placed.X_WB;
  entry.q = placed.q;
  for (int i = entry.first_body; i < entry.end_body; ++i) {
    const Body& a = source.bodies[i];
    Body& b = to.bodies[i];
    for (size_t k = 0; a.shapes_placed && k < a.shapes.size(); ++k) {
      CopyShapePlacement(a.shapes[k], &b.shapes[k]);
    }
    b.p_WC = a.p_WC;
    b.X_BA = a.X_BA;
    b.X_WL = a.X_WL;
    b.shapes_placed = a.shapes_placed;
    b.version = a.version;
    b.R_WL = a.R_WL;
    b.rotation_version = a.rotation_version;
  }
  // Its pairs with itself and the environment measured there hold here (the versions say
  // whether the environment is placed alike).
  for (const int p : source.own_pairs[robot]) {
    const CheckedPair& a = source.pairs[p];
    const CheckedPair& b = to.pairs[p];
    b.cached = a.cached;
    b.at_least = a.at_least;
    b.bound_tier = a.bound_tier;
    b.version_a = a.version_a;
    b.version_b = a.version_b;
    b.distance = a.distance;
    b.p_WCa = a.p_WCa;
    b.p_WCb = a.p_WCb;
    b.R_WLa = a.R_WLa;
    b.R_WLb = a.R_WLb;
    b.has_axis = a.has_axis;
    b.axis = a.axis;
    b.has_measured = a.has_measured;
    b.measured_distance = a.measured_distance;
    b.measured_p_WCa = a.measured_p_WCa;
    b.measured_p_WCb = a.measured_p_WCb;
    b.measured_R_WLa = a.measured_R_WLa;
    b.measured_R_WLb = a.measured_R_WLb;
  }
}

void CollisionWorld::SetObjectPose(const std::string& name, const Isometry3& X_WS) {
  const int index = FindBody(name);
  if (index < 0 || impl_->bodies[index].robot >= 0) {
    throw std::invalid_argument("no environment object '" + name + "' in the collision world");
  }
  impl_->PlaceBody(&impl_->bodies[index], X_WS);
}

ClearanceRecord CollisionWorld::MinimumClearance() const { return impl_->Record(impl_->Nearest()); }

ClearanceRecord CollisionWorld::MinimumClearanceBelow(double cap, double* at_least) const {
  return impl_->Record(impl_->Nearest(/*bound=*/false, cap, at_least));
}

ClearanceRecord CollisionWorld::MinimumClearanceBound(bool* exact, bool covers, double cap) const {
  const NearestPair nearest = impl_->Nearest(/*bound=*/true, cap, nullptr, covers);
  if (exact != nullptr) *exact = nearest.exact;
  return impl_->Record(nearest);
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

std::vector<PairLimit> CollisionWorld::LimitStructuralPairs(double margin, double check_margin,
                                                            int configurations) {
  Impl& w = *impl_;
  std::vector<PairLimit> limited;
  if (!(margin > 0.0) || configurations < 1) return limited;
  for (int r = 0; r < static_cast<int>(w.robots.size()); ++r) {
    const Robot& robot = *w.robots[r].robot;
    const JointVector lower = robot.lower_limits(), upper = robot.upper_limits();
    std::vector<int> mine;
    for (const int p : w.own_pairs[r]) {
      if (w.bodies[w.pairs[p].a].robot == r && w.bodies[w.pairs[p].b].robot == r) {
        mine.push_back(p);
      }
    }
    std::vector<double> most(mine.size(), -kInfinity);
    // A fixed sequence (splitmix64), the same on every platform.
    uint64_t state = 0x5eed0000ULL + static_cast<uint64_t>(r);
    // A pair once found at least the margin apart is not limited: it is measured no more (and
    // only up to the margin), and the sampling ends when no pair is left.
    std::size_t open = mine.size();
    for (int k = 0; k < configurations && open > 0; ++k) {
      JointVector q;
      for (int i = 0; i < kNumJoints; ++i) q[i] = SplitMix64Uniform(&state, lower[i], upper[i]);
      SetConfiguration(r, Isometry3::Identity(), q);
      for (size_t j = 0; j < mine.size(); ++j) {
        if (most[j] >= margin) continue;
        most[j] = std::max(most[j], w.BodyDistance(w.pairs[mine[j]].a, w.pairs[mine[j]].b,
                                                   /*depth=*/true, margin));
        if (most[j] >= margin) --open;
      }
    }
    SetConfiguration(r, Isometry3::Identity(), JointVector::Zero());
    for (size_t j = 0; j < mine.size(); ++j) {
      CheckedPair& pair = w.pairs[mine[j]];
      if (most[j] >= margin) continue;
      const double most_apart = std::max(most[j], 0.0);
      pair.reach = most_apart > check_margin ? 0.5 * (check_margin + most_apart) : most_apart;
      limited.push_back(PairLimit{w.bodies[pair.a].name, w.bodies[pair.b].name, pair.reach});
    }
  }
  return limited;
}

double CollisionWorld::Distance(const std::string& body_a, const std::string& body_b) const {
  return impl_->BodyDistance(impl_->BodyOrThrow(body_a), impl_->BodyOrThrow(body_b));
}

const CollisionStatistics& CollisionWorld::statistics() const { return impl_->statistics; }

std::shared_ptr<OwnPairMemo> CollisionWorld::MakeOwnPairMemo() {
  return std::make_shared<OwnPairMemo>();
}

void CollisionWorld::ShareOwnPairMemo(std::shared_ptr<OwnPairMemo> memo) {
  impl_->own_pair_memo = std::move(memo);
}

}  // namespace roboplace::planner
