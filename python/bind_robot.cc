// The Python module's robots and kinematics: Robot, load_robot, fk, jacobian, ik,
// condition_number.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "bindings.h"
#include "roboplace/core/conditioning.h"
#include "roboplace/core/ik.h"
#include "roboplace/core/kinematics.h"
#include "roboplace/core/urdf_loader.h"

namespace roboplace::python {

void BindRobot(py::module_& m) {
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

}  // namespace roboplace::python
