// Reading values out of a YAML document, for the loaders of the project's YAML files (tools,
// scenes): one set of rules and messages for all of them. Every failure throws
// std::runtime_error "SOURCE: KEY.PATH: problem" ("SOURCE: problem" at the top level), naming
// the offending value as written: "scene.yaml: weights.k1: not a finite number: '.inf'".
#pragma once

#include <initializer_list>
#include <string>
#include <utility>

#include "roboplace/core/geometry.h"
#include "roboplace/core/pose.h"

namespace YAML {
class Node;
}

namespace roboplace {

class YamlReader {
 public:
  /// `source`: how messages name the document (its path, usually).
  explicit YamlReader(std::string source) : source_(std::move(source)) {}

  const std::string& source() const { return source_; }

  [[noreturn]] void Fail(const std::string& key, const std::string& what) const;

  void ExpectMap(const YAML::Node& node, const std::string& key) const;
  void ExpectList(const YAML::Node& node, const std::string& key) const;
  /// Every key of the map `node` is one of `allowed`, and none appears twice.
  void CheckKeys(const YAML::Node& node, const std::string& key,
                 std::initializer_list<const char*> allowed) const;
  /// node[name], which must be there ("KEY: missing key 'NAME'").
  YAML::Node Required(const YAML::Node& node, const std::string& key, const char* name) const;

  /// A finite number within kMaxInputMagnitude (input_checks.h).
  double Number(const YAML::Node& node, const std::string& key) const;
  double NonNegative(const YAML::Node& node, const std::string& key) const;
  double Positive(const YAML::Node& node, const std::string& key) const;
  long long Integer(const YAML::Node& node, const std::string& key, long long min_value,
                    long long max_value) const;
  std::string String(const YAML::Node& node, const std::string& key) const;  ///< Not empty.
  /// [x, y, z]; with `positive`, every component above zero (sizes, scales).
  Vector3 Vector(const YAML::Node& node, const std::string& key, bool positive = false) const;
  /// [min, max] with min < max.
  std::pair<double, double> Range(const YAML::Node& node, const std::string& key) const;
  /// {xyz: [3] metres, rpy_deg: [3] degrees}, both optional (zero); rpy as in URDF.
  Isometry3 Pose(const YAML::Node& node, const std::string& key) const;
  /// A primitive shape of kind "box" {size}, "sphere" {radius}, "cylinder" or "capsule"
  /// {radius, length}; metres.
  Shape PrimitiveShape(const std::string& kind, const YAML::Node& node,
                       const std::string& key) const;

  /// "nothing", "'scalar'", "a list of N" or "a map": what a message says was found.
  static std::string Describe(const YAML::Node& node);
  static std::string JoinWords(std::initializer_list<const char*> words);

 private:
  std::string source_;
};

}  // namespace roboplace
