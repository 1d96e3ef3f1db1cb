// The Python module's plans: the result classes, plan(), evaluate(), verify() and the plan
// JSON. A plan made here is verified as `roboplace plan` verifies its plan.
#include <fmt/format.h>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include "bindings.h"
#include "roboplace/planner/cost.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/verify.h"

namespace roboplace::python {

// A plan made here is planned and verified as `roboplace plan` does it (planner::PlanAndVerify,
// its replans included; an evaluation by planner::VerifyIntoPlan): the same status, reason and
// bytes.
using planner::VerifyIntoPlan;

namespace {

PlanRecord PlanScene(const Scene& scene, const std::optional<std::string>& solver,
                     const std::optional<long long>& starts, const std::optional<long long>& seed,
                     const py::object& threads, const py::object& weights) {
  auto planned = std::make_shared<const Scene>(
      SceneWithOptions(scene, solver, starts, seed, threads, weights));
  std::atomic<bool> cancel{false};
  PlanRecord record{RunInterruptibly(&cancel,
                                     [&planned, &cancel] {
                                       planner::PlannerSettings settings;
                                       settings.cancel = &cancel;
                                       return planner::PlanAndVerify(*planned, settings);
                                     }),
                    planned};
  return record;
}

// Throws std::invalid_argument when the plan's placement does not fit the scene (another
// scene's plan), before PlanToJson or VerifyPlan index past its ends.
void CheckPlanFits(const Scene& scene, const PlanResult& plan) {
  FitPlacement(scene, plan.placement);
}

// Throws std::invalid_argument when `scene` is not the one the plan was made with: another file,
// or other weights or planning options than the plan's (plan(scene, weights=...) plans a copy),
// which the plan JSON would then misstate.
void CheckPlanScene(const Scene& scene, const PlanRecord& plan) {
  CheckPlanFits(scene, plan);
  const Scene& own = *plan.scene;
  std::string differs;
  if (scene.source != own.source || scene.name != own.name) {
    differs = fmt::format("scene '{}' of {} (the plan's: '{}' of {})", scene.name, scene.source,
                          own.name, own.source);
  }
  for (const auto& [name, field] : kWeightFields) {
    if (differs.empty() && !(scene.weights.*field == own.weights.*field)) {
      differs = fmt::format("weights.{} {} (the plan's: {})", name, scene.weights.*field,
                            own.weights.*field);
    }
  }
  const planner::PlanOptions& a = scene.options;
  const planner::PlanOptions& b = own.options;
  if (differs.empty() && (a.solver != b.solver || a.starts != b.starts || a.seed != b.seed ||
                          a.roll != b.roll || a.insertion_samples != b.insertion_samples)) {
    differs = fmt::format("options solver {}, starts {}, seed {} (the plan's: {}, {}, {})",
                          planner::ToString(a.solver), a.starts, a.seed,
                          planner::ToString(b.solver), b.starts, b.seed);
  }
  if (!differs.empty()) {
    throw std::invalid_argument(
        fmt::format("scene: not the scene this plan was made with: {}; use plan.to_json() (or "
                    "plan.scene), which holds the weights and options it was made with",
                    differs));
  }
}

std::string PlanJsonText(const Scene& scene, const PlanResult& plan) {
  return planner::PlanToJson(scene, plan).dump(2) + "\n";
}

py::object PlanDict(const std::string& json_text) {
  return py::module_::import("json").attr("loads")(json_text);
}

}  // namespace

void BindPlan(py::module_& m) {
  // ---- Results ----
  py::class_<planner::Placement>(m, "Placement", "Base positions (m) and tool rolls (rad).")
      .def(py::init(&PlacementFrom), py::arg("base_xy"), py::arg("rolls"))
      .def_property_readonly("base_xy", &BaseXyArray, "(robots, 2), m in W")
      .def_property_readonly(
          "rolls", [](const planner::Placement& p) { return RollArray(p, false); },
          "(robots, 1) or (robots, trajectories), rad");

  py::class_<planner::ClearanceRecord>(m, "Clearance", "Smallest distance between two bodies.")
      .def_readonly("distance", &planner::ClearanceRecord::distance, "m, <= 0 in contact")
      .def_readonly("body_a", &planner::ClearanceRecord::body_a)
      .def_readonly("body_b", &planner::ClearanceRecord::body_b)
      .def_readonly("s", &planner::ClearanceRecord::s, "where along the insertion, 0 .. 1")
      .def("__repr__", [](const planner::ClearanceRecord& c) {
        return fmt::format("<roboplace.Clearance {:.4f} m {} - {}>", c.distance, c.body_a,
                           c.body_b);
      });

  py::class_<planner::TrajectoryCheck>(m, "TrajectoryCheck",
                                       "The execution check of one trajectory.")
      .def_readonly("name", &planner::TrajectoryCheck::name)
      .def_readonly("ok", &planner::TrajectoryCheck::ok)
      .def_readonly("failure", &planner::TrajectoryCheck::failure, "'' when ok")
      .def_readonly("detail", &planner::TrajectoryCheck::detail)
      .def_readonly("failure_s", &planner::TrajectoryCheck::failure_s)
      .def_readonly("failure_robot", &planner::TrajectoryCheck::failure_robot)
      .def_readonly("failure_joint", &planner::TrajectoryCheck::failure_joint)
      .def_readonly("failure_value", &planner::TrajectoryCheck::failure_value)
      .def_readonly("failure_bodies", &planner::TrajectoryCheck::failure_bodies)
      .def_readonly("samples", &planner::TrajectoryCheck::samples)
      .def_readonly("min_clearance", &planner::TrajectoryCheck::min_clearance)
      .def_readonly("min_clearance_q", &planner::TrajectoryCheck::min_clearance_q)
      .def_readonly("j5_distance", &planner::TrajectoryCheck::j5_distance)
      .def_readonly("worst_condition_number", &planner::TrajectoryCheck::worst_condition_number)
      .def_readonly("min_joint_margin", &planner::TrajectoryCheck::min_joint_margin, "rad")
      .def_readonly("clearance_profile", &planner::TrajectoryCheck::clearance_profile,
                    "[(s, clearance m)] per sample")
      .def_readonly("fallback", &planner::TrajectoryCheck::fallback)
      .def_readonly("planned_failure", &planner::TrajectoryCheck::planned_failure)
      .def("__repr__", [](const planner::TrajectoryCheck& t) {
        return fmt::format("<roboplace.TrajectoryCheck {} {}>", t.name,
                           t.ok ? "pass" : "FAIL: " + t.failure);
      });

  py::class_<planner::RobustnessResult>(m, "Robustness",
                                        "The plan re-verified under perturbed patient poses.")
      .def_readonly("samples", &planner::RobustnessResult::samples)
      .def_readonly("executable_fraction", &planner::RobustnessResult::executable_fraction)
      .def_readonly("worst_min_clearance", &planner::RobustnessResult::worst_min_clearance)
      .def_readonly("translation", &planner::RobustnessResult::translation, "m")
      .def_readonly("rotation", &planner::RobustnessResult::rotation, "rad")
      .def_readonly("worst_failure", &planner::RobustnessResult::worst_failure);

  py::class_<planner::VerificationResult>(m, "Verification",
                                          "Every trajectory executed in simulation.")
      .def_readonly("trajectories", &planner::VerificationResult::trajectories)
      .def_readonly("execution_rate", &planner::VerificationResult::execution_rate)
      .def_readonly("min_clearance", &planner::VerificationResult::min_clearance)
      .def_readonly("robustness", &planner::VerificationResult::robustness)
      .def_property_readonly("all_pass", &planner::VerificationResult::all_pass)
      .def("__repr__", [](const planner::VerificationResult& v) {
        return fmt::format("<roboplace.Verification {:.0f} % executed, min clearance {:.4f} m>",
                           100.0 * v.execution_rate, v.min_clearance.distance);
      });

  py::class_<planner::PoseRecord>(m, "PoseRecord", "One robot at one point of one trajectory.")
      .def_readonly("robot", &planner::PoseRecord::robot, "index into scene.robot_names")
      .def_readonly("s", &planner::PoseRecord::s, "0 = entry, 1 = target")
      .def_readonly("reachable", &planner::PoseRecord::reachable)
      .def_readonly("q", &planner::PoseRecord::q, "rad")
      .def_property_readonly("branch",
                             [](const planner::PoseRecord& p) { return ToString(p.branch); })
      .def_readonly("condition_number", &planner::PoseRecord::condition_number)
      .def_readonly("phi", &planner::PoseRecord::phi)
      .def_readonly("p_WJ5", &planner::PoseRecord::p_WJ5, "m, origin of joint 5 in W");

  py::class_<planner::TrajectoryRecord>(m, "TrajectoryRecord", "Every pose of one trajectory.")
      .def_readonly("name", &planner::TrajectoryRecord::name)
      .def_readonly("poses", &planner::TrajectoryRecord::poses)
      .def_readonly("j5_distance", &planner::TrajectoryRecord::j5_distance)
      .def_readonly("reachable", &planner::TrajectoryRecord::reachable)
      .def_readonly("failure", &planner::TrajectoryRecord::failure);

  py::class_<planner::SolverRecord>(m, "SolverRecord", "What the search did.")
      .def_readonly("name", &planner::SolverRecord::name)
      .def_readonly("starts", &planner::SolverRecord::starts)
      .def_readonly("seed", &planner::SolverRecord::seed, "the seed of the search kept")
      .def_readonly("rounds", &planner::SolverRecord::rounds,
                    "searches run (replans after a failed check)")
      .def_readonly("evaluations", &planner::SolverRecord::evaluations)
      .def_readonly("seconds", &planner::SolverRecord::seconds, "wall time")
      .def_readonly("history", &planner::SolverRecord::history, "[(evaluation, best Q)]");

  py::class_<PlanRecord>(m, "Plan", "A plan: placement, Q and its terms, verification.")
      .def_property_readonly(
          "status", [](const PlanRecord& p) { return ToString(p.status); },
          "'feasible' or 'infeasible'")
      .def_property_readonly(
          "feasible",
          [](const PlanRecord& p) { return p.status == planner::PlanStatus::kFeasible; })
      .def_readonly("reason", &PlanRecord::reason, "why infeasible, '' when feasible")
      .def_property_readonly("Q", [](const PlanRecord& p) { return p.cost.Q; })
      .def_property_readonly(
          "c", [](const PlanRecord& p) { return ToArray(p.cost.c); },
          "mean normalized condition number per robot")
      .def_property_readonly(
          "phi", [](const PlanRecord& p) { return ToArray(p.cost.phi); },
          "joint-limit avoidance per robot")
      .def_property_readonly(
          "e", [](const PlanRecord& p) { return p.cost.e; }, "1/m")
      .def_property_readonly(
          "clearance", [](const PlanRecord& p) { return p.cost.clearance; },
          "the clearance penalty of Q (0 when clear or off)")
      .def_property_readonly(
          "base_xy", [](const PlanRecord& p) { return BaseXyArray(p.placement); },
          "(robots, 2), m in W")
      .def_property_readonly(
          "rolls", [](const PlanRecord& p) { return RollArray(p.placement, false); },
          "(robots, 1) or (robots, trajectories), rad")
      .def_property_readonly(
          "rolls_deg", [](const PlanRecord& p) { return RollArray(p.placement, true); },
          "rolls in degrees")
      .def_readonly("placement", &PlanRecord::placement)
      .def_readonly("trajectories", &PlanRecord::trajectories)
      .def_readonly("solver", &PlanRecord::solver)
      .def_readonly("verification", &PlanRecord::verification, "None when not verified")
      .def_property_readonly(
          "scene", [](const PlanRecord& p) { return Scene(*p.scene); },
          "a copy of the scene the plan was made with (weights and options as used)")
      .def(
          "to_json", [](const PlanRecord& p) { return PlanJsonText(*p.scene, p); },
          "the plan JSON (docs/plan-format.md), the bytes `roboplace plan --json` prints")
      .def(
          "to_dict", [](const PlanRecord& p) { return PlanDict(PlanJsonText(*p.scene, p)); },
          "the plan JSON as a dict")
      .def("__repr__", [](const PlanRecord& p) {
        return fmt::format("<roboplace.Plan {}, Q {:.6f}>", ToString(p.status), p.cost.Q);
      });

  // ---- Planning ----
  m.def("plan", &PlanScene, py::arg("scene"), py::arg("solver") = py::none(),
        py::arg("starts") = py::none(), py::arg("seed") = py::none(),
        py::arg("threads") = py::none(), py::arg("weights") = py::none(),
        "Plans and verifies the scene as `roboplace plan` does; the arguments given override "
        "the scene's options (solver 'auto' | 'nelder-mead' | 'ceres', starts, seed, threads "
        "1 .. 256 or 'auto', weights (k1, k2, k3)) for this plan only.");
  m.def(
      "evaluate",
      [](const Scene& scene, const planner::Placement& placement, bool verify) {
        const planner::Placement fitted = FitPlacement(scene, placement);
        PlanRecord evaluation;
        evaluation.scene = std::make_shared<const Scene>(scene);
        py::gil_scoped_release release;
        static_cast<PlanResult&>(evaluation) =
            planner::EvaluateScenePlacement(*evaluation.scene, fitted);
        if (verify) VerifyIntoPlan(*evaluation.scene, &evaluation);
        return evaluation;
      },
      py::arg("scene"), py::arg("placement"), py::arg("verify") = true,
      "Q, its terms and every pose at a placement, verified as a plan is (`roboplace evaluate`).");
  m.def(
      "verify",
      [](const Scene& scene, const PlanRecord& plan) {
        CheckPlanFits(scene, plan);
        const Scene scene_copy = scene;
        const PlanResult plan_copy = plan;
        py::gil_scoped_release release;
        return planner::VerifyPlan(scene_copy, plan_copy);
      },
      py::arg("scene"), py::arg("plan"),
      "Executes every trajectory of the plan in simulation (`roboplace check`).");
  m.def(
      "plan_to_json",
      [](const Scene& scene, const PlanRecord& plan) {
        CheckPlanScene(scene, plan);
        return PlanJsonText(scene, plan);
      },
      py::arg("scene"), py::arg("plan"),
      "The plan JSON (docs/plan-format.md), the bytes `roboplace plan --json` prints; the scene "
      "must be the one planned, with the weights and options the plan was made with.");
  m.def(
      "plan_to_dict",
      [](const Scene& scene, const PlanRecord& plan) {
        CheckPlanScene(scene, plan);
        return PlanDict(PlanJsonText(scene, plan));
      },
      py::arg("scene"), py::arg("plan"), "The plan JSON as a dict (plan_to_json's rules).");
}

}  // namespace roboplace::python
