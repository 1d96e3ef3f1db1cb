// Shared helpers of the test suite: paths to data/ and to the vendor URDFs, random joint vectors,
// temporary folders and running the roboplace binary.
#pragma once

#include <random>
#include <string>

#include "roboplace/core/robot.h"

namespace roboplace::testing {

/// Absolute path of a file under the source tree, e.g. DataPath("robots/ur5.urdf").
std::string SourcePath(const std::string& relative);
std::string DataPath(const std::string& relative);
/// Folder of ../shared/vendor-urdf; "" when absent (tests then GTEST_SKIP()).
std::string VendorUrdfDir();
/// Uniform joint vector inside the robot's limits.
JointVector RandomJoints(const Robot& robot, std::mt19937& rng);
/// A fresh empty temporary folder, removed at process exit.
std::string MakeTempDir();

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};
/// Runs the roboplace binary with the given argument string (shell-quoted by the caller) and
/// optional stdin text; captures stdout and stderr.
CommandResult RunRoboplace(const std::string& args, const std::string& stdin_text = "");
/// Reads a whole file; throws when missing.
std::string ReadFile(const std::string& path);
void WriteFile(const std::string& path, const std::string& text);

}  // namespace roboplace::testing
