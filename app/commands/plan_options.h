// The planning options shared by `roboplace plan`, `sweep`, `study` and the REPL's `plan`, so
// that every entry point spells them the same way.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "roboplace/planner/scene.h"

namespace roboplace::app {

struct PlanCliOptions {
  std::string solver;  ///< "" = the scene's; else nelder-mead | ceres | auto
  std::optional<int> starts;
  std::optional<unsigned> seed;
  std::string weights;  ///< "" = the scene's; else "K1,K2,K3"
  std::optional<int> threads;
};

/// Adds --solver, --starts, --seed, --weights, --threads to a (sub)command.
void AddPlanOptions(CLI::App* command, PlanCliOptions* options);

/// Overrides the scene's options and weights with those given; throws std::runtime_error naming
/// the option and value when one is invalid.
void ApplyPlanOptions(const PlanCliOptions& options, planner::Scene* scene);

/// Parses "K1,K2,K3" (non-negative, finite, not all zero); throws naming `what`.
planner::Weights ParseWeights(const std::string& text, const planner::Weights& base,
                              const std::string& what);

}  // namespace roboplace::app
