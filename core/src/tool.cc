#include "roboplace/core/tool.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <string>

#include "roboplace/core/input_checks.h"

namespace roboplace {
namespace {

// Reads one tool file; every message starts with the file and the key path of the offending
// value ("tool.yaml: geometry[2].cylinder.radius: must be positive, got -0.01").
class ToolReader {
 public:
  explicit ToolReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const {
    throw std::runtime_error(file_ + ": " + (key.empty() ? "" : key + ": ") + what);
  }

  template <typename Words>
  static std::string Join(const Words& words) {
    std::string text;
    for (const char* word : words) {
      text += (text.empty() ? "" : ", ") + std::string(word);
    }
    return text;
  }

  void ExpectMap(const YAML::Node& node, const std::string& key) const {
    if (!node.IsMap()) {
      Fail(key, "expected a map of keys, got " + Describe(node));
    }
  }

  void CheckKeys(const YAML::Node& node, const std::string& key,
                 std::initializer_list<const char*> allowed) const {
    for (const auto& entry : node) {
      const std::string name = entry.first.Scalar();
      bool known = false;
      for (const char* a : allowed) {
        known = known || name == a;
      }
      if (!known) {
        Fail(key, "unknown key '" + name + "' (expected " + Join(allowed) + ")");
      }
    }
  }

  double Number(const YAML::Node& node, const std::string& key) const {
    if (!node.IsScalar()) {
      Fail(key, "expected a number, got " + Describe(node));
    }
    double value = 0.0;
    if (!YAML::convert<double>::decode(node, value)) {
      Fail(key, "not a number: '" + node.Scalar() + "'");
    }
    if (!std::isfinite(value)) {
      Fail(key, fmt::format("must be finite, got {}", value));
    }
    if (std::abs(value) > kMaxInputMagnitude) {
      Fail(key, fmt::format("out of range: magnitude above {:g}, got '{}'", kMaxInputMagnitude,
                            node.Scalar()));
    }
    return value;
  }

  double Positive(const YAML::Node& node, const std::string& key) const {
    const double value = Number(node, key);
    if (!(value > 0.0)) {
      Fail(key, fmt::format("must be positive, got {}", value));
    }
    return value;
  }

  Vector3 Vector(const YAML::Node& node, const std::string& key) const {
    if (!node.IsSequence() || node.size() != 3) {
      Fail(key, "expected a list of 3 numbers, got " + Describe(node));
    }
    Vector3 v;
    for (int i = 0; i < 3; ++i) {
      v[i] = Number(node[i], fmt::format("{}[{}]", key, i));
    }
    return v;
  }

  // {xyz: [3] metres, rpy_deg: [3] degrees}, both optional (zero).
  Isometry3 Pose(const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    CheckKeys(node, key, {"xyz", "rpy_deg"});
    const Vector3 xyz = node["xyz"] ? Vector(node["xyz"], key + ".xyz") : Vector3::Zero();
    const Vector3 rpy_deg =
        node["rpy_deg"] ? Vector(node["rpy_deg"], key + ".rpy_deg") : Vector3::Zero();
    return MakePose(xyz, rpy_deg * (kPi / 180.0));
  }

  Shape ReadShape(const std::string& kind, const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    Shape shape;
    auto required = [&](const char* name) {
      if (!node[name]) {
        Fail(key, std::string("missing key '") + name + "'");
      }
      return node[name];
    };
    if (kind == "box") {
      CheckKeys(node, key, {"size"});
      shape.kind = ShapeKind::kBox;
      const YAML::Node size = required("size");
      const Vector3 v = Vector(size, key + ".size");
      for (int i = 0; i < 3; ++i) {
        if (!(v[i] > 0.0)) {
          Fail(fmt::format("{}.size[{}]", key, i), fmt::format("must be positive, got {}", v[i]));
        }
      }
      shape.size = v;
    } else if (kind == "sphere") {
      CheckKeys(node, key, {"radius"});
      shape.kind = ShapeKind::kSphere;
      shape.radius = Positive(required("radius"), key + ".radius");
    } else {
      CheckKeys(node, key, {"radius", "length"});
      shape.kind = kind == "cylinder" ? ShapeKind::kCylinder : ShapeKind::kCapsule;
      shape.radius = Positive(required("radius"), key + ".radius");
      shape.length = Positive(required("length"), key + ".length");
    }
    return shape;
  }

  PlacedShape ReadPlacedShape(const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    static constexpr const char* kKinds[] = {"box", "cylinder", "sphere", "capsule"};
    CheckKeys(node, key, {"box", "cylinder", "sphere", "capsule", "pose"});
    PlacedShape placed;
    std::string found;
    for (const char* kind : kKinds) {
      if (!node[kind]) {
        continue;
      }
      if (!found.empty()) {
        Fail(key, "holds two shapes ('" + found + "' and '" + kind + "'); give one per item");
      }
      found = kind;
      placed.shape = ReadShape(kind, node[kind], key + "." + kind);
    }
    if (found.empty()) {
      Fail(key, "needs one shape key: " + Join(kKinds));
    }
    if (node["pose"]) {
      placed.X_LS = Pose(node["pose"], key + ".pose");
    }
    return placed;
  }

  Tool Read(const YAML::Node& root) const {
    if (!root.IsDefined() || root.IsNull()) {
      Fail("", "empty tool file");
    }
    ExpectMap(root, "");
    CheckKeys(root, "", {"name", "tcp", "geometry"});
    Tool tool;
    tool.source = file_;
    tool.name = std::filesystem::path(file_).stem().string();
    if (root["name"]) {
      if (!root["name"].IsScalar() || root["name"].Scalar().empty()) {
        Fail("name", "expected a non-empty string, got " + Describe(root["name"]));
      }
      tool.name = root["name"].Scalar();
    }
    if (!root["tcp"]) {
      Fail("", "missing key 'tcp' (the tool centre point in the tip-link frame)");
    }
    tool.X_FT = Pose(root["tcp"], "tcp");
    if (const YAML::Node geometry = root["geometry"]) {
      if (!geometry.IsSequence()) {
        Fail("geometry", "expected a list, got " + Describe(geometry));
      }
      for (std::size_t i = 0; i < geometry.size(); ++i) {
        tool.geometry.push_back(ReadPlacedShape(geometry[i], fmt::format("geometry[{}]", i)));
      }
    }
    return tool;
  }

 private:
  static std::string Describe(const YAML::Node& node) {
    if (!node.IsDefined() || node.IsNull()) {
      return "nothing";
    }
    if (node.IsScalar()) {
      return "'" + node.Scalar() + "'";
    }
    if (node.IsSequence()) {
      return fmt::format("a list of {}", node.size());
    }
    return "a map";
  }

  std::string file_;
};

}  // namespace

Tool LoadToolYaml(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    throw std::runtime_error(path + ": tool file not found");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open() || std::filesystem::is_directory(path, ec)) {
    throw std::runtime_error(path + ": cannot read tool file");
  }
  std::ostringstream text;
  text << in.rdbuf();
  CheckUtf8(text.str(), path);
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(fmt::format("{}: line {}, column {}: YAML syntax error: {}", path,
                                         e.mark.line + 1, e.mark.column + 1, e.msg));
  }
  return ToolReader(path).Read(root);
}

}  // namespace roboplace
