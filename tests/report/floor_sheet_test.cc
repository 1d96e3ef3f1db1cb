// Tests of the floor set-up sheet: a golden file, the A4 page in millimetres at a stated scale,
// the dimensions from the landmark (or the patient origin), the footprint circles to scale, and
// a plan that does not match its scene.
//
// Golden file: tests/report/golden/floor_sheet.svg. After an intended change of the sheet,
// regenerate it with
//   ROBOPLACE_UPDATE_GOLDEN=1 ./roboplace_report_tests --gtest_filter='FloorSheet.MatchesGolden*'
// and review it (open the file in a browser, print it at 100 %) before committing it.
#include "roboplace/report/floor_sheet.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "roboplace/planner/placement.h"
#include "roboplace/report/svg.h"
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

TEST(FloorSheet, RefusesAPlanOfAnotherScene) {
  planner::PlanResult plan = SheetPlan();
  plan.placement.base_xy.pop_back();
  EXPECT_THAT([&] { RenderFloorSheet(SheetScene(), plan, "plan.json"); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  HasSubstr("placement has 1 base positions for the scene's 2 robots")));
}

}  // namespace
}  // namespace roboplace::report
