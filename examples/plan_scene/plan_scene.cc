// Loads a scene, plans it, verifies the plan and prints Q: the library's main path, as a C++
// program that links the installed roboplace package. Usage: plan_scene SCENE.yaml
#include <cstdio>
#include <exception>

#include "roboplace/planner/scene.h"
#include "roboplace/planner/verify.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s SCENE.yaml\n", argv[0]);
    return 2;
  }
  try {
    const roboplace::planner::Scene scene = roboplace::planner::LoadScene(argv[1]);
    // Planned and verified: a plan whose execution check fails comes back infeasible.
    const roboplace::planner::PlanResult plan = roboplace::planner::PlanAndVerify(scene);
    const bool feasible = plan.status == roboplace::planner::PlanStatus::kFeasible;
    if (!plan.verification) {
      std::printf("Q %.6f, infeasible: %s\n", plan.cost.Q, plan.reason.c_str());
      return 1;
    }
    const roboplace::planner::VerificationResult& check = *plan.verification;
    std::printf("Q %.6f, %s, %.0f %% of the trajectories executed, min clearance %.1f mm\n",
                plan.cost.Q, feasible ? "feasible" : "infeasible", 100.0 * check.execution_rate,
                1e3 * check.min_clearance.distance);
    return feasible ? 0 : 1;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "plan_scene: %s\n", error.what());
    return 2;
  }
}
