// Fuzzes the scene reader: any text through LoadSceneFromString either loads a scene that
// ValidateScene accepts or throws std::exception; a scene that loads writes back (SceneToYaml)
// to YAML that loads again. The text is read as if it were data/scenes/fuzz.yaml, so seeds that
// name ../robots/... and ../tools/... load the shipped robots.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <string>

#include "roboplace/planner/scene.h"

namespace {
const std::string kSource = std::string(ROBOPLACE_SOURCE_DIR) + "/data/scenes/fuzz.yaml";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  roboplace::planner::Scene scene;
  try {
    scene = roboplace::planner::LoadSceneFromString(text, kSource);
  } catch (const std::exception&) {
    return 0;  // Rejected with a message: the expected outcome for almost every input.
  }
  const std::string written = roboplace::planner::SceneToYaml(scene, kSource);
  try {
    roboplace::planner::LoadSceneFromString(written, kSource);
  } catch (const std::exception&) {
    std::abort();  // A valid scene must survive its own round trip.
  }
  return 0;
}
