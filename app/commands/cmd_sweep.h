// `roboplace sweep`, `roboplace merge` and `roboplace study montecarlo|fig4|fig2`: weight sweeps
// over the simplex, joining shard outputs, and the paper's experiments (docs/sweeps.md,
// docs/studies.md). Each runs points or samples in parallel (--jobs), shows a progress bar with
// an ETA on a terminal only, and writes every file through WriteFileAtomically.
#pragma once

#include <CLI/CLI.hpp>

#include "cli.h"

namespace roboplace::app {

/// Registers `sweep`, `merge` and `study` (with its subcommands montecarlo, fig4, fig2).
void SetupSweepCommands(CLI::App& app, CommandRunner* runner);

/// Registers `study` and its subcommands montecarlo, fig4, fig2 (cmd_study.cc).
void SetupStudyCommands(CLI::App& app, CommandRunner* runner);

}  // namespace roboplace::app
