// Fuzzes the URDF loader: any text through LoadRobotFromUrdfString either gives a validated
// six-joint Robot (with its IK model derived) or throws std::exception. The text is read as if
// it were data/robots/fuzz.urdf; collision meshes are resolved (relative paths against
// data/robots, no package path), so mesh handling is exercised too.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>

#include "roboplace/core/kinematics.h"
#include "roboplace/core/urdf_loader.h"

namespace {
const std::string kSource = std::string(ROBOPLACE_SOURCE_DIR) + "/data/robots/fuzz.urdf";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const roboplace::Robot robot = roboplace::LoadRobotFromUrdfString(xml, kSource);
    // A loaded robot must be usable: forward kinematics at the middle of the limits.
    roboplace::JointVector q;
    for (int k = 0; k < roboplace::kNumJoints; ++k) {
      q[k] = 0.5 * (robot.joint(k).limits.lower + robot.joint(k).limits.upper);
    }
    (void)roboplace::TcpPose(robot, q);
  } catch (const std::exception&) {
  }
  return 0;
}
