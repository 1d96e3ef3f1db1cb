// The Python module `roboplace` (docs/python.md): scenes, planning, evaluation, verification,
// weight sweeps and the kinematics of one robot, over roboplace::planner and roboplace::core.
//
// The names mirror the C++ API in snake_case (LoadScene -> load_scene, VerifyPlan -> verify,
// PlanToJson -> plan_to_json). Units are the library's: metres and radians; only the sweep rows
// carry degrees, in their *_deg columns, as the CSV does. Arrays go in and out as numpy float64
// arrays: joint positions (6,), poses 4x4 homogeneous matrices, base positions (robots, 2).
//
// plan() does what `roboplace plan` does (app/commands/cmd_plan.cc): the scene's options overridden
// by the arguments given, the scene validated, planned, and a feasible plan verified and marked
// infeasible when the verification fails, so that plan_to_json() gives the bytes `roboplace plan
// --json` prints. C++ exceptions reach Python with their messages and nested causes (one
// "caused by" line each, as the CLI prints them): std::invalid_argument as ValueError, every
// other std::exception as RuntimeError. The long calls (load_scene, plan, evaluate, verify,
// sweep) release the GIL, and plan() and sweep() stop at Ctrl-C (KeyboardInterrupt).
//
// The bindings are in one file per area (bindings.h); this file names the module.
#include <fmt/format.h>

#include "bindings.h"

PYBIND11_MODULE(roboplace, m) {
  using namespace roboplace::python;

  m.doc() = "roboplace: where to place collaborating robot arms around a patient (docs/python.md).";
  m.attr("__version__") = ROBOPLACE_VERSION;
  py::register_exception_translator(&TranslateException);

  BindRobot(m);
  BindScene(m);
  BindPlan(m);
  BindSweep(m);
}
