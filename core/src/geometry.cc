#include "roboplace/core/geometry.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <array>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace roboplace {
namespace {

// Appends the triangles of `node` and its children, each vertex taken to the scene root frame
// through the node transforms (identity for STL; DAE and OBJ files may carry a hierarchy).
void AppendNode(const aiScene& scene, const aiNode& node, const aiMatrix4x4& X_parent,
                const Vector3& scale, TriangleMesh* mesh) {
  const aiMatrix4x4 X = X_parent * node.mTransformation;
  for (unsigned i = 0; i < node.mNumMeshes; ++i) {
    const aiMesh& part = *scene.mMeshes[node.mMeshes[i]];
    const int first = static_cast<int>(mesh->vertices.size());
    for (unsigned v = 0; v < part.mNumVertices; ++v) {
      const aiVector3D p = X * part.mVertices[v];
      mesh->vertices.emplace_back(scale.x() * p.x, scale.y() * p.y, scale.z() * p.z);
    }
    for (unsigned f = 0; f < part.mNumFaces; ++f) {
      const aiFace& face = part.mFaces[f];
      if (face.mNumIndices != 3) {
        continue;  // Points and lines carry no surface.
      }
      mesh->triangles.push_back({first + static_cast<int>(face.mIndices[0]),
                                 first + static_cast<int>(face.mIndices[1]),
                                 first + static_cast<int>(face.mIndices[2])});
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    AppendNode(scene, *node.mChildren[c], X, scale, mesh);
  }
}

// Joins the vertices of `mesh` at the same position (an STL file repeats each corner once per
// triangle round it), first seen first: a hash of the coordinates, not assimp's
// JoinIdenticalVertices, which took most of a vendor robot's load.
void JoinIdenticalVertices(TriangleMesh* mesh) {
  struct Hash {
    std::size_t operator()(const std::array<double, 3>& p) const {
      std::size_t h = 0;
      for (const double c : p) h = h * 1000003u ^ std::hash<double>()(c);
      return h;
    }
  };
  std::unordered_map<std::array<double, 3>, int, Hash> index;
  index.reserve(mesh->vertices.size());
  std::vector<Vector3> joined;
  std::vector<int> to(mesh->vertices.size());
  for (std::size_t v = 0; v < mesh->vertices.size(); ++v) {
    const Vector3& p = mesh->vertices[v];
    // (+ 0.0: -0 and 0 are one position.)
    const auto [it, added] =
        index.try_emplace({p.x() + 0.0, p.y() + 0.0, p.z() + 0.0}, static_cast<int>(joined.size()));
    if (added) joined.push_back(p);
    to[v] = it->second;
  }
  for (std::array<int, 3>& t : mesh->triangles) {
    for (int& i : t) i = to[i];
  }
  mesh->vertices = std::move(joined);
}

}  // namespace

const char* ToString(ShapeKind kind) {
  switch (kind) {
    case ShapeKind::kBox:
      return "box";
    case ShapeKind::kCylinder:
      return "cylinder";
    case ShapeKind::kSphere:
      return "sphere";
    case ShapeKind::kCapsule:
      return "capsule";
    case ShapeKind::kMesh:
      return "mesh";
  }
  return "unknown";
}

TriangleMesh LoadTriangleMesh(const std::string& path, const Vector3& scale) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) {
    throw std::runtime_error(path + ": mesh file not found");
  }
  if (!fs::is_regular_file(path, ec)) {
    throw std::runtime_error(path + ": not a regular file");
  }
  if (!scale.allFinite() || (scale.array() == 0.0).any()) {
    throw std::runtime_error(path + ": mesh scale must be finite and non-zero");
  }
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(path, aiProcess_Triangulate);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw std::runtime_error(path + ": cannot read mesh: " + importer.GetErrorString());
  }
  TriangleMesh mesh;
  mesh.source = path;
  AppendNode(*scene, *scene->mRootNode, aiMatrix4x4(), scale, &mesh);
  if (mesh.triangles.empty()) {
    throw std::runtime_error(path + ": mesh has no triangles");
  }
  JoinIdenticalVertices(&mesh);
  for (const Vector3& v : mesh.vertices) {
    if (!v.allFinite()) {
      throw std::runtime_error(path + ": mesh has a non-finite vertex");
    }
  }
  return mesh;
}

double BoundingRadius(const PlacedShape& placed) {
  const Shape& shape = placed.shape;
  const Isometry3& X = placed.X_LS;
  const Vector3 p = X.translation();
  switch (shape.kind) {
    case ShapeKind::kSphere:
      return p.norm() + shape.radius;
    case ShapeKind::kBox: {
      // The farthest point of a convex body from the origin is one of its corners.
      double r = 0.0;
      for (int corner = 0; corner < 8; ++corner) {
        const Vector3 c(corner & 1 ? 0.5 : -0.5, corner & 2 ? 0.5 : -0.5, corner & 4 ? 0.5 : -0.5);
        r = std::max(r, (X * c.cwiseProduct(shape.size)).norm());
      }
      return r;
    }
    case ShapeKind::kCylinder: {
      // Farthest points lie on a rim circle; for a circle of centre c, unit normal n and radius
      // rho, max |c + rho u| over unit u orthogonal to n is sqrt(|c|^2 + 2 rho |c_perp| + rho^2).
      const Vector3 n = X.linear().col(2);
      double r = 0.0;
      for (double side : {-0.5, 0.5}) {
        const Vector3 c = p + side * shape.length * n;
        const double c_perp = (c - c.dot(n) * n).norm();
        r = std::max(r, std::sqrt(c.squaredNorm() + 2.0 * shape.radius * c_perp +
                                  shape.radius * shape.radius));
      }
      return r;
    }
    case ShapeKind::kCapsule: {
      const Vector3 half = 0.5 * shape.length * X.linear().col(2);
      return std::max((p + half).norm(), (p - half).norm()) + shape.radius;
    }
    case ShapeKind::kMesh: {
      double r = 0.0;
      if (shape.mesh) {
        for (const Vector3& v : shape.mesh->vertices) {
          r = std::max(r, (X * v).norm());
        }
      }
      return r;
    }
  }
  return 0.0;
}

}  // namespace roboplace
