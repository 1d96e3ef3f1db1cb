#include "commands/plan_options.h"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

namespace roboplace::app {

void AddPlanOptions(CLI::App* command, PlanCliOptions* options) {
  command->add_option("--solver", options->solver, "nelder-mead | ceres | auto (default: scene's)")
      ->check(CLI::IsMember({"nelder-mead", "ceres", "auto"}));
  command->add_option("--starts", options->starts, "Number of multi-start searches (auto solver)")
      ->check(CLI::Range(1, 100000));
  command->add_option("--seed", options->seed, "Seed of every random choice");
  command->add_option("--weights", options->weights, "K1,K2,K3 (e.g. 0.1,0.6,0.3)");
  command
      ->add_option("--threads", options->threads,
                   "Worker threads, 1 .. 256 or auto (one per core); default: the scene's "
                   "options.threads. The results do not depend on it")
      ->transform(CLI::Validator(
          [](std::string& value) -> std::string {
            if (value == "auto") {
              value = "0";  // PlanOptions::threads: 0 is auto.
              return "";
            }
            int n = 0;
            const auto [end, error] = std::from_chars(value.data(), value.data() + value.size(), n);
            if (error != std::errc() || end != value.data() + value.size() || n < 1 || n > 256) {
              return "expected 1 .. 256 or auto, got '" + value + "'";
            }
            return "";
          },
          "N|auto"))
      ->option_text("N|auto");
}

planner::Weights ParseWeights(const std::string& text, const planner::Weights& base,
                              const std::string& what) {
  std::vector<double> values;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || item.find_first_not_of(" \t", used) != std::string::npos) {
      throw std::runtime_error(fmt::format("{}: not a number: '{}'", what, item));
    }
    if (!std::isfinite(value) || value < 0.0) {
      throw std::runtime_error(
          fmt::format("{}: weights must be finite and >= 0, got '{}'", what, item));
    }
    values.push_back(value);
  }
  if (values.size() != 3) {
    throw std::runtime_error(fmt::format("{}: expected K1,K2,K3, got '{}'", what, text));
  }
  if (values[0] + values[1] + values[2] <= 0.0) {
    throw std::runtime_error(fmt::format("{}: k1, k2, k3 are all zero", what));
  }
  planner::Weights weights = base;
  weights.k1 = values[0];
  weights.k2 = values[1];
  weights.k3 = values[2];
  return weights;
}

void ApplyPlanOptions(const PlanCliOptions& options, planner::Scene* scene) {
  if (options.solver == "nelder-mead") scene->options.solver = planner::SolverKind::kNelderMead;
  if (options.solver == "ceres") scene->options.solver = planner::SolverKind::kCeres;
  if (options.solver == "auto") scene->options.solver = planner::SolverKind::kAuto;
  if (options.starts) scene->options.starts = *options.starts;
  if (options.seed) scene->options.seed = *options.seed;
  if (options.threads) scene->options.threads = *options.threads;
  if (!options.weights.empty()) {
    scene->weights = ParseWeights(options.weights, scene->weights, "--weights");
  }
}

}  // namespace roboplace::app
