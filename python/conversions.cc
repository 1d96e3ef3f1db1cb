// Conversions between Python values and the library's: exceptions with their causes, numpy
// arrays, placements, and the planning options of plan() and sweep().
#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.h"
#include "roboplace/planner/optimizer.h"

namespace roboplace::python {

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

// ---- Planning options --------------------------------------------------------------------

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
// copy of the scene, which is then validated, as app/commands/cmd_plan.cc's RunPlan does.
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

}  // namespace roboplace::python
