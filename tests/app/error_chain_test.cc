// The CLI's error output: the message, then each nested cause once, a cause that the message
// already quotes not repeated.
#include <gtest/gtest.h>

#include <sstream>
#include <stdexcept>
#include <string>

#include "cli.h"

namespace roboplace::app {
namespace {

std::string Printed(const std::exception_ptr& error) {
  std::ostringstream err;
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    PrintErrorChain(err, e);
  }
  return err.str();
}

// Throws `outer` with `inner` nested in it (std::throw_with_nested), as a pointer.
std::exception_ptr Nested(const std::string& outer, const std::exception_ptr& inner) {
  try {
    try {
      std::rethrow_exception(inner);
    } catch (...) {
      std::throw_with_nested(std::runtime_error(outer));
    }
  } catch (...) {
    return std::current_exception();
  }
  return nullptr;
}

TEST(PrintErrorChain, PrintsEachCauseOnceOnItsOwnLine) {
  const std::exception_ptr file = std::make_exception_ptr(std::runtime_error("robot.urdf: no"));
  const std::exception_ptr scene = Nested("scene.yaml: robots[0]: cannot load", file);
  EXPECT_EQ(Printed(scene),
            "roboplace: error: scene.yaml: robots[0]: cannot load\n"
            "  caused by: robot.urdf: no\n");
  EXPECT_EQ(Printed(Nested("plan failed", scene)),
            "roboplace: error: plan failed\n"
            "  caused by: scene.yaml: robots[0]: cannot load\n"
            "  caused by: robot.urdf: no\n");
}

TEST(PrintErrorChain, DoesNotRepeatACauseTheMessageQuotes) {
  const std::exception_ptr file = std::make_exception_ptr(std::runtime_error("robot.urdf: no"));
  const std::exception_ptr quoted = Nested("scene.yaml: cannot load: robot.urdf: no", file);
  EXPECT_EQ(Printed(quoted), "roboplace: error: scene.yaml: cannot load: robot.urdf: no\n");
  EXPECT_EQ(Printed(std::make_exception_ptr(std::runtime_error("plain"))),
            "roboplace: error: plain\n");
}

}  // namespace
}  // namespace roboplace::app
