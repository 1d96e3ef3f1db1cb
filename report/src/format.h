// Text formatting and the colour palette shared by the report pages (private to report/).
//
// Human-readable numbers: fixed precision, "-0" folded to "0", and non-finite values spelled so
// that a report never contains "nan" or "inf" (an em dash for NaN, the infinity sign otherwise).
#pragma once

#include <string>
#include <string_view>

namespace roboplace::report::internal {

/// Fixed decimals; NaN -> "—", +-infinity -> "∞" / "−∞"; |v| >= 1e7 in scientific notation.
std::string Fixed(double value, int digits);
/// Metres shown in millimetres with a unit: "12.3 mm".
std::string Mm(double metres, int digits = 1);
/// Radians shown in degrees with a unit: "12.3°".
std::string Deg(double radians, int digits = 1);
/// A fraction in [0, 1] shown as a percentage: "97 %".
std::string Percent(double fraction, int digits = 0);

/// Okabe-Ito colours (colour-blind safe) for robot r, cycling after six robots.
const char* RobotColour(int r);
/// Colours of pass, fail and warning marks (always paired with a text label).
inline constexpr const char* kPassColour = "#007a5a";
inline constexpr const char* kFailColour = "#b84a00";
inline constexpr const char* kMarginColour = "#D55E00";

}  // namespace roboplace::report::internal
