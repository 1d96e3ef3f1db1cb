// Reading a URDF's text: our own checks of the raw XML first, so that every message names the
// element and the offending text, then urdfdom with its console messages captured.
#include <console_bridge/console.h>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <charconv>
#include <cmath>
#include <exception>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "input_checks.h"
#include "urdf_internal.h"

namespace roboplace::internal {
namespace {

// ---------------------------------------------------------------------------------------------
// Raw XML checks. urdfdom rejects some bad values with a console message that does not always
// say where they are, and accepts others silently; reading the XML ourselves first gives every
// message the element and the offending text.

class RawXmlChecker {
 public:
  explicit RawXmlChecker(const std::string& source) : source_(source) {}

  void Check(const std::string& xml) const {
    CheckUtf8(xml, source_);
    TiXmlDocument doc;
    doc.Parse(xml.c_str(), nullptr, TIXML_ENCODING_UTF8);
    if (doc.Error()) {
      throw std::runtime_error(fmt::format("{}: malformed XML at line {}, column {}: {}", source_,
                                           doc.ErrorRow(), doc.ErrorCol(), doc.ErrorDesc()));
    }
    const TiXmlElement* robot = doc.RootElement();
    if (robot == nullptr) {
      throw std::runtime_error(source_ + ": no XML element found");
    }
    if (robot->ValueStr() != "robot") {
      throw std::runtime_error(
          fmt::format("{}: root element is <{}>, expected <robot>", source_, robot->ValueStr()));
    }
    for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      if (e->ValueStr() == "joint") {
        CheckJoint(*e);
      }
      if (e->ValueStr() == "link") {
        CheckLink(*e);
      }
    }
    CheckTree(*robot);
  }

 private:
  static std::string NameOf(const TiXmlElement& e) {
    const char* name = e.Attribute("name");
    return name ? name : "(unnamed)";
  }

  // A whitespace-separated list of `count` finite numbers, as URDF writes vectors.
  void CheckNumbers(const TiXmlElement& e, const char* attribute, int count,
                    const std::string& where) const {
    const char* text = e.Attribute(attribute);
    if (text == nullptr) {
      return;
    }
    std::istringstream tokens(text);
    std::string token;
    int n = 0;
    while (tokens >> token) {
      ++n;
      const char* begin = token.data();
      const char* end = token.data() + token.size();
      if (begin != end && *begin == '+') {
        ++begin;
      }
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(begin, end, value);
      if (ec == std::errc::result_out_of_range ||
          (ec == std::errc() && ptr == end && !std::isfinite(value))) {
        throw std::runtime_error(fmt::format("{}: {} {}: not a finite number: '{}' (in \"{}\")",
                                             source_, where, attribute, token, text));
      }
      if (ec != std::errc() || ptr != end) {
        throw std::runtime_error(fmt::format("{}: {} {}: not a number: '{}' (in \"{}\")", source_,
                                             where, attribute, token, text));
      }
      if (std::abs(value) > kMaxInputMagnitude) {
        throw std::runtime_error(
            fmt::format("{}: {} {}: out of range: magnitude above {:g}, got '{}' (in \"{}\")",
                        source_, where, attribute, kMaxInputMagnitude, token, text));
      }
    }
    if (n != count) {
      throw std::runtime_error(fmt::format("{}: {} {}: expected {} number{}, got {} (\"{}\")",
                                           source_, where, attribute, count, count > 1 ? "s" : "",
                                           n, text));
    }
  }

  void CheckOrigin(const TiXmlElement& parent, const std::string& where) const {
    for (const TiXmlElement* origin = parent.FirstChildElement("origin"); origin;
         origin = origin->NextSiblingElement("origin")) {
      CheckNumbers(*origin, "xyz", 3, where + " origin");
      CheckNumbers(*origin, "rpy", 3, where + " origin");
    }
  }

  void CheckJoint(const TiXmlElement& joint) const {
    const std::string where = "joint '" + NameOf(joint) + "'";
    CheckOrigin(joint, where);
    if (const TiXmlElement* axis = joint.FirstChildElement("axis")) {
      CheckNumbers(*axis, "xyz", 3, where + " axis");
    }
    const TiXmlElement* limit = joint.FirstChildElement("limit");
    if (limit != nullptr) {
      for (const char* attribute : {"lower", "upper", "velocity", "effort"}) {
        CheckNumbers(*limit, attribute, 1, where + " limit");
      }
    }
    const char* type = joint.Attribute("type");
    if (type != nullptr && std::string(type) == "revolute" && limit == nullptr) {
      throw std::runtime_error(
          fmt::format("{}: {} is revolute but has no <limit> element; give <limit lower=\"...\" "
                      "upper=\"...\" velocity=\"...\" effort=\"...\"/> (radians, rad/s)",
                      source_, where));
    }
  }

  // Every link is the child of at most one joint and the joints form no cycle. urdfdom refuses
  // a cycle only after building it out of shared pointers, which then leak; and a link with two
  // parents turns the tree into a graph whose walks repeat links.
  void CheckTree(const TiXmlElement& robot) const {
    std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child: joint, parent
    for (const TiXmlElement* joint = robot.FirstChildElement("joint"); joint;
         joint = joint->NextSiblingElement("joint")) {
      const TiXmlElement* parent = joint->FirstChildElement("parent");
      const TiXmlElement* child = joint->FirstChildElement("child");
      const char* parent_link = parent ? parent->Attribute("link") : nullptr;
      const char* child_link = child ? child->Attribute("link") : nullptr;
      if (parent_link == nullptr || child_link == nullptr) {
        continue;  // urdfdom names the missing element.
      }
      const auto [it, inserted] =
          parent_of.emplace(child_link, std::make_pair(NameOf(*joint), std::string(parent_link)));
      if (!inserted) {
        throw std::runtime_error(fmt::format(
            "{}: link '{}' is the child of two joints ('{}' and '{}'); a URDF is a tree", source_,
            child_link, it->second.first, NameOf(*joint)));
      }
    }
    for (const auto& [start, unused] : parent_of) {
      std::vector<std::string> walked = {start};
      for (auto it = parent_of.find(start); it != parent_of.end();
           it = parent_of.find(it->second.second)) {
        walked.push_back(it->second.second);
        if (it->second.second == start) {
          throw std::runtime_error(fmt::format("{}: the joints form a cycle: {}; a URDF is a tree",
                                               source_, JoinNames(walked, " -> ")));
        }
        if (walked.size() > parent_of.size() + 1) {
          break;  // A cycle further up, reported when the walk starts on it.
        }
      }
    }
  }

  void CheckLink(const TiXmlElement& link) const {
    const std::string where = "link '" + NameOf(link) + "'";
    for (const char* part : {"visual", "collision", "inertial"}) {
      for (const TiXmlElement* e = link.FirstChildElement(part); e;
           e = e->NextSiblingElement(part)) {
        CheckOrigin(*e, where + " " + part);
      }
    }
  }

  const std::string& source_;
};

// ---------------------------------------------------------------------------------------------
// urdfdom reports parse errors through console_bridge; capture them for the exception instead
// of letting the library print (library code never prints).

class CapturingOutputHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      messages.push_back(text);
    }
  }
  std::vector<std::string> messages;
};

}  // namespace

void CheckRawUrdfXml(const std::string& xml, const std::string& source) {
  RawXmlChecker(source).Check(xml);
}

urdf::ModelInterfaceSharedPtr ParseWithUrdfdom(const std::string& xml, const std::string& source) {
  // console_bridge's handler is process-wide; serialise our use of it.
  static std::mutex mutex;
  std::lock_guard<std::mutex> lock(mutex);
  CapturingOutputHandler handler;
  const console_bridge::LogLevel previous_level = console_bridge::getLogLevel();
  if (previous_level > console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  }
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception_text;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    exception_text = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  console_bridge::setLogLevel(previous_level);
  if (model) {
    return model;
  }
  std::vector<std::string> reasons = handler.messages;
  if (!exception_text.empty()) {
    reasons.push_back(exception_text);
  }
  if (reasons.empty()) {
    reasons.push_back("no reason given");
  }
  throw std::runtime_error(source + ": not a valid URDF: " + JoinNames(reasons, "; "));
}

}  // namespace roboplace::internal
