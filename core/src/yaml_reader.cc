#include "yaml_reader.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "input_checks.h"

namespace roboplace {

void YamlReader::Fail(const std::string& key, const std::string& what) const {
  throw std::runtime_error(source_ + ": " + (key.empty() ? "" : key + ": ") + what);
}

void YamlReader::ExpectMap(const YAML::Node& node, const std::string& key) const {
  if (!node.IsMap()) Fail(key, "expected a map of keys, got " + Describe(node));
}

void YamlReader::ExpectList(const YAML::Node& node, const std::string& key) const {
  if (!node.IsSequence()) Fail(key, "expected a list, got " + Describe(node));
}

void YamlReader::CheckKeys(const YAML::Node& node, const std::string& key,
                           std::initializer_list<const char*> allowed) const {
  std::set<std::string> seen;
  for (const auto& entry : node) {
    const std::string name = entry.first.Scalar();
    bool known = false;
    for (const char* a : allowed) known = known || name == a;
    if (!known) {
      Fail(key.empty() ? name : key + "." + name,
           "unknown key '" + name + "' (expected one of " + JoinWords(allowed) + ")");
    }
    if (!seen.insert(name).second) Fail(key, "duplicate key '" + name + "'");
  }
}

YAML::Node YamlReader::Required(const YAML::Node& node, const std::string& key,
                                const char* name) const {
  if (!node[name]) Fail(key, std::string("missing key '") + name + "'");
  return node[name];
}

double YamlReader::Number(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar()) Fail(key, "expected a number, got " + Describe(node));
  double value = 0.0;
  if (!YAML::convert<double>::decode(node, value)) {
    Fail(key, "not a number: '" + node.Scalar() + "'");
  }
  if (!std::isfinite(value)) Fail(key, "not a finite number: '" + node.Scalar() + "'");
  if (std::abs(value) > kMaxInputMagnitude) {
    Fail(key, fmt::format("out of range: magnitude above {:g}, got '{}'", kMaxInputMagnitude,
                          node.Scalar()));
  }
  return value;
}

double YamlReader::NonNegative(const YAML::Node& node, const std::string& key) const {
  const double value = Number(node, key);
  if (value < 0.0) Fail(key, "must not be negative, got " + node.Scalar());
  return value;
}

double YamlReader::Positive(const YAML::Node& node, const std::string& key) const {
  const double value = Number(node, key);
  if (!(value > 0.0)) Fail(key, "must be positive, got " + node.Scalar());
  return value;
}

long long YamlReader::Integer(const YAML::Node& node, const std::string& key, long long min_value,
                              long long max_value) const {
  if (!node.IsScalar()) Fail(key, "expected an integer, got " + Describe(node));
  long long value = 0;
  if (!YAML::convert<long long>::decode(node, value)) {
    Fail(key, "not an integer: '" + node.Scalar() + "'");
  }
  if (value < min_value || value > max_value) {
    Fail(key, fmt::format("must be in [{}, {}], got {}", min_value, max_value, node.Scalar()));
  }
  return value;
}

std::string YamlReader::String(const YAML::Node& node, const std::string& key) const {
  if (!node.IsScalar() || node.Scalar().empty()) {
    Fail(key, "expected a non-empty string, got " + Describe(node));
  }
  return node.Scalar();
}

Vector3 YamlReader::Vector(const YAML::Node& node, const std::string& key, bool positive) const {
  if (!node.IsSequence() || node.size() != 3) {
    Fail(key, "expected a list of 3 numbers, got " + Describe(node));
  }
  Vector3 v;
  for (int i = 0; i < 3; ++i) {
    const std::string element = fmt::format("{}[{}]", key, i);
    v[i] = positive ? Positive(node[i], element) : Number(node[i], element);
  }
  return v;
}

std::pair<double, double> YamlReader::Range(const YAML::Node& node, const std::string& key) const {
  if (!node.IsSequence() || node.size() != 2) {
    Fail(key, "expected [min, max], got " + Describe(node));
  }
  const double lo = Number(node[0], key + "[0]"), hi = Number(node[1], key + "[1]");
  if (!(lo < hi)) Fail(key, fmt::format("min must be below max, got [{}, {}]", lo, hi));
  return {lo, hi};
}

Isometry3 YamlReader::Pose(const YAML::Node& node, const std::string& key) const {
  ExpectMap(node, key);
  CheckKeys(node, key, {"xyz", "rpy_deg"});
  const Vector3 xyz = node["xyz"] ? Vector(node["xyz"], key + ".xyz") : Vector3::Zero();
  const Vector3 rpy_deg =
      node["rpy_deg"] ? Vector(node["rpy_deg"], key + ".rpy_deg") : Vector3::Zero();
  return MakePose(xyz, rpy_deg * (kPi / 180.0));
}

Shape YamlReader::PrimitiveShape(const std::string& kind, const YAML::Node& node,
                                 const std::string& key) const {
  ExpectMap(node, key);
  Shape shape;
  if (kind == "box") {
    CheckKeys(node, key, {"size"});
    shape.kind = ShapeKind::kBox;
    shape.size = Vector(Required(node, key, "size"), key + ".size", true);
  } else if (kind == "sphere") {
    CheckKeys(node, key, {"radius"});
    shape.kind = ShapeKind::kSphere;
    shape.radius = Positive(Required(node, key, "radius"), key + ".radius");
  } else if (kind == "cylinder" || kind == "capsule") {
    CheckKeys(node, key, {"radius", "length"});
    shape.kind = kind == "cylinder" ? ShapeKind::kCylinder : ShapeKind::kCapsule;
    shape.radius = Positive(Required(node, key, "radius"), key + ".radius");
    shape.length = Positive(Required(node, key, "length"), key + ".length");
  } else {
    Fail(key, "not a primitive shape: '" + kind +
                  "' (expected one of box, sphere, cylinder, "
                  "capsule)");
  }
  return shape;
}

std::string YamlReader::Describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  if (node.IsSequence()) return fmt::format("a list of {}", node.size());
  return "a map";
}

std::string YamlReader::JoinWords(std::initializer_list<const char*> words) {
  std::string text;
  for (const char* word : words) text += (text.empty() ? "" : ", ") + std::string(word);
  return text;
}

}  // namespace roboplace
