// Tests of the floor set-up sheet: a golden file, the A4 page in millimetres at a stated scale,
// the dimensions from the landmark (or the patient origin), the footprint circles to scale, and
// a plan that does not match its scene, and a layout in which no two texts overlap and no text
// crosses a drawn line or outline, for the golden scene and for other placements and yaws.
//
// Golden file: tests/report/golden/floor_sheet.svg. After an intended change of the sheet,
// regenerate it with
//   ROBOPLACE_UPDATE_GOLDEN=1 ./roboplace_report_tests --gtest_filter='FloorSheet.MatchesGolden*'
// and review it (open the file in a browser, print it at 100 %) before committing it.
#include "roboplace/report/floor_sheet.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <regex>
#include <string>
#include <vector>

#include "roboplace/planner/placement.h"
#include "svg.h"
#include "test_support.h"

namespace roboplace::report {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Two shipped KR6 on carts beside a table, the landmark at the table's head end.
planner::Scene SheetScene(bool with_landmark = true) {
  const std::string robot = testing::DataPath("robots/kuka_kr6r900sixx.urdf");
  const std::string yaml =
      "name: floor sheet fixture\n"
      "robots:\n"
      "  - {name: guide, urdf: " +
      robot +
      ", role: guide, base: {z: 0.8, yaw_deg: 90}}\n"
      "  - {name: instrument, urdf: " +
      robot +
      ", role: insert, base: {z: 1.0, yaw_deg: -90}}\n"
      "patient:\n  X_WP: {xyz: [0.05, 0.02, 1.1], rpy_deg: [0, 0, 15]}\n"
      "trajectories:\n  - {name: T1, entry: [0, 0, 0.09], target: [0, 0, 0.03]}\n"
      "environment:\n"
      "  - {name: head, sphere: {radius: 0.09}, pose: {xyz: [0.0, 0.0, 1.10]}}\n"
      "  - {name: table, box: {size: [1.9, 0.55, 0.06]}, pose: {xyz: [1.06, 0.0, 0.97]}}\n" +
      std::string(with_landmark ? "landmark: {name: head end of the table, xy: [0.11, 0]}\n" : "");
  return planner::LoadSceneFromString(yaml, testing::SourcePath("tests/report/sheet.yaml"));
}

// Whether the sheet holds `text` (a failure prints the text, not the whole sheet).
::testing::AssertionResult Has(const std::string& sheet, const std::string& text) {
  if (sheet.find(text) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "the sheet lacks: " << text;
}

// The sheet's texts and drawn outlines, read back from the SVG. A text's box is estimated as the
// sheet lays it out: 0.6 of the font size per character (0.7 in bold), ascent 0.8 and descent 0.2
// of it (or centred on a middle baseline), turned by its rotate() transform.
struct TextBox {
  std::string text;
  double x0, y0, x1, y1;
};
struct Segment {
  double ax, ay, bx, by;
};
struct Disc {
  double cx, cy, r;
};
struct SheetElements {
  std::vector<TextBox> texts;
  std::vector<Segment> segments;  // lines, and the edges of polygons and rectangles
  std::vector<Disc> circles;
};

std::string Attribute(const std::string& attributes, const std::string& name,
                      const std::string& fallback = "") {
  std::smatch match;
  if (std::regex_search(attributes, match, std::regex("(^|\\s)" + name + "=\"([^\"]*)\""))) {
    return match[2];
  }
  return fallback;
}

double Number(const std::string& attributes, const std::string& name) {
  return std::stod(Attribute(attributes, name, "0"));
}

std::string Unescape(std::string text) {
  for (const auto& [entity, character] : std::vector<std::pair<std::string, std::string>>{
           {"&lt;", "<"}, {"&gt;", ">"}, {"&quot;", "\""}, {"&#39;", "'"}, {"&amp;", "&"}}) {
    for (std::size_t at = text.find(entity); at != std::string::npos;
         at = text.find(entity, at + 1)) {
      text.replace(at, entity.size(), character);
    }
  }
  return text;
}

SheetElements ParseSheet(const std::string& sheet) {
  SheetElements elements;
  const std::regex text_element("<text([^>]*)>([^<]*)</text>");
  for (auto it = std::sregex_iterator(sheet.begin(), sheet.end(), text_element);
       it != std::sregex_iterator(); ++it) {
    const std::string attributes = (*it)[1];
    const std::string text = Unescape((*it)[2]);
    const double x = Number(attributes, "x"), y = Number(attributes, "y");
    const double size = std::stod(Attribute(attributes, "font-size", "12"));
    const std::string anchor = Attribute(attributes, "text-anchor", "start");
    const bool middle = Attribute(attributes, "dominant-baseline") == "middle";
    double angle = 0.0;
    std::smatch rotate;
    const std::string transform = Attribute(attributes, "transform");
    if (std::regex_search(transform, rotate, std::regex("rotate\\(([-0-9.]+)"))) {
      angle = std::stod(rotate[1]) * std::numbers::pi / 180.0;
    }
    const std::size_t characters = static_cast<std::size_t>(
        std::count_if(text.begin(), text.end(), [](char c) { return (c & 0xC0) != 0x80; }));
    const double per_character = Attribute(attributes, "font-weight") == "bold" ? 0.7 : 0.6;
    const double width = per_character * size * static_cast<double>(characters);
    const double u0 = anchor == "middle" ? -0.5 * width : (anchor == "end" ? -width : 0.0);
    const double v0 = middle ? -0.5 * size : -0.8 * size;
    const double v1 = middle ? 0.5 * size : 0.2 * size;
    TextBox box{text, 1e300, 1e300, -1e300, -1e300};
    for (const double u : {u0, u0 + width}) {
      for (const double v : {v0, v1}) {
        const double px = x + std::cos(angle) * u - std::sin(angle) * v;
        const double py = y + std::sin(angle) * u + std::cos(angle) * v;
        box.x0 = std::min(box.x0, px);
        box.x1 = std::max(box.x1, px);
        box.y0 = std::min(box.y0, py);
        box.y1 = std::max(box.y1, py);
      }
    }
    elements.texts.push_back(box);
  }
  const std::regex line_element("<line([^>]*)/>");
  for (auto it = std::sregex_iterator(sheet.begin(), sheet.end(), line_element);
       it != std::sregex_iterator(); ++it) {
    const std::string attributes = (*it)[1];
    elements.segments.push_back({Number(attributes, "x1"), Number(attributes, "y1"),
                                 Number(attributes, "x2"), Number(attributes, "y2")});
  }
  const std::regex polygon_element("<polygon points=\"([^\"]*)\"");
  for (auto it = std::sregex_iterator(sheet.begin(), sheet.end(), polygon_element);
       it != std::sregex_iterator(); ++it) {
    std::vector<std::pair<double, double>> points;
    const std::string list = (*it)[1];
    const std::regex point("([-0-9.]+),([-0-9.]+)");
    for (auto p = std::sregex_iterator(list.begin(), list.end(), point);
         p != std::sregex_iterator(); ++p) {
      points.emplace_back(std::stod((*p)[1]), std::stod((*p)[2]));
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      const auto& [ax, ay] = points[k];
      const auto& [bx, by] = points[(k + 1) % points.size()];
      elements.segments.push_back({ax, ay, bx, by});
    }
  }
  const std::regex rect_element("<rect([^>]*)/>");
  for (auto it = std::sregex_iterator(sheet.begin(), sheet.end(), rect_element);
       it != std::sregex_iterator(); ++it) {
    const std::string attributes = (*it)[1];
    const double x = Number(attributes, "x"), y = Number(attributes, "y");
    const double w = Number(attributes, "width"), h = Number(attributes, "height");
    for (const Segment& edge : {Segment{x, y, x + w, y}, Segment{x + w, y, x + w, y + h},
                                Segment{x + w, y + h, x, y + h}, Segment{x, y + h, x, y}}) {
      elements.segments.push_back(edge);
    }
  }
  const std::regex circle_element("<circle([^>]*)/>");
  for (auto it = std::sregex_iterator(sheet.begin(), sheet.end(), circle_element);
       it != std::sregex_iterator(); ++it) {
    const std::string attributes = (*it)[1];
    elements.circles.push_back(
        {Number(attributes, "cx"), Number(attributes, "cy"), Number(attributes, "r")});
  }
  return elements;
}

// Whether the segment passes through the box's interior (Liang-Barsky clipping).
bool Crosses(const Segment& s, const TextBox& box) {
  double t0 = 0.0, t1 = 1.0;
  const double dx = s.bx - s.ax, dy = s.by - s.ay;
  const double p[] = {-dx, dx, -dy, dy};
  const double q[] = {s.ax - box.x0, box.x1 - s.ax, s.ay - box.y0, box.y1 - s.ay};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] <= 0.0) return false;
    } else {
      const double t = q[k] / p[k];
      if (p[k] < 0.0) {
        t0 = std::max(t0, t);
      } else {
        t1 = std::min(t1, t);
      }
      if (t0 >= t1) return false;
    }
  }
  return true;
}

// Whether the circle's outline passes through the box.
bool Crosses(const Disc& c, const TextBox& box) {
  const double near_x = std::max({box.x0 - c.cx, 0.0, c.cx - box.x1});
  const double near_y = std::max({box.y0 - c.cy, 0.0, c.cy - box.y1});
  const double far_x = std::max(std::abs(box.x0 - c.cx), std::abs(box.x1 - c.cx));
  const double far_y = std::max(std::abs(box.y0 - c.cy), std::abs(box.y1 - c.cy));
  return std::hypot(near_x, near_y) < c.r && std::hypot(far_x, far_y) > c.r;
}

// Every text on the page (at least `min_texts` of them), clear of the other texts and of every
// drawn line and outline.
::testing::AssertionResult TextsAreClear(const std::string& sheet, std::size_t min_texts = 20) {
  const SheetElements elements = ParseSheet(sheet);
  if (elements.texts.size() < min_texts) {
    return ::testing::AssertionFailure() << "only " << elements.texts.size() << " texts parsed";
  }
  ::testing::AssertionResult result = ::testing::AssertionSuccess();
  bool clear = true;
  for (std::size_t i = 0; i < elements.texts.size(); ++i) {
    const TextBox& a = elements.texts[i];
    if (a.x0 < 0.0 || a.y0 < 0.0 || a.x1 > 210.0 || a.y1 > 297.0) {
      clear = false;
      result << "\"" << a.text << "\" leaves the page; ";
    }
    for (std::size_t j = i + 1; j < elements.texts.size(); ++j) {
      const TextBox& b = elements.texts[j];
      if (a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1) {
        clear = false;
        result << "\"" << a.text << "\" overlaps \"" << b.text << "\"; ";
      }
    }
    for (const Segment& s : elements.segments) {
      if (Crosses(s, a)) {
        clear = false;
        result << "\"" << a.text << "\" crosses the line (" << s.ax << ", " << s.ay << ")-(" << s.bx
               << ", " << s.by << "); ";
      }
    }
    for (const Disc& c : elements.circles) {
      if (Crosses(c, a)) {
        clear = false;
        result << "\"" << a.text << "\" crosses the circle at (" << c.cx << ", " << c.cy << "); ";
      }
    }
  }
  if (clear) return result;
  return ::testing::AssertionFailure() << result.message();
}

planner::PlanResult SheetPlan() {
  planner::PlanResult plan;
  plan.status = planner::PlanStatus::kFeasible;
  plan.placement.base_xy = {planner::Vector2(-0.34, -0.65), planner::Vector2(-0.12, 0.71)};
  plan.placement.roll = {{0.0}, {0.0}};
  return plan;
}

TEST(FloorSheet, MatchesGoldenFileByteForByte) {
  const std::string sheet = RenderFloorSheet(SheetScene(), SheetPlan(), "plan.json");
  const std::string golden = testing::SourcePath("tests/report/golden/floor_sheet.svg");
  const char* update = std::getenv("ROBOPLACE_UPDATE_GOLDEN");
  if (update != nullptr && std::string(update) == "1") {
    fs::create_directories(fs::path(golden).parent_path());
    testing::WriteFile(golden, sheet);
    GTEST_SKIP() << "golden file rewritten: " << golden;
  }
  ASSERT_TRUE(fs::exists(golden)) << "missing " << golden
                                  << "; create it with ROBOPLACE_UPDATE_GOLDEN=1";
  const std::string expected = testing::ReadFile(golden);
  if (sheet != expected) {
    size_t k = 0;
    while (k < sheet.size() && k < expected.size() && sheet[k] == expected[k]) ++k;
    FAIL() << "sheet differs from " << golden << " at byte " << k << ": got \""
           << sheet.substr(k, 80) << "\", expected \"" << expected.substr(k, 80)
           << "\". If the change is intended, rerun with ROBOPLACE_UPDATE_GOLDEN=1.";
  }
}

TEST(FloorSheet, IsAnA4PageInMillimetresAtAStatedScale) {
  const std::string sheet = RenderFloorSheet(SheetScene(), SheetPlan(), "plan.json");
  EXPECT_TRUE(Has(sheet, "viewBox=\"0 0 210 297\" width=\"210mm\" height=\"297mm\""));
  // The table (1.9 m) and the carts (1.36 m apart) fit the 180 x 172 mm frame at 1:20.
  EXPECT_TRUE(Has(sheet, "Scale 1:20 on A4"));
  // The scale bar: 1 m is 50 mm on paper at 1:20.
  EXPECT_TRUE(Has(sheet, "50 mm on paper"));
}

TEST(FloorSheet, DimensionsEachBaseFromTheLandmark) {
  const std::string sheet = RenderFloorSheet(SheetScene(), SheetPlan(), "plan.json");
  EXPECT_THAT(sheet, HasSubstr("measured from: head end of the table (x 110 mm, y 0 mm"));
  // guide at (-0.34, -0.65): 450 mm towards -x and 650 mm towards -y of the landmark.
  EXPECT_TRUE(Has(sheet, ">x -450 mm<"));
  EXPECT_TRUE(Has(sheet, ">y -650 mm<"));
  EXPECT_TRUE(Has(sheet, ">x -230 mm<"));
  EXPECT_TRUE(Has(sheet, ">y 710 mm<"));
  EXPECT_TRUE(Has(sheet, "yaw 90 deg"));
  EXPECT_TRUE(Has(sheet, "yaw -90 deg"));
}

TEST(FloorSheet, MeasuresFromThePatientOriginWithoutALandmark) {
  const planner::Scene scene = SheetScene(/*with_landmark=*/false);
  EXPECT_EQ(FloorLandmark(scene).name, "patient frame origin");
  EXPECT_EQ(FloorLandmark(scene).p_W, planner::Vector2(0.05, 0.02));
  const std::string sheet = RenderFloorSheet(scene, SheetPlan(), "plan.json");
  EXPECT_THAT(sheet, HasSubstr("measured from: patient frame origin (x 50 mm, y 20 mm"));
  EXPECT_TRUE(Has(sheet, ">x -390 mm<"));
  EXPECT_TRUE(Has(sheet, ">y -670 mm<"));
}

TEST(FloorSheet, DrawsEachFootprintCircleToScale) {
  const planner::Scene scene = SheetScene();
  const double radius = planner::FootprintRadius(*scene.robots[0].robot);
  ASSERT_GT(radius, 0.05);
  const std::string sheet = RenderFloorSheet(scene, SheetPlan(), "plan.json");
  // At 1:20 a metre is 50 mm: the circle's radius on paper, and the radius in the table.
  EXPECT_TRUE(Has(sheet, " r=\"" + svg::Num(radius * 50.0, 2) + "\""));
  EXPECT_TRUE(Has(sheet, ">" + svg::Num(radius * 1000.0, 0) + "<"));
}

TEST(FloorSheet, PlacesTheGoldenScenesTextsClearOfEachOtherAndOfTheDrawing) {
  EXPECT_TRUE(TextsAreClear(RenderFloorSheet(SheetScene(), SheetPlan(), "plan.json")));
  EXPECT_TRUE(TextsAreClear(
      RenderFloorSheet(SheetScene(/*with_landmark=*/false), SheetPlan(), "plan.json")));
}

TEST(FloorSheet, PlacesTextsClearForBasesNearTheLandmarkOnOneSideAndFarAway) {
  const std::vector<std::vector<planner::Vector2>> placements = {
      {planner::Vector2(0.05, -0.35), planner::Vector2(0.2, 0.4)},     // close to the landmark
      {planner::Vector2(-0.4, -0.6), planner::Vector2(0.6, -0.7)},     // both on the -y side
      {planner::Vector2(-1.2, -2.4), planner::Vector2(2.6, 1.9)},      // far away, small scale
      {planner::Vector2(-0.3, 0.02), planner::Vector2(-0.35, 0.75)}};  // in line with the head
  for (const std::vector<planner::Vector2>& base_xy : placements) {
    planner::PlanResult plan = SheetPlan();
    plan.placement.base_xy = base_xy;
    const std::string sheet = RenderFloorSheet(SheetScene(), plan, "plan.json");
    EXPECT_TRUE(TextsAreClear(sheet))
        << "bases at (" << base_xy[0].transpose() << "), (" << base_xy[1].transpose() << ")";
  }
}

TEST(FloorSheet, PlacesTextsClearOnShippedScenesAtTheirPlannedBases) {
  // Base positions as `roboplace plan` places them (rounded to the millimetre).
  const std::vector<std::pair<std::string, std::vector<planner::Vector2>>> cases = {
      {"scenes/phantom_dual_kr6.yaml",
       {planner::Vector2(-0.150, -0.531), planner::Vector2(0.042, 0.618)}},
      {"scenes/three_robots.yaml",
       {planner::Vector2(-0.293, -0.518), planner::Vector2(-0.012, 0.590),
        planner::Vector2(-0.579, -0.190)}}};
  for (const auto& [scene_file, base_xy] : cases) {
    const planner::Scene scene = planner::LoadScene(testing::DataPath(scene_file));
    planner::PlanResult plan = SheetPlan();
    plan.placement.base_xy = base_xy;
    EXPECT_TRUE(TextsAreClear(RenderFloorSheet(scene, plan, "plan.json"))) << scene_file;
  }
}

TEST(FloorSheet, PlacesTextsClearForRobotsAtAnyYaw) {
  for (int step = 0; step < 12; ++step) {
    planner::Scene scene = SheetScene();
    scene.robots[0].base_yaw = DegToRad(30.0 * step);
    scene.robots[1].base_yaw = DegToRad(-75.0 + 30.0 * step);
    const std::string sheet = RenderFloorSheet(scene, SheetPlan(), "plan.json");
    EXPECT_TRUE(TextsAreClear(sheet)) << "yaws " << 30 * step << " and " << -75 + 30 * step;
  }
}

TEST(FloorSheet, TextCheckFindsOverlappingTexts) {
  // The check itself: two texts apart pass; two texts on one spot, or a text across a line, fail.
  const std::string apart =
      "<svg><text x=\"10\" y=\"10\" font-size=\"3\">first label</text>"
      "<text x=\"10\" y=\"20\" font-size=\"3\">second label</text></svg>";
  EXPECT_TRUE(TextsAreClear(apart, 2));
  const std::string overlapping =
      "<svg><text x=\"10\" y=\"10\" font-size=\"3\">first label</text>"
      "<text x=\"12\" y=\"11\" font-size=\"3\">second label</text></svg>";
  EXPECT_FALSE(TextsAreClear(overlapping, 2));
  const std::string crossing =
      "<svg><text x=\"10\" y=\"10\" font-size=\"3\">a label</text>"
      "<line x1=\"12\" y1=\"0\" x2=\"12\" y2=\"20\"/></svg>";
  EXPECT_FALSE(TextsAreClear(crossing, 1));
}

TEST(FloorSheet, RefusesAPlanOfAnotherScene) {
  planner::PlanResult plan = SheetPlan();
  plan.placement.base_xy.pop_back();
  EXPECT_THAT([&] { RenderFloorSheet(SheetScene(), plan, "plan.json"); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("placement has 1 base positions for the scene's 2 robots")));
}

}  // namespace
}  // namespace roboplace::report
