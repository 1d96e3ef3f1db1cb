// The Python module's scenes: Weights, PlanOptions, Scene and loading.
#include <fmt/format.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "bindings.h"

namespace roboplace::python {

namespace {

std::string ReprScene(const Scene& scene) {
  return fmt::format("<roboplace.Scene '{}': {} robot(s), {} trajectories>", scene.name,
                     scene.robots.size(), scene.trajectories.size());
}

}  // namespace

void BindScene(py::module_& m) {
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
      .def_readonly("max_evaluations", &planner::PlanOptions::max_evaluations)
      .def_readonly("replans", &planner::PlanOptions::replans);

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
}

}  // namespace roboplace::python
