// The Python module's parts (private to python/): the conversions between Python values and the
// library's (errors, arrays, placements, planning options; conversions.cc), the handles Python
// holds (a robot, a plan with its scene), and one Bind* function per area, called in this order
// by module.cc: robots and kinematics (bind_robot.cc), scenes (bind_scene.cc), results and
// planning (bind_plan.cc), sweeps (bind_sweep.cc).
#pragma once

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "roboplace/core/conditioning.h"
#include "roboplace/core/robot.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"

namespace py = pybind11;

namespace roboplace::python {

using planner::PlanResult;
using planner::Scene;

// ---- Errors ------------------------------------------------------------------------------

/// e's message followed by its nested causes, one "caused by" line each.
std::string MessageWithCauses(const std::exception& e);
/// std::invalid_argument to ValueError, every other std::exception to RuntimeError.
void TranslateException(std::exception_ptr error);

// Runs `work` on its own thread with the GIL released, polling for Ctrl-C: on a signal, sets
// *cancel, waits for the work to stop and raises the KeyboardInterrupt. The work's exceptions are
// rethrown here, on the caller's thread.
template <typename Work>
auto RunInterruptibly(std::atomic<bool>* cancel, Work work) -> decltype(work()) {
  auto result = std::async(std::launch::async, std::move(work));
  for (;;) {
    bool ready = false;
    {
      py::gil_scoped_release release;
      ready = result.wait_for(std::chrono::milliseconds(50)) == std::future_status::ready;
    }
    if (ready) return result.get();
    if (PyErr_CheckSignals() != 0) {
      cancel->store(true);
      {
        py::gil_scoped_release release;
        result.wait();
      }
      throw py::error_already_set();
    }
  }
}

// ---- Arrays in and out -------------------------------------------------------------------

/// q (6,) in rad from an array-like; throws naming `what`.
JointVector JointsFrom(const py::handle& value, const std::string& what);
/// A rigid transform from a 4x4 homogeneous matrix (rotation re-orthonormalised).
Isometry3 PoseFrom(const py::handle& value, const std::string& what);
py::array_t<double> ToArray(const std::vector<double>& values);
/// (robots, 2): x, y of each base in W, m.
py::array_t<double> BaseXyArray(const planner::Placement& placement);
/// (robots, rolls): one column with a roll per robot, one per trajectory otherwise; rad or deg.
py::array_t<double> RollArray(const planner::Placement& placement, bool degrees);
/// Placement(base_xy, rolls): base_xy (robots, 2) in m; rolls one entry per robot, rad.
planner::Placement PlacementFrom(const py::handle& base_xy, const py::handle& rolls);
/// The placement fitted to the scene's robots and roll counts; throws std::invalid_argument.
planner::Placement FitPlacement(const Scene& scene, planner::Placement placement);

// ---- Planning options --------------------------------------------------------------------

/// The weights as Python sees them: every field, by its C++ (and scene file) name.
inline constexpr std::pair<const char*, double planner::Weights::*> kWeightFields[] = {
    {"k1", &planner::Weights::k1},
    {"k2", &planner::Weights::k2},
    {"k3", &planner::Weights::k3},
    {"k_clearance", &planner::Weights::k_clearance},
    {"clearance_margin", &planner::Weights::clearance_margin}};

void CheckWeight(const char* name, double value);
planner::SolverKind ParseSolver(const std::string& text);
void CheckStarts(long long starts);
unsigned SeedFrom(long long seed);
/// threads: an int 1 .. 256, or 0 or "auto" (one per hardware thread).
int ThreadsFrom(const py::handle& value);
/// The options of `roboplace plan` applied to a copy of the scene, which is then validated.
Scene SceneWithOptions(const Scene& scene, const std::optional<std::string>& solver,
                       const std::optional<long long>& starts, const std::optional<long long>& seed,
                       const py::object& threads, const py::object& weights);

// ---- Handles -----------------------------------------------------------------------------

// A robot for fk/ik/condition_number: the immutable model, shared with the scene it came from,
// and the characteristic length L that normalizes its Jacobian (the scene's; for load_robot
// computed on first use).
struct RobotHandle {
  std::shared_ptr<const Robot> robot;
  double characteristic_length = std::numeric_limits<double>::quiet_NaN();

  double CharacteristicLength() {
    // Computed with the GIL held: no two threads fill the cache at once.
    if (std::isnan(characteristic_length)) {
      characteristic_length = ComputeCharacteristicLength(*robot).length;
    }
    return characteristic_length;
  }
};

// A plan as Python holds it: the result and the scene it was made with (its weights and options
// after plan()'s arguments), which the plan JSON records.
struct PlanRecord : PlanResult {
  std::shared_ptr<const Scene> scene;
};

// ---- Bindings ----------------------------------------------------------------------------

/// Robot, load_robot, fk, jacobian, ik, condition_number.
void BindRobot(py::module_& m);
/// Weights, PlanOptions, Scene, load_scene, load_scene_from_string.
void BindScene(py::module_& m);
/// The result classes (Placement, Verification, Plan, ...) and plan, evaluate, verify, plan_to_*.
void BindPlan(py::module_& m);
/// sweep, sweep_columns.
void BindSweep(py::module_& m);

}  // namespace roboplace::python
