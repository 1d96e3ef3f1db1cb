// The helpers the URDF loader's parts share.
#include <urdf_model/pose.h>

#include <string>
#include <vector>

#include "urdf_internal.h"

namespace roboplace::internal {

std::string JoinNames(const std::vector<std::string>& names, const char* separator) {
  std::string text;
  for (const std::string& name : names) {
    text += (text.empty() ? "" : separator) + name;
  }
  return text;
}

Isometry3 ToIsometry(const urdf::Pose& pose) {
  Isometry3 X = Isometry3::Identity();
  X.linear() =
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
          .toRotationMatrix();
  X.translation() = Vector3(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

}  // namespace roboplace::internal
