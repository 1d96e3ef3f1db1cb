// Fuzzes the plan JSON reader, as `roboplace check` and `roboplace report` use it: any text is
// parsed as JSON and read with PlanFromJson against tests/bad_inputs/scenes/valid_base.yaml.
// A plan that reads is written back (PlanToJson), verified (VerifyPlan) and rendered
// (RenderPlanReport); all must either work or throw std::exception.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <nlohmann/json.hpp>
#include <string>

#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/verify.h"
#include "roboplace/report/report.h"

namespace {

const roboplace::planner::Scene& FuzzScene() {
  static const roboplace::planner::Scene scene = [] {
    roboplace::planner::Scene loaded = roboplace::planner::LoadScene(
        std::string(ROBOPLACE_SOURCE_DIR) + "/tests/bad_inputs/scenes/valid_base.yaml");
    loaded.verification.robustness_samples = 0;  // Keep each run short.
    return loaded;
  }();
  return scene;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const roboplace::planner::Scene& scene = FuzzScene();
  const nlohmann::json value =
      nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) return 0;
  try {
    roboplace::planner::PlanResult plan =
        roboplace::planner::PlanFromJson(scene, value, "fuzz.json");
    (void)roboplace::planner::PlanToJson(scene, plan).dump();
    plan.verification = roboplace::planner::VerifyPlan(scene, plan);
    roboplace::report::ReportInput input;
    input.scene = &scene;
    input.plan = &plan;
    (void)roboplace::report::RenderPlanReport(input);
  } catch (const std::exception&) {
  }
  return 0;
}
