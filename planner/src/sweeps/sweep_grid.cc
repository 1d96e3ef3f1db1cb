// Weight grids from exact decimal ranges, and shards of them.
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

namespace {

constexpr int kMaxDecimals = 6;

// ---- Exact decimals ------------------------------------------------------------------------

// A non-negative decimal "12.345" as digits 12345 and 3 decimals.
struct Decimal {
  std::int64_t digits = 0;
  int decimals = 0;
};

std::optional<Decimal> ParseDecimal(const std::string& text) {
  Decimal d;
  bool any_digit = false;
  bool point = false;
  for (char ch : text) {
    if (ch == '.') {
      if (point) return std::nullopt;
      point = true;
    } else if (ch >= '0' && ch <= '9') {
      if (point) ++d.decimals;
      // Leading zeros and values far above 1 are rejected later; keep the number bounded here.
      if (d.digits > 1000000000000LL) return std::nullopt;
      d.digits = d.digits * 10 + (ch - '0');
      any_digit = true;
    } else {
      return std::nullopt;
    }
  }
  if (!any_digit) return std::nullopt;
  return d;
}

std::int64_t Pow10(int n) {
  std::int64_t p = 1;
  for (int i = 0; i < n; ++i) p *= 10;
  return p;
}

std::int64_t Scale(const Decimal& d, int decimals) {
  return d.digits * Pow10(decimals - d.decimals);
}

// n / denominator (a power of ten) as the shortest exact decimal: 3/10 -> "0.3", 10/10 -> "1".
std::string FormatExact(std::int64_t n, std::int64_t denominator) {
  std::string text = std::to_string(n / denominator);
  std::int64_t rest = n % denominator;
  if (rest == 0) return text;
  std::string fraction;
  for (std::int64_t unit = denominator / 10; unit >= 1; unit /= 10) {
    fraction += static_cast<char>('0' + rest / unit);
    rest %= unit;
  }
  while (!fraction.empty() && fraction.back() == '0') fraction.pop_back();
  return text + "." + fraction;
}

// One range in units of 1/denominator.
struct IntRange {
  std::int64_t lo = 0, hi = 0, step = 1;
  bool Contains(std::int64_t n) const { return n >= lo && n <= hi && (n - lo) % step == 0; }
  std::int64_t Count() const { return (hi - lo) / step + 1; }
};

struct ParsedRange {
  std::string option;  // "--k1"
  std::string text;    // as given
  Decimal lo, hi, step;
};

Decimal CheckedDecimal(const std::string& part, const std::string& option, const std::string& text,
                       const char* role) {
  const std::optional<Decimal> d = ParseDecimal(part);
  if (!d) {
    throw std::invalid_argument(
        fmt::format("{}: {} '{}' of '{}' is not a plain decimal number such as 0.25", option, role,
                    part, text));
  }
  if (d->decimals > kMaxDecimals) {
    throw std::invalid_argument(fmt::format("{}: {} '{}' of '{}' has more than {} decimals", option,
                                            role, part, text, kMaxDecimals));
  }
  return *d;
}

ParsedRange ParseRange(const std::string& option, const std::string& text) {
  std::vector<std::string> parts;
  std::size_t begin = 0;
  for (;;) {
    const std::size_t colon = text.find(':', begin);
    parts.push_back(text.substr(begin, colon == std::string::npos ? colon : colon - begin));
    if (colon == std::string::npos) break;
    begin = colon + 1;
  }
  if (parts.size() != 3) {
    throw std::invalid_argument(
        fmt::format("{}: expected A:B:STEP (e.g. 0:1:0.1), got '{}'", option, text));
  }
  ParsedRange range{option, text, CheckedDecimal(parts[0], option, text, "start"),
                    CheckedDecimal(parts[1], option, text, "end"),
                    CheckedDecimal(parts[2], option, text, "step")};
  return range;
}

IntRange ToIntRange(const ParsedRange& r, int decimals) {
  const std::int64_t one = Pow10(decimals);
  IntRange range{Scale(r.lo, decimals), Scale(r.hi, decimals), Scale(r.step, decimals)};
  const auto exact = [&](std::int64_t n) { return FormatExact(n, one); };
  if (range.step <= 0) {
    throw std::invalid_argument(
        fmt::format("{}: '{}': step must be greater than 0", r.option, r.text));
  }
  if (range.lo > one || range.hi > one) {
    throw std::invalid_argument(fmt::format("{}: '{}': weights must lie in [0, 1], got {}",
                                            r.option, r.text, exact(std::max(range.lo, range.hi))));
  }
  if (range.lo > range.hi) {
    throw std::invalid_argument(fmt::format("{}: '{}': start {} is above end {}", r.option, r.text,
                                            exact(range.lo), exact(range.hi)));
  }
  if (range.Count() > kMaxRangeValues) {
    throw std::invalid_argument(fmt::format("{}: '{}': {} values, at most {} (use a larger step)",
                                            r.option, r.text, range.Count(), kMaxRangeValues));
  }
  return range;
}

std::string Canonical(const IntRange& r, std::int64_t denominator) {
  return FormatExact(r.lo, denominator) + ":" + FormatExact(r.hi, denominator) + ":" +
         FormatExact(r.step, denominator);
}

}  // namespace

// ---- Grid ------------------------------------------------------------------------------------

SweepGrid MakeSweepGrid(const SweepGridSpec& spec) {
  const ParsedRange step_range = [&] {
    // --k-step is a single decimal; reuse the range checks on "0:1:STEP".
    const Decimal step = CheckedDecimal(spec.k_step, "--k-step", spec.k_step, "step");
    return ParsedRange{"--k-step", spec.k_step, Decimal{0, 0}, Decimal{1, 0}, step};
  }();
  std::vector<ParsedRange> given(3);
  const std::string* texts[3] = {&spec.k1, &spec.k2, &spec.k3};
  int decimals = step_range.step.decimals;
  bool uses_step = false;
  for (int k = 0; k < 3; ++k) {
    const std::string option = fmt::format("--k{}", k + 1);
    if (texts[k]->empty()) {
      given[k] = step_range;
      given[k].option = "--k-step";
      uses_step = true;
    } else {
      given[k] = ParseRange(option, *texts[k]);
      decimals =
          std::max({decimals, given[k].lo.decimals, given[k].hi.decimals, given[k].step.decimals});
    }
  }
  SweepGrid grid;
  grid.spec = spec;
  grid.denominator = Pow10(decimals);
  if (uses_step) {
    const IntRange r = ToIntRange(step_range, decimals);
    if (grid.denominator % r.step != 0) {
      throw std::invalid_argument(fmt::format(
          "--k-step: {} does not divide 1 (use e.g. 0.1, 0.05, 0.2, 0.25)", spec.k_step));
    }
  }
  IntRange ranges[3];
  for (int k = 0; k < 3; ++k) ranges[k] = ToIntRange(given[k], decimals);
  grid.k1 = Canonical(ranges[0], grid.denominator);
  grid.k2 = Canonical(ranges[1], grid.denominator);
  grid.k3 = Canonical(ranges[2], grid.denominator);

  for (std::int64_t n1 = ranges[0].lo; n1 <= ranges[0].hi; n1 += ranges[0].step) {
    for (std::int64_t n2 = ranges[1].lo; n2 <= ranges[1].hi; n2 += ranges[1].step) {
      const std::int64_t n3 = grid.denominator - n1 - n2;
      if (n3 < 0) break;
      if (!ranges[2].Contains(n3)) continue;
      if (static_cast<int>(grid.points.size()) >= kMaxSweepPoints) {
        throw std::invalid_argument(
            fmt::format("the weight grid ({} {} {}) has more than {} points; use larger steps",
                        grid.k1, grid.k2, grid.k3, kMaxSweepPoints));
      }
      SweepPoint point;
      point.id = static_cast<int>(grid.points.size());
      point.n1 = n1;
      point.n2 = n2;
      point.n3 = n3;
      point.denominator = grid.denominator;
      grid.points.push_back(point);
    }
  }
  if (grid.points.empty()) {
    throw std::invalid_argument(fmt::format(
        "no weight triple of the ranges k1 {}, k2 {}, k3 {} sums to 1", grid.k1, grid.k2, grid.k3));
  }
  return grid;
}

Shard ParseShard(const std::string& text) {
  const auto fail = [&] {
    return std::invalid_argument(fmt::format(
        "--shard: expected I/N with integers 1 <= I <= N <= 100000 (e.g. 2/8), got '{}'", text));
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) throw fail();
  const auto parse = [&](const std::string& part) {
    int value = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size()) throw fail();
    return value;
  };
  Shard shard{parse(text.substr(0, slash)), parse(text.substr(slash + 1))};
  if (shard.count < 1 || shard.count > 100000 || shard.index < 1 || shard.index > shard.count) {
    throw fail();
  }
  return shard;
}

std::vector<SweepPoint> ShardPoints(const SweepGrid& grid, const Shard& shard) {
  std::vector<SweepPoint> points;
  for (const SweepPoint& p : grid.points) {
    if (InShard(p.id, shard)) points.push_back(p);
  }
  return points;
}

}  // namespace roboplace::planner
