#include "parallel.h"

#include <fmt/format.h>

#include <algorithm>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace roboplace::planner {

int WorkerCount(int count, int jobs) { return std::max(1, std::min(jobs, count)); }

void RunInParallel(int count, int jobs, const std::function<void(int item, int worker)>& task,
                   const std::atomic<bool>* cancel) {
  if (jobs < 1) throw std::invalid_argument(fmt::format("jobs must be >= 1, got {}", jobs));
  if (count <= 0) return;
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  const auto work = [&](int worker) {
    for (;;) {
      if (failed.load() || (cancel != nullptr && cancel->load())) return;
      const int item = next.fetch_add(1);
      if (item >= count) return;
      try {
        task(item, worker);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed.store(true);
        return;
      }
    }
  };
  const int threads = WorkerCount(count, jobs);
  if (threads == 1) {
    work(0);
  } else {
    // The caller's thread is worker 0.
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
    work(0);
    for (std::thread& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace roboplace::planner
