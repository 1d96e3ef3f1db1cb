// The plan's verification: every trajectory checked (with other branches and rolls where the
// plan's fail), the robustness to registration error, and the public entry points.
#include "roboplace/planner/verify.h"

#include "verify/trajectory_checker.h"

namespace roboplace::planner {
namespace {

using namespace verification;  // NOLINT(google-build-using-namespace): the check's own parts.

constexpr int kFallbackRolls = 12;

// Trajectory i when the plan's own branches and rolls fail it (`planned`): each other branch of
// one robot at its planned roll, and with a roll per trajectory then each other grid roll (nearest
// the planned first) with each branch there. Of the alternatives that pass at the planned rolls,
// the one with the most clearance; else those of the first roll at which any passes. Returns the
// full check of the one taken, or `planned` when none executes the trajectory.
TrajectoryCheck Fallback(const Scene& scene, const PlanResult& plan, int i,
                         const std::vector<double>& characteristic_lengths, CollisionWorld* world,
                         bool stop_at_failure, bool exact_minimum, TrajectoryCheck planned,
                         const TrajectoryChecker& planned_checker,
                         std::optional<Alternative>* taken,
                         std::vector<SampleRecord>* recorder = nullptr) {
  const int robots = static_cast<int>(scene.robots.size());
  std::optional<Alternative> best;
  double best_clearance = -kInfinity;
  auto attempt = [&](const Alternative& alternative) {
    const TrajectoryCheck check =
        TrajectoryChecker(scene, plan, i, characteristic_lengths, world, /*stop_at_failure=*/true,
                          /*exact_minimum=*/false, kInfinity, &alternative)
            .Run();
    if (check.ok && check.min_clearance.distance > best_clearance) {
      best_clearance = check.min_clearance.distance;
      best = alternative;
    }
  };
  TrajectoryChecker probe(scene, plan, i, characteristic_lengths, world);
  for (int r = 0; r < robots; ++r) {
    const double roll = planned_checker.roll(r);
    for (const IkBranch& branch : probe.EntryBranches(r, roll)) {
      if (!(branch == planned_checker.branch(r))) attempt(Alternative{r, branch, roll});
    }
  }
  const bool per_trajectory =
      std::any_of(plan.placement.roll.begin(), plan.placement.roll.end(),
                  [](const std::vector<double>& r) { return r.size() > 1; });
  for (int k = 1; per_trajectory && !best && k <= kFallbackRolls / 2; ++k) {
    for (const int sign : {1, -1}) {
      if (sign < 0 && 2 * k == kFallbackRolls) continue;  // +180 and -180 are one roll.
      for (int r = 0; r < robots; ++r) {
        if (plan.placement.roll[r].size() <= 1) continue;
        const double roll = planned_checker.roll(r) + sign * k * (2.0 * kPi / kFallbackRolls);
        for (const IkBranch& branch : probe.EntryBranches(r, roll))
          attempt(Alternative{r, branch, roll});
      }
    }
  }
  if (!best) return planned;
  *taken = best;
  TrajectoryChecker checker(scene, plan, i, characteristic_lengths, world, stop_at_failure,
                            exact_minimum, kInfinity, &*best);
  checker.set_recorder(recorder);
  TrajectoryCheck check = checker.Run();
  const double planned_roll = planned_checker.roll(best->robot);
  check.fallback =
      fmt::format("{}: branch {}{}", scene.robots[best->robot].name, ToString(best->branch),
                  best->roll == planned_roll
                      ? std::string()
                      : fmt::format(", roll {:.1f} deg", RadToDeg(WrapToPi(best->roll))));
  check.planned_failure = planned.failure + ": " + planned.detail;
  return check;
}

// Every trajectory checked. With `fallbacks`, a trajectory the plan's choice fails is tried on
// other branches and rolls (Fallback), and what was taken is stored there; otherwise each
// trajectory is checked with the alternative `fallbacks` holds for it, if any. With `samples`,
// the configurations of each reported check's samples go to (*samples)[i].
VerificationResult VerifyTrajectories(const Scene& scene, const PlanResult& plan,
                                      const std::vector<double>& characteristic_lengths,
                                      CollisionWorld* world, bool stop_at_failure = false,
                                      bool exact_minimum = true,
                                      std::vector<std::optional<Alternative>>* fallbacks = nullptr,
                                      bool find_fallbacks = false,
                                      std::vector<std::vector<SampleRecord>>* samples = nullptr) {
  VerificationResult result;
  result.min_clearance.distance = kInfinity;
  int passed = 0;
  const int count = static_cast<int>(scene.trajectories.size());
  if (fallbacks != nullptr) fallbacks->resize(count);
  if (samples != nullptr) samples->assign(count, {});
  for (int i = 0; i < count; ++i) {
    const Alternative* alternative =
        fallbacks != nullptr && !find_fallbacks && (*fallbacks)[i] ? &*(*fallbacks)[i] : nullptr;
    TrajectoryChecker checker(scene, plan, i, characteristic_lengths, world, stop_at_failure,
                              exact_minimum, kInfinity, alternative);
    if (samples != nullptr) checker.set_recorder(&(*samples)[i]);
    TrajectoryCheck check = checker.Run();
    if (!check.ok && find_fallbacks) {
      std::vector<SampleRecord> fallback_samples;
      check = Fallback(scene, plan, i, characteristic_lengths, world, stop_at_failure,
                       exact_minimum, std::move(check), checker, &(*fallbacks)[i],
                       samples != nullptr ? &fallback_samples : nullptr);
      if (samples != nullptr && (*fallbacks)[i]) (*samples)[i] = std::move(fallback_samples);
    }
    if (check.ok) ++passed;
    if (check.min_clearance.distance < result.min_clearance.distance) {
      result.min_clearance = check.min_clearance;
    }
    result.trajectories.push_back(std::move(check));
  }
  result.execution_rate = count == 0 ? 0.0 : static_cast<double>(passed) / count;
  return result;
}

RobustnessResult Robustness(const Scene& scene, const PlanResult& plan,
                            const std::vector<double>& characteristic_lengths,
                            CollisionWorld* world,
                            const std::vector<std::optional<Alternative>>& fallbacks = {}) {
  const VerificationOptions& options = scene.verification;
  RobustnessResult result;
  result.samples = options.robustness_samples;
  result.translation = options.robustness_translation;
  result.rotation = options.robustness_rotation;
  result.worst_min_clearance = kInfinity;
  // The perturbations drawn first, in order, so that they do not depend on the threads.
  std::mt19937 rng(scene.options.seed);
  std::vector<std::pair<Vector3, Vector3>> perturbations(options.robustness_samples);
  for (auto& [p_PP, rpy] : perturbations) {
    for (int axis = 0; axis < 3; ++axis)
      p_PP[axis] = options.robustness_translation * UniformSymmetric(rng);
    for (int axis = 0; axis < 3; ++axis)
      rpy[axis] = options.robustness_rotation * UniformSymmetric(rng);
  }
  // The patient's own body (the environment objects around P's origin: the head) moves with it.
  const std::vector<std::string> carried = ObjectsAtPatientOrigin(scene);
  // Each perturbation checked on its own worker's scene copy and collision world (worker 0 uses
  // the caller's); the results reduced in order below.
  const int samples = options.robustness_samples;
  const int workers = WorkerCount(samples, WorkerThreads(scene.options));
  std::vector<Scene> perturbed(workers, scene);
  std::vector<CollisionWorld> clones;
  for (int w = 1; w < workers; ++w) clones.push_back(world->Clone());
  std::vector<VerificationResult> checked(samples);
  // Perturbation k applied to a worker's scene copy and world.
  auto perturb = [&](int k, Scene* moved, CollisionWorld* moved_world) {
    const auto& [p_PP, rpy] = perturbations[k];
    moved->X_WP = scene.X_WP * MakePose(p_PP, rpy);
    // A carried object keeps its pose in P: X_WS' = X_WP' X_WP^-1 X_WS.
    const Isometry3 X_WWnew = moved->X_WP * scene.X_WP.inverse();
    for (size_t i = 0; i < scene.environment.size(); ++i) {
      const EnvironmentObject& object = scene.environment[i];
      if (std::find(carried.begin(), carried.end(), object.name) == carried.end()) continue;
      moved->environment[i].shape.X_LS = X_WWnew * object.shape.X_LS;
      moved_world->SetObjectPose(object.name, moved->environment[i].shape.X_LS);
    }
  };
  // Pass or fail from the bounds (each perturbation's smallest clearance may be a lower bound).
  RunInParallel(samples, workers, [&](int k, int worker) {
    CollisionWorld* moved_world = worker == 0 ? world : &clones[worker - 1];
    perturb(k, &perturbed[worker], moved_world);
    std::vector<std::optional<Alternative>> taken = fallbacks;  // The nominal check's.
    checked[k] = VerifyTrajectories(perturbed[worker], plan, characteristic_lengths, moved_world,
                                    /*stop_at_failure=*/true, /*exact_minimum=*/false,
                                    fallbacks.empty() ? nullptr : &taken);
  });
  // The smallest clearance over all of them, as the bounds give it: exact on primitives and
  // convex meshes, a lower bound where a concave mesh was measured by its hull (exact, it would
  // re-measure every perturbed trajectory on the triangles: most of a vendor-mesh plan's time).
  for (const VerificationResult& v : checked) {
    for (const TrajectoryCheck& trajectory : v.trajectories) {
      result.worst_min_clearance =
          std::min(result.worst_min_clearance, trajectory.min_clearance.distance);
    }
  }
  for (const EnvironmentObject& object : scene.environment) {
    if (std::find(carried.begin(), carried.end(), object.name) != carried.end()) {
      world->SetObjectPose(object.name, object.shape.X_LS);  // Back where the scene has it.
    }
  }

  int executable = 0;
  double worst_rate = kInfinity, worst_rate_clearance = kInfinity;
  for (int k = 0; k < samples; ++k) {
    const VerificationResult& v = checked[k];
    if (v.all_pass()) {
      ++executable;
      continue;
    }
    // The worst perturbation: fewest trajectories executable, then the smallest clearance.
    if (v.execution_rate < worst_rate ||
        (v.execution_rate == worst_rate && v.min_clearance.distance < worst_rate_clearance)) {
      worst_rate = v.execution_rate;
      worst_rate_clearance = v.min_clearance.distance;
      const auto failed = std::find_if(v.trajectories.begin(), v.trajectories.end(),
                                       [](const TrajectoryCheck& c) { return !c.ok; });
      const auto& [p_PP, rpy] = perturbations[k];
      result.worst_failure = fmt::format(
          "perturbation {} (translation {:+.2f}, {:+.2f}, {:+.2f} mm; rotation {:+.2f}, {:+.2f}, "
          "{:+.2f} deg): execution rate {:.2f}; {}: {}: {}",
          k, Millimetres(p_PP.x()), Millimetres(p_PP.y()), Millimetres(p_PP.z()), RadToDeg(rpy.x()),
          RadToDeg(rpy.y()), RadToDeg(rpy.z()), v.execution_rate, failed->name, failed->failure,
          failed->detail);
    }
  }
  result.executable_fraction = samples > 0 ? static_cast<double>(executable) / samples : 0.0;
  return result;
}

}  // namespace

namespace verification {

VerificationResult VerifyRecordingSamples(const Scene& scene, const PlanResult& plan,
                                          CollisionWorld* world,
                                          std::vector<std::vector<SampleRecord>>* samples) {
  ValidateVerificationOptions(scene.verification);
  CheckPlanMatchesScene(scene, plan);
  std::vector<std::optional<Alternative>> fallbacks;
  return VerifyTrajectories(scene, plan, CharacteristicLengths(scene), world,
                            /*stop_at_failure=*/false, /*exact_minimum=*/true, &fallbacks,
                            /*find_fallbacks=*/true, samples);
}

}  // namespace verification

void ValidateVerificationOptions(const VerificationOptions& options) {
  auto check = [](bool ok, const char* key, double value, const char* rule) {
    if (!ok) {
      throw std::invalid_argument(fmt::format("verification.{}: {}, got {}", key, rule, value));
    }
  };
  check(std::isfinite(options.step) && options.step > 0.0, "step", options.step,
        "must be a positive length (m)");
  check(std::isfinite(options.joint_margin) && options.joint_margin >= 0.0, "joint_margin",
        options.joint_margin, "must be >= 0 (rad)");
  check(options.max_joint_step > 0.0, "max_joint_step", options.max_joint_step,
        "must be > 0 (rad)");
  check(options.max_condition_number >= 1.0, "max_condition_number", options.max_condition_number,
        "must be at least 1");
  check(std::isfinite(options.clearance_margin) && options.clearance_margin >= 0.0,
        "clearance_margin", options.clearance_margin, "must be >= 0 (m)");
  check(options.robustness_samples >= 0, "robustness_samples", options.robustness_samples,
        "must not be negative");
  check(std::isfinite(options.robustness_translation) && options.robustness_translation >= 0.0,
        "robustness_translation", options.robustness_translation, "must be >= 0 (m)");
  check(std::isfinite(options.robustness_rotation) && options.robustness_rotation >= 0.0,
        "robustness_rotation", options.robustness_rotation, "must be >= 0 (rad)");
}

VerificationResult VerifyPlan(const Scene& scene, const PlanResult& plan) {
  CollisionWorld world(scene);
  return VerifyPlan(scene, plan, &world);
}

VerificationResult VerifyPlan(const Scene& scene, const PlanResult& plan, CollisionWorld* world) {
  ValidateVerificationOptions(scene.verification);
  CheckPlanMatchesScene(scene, plan);
  const std::vector<double> lengths = CharacteristicLengths(scene);
  std::vector<std::optional<Alternative>> fallbacks;
  VerificationResult result = VerifyTrajectories(scene, plan, lengths, world,
                                                 /*stop_at_failure=*/false, /*exact_minimum=*/true,
                                                 &fallbacks, /*find_fallbacks=*/true);
  // A plan that fails at the nominal patient pose is not re-checked under perturbed ones; the
  // perturbed checks keep the branches and rolls the nominal one took.
  if (scene.verification.robustness_samples > 0 && result.all_pass()) {
    result.robustness = Robustness(scene, plan, lengths, world, fallbacks);
  }
  return result;
}

void VerifyIntoPlan(const Scene& scene, PlanResult* plan, CollisionWorld* world) {
  if (plan->status != PlanStatus::kFeasible) return;
  plan->verification =
      world != nullptr ? VerifyPlan(scene, *plan, world) : VerifyPlan(scene, *plan);
  if (plan->verification->all_pass()) return;
  plan->status = PlanStatus::kInfeasible;
  for (const TrajectoryCheck& t : plan->verification->trajectories) {
    if (t.ok) continue;
    plan->reason = fmt::format("verification failed: trajectory {}: {} at s = {:.3f}: {}", t.name,
                               t.failure, t.failure_s, t.detail);
    // Without the clearance term the objective sees the J5 distance only, not the links.
    const bool links = t.failure == kFailureCollision || t.failure == kFailureClearance;
    if (links && !(scene.weights.k_clearance > 0.0)) {
      plan->reason +=
          "; the scene turns the clearance term off (weights.k_clearance is 0, the paper's "
          "formulation), so the planner kept only the J5 points apart, not the links: leave "
          "k_clearance out (default 100) to plan clear of collisions";
    }
    break;
  }
}

PlanResult PlanAndVerify(const Scene& scene, const PlannerSettings& settings,
                         const ProgressCallback& progress, CollisionWorld* world) {
  auto cancelled = [&settings] { return settings.cancel != nullptr && settings.cancel->load(); };
  std::optional<PlanResult> kept;
  int evaluations = 0;
  double seconds = 0.0;
  // Without the clearance term (the paper's formulation) the search is not asked to keep the
  // links apart: its plan is the answer.
  const int replans = scene.weights.k_clearance > 0.0 ? scene.options.replans : 0;
  for (int round = 0; round <= replans; ++round) {
    Scene seeded = scene;
    seeded.options.seed = scene.options.seed + static_cast<unsigned>(round);
    ProgressCallback tagged;
    if (progress) {
      tagged = [&progress, round](const PlanProgress& p) {
        PlanProgress copy = p;
        copy.round = round;
        progress(copy);
      };
    }
    PlanResult plan = Plan(seeded, settings, tagged);
    for (auto& [evaluation, Q] : plan.solver.history) evaluation += evaluations;
    evaluations += plan.solver.evaluations;
    seconds += plan.solver.seconds;
    if (cancelled()) return plan;
    // The search's own answer when it finds no reachable placement: another seed would not
    // reach what the criteria cannot (an unreachable trajectory, bases that overlap).
    const bool searched_feasible = plan.status == PlanStatus::kFeasible;
    VerifyIntoPlan(scene, &plan, world);
    // The plan that executes the most trajectories, the earliest of equals.
    const auto executed = [](const PlanResult& p) {
      return p.verification ? p.verification->execution_rate : -1.0;
    };
    if (!kept || executed(plan) > executed(*kept)) kept = std::move(plan);
    kept->solver.rounds = round + 1;
    kept->solver.evaluations = evaluations;
    kept->solver.seconds = seconds;
    if (!searched_feasible || kept->status == PlanStatus::kFeasible) break;
  }
  return std::move(*kept);
}

TrajectoryCheck CheckTrajectory(const Scene& scene, const PlanResult& plan, int trajectory,
                                CollisionWorld* world) {
  ValidateVerificationOptions(scene.verification);
  CheckPlanMatchesScene(scene, plan);
  if (trajectory < 0 || trajectory >= static_cast<int>(scene.trajectories.size())) {
    throw std::invalid_argument(fmt::format("trajectory index {} out of range (scene has {})",
                                            trajectory, scene.trajectories.size()));
  }
  return TrajectoryChecker(scene, plan, trajectory, CharacteristicLengths(scene), world).Run();
}

RobustnessResult CheckRobustness(const Scene& scene, const PlanResult& plan,
                                 CollisionWorld* world) {
  ValidateVerificationOptions(scene.verification);
  CheckPlanMatchesScene(scene, plan);
  return Robustness(scene, plan, CharacteristicLengths(scene), world);
}

}  // namespace roboplace::planner
