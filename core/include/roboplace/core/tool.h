// A tool mounted on the chain's tip link: its tool centre point (TCP) and collision geometry.
//
// The TCP frame T has its z axis along the tool's approach direction (into the patient). The
// tool is given in the tip-link frame F: X_FT places the TCP, and each shape is placed in F.
// A tool is read from a small YAML file (see docs/tool-format.md):
//
//   name: guide tube
//   tcp: {xyz: [0, 0, 0.16], rpy_deg: [0, 0, 0]}
//   geometry:
//     - {cylinder: {radius: 0.012, length: 0.16}, pose: {xyz: [0, 0, 0.08], rpy_deg: [0, 0, 0]}}
#pragma once

#include <string>
#include <vector>

#include "roboplace/core/geometry.h"
#include "roboplace/core/pose.h"

namespace roboplace {

struct Tool {
  std::string name = "none";
  Isometry3 X_FT = Isometry3::Identity();  ///< TCP in the tip-link frame.
  std::vector<PlacedShape> geometry;       ///< In the tip-link frame F.
  std::string source;                      ///< File it came from ("" when built in code).
};

/// Reads a tool YAML file. Throws std::runtime_error naming the file, key and value on bad input.
Tool LoadToolYaml(const std::string& path);

}  // namespace roboplace
