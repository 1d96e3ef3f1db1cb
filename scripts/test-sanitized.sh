#!/usr/bin/env bash
# Builds roboplace with AddressSanitizer and UndefinedBehaviorSanitizer (-O1 -g1: line tables for
# the stack traces, a quicker build than -g; every report fatal) and runs the whole test suite
# under it, the roboplace binary that the app tests start included.
# Usage: scripts/test-sanitized.sh [BUILD_DIR]   (default build-asan)
# ROBOPLACE_JOBS sets the parallelism of the build and of ctest (default: the number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir="${1:-build-asan}"
jobs="${ROBOPLACE_JOBS:-$(nproc)}"
start=$(date +%s)
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
  -DROBOPLACE_SANITIZE=ON -DROBOPLACE_BUILD_BENCHMARKS=OFF
cmake --build "$build_dir" -j "$jobs"
built=$(date +%s)
# Leaks count as failures too; a report stops the process with a stack trace.
export ASAN_OPTIONS="detect_leaks=1:detect_stack_use_after_return=1:check_initialization_order=1:strict_init_order=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The slowest tests run in the normal Release suite only: they repeat the code paths of faster
# tests many times over (every pose of four scenes recomputed, 500 random REPL lines, plans at
# 1-8 threads, a plan interrupted in a tmux terminal on a timer, the REPL planning transcript's
# six plans, a sweep run three times over in shards, an exhaustive grid search of a cost the
# other tests evaluate too, a brute force over the 13 824 roll combinations of three robots that
# the two-robot brute forces check on 64).
slow='CostModel.EqualsAnIndependentRecomputationFromItsPoses|ReplWithScene.SurvivesRandomLines'
slow+='|Plan.IsDeterministicForASeedWhateverTheThreads|ReplTerminal.CtrlCCancelsARunningPlan'
slow+='|Repl/GoldenSession.MatchesItsTranscript/planning'
slow+='|SweepCli.ThreeShardsMergeToTheUnshardedSweepAndJobsDoNotMatter'
slow+='|Plan.RecoversTheOptimumOfAGridSearch|SelectGridRolls.SearchesEveryCombinationOfThreeRobotsOnTheirFinerGrid'
# Whole plans repeated for their figures (starts, solvers, sweeps): the code they run is the
# code the other plan tests run once.
slow+='|Plan.RunsEverySolver|Plan.WithOneRollPerRobotEightStartsMatchFourTimesAsMany'
slow+='|Plan.WithEightStartsMatchesFourTimesAsManyOnTheSingleRobotScene'
slow+='|NonFiniteOutputs.WeightsAtTheSimplexCornersAreFinite'
# Two whole plans each, minutes under ASan: with and without the hops on the KR6 + UR5 scene
# (Plan.HopsNeverEndWorseThanTheStartsWithoutThem runs both ways on a smaller scene), with and
# without the default scene's planning joint margin.
slow+='|Plan.HopsOutOfTheBasinItsStartsEndInWhenEachTrajectoryHasItsOwnRolls'
slow+='|Plan.KeepsThePlannersJointMarginWhereTheSceneSetsOne'
slow+='|SweepCli.MonteCarloRunsShardsAndReports|SweepCli.ResumeSkipsRowsAlreadyInTheOutput'
slow+='|SweepCli.Fig4AndFig2StudiesPrintTheirFigures'
slow+='|Fig4.ComparesPlansWithAndWithoutSeparationOverEnoughTrajectories'
ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -E "$slow"
end=$(date +%s)
echo "test-sanitized: build $((built - start)) s, tests $((end - built)) s"
