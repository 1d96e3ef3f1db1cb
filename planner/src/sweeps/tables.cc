#include "sweeps/tables.h"

#include <fmt/format.h>

namespace roboplace::planner::tables {

bool SameDouble(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

bool SameVector(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!SameDouble(a[i], b[i])) return false;
  }
  return true;
}

std::string Quote(const std::string& field) {
  if (field.find_first_of(",\"\n\r") == std::string::npos) return field;
  std::string quoted = "\"";
  for (char ch : field) {
    if (ch == '"') quoted += '"';
    quoted += ch;
  }
  return quoted + "\"";
}

std::string RobotColumn(const char* what, int r) { return fmt::format("{}_r{}", what, r + 1); }
std::string RollColumn(const SweepLayout& layout, int r, int t) {
  return layout.rolls == 1 ? fmt::format("roll_r{}_deg", r + 1)
                           : fmt::format("roll_r{}_t{}_deg", r + 1, t + 1);
}

int CountColumns(const CsvReader& reader, const std::function<std::string(int)>& name) {
  int n = 0;
  while (reader.Has(name(n))) ++n;
  return n;
}

// ---- JSON ------------------------------------------------------------------------------------

json NumberJson(double value) { return std::isnan(value) ? json(nullptr) : json(value); }

json VectorJson(const std::vector<double>& values) {
  json array = json::array();
  for (double v : values) array.push_back(NumberJson(v));
  return array;
}

double JsonNumber(const json& j, const std::string& where) {
  if (j.is_null()) return kNaN;
  if (!j.is_number()) {
    throw std::runtime_error(fmt::format("{}: expected a number, got {}", where, j.dump()));
  }
  return j.get<double>();
}

const json& JsonKey(const json& object, const char* key, const std::string& where) {
  if (!object.is_object() || !object.contains(key)) {
    throw std::runtime_error(fmt::format("{}: missing key '{}'", where, key));
  }
  return object[key];
}

std::vector<double> JsonVector(const json& j, const std::string& where) {
  if (!j.is_array()) throw std::runtime_error(fmt::format("{}: expected an array", where));
  std::vector<double> values;
  for (std::size_t i = 0; i < j.size(); ++i) {
    values.push_back(JsonNumber(j[i], fmt::format("{}[{}]", where, i)));
  }
  return values;
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// An object without its timing keys, for comparisons.
json WithoutTiming(const json& object) {
  json copy = object;
  if (!copy.is_object()) return copy;
  for (auto it = copy.begin(); it != copy.end();) {
    if (IsTimingColumn(it.key())) {
      it = copy.erase(it);
    } else {
      ++it;
    }
  }
  return copy;
}

int JsonRowId(const json& row, const std::string& where) {
  const json& id = JsonKey(row, "id", where);
  if (!id.is_number_integer() || id.get<long long>() < 0 ||
      id.get<long long>() > std::numeric_limits<int>::max()) {
    throw std::runtime_error(
        fmt::format("{}: id must be a non-negative integer, got {}", where, id.dump()));
  }
  return id.get<int>();
}

int CsvRowId(const CsvTable& table, std::size_t row, const std::string& source) {
  const std::string& text = table.rows[row][0];
  int value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || value < 0) {
    throw std::runtime_error(fmt::format("{}: line {}: id must be a non-negative integer, got '{}'",
                                         source, row + 2, text));
  }
  return value;
}

void FillMissing(int expected, const std::set<int>& ids, MergeSummary* summary) {
  const int end = expected > 0 ? expected : (ids.empty() ? 0 : *ids.rbegin() + 1);
  for (int id = 0; id < end; ++id) {
    if (!ids.count(id)) summary->missing.push_back(id);
  }
}

}  // namespace roboplace::planner::tables
