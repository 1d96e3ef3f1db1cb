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

/// HTML-escaped text (HtmlEscape).
std::string E(std::string_view text);
/// A key-figure card (kKpiCss): the value large, its label below; `cls` "ok" or "bad" colours it.
std::string Kpi(const std::string& value, const std::string& label, const std::string& cls = "");

/// Okabe-Ito colours (colour-blind safe) for robot r, cycling after six robots.
const char* RobotColour(int r);
/// Colours of pass, fail and warning marks (always paired with a text label).
/// The reports' shared style sheet rules: the page (colours, fonts, headings) and the key-figure
/// cards; each report adds its own tables, figures and SVG classes.
inline constexpr const char* kPageBaseCss =
    R"(:root{--ink:#1b1b1b;--muted:#595959;--line:#d4d4d4;--pass:#007a5a;--fail:#b84a00}
*{box-sizing:border-box}
body{margin:0;background:#fff;color:var(--ink);font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,"Helvetica Neue",Arial,"Noto Sans","Liberation Sans",sans-serif}
main{max-width:1080px;margin:0 auto;padding:12px 20px 40px}
header h1{font-size:24px;margin:10px 0 2px}
header p{margin:2px 0;color:var(--muted)}
h2{font-size:19px;margin:30px 0 10px;padding-bottom:3px;border-bottom:2px solid #333}
h3{font-size:15.5px;margin:18px 0 6px}
)";
inline constexpr const char* kKpiCss =
    R"(.kpis{display:grid;grid-template-columns:repeat(auto-fill,minmax(165px,1fr));gap:8px;margin:8px 0}
.kpi{border:1px solid var(--line);border-left:4px solid #888;border-radius:3px;padding:5px 10px}
.kpi.ok{border-left-color:var(--pass)}.kpi.bad{border-left-color:var(--fail)}
.kpi b{display:block;font-size:20px;font-variant-numeric:tabular-nums}
.kpi span{display:block;color:var(--muted);font-size:12px;line-height:1.3}
.na{color:var(--muted);font-style:italic;border-left:3px solid #aaa;background:#f6f6f6;padding:4px 10px}
)";
inline constexpr const char* kPassColour = "#007a5a";
inline constexpr const char* kFailColour = "#b84a00";
inline constexpr const char* kMarginColour = "#D55E00";

}  // namespace roboplace::report::internal
