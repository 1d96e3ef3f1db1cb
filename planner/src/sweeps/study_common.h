// What the studies share (internal): timing, the samples' generator, JSON fields of their rows,
// means, and a trajectory's condition number.
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>

#include "parallel.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/study.h"
#include "roboplace/planner/verify.h"

namespace roboplace::planner::studies {

using nlohmann::json;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

inline double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

inline bool SameDouble(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

inline bool SameVector(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!SameDouble(a[i], b[i])) return false;
  }
  return true;
}

// splitmix64 step: decorrelates (seed, id) into a generator state.
inline std::uint64_t SplitMix(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// Uniform in [lo, hi] from 53 random bits: the same numbers on every platform (the standard
// distributions are implementation-defined).
inline double Uniform(std::uint64_t* state, double lo, double hi) {
  const double u = static_cast<double>(SplitMix(state) >> 11) * 0x1.0p-53;
  return lo + u * (hi - lo);
}

inline std::string RobotColumn(const char* what, int r) {
  return fmt::format("{}_r{}", what, r + 1);
}

inline json NumberJson(double value) { return std::isnan(value) ? json(nullptr) : json(value); }

inline double JsonNumber(const json& row, const char* key, const std::string& where) {
  if (!row.contains(key)) throw std::runtime_error(fmt::format("{}: missing key '{}'", where, key));
  const json& j = row[key];
  if (j.is_null()) return kNaN;
  if (!j.is_number()) {
    throw std::runtime_error(fmt::format("{}.{}: expected a number, got {}", where, key, j.dump()));
  }
  return j.get<double>();
}

inline int JsonInt(const json& row, const char* key, const std::string& where) {
  if (!row.contains(key) || !row[key].is_number_integer()) {
    throw std::runtime_error(fmt::format("{}: {}: expected an integer", where, key));
  }
  return row[key].get<int>();
}

inline std::vector<double> JsonVector(const json& row, const char* key, const std::string& where) {
  if (!row.contains(key) || !row[key].is_array()) {
    throw std::runtime_error(fmt::format("{}: {}: expected an array", where, key));
  }
  std::vector<double> values;
  for (const json& v : row[key]) values.push_back(v.is_null() ? kNaN : v.get<double>());
  return values;
}

inline json VectorJson(const std::vector<double>& values) {
  json array = json::array();
  for (double v : values) array.push_back(NumberJson(v));
  return array;
}

inline double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

inline double PercentChange(double from, double to) { return (to - from) / from * 100.0; }

// Mean condition number of robot r over its poses on one trajectory record.
inline double TrajectoryConditionNumber(const TrajectoryRecord& record, int r) {
  double sum = 0.0;
  int count = 0;
  for (const PoseRecord& pose : record.poses) {
    if (pose.robot != r || !pose.reachable) continue;
    sum += pose.condition_number;
    ++count;
  }
  return count > 0 ? sum / count : kNaN;
}

// One worker's scratch for studies: a collision world of the scene when nothing moves with the
// patient (else each sample builds its own).
struct StudyWorker {
  std::unique_ptr<CollisionWorld> world;
};

}  // namespace roboplace::planner::studies
