// Sweep tables as CSV and JSON: layout, writers, readers.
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

SweepLayout SweepLayoutOf(const Scene& scene) {
  SweepLayout layout;
  layout.robots = static_cast<int>(scene.robots.size());
  layout.rolls = scene.options.roll == RollMode::kPerTrajectory
                     ? static_cast<int>(scene.trajectories.size())
                     : 1;
  return layout;
}

// ---- Files -----------------------------------------------------------------------------------

CsvTable ParseCsv(const std::string& text, const std::string& source) {
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false;
  bool field_started = false;
  int line = 1;
  int record_line = 1;
  const auto end_field = [&] {
    record.push_back(std::move(field));
    field.clear();
    field_started = false;
  };
  const auto end_record = [&] {
    end_field();
    records.push_back(std::move(record));
    record.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char ch = text[i];
    if (quoted) {
      if (ch == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (ch == '\n') ++line;
        field += ch;
      }
      continue;
    }
    if (ch == '"' && !field_started && field.empty()) {
      quoted = true;
      field_started = true;
    } else if (ch == ',') {
      end_field();
    } else if (ch == '\n' || ch == '\r') {
      if (ch == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_record();
      ++line;
      record_line = line;
    } else {
      field += ch;
      field_started = true;
    }
  }
  if (quoted) {
    throw std::runtime_error(
        fmt::format("{}: line {}: unterminated quoted field", source, record_line));
  }
  if (field_started || !field.empty() || !record.empty()) end_record();
  if (records.empty() || (records[0].size() == 1 && records[0][0].empty())) {
    throw std::runtime_error(fmt::format("{}: empty file, expected a CSV header", source));
  }
  CsvTable table;
  table.header = std::move(records[0]);
  for (std::size_t r = 1; r < records.size(); ++r) {
    if (records[r].size() == 1 && records[r][0].empty()) continue;  // blank line
    if (records[r].size() != table.header.size()) {
      throw std::runtime_error(fmt::format("{}: row {}: {} fields, the header has {}", source,
                                           r + 1, records[r].size(), table.header.size()));
    }
    table.rows.push_back(std::move(records[r]));
  }
  return table;
}

std::string WriteCsv(const CsvTable& table) {
  std::string out;
  const auto write = [&](const std::vector<std::string>& fields) {
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (i > 0) out += ',';
      out += Quote(fields[i]);
    }
    out += '\n';
  };
  write(table.header);
  for (const auto& row : table.rows) write(row);
  return out;
}

std::string FormatNumber(double value) {
  if (std::isnan(value)) return "";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0.0) return "0";  // also folds -0
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

double ParseNumber(const std::string& text, const std::string& what) {
  if (text.empty()) return kNaN;
  if (text == "inf") return std::numeric_limits<double>::infinity();
  if (text == "-inf") return -std::numeric_limits<double>::infinity();
  double value = 0.0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || end != text.data() + text.size() || std::isnan(value)) {
    throw std::runtime_error(fmt::format("{}: not a number: '{}'", what, text));
  }
  return value;
}

std::vector<std::string> SweepCsvHeader(const SweepLayout& layout) {
  std::vector<std::string> header = {"id", "k1", "k2", "k3", "Q"};
  for (int r = 0; r < layout.robots; ++r) header.push_back(RobotColumn("c", r));
  for (int r = 0; r < layout.robots; ++r) header.push_back(RobotColumn("phi", r));
  for (const char* name : {"e", "min_j5_distance", "min_clearance", "execution_rate", "feasible"}) {
    header.push_back(name);
  }
  for (int r = 0; r < layout.robots; ++r) {
    header.push_back(RobotColumn("x", r));
    header.push_back(RobotColumn("y", r));
  }
  for (int r = 0; r < layout.robots; ++r) {
    for (int t = 0; t < layout.rolls; ++t) header.push_back(RollColumn(layout, r, t));
  }
  header.push_back("reason");
  header.push_back("seconds");
  return header;
}

std::string SweepToCsv(const SweepLayout& layout, const std::vector<SweepRow>& rows) {
  CsvTable table;
  table.header = SweepCsvHeader(layout);
  const std::size_t robots = static_cast<std::size_t>(layout.robots);
  for (const SweepRow& row : rows) {
    bool fits = row.c.size() == robots && row.phi.size() == robots && row.x.size() == robots &&
                row.y.size() == robots && row.roll_deg.size() == robots;
    for (const auto& rolls : row.roll_deg) fits = fits && rolls.size() == std::size_t(layout.rolls);
    if (!fits) {
      throw std::invalid_argument(
          fmt::format("sweep row {}: per-robot values do not match {} robots with {} roll(s) each",
                      row.id, layout.robots, layout.rolls));
    }
    std::vector<std::string> fields = {std::to_string(row.id), FormatNumber(row.k1),
                                       FormatNumber(row.k2), FormatNumber(row.k3),
                                       FormatNumber(row.Q)};
    for (double v : row.c) fields.push_back(FormatNumber(v));
    for (double v : row.phi) fields.push_back(FormatNumber(v));
    fields.push_back(FormatNumber(row.e));
    fields.push_back(FormatNumber(row.min_j5_distance));
    fields.push_back(FormatNumber(row.min_clearance));
    fields.push_back(FormatNumber(row.execution_rate));
    fields.push_back(row.feasible ? "true" : "false");
    for (std::size_t r = 0; r < robots; ++r) {
      fields.push_back(FormatNumber(row.x[r]));
      fields.push_back(FormatNumber(row.y[r]));
    }
    for (const auto& rolls : row.roll_deg) {
      for (double v : rolls) fields.push_back(FormatNumber(v));
    }
    fields.push_back(row.reason);
    fields.push_back(FormatNumber(row.seconds));
    table.rows.push_back(std::move(fields));
  }
  return WriteCsv(table);
}

std::vector<SweepRow> SweepFromCsv(const std::string& text, const std::string& source,
                                   SweepLayout* layout_out) {
  const CsvTable table = ParseCsv(text, source);
  const CsvReader reader(table, source);
  for (const char* column : {"id", "k1", "k2", "k3", "Q"}) reader.Column(column);
  SweepLayout layout;
  layout.robots = CountColumns(reader, [](int r) { return RobotColumn("c", r); });
  if (layout.robots == 0) {
    throw std::runtime_error(fmt::format("{}: missing column 'c_r1' (not a sweep file?)", source));
  }
  if (reader.Has("roll_r1_deg")) {
    layout.rolls = 1;
  } else {
    layout.rolls =
        CountColumns(reader, [](int t) { return fmt::format("roll_r1_t{}_deg", t + 1); });
    if (layout.rolls == 0) reader.Column("roll_r1_deg");  // throws naming it
  }
  std::vector<SweepRow> rows;
  for (std::size_t i = 0; i < reader.size(); ++i) {
    SweepRow row;
    row.id = reader.Integer(i, "id");
    row.k1 = reader.Number(i, "k1");
    row.k2 = reader.Number(i, "k2");
    row.k3 = reader.Number(i, "k3");
    row.Q = reader.Number(i, "Q");
    for (int r = 0; r < layout.robots; ++r) {
      row.c.push_back(reader.Number(i, RobotColumn("c", r)));
      row.phi.push_back(reader.Number(i, RobotColumn("phi", r)));
      row.x.push_back(reader.Number(i, RobotColumn("x", r)));
      row.y.push_back(reader.Number(i, RobotColumn("y", r)));
      std::vector<double> rolls;
      rolls.reserve(layout.rolls);
      for (int t = 0; t < layout.rolls; ++t) {
        rolls.push_back(reader.Number(i, RollColumn(layout, r, t)));
      }
      row.roll_deg.push_back(std::move(rolls));
    }
    row.e = reader.Number(i, "e");
    row.min_j5_distance = reader.Number(i, "min_j5_distance");
    row.min_clearance = reader.Number(i, "min_clearance");
    row.execution_rate = reader.Number(i, "execution_rate");
    row.feasible = reader.Bool(i, "feasible");
    row.reason = reader.Text(i, "reason");
    row.seconds = reader.Number(i, "seconds");
    rows.push_back(std::move(row));
  }
  if (layout_out != nullptr) *layout_out = layout;
  return rows;
}

SweepMeta SweepMetaOf(const Scene& scene, const SweepGrid& grid) {
  SweepMeta meta;
  meta.scene = scene.name;
  for (const SceneRobot& robot : scene.robots) meta.robots.push_back(robot.name);
  meta.k1 = grid.k1;
  meta.k2 = grid.k2;
  meta.k3 = grid.k3;
  meta.grid_points = static_cast<int>(grid.points.size());
  return meta;
}

json SweepToJson(const SweepMeta& meta, const std::vector<SweepRow>& rows) {
  json j;
  j["format"] = "roboplace-sweep";
  j["version"] = 1;
  j["scene"] = meta.scene;
  j["robots"] = meta.robots;
  j["grid"] = {{"k1", meta.k1}, {"k2", meta.k2}, {"k3", meta.k3}, {"points", meta.grid_points}};
  json out_rows = json::array();
  for (const SweepRow& row : rows) {
    json roll = json::array();
    for (const auto& rolls : row.roll_deg) roll.push_back(VectorJson(rolls));
    out_rows.push_back({{"id", row.id},
                        {"k1", NumberJson(row.k1)},
                        {"k2", NumberJson(row.k2)},
                        {"k3", NumberJson(row.k3)},
                        {"Q", NumberJson(row.Q)},
                        {"c", VectorJson(row.c)},
                        {"phi", VectorJson(row.phi)},
                        {"e", NumberJson(row.e)},
                        {"min_j5_distance", NumberJson(row.min_j5_distance)},
                        {"min_clearance", NumberJson(row.min_clearance)},
                        {"execution_rate", NumberJson(row.execution_rate)},
                        {"feasible", row.feasible},
                        {"x", VectorJson(row.x)},
                        {"y", VectorJson(row.y)},
                        {"roll_deg", roll},
                        {"reason", row.reason},
                        {"seconds", NumberJson(row.seconds)}});
  }
  j["rows"] = std::move(out_rows);
  return j;
}

std::vector<SweepRow> SweepFromJson(const json& j, const std::string& source, SweepMeta* meta) {
  if (!j.is_object() || j.value("format", "") != "roboplace-sweep") {
    throw std::runtime_error(
        fmt::format("{}: not a sweep file (expected \"format\": \"roboplace-sweep\")", source));
  }
  if (meta != nullptr) {
    meta->scene = j.value("scene", "");
    meta->robots = j.value("robots", std::vector<std::string>{});
    const json grid = j.value("grid", json::object());
    meta->k1 = grid.value("k1", "");
    meta->k2 = grid.value("k2", "");
    meta->k3 = grid.value("k3", "");
    meta->grid_points = grid.value("points", 0);
  }
  const json& rows_json = JsonKey(j, "rows", source);
  if (!rows_json.is_array())
    throw std::runtime_error(fmt::format("{}: rows: expected an array", source));
  std::vector<SweepRow> rows;
  for (std::size_t i = 0; i < rows_json.size(); ++i) {
    const json& r = rows_json[i];
    const std::string where = fmt::format("{}: rows[{}]", source, i);
    const auto number = [&](const char* key) {
      return JsonNumber(JsonKey(r, key, where), where + "." + key);
    };
    const auto vector = [&](const char* key) {
      return JsonVector(JsonKey(r, key, where), where + "." + key);
    };
    SweepRow row;
    row.id = JsonRowId(r, where);
    row.k1 = number("k1");
    row.k2 = number("k2");
    row.k3 = number("k3");
    row.Q = number("Q");
    row.c = vector("c");
    row.phi = vector("phi");
    row.e = number("e");
    row.min_j5_distance = number("min_j5_distance");
    row.min_clearance = number("min_clearance");
    row.execution_rate = number("execution_rate");
    const json& feasible = JsonKey(r, "feasible", where);
    if (!feasible.is_boolean()) {
      throw std::runtime_error(fmt::format("{}.feasible: expected true or false", where));
    }
    row.feasible = feasible.get<bool>();
    row.x = vector("x");
    row.y = vector("y");
    const json& roll = JsonKey(r, "roll_deg", where);
    if (!roll.is_array())
      throw std::runtime_error(fmt::format("{}.roll_deg: expected an array", where));
    for (std::size_t k = 0; k < roll.size(); ++k) {
      row.roll_deg.push_back(JsonVector(roll[k], fmt::format("{}.roll_deg[{}]", where, k)));
    }
    const json& reason = JsonKey(r, "reason", where);
    if (!reason.is_string())
      throw std::runtime_error(fmt::format("{}.reason: expected a string", where));
    row.reason = reason.get<std::string>();
    row.seconds = number("seconds");
    rows.push_back(std::move(row));
  }
  return rows;
}

std::vector<SweepRow> ReadSweepFile(const std::string& text, const std::string& path,
                                    SweepLayout* layout) {
  if (EndsWith(path, ".json")) {
    json j;
    try {
      j = json::parse(text);
    } catch (const json::parse_error& e) {
      throw std::runtime_error(fmt::format("{}: invalid JSON: {}", path, e.what()));
    }
    std::vector<SweepRow> rows = SweepFromJson(j, path);
    if (layout != nullptr) {
      const std::vector<std::string> robots = j.value("robots", std::vector<std::string>{});
      layout->robots = static_cast<int>(robots.size());
      layout->rolls = rows.empty() || rows[0].roll_deg.empty()
                          ? 1
                          : static_cast<int>(rows[0].roll_deg[0].size());
    }
    return rows;
  }
  if (EndsWith(path, ".csv")) return SweepFromCsv(text, path, layout);
  throw std::runtime_error(fmt::format("{}: unknown file type (expected .csv or .json)", path));
}

}  // namespace roboplace::planner
