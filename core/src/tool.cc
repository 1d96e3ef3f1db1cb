#include "roboplace/core/tool.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "input_checks.h"
#include "yaml_reader.h"

namespace roboplace {
namespace {

// Reads one tool file; every message starts with the file and the key path of the offending
// value ("tool.yaml: geometry[2].cylinder.radius: must be positive, got -0.01").
class ToolReader : public YamlReader {
 public:
  using YamlReader::YamlReader;

  PlacedShape ReadPlacedShape(const YAML::Node& node, const std::string& key) const {
    ExpectMap(node, key);
    CheckKeys(node, key, {"box", "cylinder", "sphere", "capsule", "pose"});
    static constexpr const char* kKinds[] = {"box", "cylinder", "sphere", "capsule"};
    PlacedShape placed;
    std::string found;
    for (const char* kind : kKinds) {
      if (!node[kind]) continue;
      if (!found.empty()) {
        Fail(key, "holds two shapes ('" + found + "' and '" + kind + "'); give one per item");
      }
      found = kind;
      placed.shape = PrimitiveShape(kind, node[kind], key + "." + kind);
    }
    if (found.empty()) Fail(key, "needs one shape key: box, cylinder, sphere, capsule");
    if (node["pose"]) placed.X_LS = Pose(node["pose"], key + ".pose");
    return placed;
  }

  Tool Read(const YAML::Node& root) const {
    if (!root.IsDefined() || root.IsNull()) Fail("", "empty tool file");
    ExpectMap(root, "");
    CheckKeys(root, "", {"name", "tcp", "geometry"});
    Tool tool;
    tool.source = source();
    tool.name = std::filesystem::path(source()).stem().string();
    if (root["name"]) tool.name = String(root["name"], "name");
    if (!root["tcp"]) Fail("", "missing key 'tcp' (the tool centre point in the tip-link frame)");
    tool.X_FT = Pose(root["tcp"], "tcp");
    if (const YAML::Node geometry = root["geometry"]) {
      ExpectList(geometry, "geometry");
      for (std::size_t i = 0; i < geometry.size(); ++i) {
        tool.geometry.push_back(ReadPlacedShape(geometry[i], fmt::format("geometry[{}]", i)));
      }
    }
    return tool;
  }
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
