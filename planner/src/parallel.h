// Independent tasks on worker threads, for the planner's starts and hops, the verification's
// perturbed patient poses, sweeps and studies.
//
// Usage:
//   std::vector<Scratch> scratch(WorkerCount(count, threads));
//   std::vector<Result> results(count);
//   RunInParallel(count, threads, [&](int item, int worker) {
//     results[item] = Compute(item, &scratch[worker]);   // each item writes its own slot
//   });
//   // then reduce `results` in item order: the outcome does not depend on the threads.
#pragma once

#include <atomic>
#include <functional>

namespace roboplace::planner {

/// The threads RunInParallel uses for `count` items on `jobs` threads: min(jobs, count), at
/// least 1. Worker indices are below it.
int WorkerCount(int count, int jobs);

/// Runs task(item, worker) for item = 0 .. count - 1 on WorkerCount(count, jobs) threads (the
/// caller's thread alone when that is 1; worker = 0 .. WorkerCount - 1, so per-worker scratch can
/// be indexed by it); items are handed out in increasing order. Stops handing out items when
/// *cancel becomes true or a task throws; the first exception is rethrown after every thread
/// joined. Throws std::invalid_argument when jobs < 1.
void RunInParallel(int count, int jobs, const std::function<void(int item, int worker)>& task,
                   const std::atomic<bool>* cancel = nullptr);

}  // namespace roboplace::planner
