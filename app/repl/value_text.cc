// How the REPL writes values (fixed digits, poses, bounds, postures, retypable words) and reads
// lists of numbers.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <string>
#include <vector>

#include "repl/session.h"

namespace roboplace::app {

std::string Fixed(double value, int digits) {
  std::string text = fmt::format("{:.{}f}", value, digits);
  if (text[0] == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string Vec3(const Vector3& v, int digits) {
  return "[" + Fixed(v.x(), digits) + ", " + Fixed(v.y(), digits) + ", " + Fixed(v.z(), digits) +
         "]";
}

std::string Join(const std::vector<std::string>& words, const std::string& separator) {
  return fmt::format("{}", fmt::join(words, separator));
}

std::string PoseText(const Isometry3& X) {
  const Vector3 rpy = RpyFromRotation(X.linear()) * (180.0 / kPi);
  return fmt::format("xyz {} m, rpy {} deg", Vec3(X.translation()), Vec3(rpy, 2));
}

std::string BoundsText(const planner::Bounds& b) {
  return fmt::format("x [{:.3f}, {:.3f}] m, y [{:.3f}, {:.3f}] m", b.x_min, b.x_max, b.y_min,
                     b.y_max);
}

std::string PostureText(const planner::PostureChoice& posture) {
  return posture.automatic ? "auto" : ToString(posture.branch);
}

std::string QuoteWord(const std::string& word) {
  if (!word.empty() && word.find_first_of(" \t'\"\\#") == std::string::npos) return word;
  std::string quoted = "'";
  for (char c : word) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

std::vector<double> Numbers(const std::vector<std::string>& words, const std::string& what,
                            const std::vector<std::string>& names) {
  const std::vector<std::string> parts = SplitNumberWords(words);
  if (parts.size() != names.size()) {
    throw BadInput(fmt::format("{}: expected {} numbers ({}), got {}", what, names.size(),
                               Join(names), parts.size()));
  }
  std::vector<double> values;
  for (size_t i = 0; i < parts.size(); ++i) {
    values.push_back(ParseFiniteNumber(parts[i], what + ": " + names[i]));
  }
  return values;
}

}  // namespace roboplace::app
