// Tests of the sweep report's weight simplex and its colour bar: no two texts overlap, and the
// colour bar's end values carry the digits the data need.
//
// Text boxes are estimated as a browser would draw them at the SVG's own scale (the page scales
// the figure as a whole, so what does not overlap here does not overlap at any width): width =
// characters x font size x 0.6 (0.65 bold), height from 0.8 font size above the baseline to 0.25
// below, placed by the text anchor.
#include "roboplace/report/sweep_report.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <string>
#include <vector>

namespace roboplace::report {
namespace {

struct TextBox {
  std::string text;
  double x0, y0, x1, y1;
};

// Characters as drawn: UTF-8 code points, an entity (&amp;) one character.
int DrawnLength(const std::string& text) {
  int count = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '&') {
      const std::size_t end = text.find(';', i);
      if (end != std::string::npos) i = end;
    }
    if ((c & 0xC0) != 0x80) ++count;
  }
  return count;
}

std::string Attribute(const std::string& attributes, const std::string& name,
                      const std::string& fallback) {
  const std::regex re("(^| )" + name + "=\"([^\"]*)\"");
  std::smatch match;
  return std::regex_search(attributes, match, re) ? match[2].str() : fallback;
}

std::vector<TextBox> TextBoxes(const std::string& svg) {
  std::vector<TextBox> boxes;
  const std::regex text_re("<text ([^>]*)>([^<]*)</text>");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text_re);
       it != std::sregex_iterator(); ++it) {
    const std::string attributes = (*it)[1].str();
    const std::string text = (*it)[2].str();
    const double x = std::stod(Attribute(attributes, "x", "0"));
    const double y = std::stod(Attribute(attributes, "y", "0"));
    const double size = std::stod(Attribute(attributes, "font-size", "12"));
    const bool bold = Attribute(attributes, "font-weight", "") == "bold";
    const std::string anchor = Attribute(attributes, "text-anchor", "start");
    const double width = DrawnLength(text) * size * (bold ? 0.65 : 0.6);
    const double x0 = anchor == "middle" ? x - width / 2 : anchor == "end" ? x - width : x;
    boxes.push_back({text, x0, y - 0.8 * size, x0 + width, y + 0.25 * size});
  }
  return boxes;
}

bool Overlap(const TextBox& a, const TextBox& b) {
  return a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
}

// A 15-point sweep (k step 0.25) whose mean condition numbers run from 5.1427 to 9.0778.
SweepReportInput FifteenPointSweep() {
  SweepReportInput input;
  input.scene_name = "simplex";
  input.robots = {"guide", "insert"};
  int id = 0;
  for (int i = 0; i <= 4; ++i) {
    for (int j = 0; j <= 4 - i; ++j) {
      planner::SweepRow row;
      row.id = id;
      row.k1 = i / 4.0;
      row.k2 = j / 4.0;
      row.k3 = 1.0 - row.k1 - row.k2;
      const double c = 5.1427 + (9.0778 - 5.1427) * id / 14.0;
      row.c = {c, c};
      row.phi = {0.1, 0.2};
      row.Q = c;
      row.e = 3.0;
      row.min_j5_distance = 0.3;
      row.min_clearance = 0.02;
      row.execution_rate = 1.0;
      row.feasible = true;
      row.x = {0.5, -0.5};
      row.y = {0.4, 0.4};
      row.roll_deg = {{10.0}, {20.0}};
      input.rows.push_back(row);
      ++id;
    }
  }
  return input;
}

// The simplex figure of the page: its <svg> element.
std::string SimplexSvg(const std::string& html) {
  const std::size_t label = html.find("aria-label=\"Weight simplex coloured by");
  if (label == std::string::npos) return "";
  const std::size_t start = html.rfind("<svg", label);
  const std::size_t end = html.find("</svg>", label);
  return html.substr(start, end + 6 - start);
}

std::vector<std::string> Texts(const std::vector<TextBox>& boxes) {
  std::vector<std::string> texts;
  for (const TextBox& box : boxes) texts.push_back(box.text);
  return texts;
}

TEST(SweepReportSimplex, DrawsNoTwoTextsOverEachOther) {
  for (const std::string metric : {"c", "Q", "min_clearance", "execution_rate"}) {
    SweepReportInput input = FifteenPointSweep();
    input.metric = metric;
    const std::string svg = SimplexSvg(RenderSweepReport(input));
    ASSERT_FALSE(svg.empty()) << metric;
    const std::vector<TextBox> boxes = TextBoxes(svg);
    ASSERT_GE(boxes.size(), 20u) << metric;
    for (std::size_t a = 0; a < boxes.size(); ++a) {
      for (std::size_t b = a + 1; b < boxes.size(); ++b) {
        EXPECT_FALSE(Overlap(boxes[a], boxes[b]))
            << metric << ": '" << boxes[a].text << "' overlaps '" << boxes[b].text << "'";
      }
    }
  }
}

TEST(SweepReportSimplex, KeepsEveryTextInsideTheFigure) {
  const std::string svg = SimplexSvg(RenderSweepReport(FifteenPointSweep()));
  std::smatch size;
  ASSERT_TRUE(std::regex_search(svg, size, std::regex("viewBox=\"0 0 ([0-9.]+) ([0-9.]+)\"")));
  const double width = std::stod(size[1].str()), height = std::stod(size[2].str());
  for (const TextBox& box : TextBoxes(svg)) {
    EXPECT_GE(box.x0, 0.0) << box.text;
    EXPECT_GE(box.y0, 0.0) << box.text;
    EXPECT_LE(box.x1, width) << box.text;
    EXPECT_LE(box.y1, height) << box.text;
  }
}

TEST(SweepReportSimplex, RoundsTheColourBarsEndValuesToTheDigitsTheRangeNeeds) {
  const std::vector<std::string> texts =
      Texts(TextBoxes(SimplexSvg(RenderSweepReport(FifteenPointSweep()))));
  const auto has = [&](const std::string& text) {
    return std::find(texts.begin(), texts.end(), text) != texts.end();
  };
  EXPECT_TRUE(has("5.14"));
  EXPECT_TRUE(has("9.08"));
  EXPECT_FALSE(has("5.1427"));
  EXPECT_FALSE(has("9.0778"));
}

TEST(SweepReportSimplex, GivesANarrowRangeTheDigitsThatTellItsEndsApart) {
  SweepReportInput input = FifteenPointSweep();
  for (planner::SweepRow& row : input.rows) {
    const double c = 1.00012 + 0.00035 * row.id / 14.0;
    row.c = {c, c};
  }
  const std::vector<std::string> texts = Texts(TextBoxes(SimplexSvg(RenderSweepReport(input))));
  EXPECT_NE(std::find(texts.begin(), texts.end(), "1.000120"), texts.end());
  EXPECT_NE(std::find(texts.begin(), texts.end(), "1.000470"), texts.end());
}

}  // namespace
}  // namespace roboplace::report
