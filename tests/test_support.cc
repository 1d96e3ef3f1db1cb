#include "test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace roboplace::testing {
namespace fs = std::filesystem;

std::string SourcePath(const std::string& relative) {
  return (fs::path(ROBOPLACE_SOURCE_DIR) / relative).string();
}

std::string DataPath(const std::string& relative) { return SourcePath("data/" + relative); }

std::string VendorUrdfDir() {
  const fs::path dir = fs::weakly_canonical(fs::path(ROBOPLACE_VENDOR_URDF_DIR));
  return fs::is_directory(dir) ? dir.string() : std::string();
}

JointVector RandomJoints(const Robot& robot, std::mt19937& rng) {
  JointVector q;
  for (int k = 0; k < kNumJoints; ++k) {
    std::uniform_real_distribution<double> u(robot.joint(k).limits.lower,
                                             robot.joint(k).limits.upper);
    q[k] = u(rng);
  }
  return q;
}

namespace {
// One static owns both the list and its clean-up, so the list cannot be destroyed first.
struct TempDirRegistry {
  std::vector<std::string> dirs;
  ~TempDirRegistry() {
    for (const auto& d : dirs) {
      std::error_code ec;
      fs::remove_all(d, ec);
    }
  }
};
std::vector<std::string>& TempDirs() {
  static TempDirRegistry registry;
  return registry.dirs;
}
}  // namespace

std::string MakeTempDir() {
  std::string pattern = (fs::temp_directory_path() / "roboplace-test-XXXXXX").string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (mkdtemp(buffer.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
  TempDirs().emplace_back(buffer.data());
  return buffer.data();
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

CommandResult RunRoboplace(const std::string& args, const std::string& stdin_text) {
  const std::string dir = MakeTempDir();
  const std::string in_path = dir + "/stdin", out_path = dir + "/stdout", err_path = dir + "/stderr";
  WriteFile(in_path, stdin_text);
  const std::string command = std::string("'") + ROBOPLACE_BINARY + "' " + args + " <'" + in_path +
                              "' >'" + out_path + "' 2>'" + err_path + "'";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  result.out = ReadFile(out_path);
  result.err = ReadFile(err_path);
  return result;
}

}  // namespace roboplace::testing
