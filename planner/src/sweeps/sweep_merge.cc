// Resuming a sweep from its output file, and merging shard outputs.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "parallel.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/sweep.h"
#include "roboplace/planner/verify.h"
#include "sweeps/tables.h"

namespace roboplace::planner {

using nlohmann::json;
using namespace tables;  // NOLINT(google-build-using-namespace): this module's own helpers.

// ---- Resume and merge ------------------------------------------------------------------------

std::vector<SweepRow> RowsToResume(const SweepGrid& grid, const std::vector<SweepRow>& existing,
                                   const std::string& source) {
  std::map<int, SweepRow> kept;
  for (const SweepRow& row : existing) {
    const auto k_text = [](double a, double b, double c) {
      return fmt::format("({}, {}, {})", FormatNumber(a), FormatNumber(b), FormatNumber(c));
    };
    if (row.id < 0 || row.id >= static_cast<int>(grid.points.size())) {
      throw std::runtime_error(fmt::format(
          "{}: row id {} is not a point of this grid ({} points): written by a different sweep; "
          "choose another output file or remove it",
          source, row.id, grid.points.size()));
    }
    const SweepPoint& p = grid.points[row.id];
    if (row.k1 != p.k1() || row.k2 != p.k2() || row.k3 != p.k3()) {
      throw std::runtime_error(fmt::format(
          "{}: row id {} has k = {}, the grid has {}: written by a different sweep; choose "
          "another output file or remove it",
          source, row.id, k_text(row.k1, row.k2, row.k3), k_text(p.k1(), p.k2(), p.k3())));
    }
    kept.emplace(row.id, row);
  }
  std::vector<SweepRow> rows;
  rows.reserve(kept.size());
  for (auto& [id, row] : kept) rows.push_back(std::move(row));
  return rows;
}

std::vector<SweepPoint> PendingPoints(const std::vector<SweepPoint>& points,
                                      const std::vector<SweepRow>& done) {
  std::set<int> ids;
  for (const SweepRow& row : done) ids.insert(row.id);
  std::vector<SweepPoint> pending;
  for (const SweepPoint& p : points) {
    if (!ids.count(p.id)) pending.push_back(p);
  }
  return pending;
}

bool IsTimingColumn(const std::string& name) { return EndsWith(name, "seconds"); }

CsvTable MergeCsvTables(const std::vector<std::pair<std::string, CsvTable>>& inputs, int expected,
                        MergeSummary* summary) {
  if (inputs.empty()) throw std::invalid_argument("merge: no input files");
  const auto& [first_source, first] = inputs.front();
  if (first.header.empty() || first.header[0] != "id") {
    throw std::runtime_error(fmt::format("{}: the first column must be 'id'", first_source));
  }
  MergeSummary local;
  local.files = static_cast<int>(inputs.size());
  std::map<int, std::pair<const std::vector<std::string>*, std::string>> by_id;
  for (const auto& [source, table] : inputs) {
    if (table.header != first.header) {
      throw std::runtime_error(fmt::format(
          "{}: columns differ from {} (different scenes or programs?)", source, first_source));
    }
    for (std::size_t i = 0; i < table.rows.size(); ++i) {
      const int id = CsvRowId(table, i, source);
      const auto [it, inserted] = by_id.emplace(id, std::make_pair(&table.rows[i], source));
      if (inserted) continue;
      const std::vector<std::string>& seen = *it->second.first;
      for (std::size_t c = 0; c < first.header.size(); ++c) {
        if (IsTimingColumn(first.header[c]) || seen[c] == table.rows[i][c]) continue;
        throw std::runtime_error(
            fmt::format("row id {} differs between {} and {} in column {}: '{}' vs '{}'", id,
                        it->second.second, source, first.header[c], seen[c], table.rows[i][c]));
      }
      ++local.duplicates;
    }
  }
  CsvTable merged;
  merged.header = first.header;
  std::set<int> ids;
  for (const auto& [id, entry] : by_id) {
    merged.rows.push_back(*entry.first);
    ids.insert(id);
  }
  local.rows = static_cast<int>(merged.rows.size());
  FillMissing(expected, ids, &local);
  if (summary != nullptr) *summary = local;
  return merged;
}

json MergeJsonTables(const std::vector<std::pair<std::string, json>>& inputs, int expected,
                     MergeSummary* summary) {
  if (inputs.empty()) throw std::invalid_argument("merge: no input files");
  const auto& [first_source, first] = inputs.front();
  const auto meta_of = [](const std::string& source, const json& j) {
    if (!j.is_object() || !j.contains("rows") || !j["rows"].is_array()) {
      throw std::runtime_error(fmt::format("{}: expected an object with a \"rows\" array", source));
    }
    json meta = j;
    meta.erase("rows");
    return meta;
  };
  const json first_meta = meta_of(first_source, first);
  MergeSummary local;
  local.files = static_cast<int>(inputs.size());
  std::map<int, std::pair<const json*, std::string>> by_id;
  for (const auto& [source, j] : inputs) {
    if (meta_of(source, j) != first_meta) {
      throw std::runtime_error(
          fmt::format("{}: header keys differ from {} (different scene, grid or study options)",
                      source, first_source));
    }
    const json& rows = j["rows"];
    for (std::size_t i = 0; i < rows.size(); ++i) {
      const int id = JsonRowId(rows[i], fmt::format("{}: rows[{}]", source, i));
      const auto [it, inserted] = by_id.emplace(id, std::make_pair(&rows[i], source));
      if (inserted) continue;
      if (WithoutTiming(*it->second.first) != WithoutTiming(rows[i])) {
        throw std::runtime_error(
            fmt::format("row id {} differs between {} and {}", id, it->second.second, source));
      }
      ++local.duplicates;
    }
  }
  json merged = first_meta;
  json rows = json::array();
  std::set<int> ids;
  for (const auto& [id, entry] : by_id) {
    rows.push_back(*entry.first);
    ids.insert(id);
  }
  merged["rows"] = std::move(rows);
  local.rows = static_cast<int>(ids.size());
  if (expected <= 0) {
    if (first_meta.contains("grid") && first_meta["grid"].is_object()) {
      expected = first_meta["grid"].value("points", 0);
    } else if (first_meta.contains("samples") && first_meta["samples"].is_number_integer()) {
      expected = first_meta["samples"].get<int>();
    }
  }
  FillMissing(expected, ids, &local);
  if (summary != nullptr) *summary = local;
  return merged;
}

std::string CompareCsvTables(const CsvTable& a, const CsvTable& b) {
  if (a.header != b.header) return "the columns differ";
  if (a.rows.size() != b.rows.size()) {
    return fmt::format("{} rows vs {} rows", a.rows.size(), b.rows.size());
  }
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    for (std::size_t c = 0; c < a.header.size(); ++c) {
      if (IsTimingColumn(a.header[c]) || a.rows[i][c] == b.rows[i][c]) continue;
      return fmt::format("row {} (id {}), column {}: '{}' vs '{}'", i + 1, a.rows[i][0],
                         a.header[c], a.rows[i][c], b.rows[i][c]);
    }
  }
  return "";
}

std::string CompareJsonTables(const json& a, const json& b) {
  json meta_a = a, meta_b = b;
  meta_a.erase("rows");
  meta_b.erase("rows");
  if (meta_a != meta_b) return "the header keys differ";
  const json& rows_a = a.at("rows");
  const json& rows_b = b.at("rows");
  if (rows_a.size() != rows_b.size()) {
    return fmt::format("{} rows vs {} rows", rows_a.size(), rows_b.size());
  }
  for (std::size_t i = 0; i < rows_a.size(); ++i) {
    const json ra = WithoutTiming(rows_a[i]);
    const json rb = WithoutTiming(rows_b[i]);
    if (ra == rb) continue;
    for (auto it = ra.begin(); it != ra.end(); ++it) {
      if (!rb.contains(it.key()) || rb[it.key()] != it.value()) {
        return fmt::format("row {} (id {}), key {}: {} vs {}", i + 1, ra.value("id", -1), it.key(),
                           it.value().dump(),
                           rb.contains(it.key()) ? rb[it.key()].dump() : "absent");
      }
    }
    return fmt::format("row {}: keys differ", i + 1);
  }
  return "";
}

}  // namespace roboplace::planner
