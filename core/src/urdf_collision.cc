// A URDF link's collision geometry: primitives with checked sizes, and meshes found through
// package://, file:// or paths relative to the URDF, each loaded once per file and scale while
// any robot holds it (two robots of one URDF share their meshes, and so their hulls).
#include <fmt/format.h>
#include <urdf_model/model.h>

#include <cmath>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "urdf_internal.h"

namespace roboplace::internal {

namespace fs = std::filesystem;

CollisionReader::CollisionReader(const std::string& source, const RobotLoadOptions& options)
    : source_(source), options_(options) {
  const fs::path parent = fs::path(source).parent_path();
  urdf_dir_ = parent.empty() ? fs::path(".") : parent;
}

void CollisionReader::Fail(const std::string& what) const {
  throw std::runtime_error(source_ + ": " + what);
}

std::vector<PlacedShape> CollisionReader::Read(const urdf::Link& link) {
  std::vector<PlacedShape> shapes;
  for (std::size_t i = 0; i < link.collision_array.size(); ++i) {
    const urdf::Collision& collision = *link.collision_array[i];
    const std::string where = fmt::format("link '{}': collision[{}]", link.name, i);
    if (!collision.geometry) {
      Fail(where + ": no geometry");
    }
    PlacedShape placed;
    placed.X_LS = ToIsometry(collision.origin);
    Shape& shape = placed.shape;
    auto positive = [&](double value, const char* what) {
      if (!(value > 0.0) || !std::isfinite(value)) {
        Fail(fmt::format("{}: {} must be positive, got {}", where, what, value));
      }
      return value;
    };
    switch (collision.geometry->type) {
      case urdf::Geometry::SPHERE: {
        const auto& sphere = static_cast<const urdf::Sphere&>(*collision.geometry);
        shape.kind = ShapeKind::kSphere;
        shape.radius = positive(sphere.radius, "sphere radius");
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& box = static_cast<const urdf::Box&>(*collision.geometry);
        shape.kind = ShapeKind::kBox;
        shape.size = Vector3(positive(box.dim.x, "box size x"), positive(box.dim.y, "box size y"),
                             positive(box.dim.z, "box size z"));
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& cylinder = static_cast<const urdf::Cylinder&>(*collision.geometry);
        shape.kind = ShapeKind::kCylinder;
        shape.radius = positive(cylinder.radius, "cylinder radius");
        shape.length = positive(cylinder.length, "cylinder length");
        break;
      }
      case urdf::Geometry::MESH: {
        if (options_.kinematics_only) {
          continue;
        }
        const auto& mesh = static_cast<const urdf::Mesh&>(*collision.geometry);
        shape.kind = ShapeKind::kMesh;
        shape.mesh = LoadMesh(mesh, where);
        break;
      }
      default:
        Fail(where + ": unsupported geometry type");
    }
    shapes.push_back(std::move(placed));
  }
  return shapes;
}

namespace {

// The meshes some robot of the process still holds, by file (its canonical path, size and
// modification time, so an edited file is read again) and scale.
class SharedMeshes {
 public:
  static SharedMeshes& Instance() {
    static SharedMeshes meshes;
    return meshes;
  }

  std::shared_ptr<const TriangleMesh> Find(const std::string& key) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = meshes_.find(key);
    return it == meshes_.end() ? nullptr : it->second.lock();
  }

  // The mesh kept under `key`: `loaded`, or the one another thread kept first.
  std::shared_ptr<const TriangleMesh> Keep(const std::string& key,
                                           std::shared_ptr<const TriangleMesh> loaded) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::erase_if(meshes_, [](const auto& entry) { return entry.second.expired(); });
    std::weak_ptr<const TriangleMesh>& kept = meshes_[key];
    if (std::shared_ptr<const TriangleMesh> first = kept.lock()) return first;
    kept = loaded;
    return loaded;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::weak_ptr<const TriangleMesh>> meshes_;
};

// The key of a mesh file at a scale; empty when the file cannot be described (then it is not
// shared).
std::string SharedMeshKey(const fs::path& path, const Vector3& scale) {
  std::error_code error;
  const fs::path canonical = fs::canonical(path, error);
  if (error) return "";
  const auto size = fs::file_size(canonical, error);
  if (error) return "";
  const auto modified = fs::last_write_time(canonical, error);
  if (error) return "";
  return fmt::format("{}|{}|{}|{}|{}|{}", canonical.string(), size,
                     modified.time_since_epoch().count(), scale.x(), scale.y(), scale.z());
}

}  // namespace

std::shared_ptr<const TriangleMesh> CollisionReader::LoadMesh(const urdf::Mesh& mesh,
                                                              const std::string& where) {
  const fs::path path = ResolveMesh(mesh.filename, where);
  const Vector3 scale(mesh.scale.x, mesh.scale.y, mesh.scale.z);
  const std::string key =
      fmt::format("{}|{}|{}|{}", path.string(), scale.x(), scale.y(), scale.z());
  if (auto it = meshes_.find(key); it != meshes_.end()) {
    return it->second;
  }
  const std::string shared_key = SharedMeshKey(path, scale);
  std::shared_ptr<const TriangleMesh> loaded =
      shared_key.empty() ? nullptr : SharedMeshes::Instance().Find(shared_key);
  if (loaded == nullptr) {
    try {
      loaded = std::make_shared<const TriangleMesh>(LoadTriangleMesh(path.string(), scale));
    } catch (const std::exception& e) {
      std::throw_with_nested(std::runtime_error(fmt::format(
          "{}: {}: cannot load collision mesh '{}': {}", source_, where, mesh.filename, e.what())));
    }
    if (!shared_key.empty()) loaded = SharedMeshes::Instance().Keep(shared_key, loaded);
  }
  meshes_[key] = loaded;
  return loaded;
}

// package://PKG/rest against each package path (a folder holding PKG, or PKG itself) then
// ROS_PACKAGE_PATH; file:// and plain paths against the URDF's folder.
fs::path CollisionReader::ResolveMesh(const std::string& uri, const std::string& where) const {
  const std::string kPackage = "package://", kFile = "file://";
  if (uri.rfind(kPackage, 0) != 0) {
    fs::path path = uri.rfind(kFile, 0) == 0 ? fs::path(uri.substr(kFile.size())) : fs::path(uri);
    if (path.is_relative()) {
      path = urdf_dir_ / path;
    }
    if (!fs::is_regular_file(path)) {
      Fail(fmt::format("{}: collision mesh not found: {} (looked for {})", where, uri,
                       path.string()));
    }
    return path;
  }
  const std::string rest = uri.substr(kPackage.size());
  const std::size_t slash = rest.find('/');
  if (slash == std::string::npos || slash == 0 || slash + 1 == rest.size()) {
    Fail(fmt::format("{}: mesh '{}': expected package://PACKAGE/PATH", where, uri));
  }
  const std::string package = rest.substr(0, slash);
  const fs::path relative = fs::path(rest.substr(slash + 1)).lexically_normal();
  if (relative.has_root_path() || relative.empty() || *relative.begin() == "..") {
    Fail(fmt::format("{}: mesh '{}' escapes its package folder '{}'", where, uri, package));
  }
  std::vector<std::string> roots = options_.package_paths;
  if (const char* env = std::getenv("ROS_PACKAGE_PATH")) {
    std::istringstream entries(env);
    std::string entry;
    while (std::getline(entries, entry, ':')) {
      if (!entry.empty()) {
        roots.push_back(entry);
      }
    }
  }
  std::vector<std::string> searched;
  for (const std::string& root : roots) {
    fs::path root_dir = fs::path(root).lexically_normal();
    if (root_dir.filename().empty()) {
      root_dir = root_dir.parent_path();  // Trailing '/'.
    }
    std::vector<fs::path> candidates = {root_dir / package};
    if (root_dir.filename() == package) {
      candidates.push_back(root_dir);
    }
    for (const fs::path& package_dir : candidates) {
      if (!fs::is_directory(package_dir)) {
        continue;
      }
      fs::path path = package_dir / relative;
      searched.push_back(path.string());
      if (fs::is_regular_file(path)) {
        return path;
      }
    }
  }
  if (roots.empty()) {
    Fail(
        fmt::format("{}: collision mesh not found: {} (no package path given and "
                    "ROS_PACKAGE_PATH is unset; add a folder holding '{}')",
                    where, uri, package));
  }
  if (searched.empty()) {
    Fail(fmt::format("{}: collision mesh not found: {} (package '{}' is in none of: {})", where,
                     uri, package, JoinNames(roots)));
  }
  Fail(fmt::format("{}: collision mesh not found: {} (looked for {})", where, uri,
                   JoinNames(searched)));
}

}  // namespace roboplace::internal
