// Helpers of the sweep and study tables (internal): CSV fields and columns, JSON numbers and
// keys, row ids, and the comparisons that resume and merge use.
#pragma once

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "roboplace/planner/sweep.h"

namespace roboplace::planner::tables {

using nlohmann::json;

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Column lookup for the readers, with messages naming the line and the column.
class CsvReader {
 public:
  CsvReader(const CsvTable& table, std::string source) : table_(table), source_(std::move(source)) {
    for (std::size_t i = 0; i < table.header.size(); ++i) index_[table.header[i]] = i;
  }
  bool Has(const std::string& column) const { return index_.count(column) > 0; }
  std::size_t Column(const std::string& column) const {
    const auto it = index_.find(column);
    if (it == index_.end()) {
      throw std::runtime_error(fmt::format("{}: missing column '{}'", source_, column));
    }
    return it->second;
  }
  const std::string& Text(std::size_t row, const std::string& column) const {
    return table_.rows[row][Column(column)];
  }
  std::string Where(std::size_t row, const std::string& column) const {
    return fmt::format("{}: line {}: column {}", source_, row + 2, column);
  }
  double Number(std::size_t row, const std::string& column) const {
    return ParseNumber(Text(row, column), Where(row, column));
  }
  int Integer(std::size_t row, const std::string& column) const {
    const std::string& text = Text(row, column);
    int value = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
    if (ec != std::errc() || end != text.data() + text.size() || value < 0) {
      throw std::runtime_error(
          fmt::format("{}: expected a non-negative integer, got '{}'", Where(row, column), text));
    }
    return value;
  }
  bool Bool(std::size_t row, const std::string& column) const {
    const std::string& text = Text(row, column);
    if (text == "true") return true;
    if (text == "false") return false;
    throw std::runtime_error(
        fmt::format("{}: expected true or false, got '{}'", Where(row, column), text));
  }
  std::size_t size() const { return table_.rows.size(); }

 private:
  const CsvTable& table_;
  std::string source_;
  std::map<std::string, std::size_t> index_;
};

bool SameDouble(double a, double b);

bool SameVector(const std::vector<double>& a, const std::vector<double>& b);

std::string Quote(const std::string& field);

std::string RobotColumn(const char* what, int r);

std::string RollColumn(const SweepLayout& layout, int r, int t);

int CountColumns(const CsvReader& reader, const std::function<std::string(int)>& name);

json NumberJson(double value);

json VectorJson(const std::vector<double>& values);

double JsonNumber(const json& j, const std::string& where);

const json& JsonKey(const json& object, const char* key, const std::string& where);

std::vector<double> JsonVector(const json& j, const std::string& where);

bool EndsWith(const std::string& text, const std::string& suffix);

// An object without its timing keys, for comparisons.
json WithoutTiming(const json& object);

int JsonRowId(const json& row, const std::string& where);

int CsvRowId(const CsvTable& table, std::size_t row, const std::string& source);

void FillMissing(int expected, const std::set<int>& ids, MergeSummary* summary);

}  // namespace roboplace::planner::tables
