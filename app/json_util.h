// Small JSON helpers shared by the subcommands.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

namespace roboplace::app {

/// Row-major nested array of a matrix.
template <typename Derived>
nlohmann::json MatrixJson(const Eigen::MatrixBase<Derived>& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < M.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index c = 0; c < M.cols(); ++c) row.push_back(M(r, c));
    rows.push_back(std::move(row));
  }
  return rows;
}

/// Pretty JSON, two-space indent, as every --json output prints it.
inline std::string DumpJson(const nlohmann::json& j) { return j.dump(2); }

}  // namespace roboplace::app
