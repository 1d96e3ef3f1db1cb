// The Python module `roboplace` (docs/python.md): scenes, planning, evaluation, verification,
// weight sweeps and the kinematics of one robot, over roboplace::planner and roboplace::core.
//
// The names mirror the C++ API in snake_case (LoadScene -> load_scene, VerifyPlan -> verify,
// PlanToJson -> plan_to_json). Units are the library's: metres and radians; only the sweep rows
// carry degrees, in their *_deg columns, as the CSV does. Arrays go in and out as numpy float64
// arrays: joint positions (6,), poses 4x4 homogeneous matrices, base positions (robots, 2).
//
// plan() does what `roboplace plan` does (app/cmd_plan.cc): the scene's options overridden by the
// arguments given, the scene validated, planned, and a feasible plan verified and marked
// infeasible when the verification fails, so that plan_to_json() gives the bytes `roboplace plan
// --json` prints. C++ exceptions reach Python with their messages and nested causes (one
// "caused by" line each, as the CLI prints them): std::invalid_argument as ValueError, every
// other std::exception as RuntimeError. The long calls (load_scene, plan, evaluate, verify,
// sweep) release the GIL, and plan() and sweep() stop at Ctrl-C (KeyboardInterrupt).
#include <fmt/format.h>
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/robot.h"
#include "roboplace/core/urdf_loader.h"
#include "roboplace/planner/cost.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/placement.h"
#include "roboplace/planner/plan.h"
#include "roboplace/planner/scene.h"
#include "roboplace/planner/sweep.h"
#include "roboplace/planner/verify.h"

namespace py = pybind11;

namespace roboplace::python {
namespace {

using planner::PlanResult;
using planner::Scene;

// ---- Errors ------------------------------------------------------------------------------

// e's message followed by its nested causes, one "caused by" line each; a cause whose text is
// already in the message is not repeated (as the CLI's PrintErrorChain).
void AppendCauses(const std::exception& e, std::string* message) {
  try {
    std::rethrow_if_nested(e);
  } catch (const std::exception& cause) {
    const std::string what = cause.what();
    if (message->find(what) == std::string::npos) *message += "\n  caused by: " + what;
    AppendCauses(cause, message);
  } catch (...) {
    *message += "\n  caused by: unknown error";
  }
}

std::string MessageWithCauses(const std::exception& e) {
  std::string message = e.what();
  AppendCauses(e, &message);
  return message;
}

void TranslateException(std::exception_ptr error) {
  try {
    if (error) std::rethrow_exception(error);
  } catch (const py::builtin_exception&) {
    throw;  // pybind11's own (value_error, key_error, ...): its translator knows them.
  } catch (const py::error_already_set&) {
    throw;
  } catch (const std::invalid_argument& e) {
    PyErr_SetString(PyExc_ValueError, MessageWithCauses(e).c_str());
  } catch (const std::exception& e) {
    PyErr_SetString(PyExc_RuntimeError, MessageWithCauses(e).c_str());
  }
}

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

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string ShapeText(const DoubleArray& a) {
  std::string text = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) {
    text += (k > 0 ? ", " : "") + std::to_string(a.shape(k));
  }
  return text + (a.ndim() == 1 ? ",)" : ")");
}

// A float64 view of an array-like; throws naming `what` when it is not numbers.
DoubleArray NumbersFrom(const py::handle& value, const std::string& what) {
  DoubleArray a = DoubleArray::ensure(value);
  if (!a) {
    throw std::invalid_argument(fmt::format("{}: expected an array of numbers, got {}", what,
                                            std::string(py::repr(value))));
  }
  return a;
}

void CheckFinite(const DoubleArray& a, const std::string& what) {
  for (py::ssize_t i = 0; i < a.size(); ++i) {
    if (!std::isfinite(a.data()[i])) {
      throw std::invalid_argument(fmt::format("{}: value {} is not finite", what, i + 1));
    }
  }
}

JointVector JointsFrom(const py::handle& value, const std::string& what) {
  const DoubleArray a = NumbersFrom(value, what);
  if (a.ndim() != 1 || a.shape(0) != kNumJoints) {
    throw std::invalid_argument(fmt::format("{}: expected {} joint positions (rad), got shape {}",
                                            what, kNumJoints, ShapeText(a)));
  }
  CheckFinite(a, what);
  JointVector q;
  for (int k = 0; k < kNumJoints; ++k) q[k] = a.data()[k];
  return q;
}

// A rigid transform from a 4x4 homogeneous matrix, with the checks of `roboplace robot ik
// --batch`; the rotation is re-orthonormalised so that rounding in the input does not reach IK.
Isometry3 PoseFrom(const py::handle& value, const std::string& what) {
  const DoubleArray a = NumbersFrom(value, what);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) {
    throw std::invalid_argument(
        fmt::format("{}: expected a 4x4 homogeneous matrix, got shape {}", what, ShapeText(a)));
  }
  CheckFinite(a, what);
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) M(r, c) = a.data()[4 * r + c];
  }
  const Matrix3 R = M.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Matrix3::Identity()).norm() > 1e-6 || R.determinant() < 0 ||
      (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-12) {
    throw std::invalid_argument(fmt::format(
        "{}: not a rigid transform (rotation not orthonormal or last row not 0 0 0 1)", what));
  }
  Isometry3 X = Isometry3::Identity();
  X.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
  X.translation() = M.topRightCorner<3, 1>();
  return X;
}

py::array_t<double> ToArray(const std::vector<double>& values) {
  return py::array_t<double>(static_cast<py::ssize_t>(values.size()), values.data());
}

// (robots, 2): x, y of each base in W, m.
py::array_t<double> BaseXyArray(const planner::Placement& placement) {
  const auto robots = static_cast<py::ssize_t>(placement.base_xy.size());
  py::array_t<double> xy({robots, py::ssize_t{2}});
  auto view = xy.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < robots; ++r) {
    view(r, 0) = placement.base_xy[r].x();
    view(r, 1) = placement.base_xy[r].y();
  }
  return xy;
}

// (robots, rolls): one column with a roll per robot, one per trajectory otherwise; rad or deg.
py::array_t<double> RollArray(const planner::Placement& placement, bool degrees) {
  const auto robots = static_cast<py::ssize_t>(placement.roll.size());
  const auto columns = robots > 0 ? static_cast<py::ssize_t>(placement.roll[0].size()) : 0;
  for (const auto& rolls : placement.roll) {
    if (static_cast<py::ssize_t>(rolls.size()) != columns) {
      throw std::invalid_argument("placement: the robots have different numbers of rolls");
    }
  }
  py::array_t<double> out({robots, columns});
  auto view = out.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < robots; ++r) {
    for (py::ssize_t i = 0; i < columns; ++i) {
      const double roll = placement.roll[r][i];
      view(r, i) = degrees ? RadToDeg(roll) : roll;
    }
  }
  return out;
}

// Placement(base_xy, rolls): base_xy (robots, 2) in m; rolls one entry per robot, each a number
// or a sequence (one per trajectory), rad.
planner::Placement PlacementFrom(const py::handle& base_xy, const py::handle& rolls) {
  const DoubleArray xy = NumbersFrom(base_xy, "base_xy");
  if (xy.ndim() != 2 || xy.shape(1) != 2) {
    throw std::invalid_argument(
        fmt::format("base_xy: expected shape (robots, 2), got {}", ShapeText(xy)));
  }
  CheckFinite(xy, "base_xy");
  planner::Placement placement;
  for (py::ssize_t r = 0; r < xy.shape(0); ++r) {
    placement.base_xy.emplace_back(xy.data()[2 * r], xy.data()[2 * r + 1]);
  }
  if (!py::isinstance<py::sequence>(rolls) || py::isinstance<py::str>(rolls)) {
    throw std::invalid_argument(
        fmt::format("rolls: expected one entry per robot, got {}", std::string(py::repr(rolls))));
  }
  for (const py::handle& item : py::reinterpret_borrow<py::sequence>(rolls)) {
    const std::string what = fmt::format("rolls[{}]", placement.roll.size());
    const DoubleArray a = NumbersFrom(item, what);
    if (a.ndim() > 1 || a.size() == 0) {
      throw std::invalid_argument(fmt::format(
          "{}: expected a roll or a list of rolls (rad), got shape {}", what, ShapeText(a)));
    }
    CheckFinite(a, what);
    placement.roll.emplace_back(a.data(), a.data() + a.size());
  }
  if (placement.roll.size() != placement.base_xy.size()) {
    throw std::invalid_argument(fmt::format("rolls: {} entries for {} robots in base_xy",
                                            placement.roll.size(), placement.base_xy.size()));
  }
  return placement;
}

// Throws std::invalid_argument unless the placement has the scene's robots and roll counts: one
// roll per robot, or with one roll per trajectory that many (one roll of a robot then holds on
// every trajectory, as `roboplace evaluate` accepts it).
planner::Placement FitPlacement(const Scene& scene, planner::Placement placement) {
  const std::size_t robots = scene.robots.size();
  const std::size_t trajectories = scene.trajectories.size();
  if (placement.base_xy.size() != robots) {
    throw std::invalid_argument(
        fmt::format("placement: {} base position(s), the scene has {} robots",
                    placement.base_xy.size(), robots));
  }
  const bool per_trajectory = scene.options.roll == planner::RollMode::kPerTrajectory;
  for (std::size_t r = 0; r < robots; ++r) {
    std::vector<double>& rolls = placement.roll[r];
    if (per_trajectory && rolls.size() == 1) rolls.assign(trajectories, rolls[0]);
    const std::size_t expected = per_trajectory ? trajectories : 1;
    if (rolls.size() != expected) {
      throw std::invalid_argument(fmt::format(
          "placement: robot '{}' has {} roll(s), the scene ({}) takes {}", scene.robots[r].name,
          rolls.size(), planner::ToString(scene.options.roll), expected));
    }
  }
  return placement;
}

// ---- Robots ------------------------------------------------------------------------------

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

// ---- Planning ----------------------------------------------------------------------------

// A plan made here is verified as `roboplace plan` verifies its plan (planner::VerifyIntoPlan):
// the same status, reason and bytes.
using planner::VerifyIntoPlan;

// The weights as Python sees them: every field, by its C++ (and scene file) name.
constexpr std::pair<const char*, double planner::Weights::*> kWeightFields[] = {
    {"k1", &planner::Weights::k1},
    {"k2", &planner::Weights::k2},
    {"k3", &planner::Weights::k3},
    {"k_clearance", &planner::Weights::k_clearance},
    {"clearance_margin", &planner::Weights::clearance_margin}};

void CheckWeight(const char* name, double value) {
  if (!std::isfinite(value) || value < 0.0) {
    throw std::invalid_argument(
        fmt::format("weights.{}: must be a finite number >= 0, got {}", name, value));
  }
}

planner::SolverKind ParseSolver(const std::string& text) {
  if (text == "auto") return planner::SolverKind::kAuto;
  if (text == "nelder-mead") return planner::SolverKind::kNelderMead;
  if (text == "ceres") return planner::SolverKind::kCeres;
  throw std::invalid_argument(
      fmt::format("solver: expected 'auto', 'nelder-mead' or 'ceres', got '{}'", text));
}

void CheckStarts(long long starts) {
  if (starts < 1 || starts > 100000) {
    throw std::invalid_argument(fmt::format("starts: expected 1 .. 100000, got {}", starts));
  }
}

unsigned SeedFrom(long long seed) {
  if (seed < 0 || seed > std::numeric_limits<unsigned>::max()) {
    throw std::invalid_argument(
        fmt::format("seed: expected 0 .. {}, got {}", std::numeric_limits<unsigned>::max(), seed));
  }
  return static_cast<unsigned>(seed);
}

// threads: an int 1 .. 256, or 0 or "auto" (one per hardware thread).
int ThreadsFrom(const py::handle& value) {
  if (py::isinstance<py::str>(value)) {
    const std::string text = value.cast<std::string>();
    if (text == "auto") return 0;
    throw std::invalid_argument(
        fmt::format("threads: expected 1 .. 256 or 'auto', got '{}'", text));
  }
  if (!py::isinstance<py::int_>(value) || py::isinstance<py::bool_>(value)) {
    throw std::invalid_argument(
        fmt::format("threads: expected 1 .. 256 or 'auto', got {}", std::string(py::repr(value))));
  }
  const long long n = value.cast<long long>();
  if (n < 0 || n > 256) {
    throw std::invalid_argument(fmt::format("threads: expected 1 .. 256 or 'auto', got {}", n));
  }
  return static_cast<int>(n);
}

// weights: (k1, k2, k3), the rest of the scene's weights kept, or a Weights object; the rules of
// `roboplace plan --weights`: finite, >= 0, not all zero.
planner::Weights WeightsFrom(const py::handle& value, const planner::Weights& base) {
  if (py::isinstance<planner::Weights>(value)) return value.cast<planner::Weights>();
  const DoubleArray a = NumbersFrom(value, "weights");
  if (a.ndim() != 1 || a.shape(0) != 3) {
    throw std::invalid_argument(
        fmt::format("weights: expected (k1, k2, k3), got shape {}", ShapeText(a)));
  }
  planner::Weights weights = base;
  CheckWeight("k1", weights.k1 = a.data()[0]);
  CheckWeight("k2", weights.k2 = a.data()[1]);
  CheckWeight("k3", weights.k3 = a.data()[2]);
  if (weights.k1 + weights.k2 + weights.k3 <= 0.0) {
    throw std::invalid_argument("weights: k1, k2, k3 are all zero");
  }
  return weights;
}

// The options of `roboplace plan` (--solver, --starts, --seed, --threads, --weights) applied to a
// copy of the scene, which is then validated, as app/cmd_plan.cc's RunPlan does.
Scene SceneWithOptions(const Scene& scene, const std::optional<std::string>& solver,
                       const std::optional<long long>& starts, const std::optional<long long>& seed,
                       const py::object& threads, const py::object& weights) {
  Scene copy = scene;
  if (solver) copy.options.solver = ParseSolver(*solver);
  if (starts) {
    CheckStarts(*starts);
    copy.options.starts = static_cast<int>(*starts);
  }
  if (seed) copy.options.seed = SeedFrom(*seed);
  if (!threads.is_none()) copy.options.threads = ThreadsFrom(threads);
  if (!weights.is_none()) copy.weights = WeightsFrom(weights, copy.weights);
  planner::ValidateScene(copy);
  return copy;
}

// A plan as Python holds it: the result and the scene it was made with (its weights and options
// after plan()'s arguments), which the plan JSON records.
struct PlanRecord : PlanResult {
  std::shared_ptr<const Scene> scene;
};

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
                                       PlanResult plan = planner::Plan(*planned, settings);
                                       if (!cancel.load()) VerifyIntoPlan(*planned, &plan);
                                       return plan;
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

// ---- Sweeps ------------------------------------------------------------------------------

// One row as {column: value} with the CSV's columns (SweepCsvHeader) in its order: numbers as
// floats (NaN where the CSV field is empty), id as int, feasible as bool, reason as str.
py::dict SweepRowDict(const std::vector<std::string>& header, const planner::SweepRow& row) {
  std::vector<py::object> values = {py::int_(row.id), py::float_(row.k1), py::float_(row.k2),
                                    py::float_(row.k3), py::float_(row.Q)};
  for (double v : row.c) values.push_back(py::float_(v));
  for (double v : row.phi) values.push_back(py::float_(v));
  for (double v : {row.e, row.min_j5_distance, row.min_clearance, row.execution_rate}) {
    values.push_back(py::float_(v));
  }
  values.push_back(py::bool_(row.feasible));
  for (std::size_t r = 0; r < row.x.size() && r < row.y.size(); ++r) {
    values.push_back(py::float_(row.x[r]));
    values.push_back(py::float_(row.y[r]));
  }
  for (const auto& rolls : row.roll_deg) {
    for (double v : rolls) values.push_back(py::float_(v));
  }
  values.push_back(py::str(row.reason));
  values.push_back(py::float_(row.seconds));
  if (values.size() != header.size()) {
    throw std::logic_error(fmt::format("sweep row {}: {} values for {} columns", row.id,
                                       values.size(), header.size()));
  }
  py::dict dict;
  for (std::size_t i = 0; i < header.size(); ++i) dict[py::str(header[i])] = values[i];
  return dict;
}

py::list Sweep(const Scene& scene, const std::string& k_step, const std::string& k1,
               const std::string& k2, const std::string& k3,
               const std::optional<std::string>& shard, int jobs,
               const std::optional<std::string>& solver, const std::optional<long long>& starts,
               const std::optional<long long>& seed) {
  if (jobs < 1) throw std::invalid_argument(fmt::format("jobs: must be >= 1, got {}", jobs));
  // As `roboplace sweep`: the grid sets the weights and each point plans with one thread.
  const Scene swept = SceneWithOptions(scene, solver, starts, seed, py::none(), py::none());
  const planner::SweepGrid grid = planner::MakeSweepGrid({k_step, k1, k2, k3});
  const planner::Shard part = shard ? planner::ParseShard(*shard) : planner::Shard{};
  const std::vector<planner::SweepPoint> points = planner::ShardPoints(grid, part);
  std::atomic<bool> cancel{false};
  const std::vector<planner::SweepRow> rows =
      RunInterruptibly(&cancel, [&swept, &points, jobs, &cancel] {
        return planner::RunSweep(swept, points, {jobs, &cancel});
      });
  const std::vector<std::string> header = planner::SweepCsvHeader(planner::SweepLayoutOf(swept));
  py::list out;
  for (const planner::SweepRow& row : rows) out.append(SweepRowDict(header, row));
  return out;
}

std::string ReprScene(const Scene& scene) {
  return fmt::format("<roboplace.Scene '{}': {} robot(s), {} trajectories>", scene.name,
                     scene.robots.size(), scene.trajectories.size());
}

}  // namespace
}  // namespace roboplace::python

PYBIND11_MODULE(roboplace, m) {
  using namespace roboplace;
  using namespace roboplace::python;
  using planner::Scene;

  m.doc() = "roboplace: where to place collaborating robot arms around a patient (docs/python.md).";
  m.attr("__version__") = ROBOPLACE_VERSION;
  py::register_exception_translator(&TranslateException);

  // ---- Scene ----
  py::class_<planner::Weights> weights(m, "Weights",
                                       "Weights of Q = k1 sum(c) + k2 sum(phi) + k3 e + "
                                       "k_clearance clearance; setting one checks it is finite "
                                       "and >= 0.");
  weights.def(py::init<>())
      .def(py::init(
               [](double k1, double k2, double k3, double k_clearance, double clearance_margin) {
                 const planner::Weights w{k1, k2, k3, k_clearance, clearance_margin};
                 for (const auto& [name, field] : kWeightFields) CheckWeight(name, w.*field);
                 return w;
               }),
           py::arg("k1"), py::arg("k2"), py::arg("k3"), py::arg("k_clearance") = 100.0,
           py::arg("clearance_margin") = 0.02)
      .def("__repr__", [](const planner::Weights& w) {
        return fmt::format("Weights(k1={}, k2={}, k3={}, k_clearance={}, clearance_margin={})",
                           w.k1, w.k2, w.k3, w.k_clearance, w.clearance_margin);
      });
  for (const auto& [name, field] : kWeightFields) {
    weights.def_property(
        name, [field = field](const planner::Weights& w) { return w.*field; },
        [name = name, field = field](planner::Weights& w, double value) {
          CheckWeight(name, value);
          w.*field = value;
        });
  }

  py::class_<planner::PlanOptions>(m, "PlanOptions", "The scene's planning options.")
      .def_property(
          "solver", [](const planner::PlanOptions& o) { return planner::ToString(o.solver); },
          [](planner::PlanOptions& o, const std::string& text) { o.solver = ParseSolver(text); },
          "'auto', 'nelder-mead' or 'ceres'")
      .def_property(
          "starts", [](const planner::PlanOptions& o) { return o.starts; },
          [](planner::PlanOptions& o, long long starts) {
            CheckStarts(starts);
            o.starts = static_cast<int>(starts);
          },
          "multi-start searches")
      .def_property(
          "seed", [](const planner::PlanOptions& o) { return o.seed; },
          [](planner::PlanOptions& o, long long seed) { o.seed = SeedFrom(seed); },
          "seed of every random choice: same seed, same plan")
      .def_property(
          "threads", [](const planner::PlanOptions& o) { return o.threads; },
          [](planner::PlanOptions& o, const py::object& value) { o.threads = ThreadsFrom(value); },
          "worker threads, 0 = one per hardware thread; the plan does not depend on it")
      .def_property_readonly(
          "roll", [](const planner::PlanOptions& o) { return planner::ToString(o.roll); })
      .def_readonly("insertion_samples", &planner::PlanOptions::insertion_samples)
      .def_readonly("max_evaluations", &planner::PlanOptions::max_evaluations);

  py::class_<RobotHandle>(m, "Robot", "A 6-DOF arm with its tool: load_robot() or Scene.robot().")
      .def_property_readonly("name", [](const RobotHandle& h) { return h.robot->name(); })
      .def_property_readonly("source", [](const RobotHandle& h) { return h.robot->source(); })
      .def_property_readonly("tool", [](const RobotHandle& h) { return h.robot->tool().name; })
      .def_property_readonly("base_link", [](const RobotHandle& h) { return h.robot->base_link(); })
      .def_property_readonly("tip_link", [](const RobotHandle& h) { return h.robot->tip_link(); })
      .def_property_readonly("joint_names",
                             [](const RobotHandle& h) {
                               std::vector<std::string> names;
                               for (const ChainJoint& j : h.robot->joints())
                                 names.push_back(j.name);
                               return names;
                             })
      .def_property_readonly("lower_limits",
                             [](const RobotHandle& h) { return h.robot->lower_limits(); })
      .def_property_readonly("upper_limits",
                             [](const RobotHandle& h) { return h.robot->upper_limits(); })
      .def_property_readonly(
          "ik_kind", [](const RobotHandle& h) { return ToString(h.robot->ik_model().kind); })
      .def_property_readonly("characteristic_length", &RobotHandle::CharacteristicLength,
                             "L in m, which normalizes the Jacobian (the scene's for a scene "
                             "robot; computed on first use for load_robot)")
      .def("__repr__", [](const RobotHandle& h) {
        return fmt::format("<roboplace.Robot '{}' with tool '{}'>", h.robot->name(),
                           h.robot->tool().name);
      });

  py::class_<Scene>(m, "Scene", "A planning scene: load_scene(path).")
      .def_readonly("name", &Scene::name)
      .def_readonly("source", &Scene::source)
      .def_property_readonly("robot_names",
                             [](const Scene& s) {
                               std::vector<std::string> names;
                               for (const auto& r : s.robots) names.push_back(r.name);
                               return names;
                             })
      .def_property_readonly("robot_roles",
                             [](const Scene& s) {
                               std::vector<std::string> roles;
                               for (const auto& r : s.robots) roles.push_back(ToString(r.role));
                               return roles;
                             })
      .def_property_readonly("trajectory_names",
                             [](const Scene& s) {
                               std::vector<std::string> names;
                               for (const auto& t : s.trajectories) names.push_back(t.name);
                               return names;
                             })
      .def_readwrite("weights", &Scene::weights,
                     "the weights; scene.weights.k1 = 0.2 changes this scene")
      .def_readwrite("options", &Scene::options)
      .def(
          "robot",
          [](const Scene& s, const std::string& name) {
            const int r = s.FindRobot(name);
            if (r < 0) {
              std::string names;
              for (const auto& robot : s.robots) names += (names.empty() ? "" : ", ") + robot.name;
              throw std::invalid_argument(
                  fmt::format("scene '{}': no robot named '{}' (robots: {})", s.name, name, names));
            }
            return RobotHandle{s.robots[r].robot, s.robots[r].characteristic_length};
          },
          py::arg("name"), "the robot of that name, with the scene's characteristic length")
      .def("validate", &planner::ValidateScene, "raises when the scene is not consistent")
      .def("copy", [](const Scene& s) { return s; })
      .def("__copy__", [](const Scene& s) { return s; })
      .def(
          "__deepcopy__", [](const Scene& s, const py::dict&) { return s; }, py::arg("memo"))
      .def("__repr__", &ReprScene);

  m.def(
      "load_scene",
      [](const std::filesystem::path& path) {
        py::gil_scoped_release release;
        return planner::LoadScene(path.string());
      },
      py::arg("path"), "Reads a scene YAML file (docs/scene-format.md) and loads its robots.");
  m.def(
      "load_scene_from_string",
      [](const std::string& yaml, const std::string& source) {
        py::gil_scoped_release release;
        return planner::LoadSceneFromString(yaml, source);
      },
      py::arg("yaml"), py::arg("source"),
      "A scene from YAML text; `source` names it in messages and anchors relative paths.");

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

  m.def("sweep", &Sweep, py::arg("scene"), py::arg("k_step") = "0.1", py::arg("k1") = "",
        py::arg("k2") = "", py::arg("k3") = "", py::arg("shard") = py::none(), py::arg("jobs") = 1,
        py::arg("solver") = py::none(), py::arg("starts") = py::none(),
        py::arg("seed") = py::none(),
        "Plans and verifies every weight triple of the grid (`roboplace sweep`, docs/sweeps.md); "
        "ranges 'A:B:STEP', shard 'I/N'. Returns one dict per point, sorted by id, with the "
        "CSV's columns.");
  m.def(
      "sweep_columns",
      [](const Scene& scene) { return planner::SweepCsvHeader(planner::SweepLayoutOf(scene)); },
      py::arg("scene"), "The columns of the scene's sweep rows, in CSV order.");

  // ---- Kinematics ----
  m.def(
      "load_robot",
      [](const std::filesystem::path& urdf, const std::optional<std::filesystem::path>& tool,
         const std::string& base_link, const std::string& tip_link,
         const std::vector<std::string>& package_paths, bool kinematics_only) {
        RobotLoadOptions options;
        options.base_link = base_link;
        options.tip_link = tip_link;
        options.package_paths = package_paths;
        options.kinematics_only = kinematics_only;
        if (tool) options.tool_file = tool->string();
        py::gil_scoped_release release;
        return RobotHandle{
            std::make_shared<const Robot>(LoadRobotFromUrdf(urdf.string(), options))};
      },
      py::arg("urdf"), py::arg("tool") = py::none(), py::arg("base_link") = "",
      py::arg("tip_link") = "", py::arg("package_paths") = std::vector<std::string>{},
      py::arg("kinematics_only") = false,
      "Loads a robot from its URDF (`roboplace robot info`'s options), with a tool YAML.");
  m.def(
      "fk",
      [](const RobotHandle& robot, const py::object& q) {
        const Eigen::Matrix4d X_BT = TcpPose(*robot.robot, JointsFrom(q, "q")).matrix();
        return X_BT;
      },
      py::arg("robot"), py::arg("q"), "X_BT: the TCP pose in the base frame at q (rad), 4x4.");
  m.def(
      "jacobian",
      [](const RobotHandle& robot, const py::object& q) {
        KinematicState state;
        ForwardKinematics(*robot.robot, JointsFrom(q, "q"), &state);
        const Jacobian J = TcpJacobian(state);
        return J;
      },
      py::arg("robot"), py::arg("q"),
      "The geometric TCP Jacobian in the base frame, linear rows first, 6x6.");
  m.def(
      "ik",
      [](const RobotHandle& robot, const py::object& X_BT, bool all_turns, const py::object& seed) {
        IkOptions options;
        options.all_turns = all_turns;
        if (!seed.is_none()) options.seed = JointsFrom(seed, "seed");
        IkResult result;
        InverseKinematics(*robot.robot, PoseFrom(X_BT, "X_BT"), options, &result);
        std::vector<std::pair<JointVector, std::string>> solutions;
        for (const IkSolution& s : result.solutions)
          solutions.emplace_back(s.q, ToString(s.branch));
        return solutions;
      },
      py::arg("robot"), py::arg("X_BT"), py::arg("all_turns") = true, py::arg("seed") = py::none(),
      "Every joint solution inside the limits for the TCP pose X_BT (4x4, base frame): a list "
      "of (q, branch), branch like 'front/up/noflip'; empty when unreachable.");
  m.def(
      "condition_number",
      [](RobotHandle& robot, const py::object& q, std::optional<double> characteristic_length) {
        const double L =
            characteristic_length ? *characteristic_length : robot.CharacteristicLength();
        if (!std::isfinite(L) || L <= 0.0) {
          throw std::invalid_argument(
              fmt::format("characteristic_length: must be positive, got {}", L));
        }
        KinematicState state;
        ForwardKinematics(*robot.robot, JointsFrom(q, "q"), &state);
        return ConditionNumber(NormalizedJacobian(TcpJacobian(state), L));
      },
      py::arg("robot"), py::arg("q"), py::arg("characteristic_length") = py::none(),
      "cond(diag(I/L, I) J(q)) >= 1 (inf when singular), with the robot's L unless given (m).");
}
