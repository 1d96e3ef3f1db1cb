// Planning and verifying sweep points, one at a time and in parallel.
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "parallel.h"
#include "roboplace/planner/collision_world.h"
#include "roboplace/planner/optimizer.h"
#include "roboplace/planner/sweep.h"
#include "roboplace/planner/verify.h"
#include "sweeps/tables.h"

namespace roboplace::planner {

using nlohmann::json;
using namespace tables;  // NOLINT(google-build-using-namespace): this module's own helpers.

namespace {

// One worker's scratch: its own scene copy and collision world (queries update a cache, so a
// world serves one thread).
class SweepWorker {
 public:
  explicit SweepWorker(const Scene& scene) : scene_(scene), world_(scene_) {}
  SweepRow Run(const SweepPoint& point, const std::atomic<bool>* cancel) {
    return RunSweepPoint(scene_, point, &world_, cancel);
  }

 private:
  Scene scene_;
  CollisionWorld world_;
};

}  // namespace

bool SameResult(const SweepRow& a, const SweepRow& b) {
  if (a.id != b.id || !SameDouble(a.k1, b.k1) || !SameDouble(a.k2, b.k2) ||
      !SameDouble(a.k3, b.k3) || !SameDouble(a.Q, b.Q) || !SameVector(a.c, b.c) ||
      !SameVector(a.phi, b.phi) || !SameDouble(a.e, b.e) ||
      !SameDouble(a.min_j5_distance, b.min_j5_distance) ||
      !SameDouble(a.min_clearance, b.min_clearance) ||
      !SameDouble(a.execution_rate, b.execution_rate) || a.feasible != b.feasible ||
      !SameVector(a.x, b.x) || !SameVector(a.y, b.y) || a.reason != b.reason ||
      a.roll_deg.size() != b.roll_deg.size()) {
    return false;
  }
  for (std::size_t r = 0; r < a.roll_deg.size(); ++r) {
    if (!SameVector(a.roll_deg[r], b.roll_deg[r])) return false;
  }
  return true;
}

Scene SceneForWeights(const Scene& scene, double k1, double k2, double k3) {
  Scene copy = scene;
  copy.weights.k1 = k1;
  copy.weights.k2 = k2;
  copy.weights.k3 = k3;
  copy.options.threads = 1;
  copy.verification.robustness_samples = 0;
  return copy;
}

PlanResult PlanAndVerifyQuietly(const Scene& scene, CollisionWorld* world,
                                const std::atomic<bool>* cancel) {
  PlannerSettings settings;
  settings.cancel = cancel;
  PlanResult plan = Plan(scene, settings);
  if (plan.status == PlanStatus::kFeasible && !(cancel != nullptr && cancel->load())) {
    if (world != nullptr) {
      plan.verification = VerifyPlan(scene, plan, world);
    } else {
      plan.verification = VerifyPlan(scene, plan);
    }
  }
  return plan;
}

SweepRow SweepRowFromPlan(const Scene& scene, const PlanResult& plan) {
  SweepRow row;
  row.Q = plan.cost.Q;
  row.c = plan.cost.c;
  row.phi = plan.cost.phi;
  row.e = plan.cost.e;
  row.feasible = plan.status == PlanStatus::kFeasible;
  row.reason = row.feasible ? "" : plan.reason;
  const std::size_t robots = scene.robots.size();
  row.c.resize(robots, kNaN);
  row.phi.resize(robots, kNaN);
  const int rolls = SweepLayoutOf(scene).rolls;
  for (std::size_t r = 0; r < robots; ++r) {
    const bool placed = r < plan.placement.base_xy.size();
    row.x.push_back(placed ? plan.placement.base_xy[r].x() : kNaN);
    row.y.push_back(placed ? plan.placement.base_xy[r].y() : kNaN);
    std::vector<double> roll(rolls, kNaN);
    for (int t = 0; t < rolls && r < plan.placement.roll.size(); ++t) {
      roll[t] = RadToDeg(plan.placement.RollAt(static_cast<int>(r), t));
    }
    row.roll_deg.push_back(std::move(roll));
  }
  row.min_j5_distance = kNaN;
  row.min_clearance = kNaN;
  row.execution_rate = 0.0;
  if (plan.verification) {
    const VerificationResult& v = *plan.verification;
    row.execution_rate = v.execution_rate;
    row.min_clearance = v.min_clearance.distance;
    for (const TrajectoryCheck& check : v.trajectories) {
      if (std::isnan(row.min_j5_distance) || check.j5_distance < row.min_j5_distance) {
        row.min_j5_distance = check.j5_distance;
      }
      if (row.reason.empty() && !check.ok) row.reason = check.name + ": " + check.failure;
    }
  } else {
    for (const TrajectoryRecord& record : plan.trajectories) {
      if (!record.reachable) continue;
      if (std::isnan(row.min_j5_distance) || record.j5_distance < row.min_j5_distance) {
        row.min_j5_distance = record.j5_distance;
      }
    }
  }
  return row;
}

SweepRow RunSweepPoint(const Scene& scene, const SweepPoint& point, CollisionWorld* world,
                       const std::atomic<bool>* cancel) {
  const auto start = std::chrono::steady_clock::now();
  const Scene weighted = SceneForWeights(scene, point.k1(), point.k2(), point.k3());
  const PlanResult plan = PlanAndVerifyQuietly(weighted, world, cancel);
  SweepRow row = SweepRowFromPlan(weighted, plan);
  if (cancel != nullptr && cancel->load()) row.reason = "cancelled";
  row.id = point.id;
  row.k1 = point.k1();
  row.k2 = point.k2();
  row.k3 = point.k3();
  row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return row;
}

// ---- Parallel runs ---------------------------------------------------------------------------

std::vector<SweepRow> RunSweep(const Scene& scene, const std::vector<SweepPoint>& points,
                               const SweepOptions& options, const SweepRowCallback& on_row) {
  if (options.jobs < 1) {
    throw std::invalid_argument(fmt::format("--jobs must be >= 1, got {}", options.jobs));
  }
  const int count = static_cast<int>(points.size());
  const int workers = std::max(1, std::min(options.jobs, count));
  // Collision worlds are built lazily by the thread that uses them (queries update a cache).
  std::vector<std::unique_ptr<SweepWorker>> scratch(workers);
  std::vector<std::optional<SweepRow>> rows(count);
  std::mutex progress_mutex;
  int done = 0;
  const auto start = std::chrono::steady_clock::now();
  RunInParallel(
      count, workers,
      [&](int item, int worker) {
        if (!scratch[worker]) scratch[worker] = std::make_unique<SweepWorker>(scene);
        SweepRow row = scratch[worker]->Run(points[item], options.cancel);
        // A point cut short by a cancel is not a result: it is left for a resumed run.
        if (options.cancel != nullptr && options.cancel->load()) return;
        const std::lock_guard<std::mutex> lock(progress_mutex);
        rows[item] = std::move(row);
        ++done;
        if (on_row) {
          const double elapsed =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          on_row(*rows[item], SweepProgress{done, count, elapsed});
        }
      },
      options.cancel);
  std::vector<SweepRow> finished;
  for (std::optional<SweepRow>& row : rows) {
    if (row) finished.push_back(std::move(*row));
  }
  std::sort(finished.begin(), finished.end(),
            [](const SweepRow& a, const SweepRow& b) { return a.id < b.id; });
  return finished;
}

}  // namespace roboplace::planner
