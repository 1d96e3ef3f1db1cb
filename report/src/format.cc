#include "format.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "roboplace/report/report.h"

namespace roboplace::report::internal {

std::string E(std::string_view text) { return HtmlEscape(text); }

std::string Kpi(const std::string& value, const std::string& label, const std::string& cls) {
  return "<div class=\"kpi" + (cls.empty() ? "" : " " + cls) + "\"><b>" + value + "</b><span>" +
         label + "</span></div>";
}

std::string Fixed(double value, int digits) {
  if (std::isnan(value)) return "—";
  if (std::isinf(value)) return value > 0 ? "∞" : "−∞";
  digits = std::clamp(digits, 0, 9);
  if (std::abs(value) >= 1e7) return fmt::format("{:.3e}", value);
  std::string text = fmt::format("{:.{}f}", value, digits);
  // "-0.00" after rounding reads as a sign error.
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) {
    text.erase(0, 1);
  }
  return text;
}

std::string Mm(double metres, int digits) {
  if (!std::isfinite(metres)) return Fixed(metres, digits);
  return Fixed(metres * 1000.0, digits) + " mm";
}

std::string Deg(double radians, int digits) {
  if (!std::isfinite(radians)) return Fixed(radians, digits);
  return Fixed(radians * 180.0 / std::numbers::pi, digits) + "°";
}

std::string Percent(double fraction, int digits) {
  if (!std::isfinite(fraction)) return Fixed(fraction, digits);
  return Fixed(fraction * 100.0, digits) + " %";
}

const char* RobotColour(int r) {
  static constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73",
                                             "#CC79A7", "#E69F00", "#56B4E9"};
  return kColours[((r % 6) + 6) % 6];
}

}  // namespace roboplace::report::internal
