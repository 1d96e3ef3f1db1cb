#include "search/ceres_cost.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "roboplace/planner/optimizer.h"
#include "search/local_search.h"

namespace roboplace::planner {
namespace {

constexpr double kRollPriorWeight = 1e-3;

// Every point Ceres evaluates goes through here: counted, and the best kept.
struct Tracker {
  const CostModel* model = nullptr;
  CostModel::Workspace* workspace = nullptr;
  std::vector<double>* best_x = nullptr;
  double* best_Q = nullptr;
  int* evaluations = nullptr;
  std::vector<std::pair<int, double>>* history = nullptr;
  int base_evaluations = 0;

  bool InsideBounds(const double* x) const {
    for (int r = 0; r < model->num_robots(); ++r) {
      const Bounds& b = model->scene().RobotBounds(r);
      if (x[2 * r] < b.x_min || x[2 * r] > b.x_max || x[2 * r + 1] < b.y_min ||
          x[2 * r + 1] > b.y_max) {
        return false;
      }
    }
    return true;
  }
};

int NumResiduals(const CostModel& model) { return 2 * model.num_robots() + 2; }

class QResiduals {
 public:
  explicit QResiduals(Tracker* tracker) : tracker_(tracker) {}

  bool operator()(double const* const* parameters, double* residuals) const {
    const CostModel& model = *tracker_->model;
    const double* x = parameters[0];
    const double Q = model.Evaluate(x, tracker_->workspace);
    ++*tracker_->evaluations;
    // Numeric differentiation probes a little beyond the bounds: such points are not kept.
    if (Q < *tracker_->best_Q && tracker_->InsideBounds(x)) {
      *tracker_->best_Q = Q;
      tracker_->best_x->assign(x, x + model.num_variables());
      if (tracker_->history) {
        tracker_->history->emplace_back(*tracker_->evaluations - tracker_->base_evaluations, Q);
      }
    }
    const CostBreakdown& b = model.LastBreakdown(*tracker_->workspace);
    const int n = model.num_robots();
    const int m = NumResiduals(model);
    for (int i = 0; i < m; ++i) residuals[i] = 0.0;
    if (!b.feasible) {
      residuals[0] = std::sqrt(2.0 * Q);
      return true;
    }
    const Weights& w = model.scene().weights;
    for (int r = 0; r < n; ++r) {
      residuals[r] = std::sqrt(2.0 * w.k1 * b.c[r]);
      residuals[n + r] = std::sqrt(2.0 * w.k2 * std::max(0.0, b.phi[r]));
    }
    residuals[2 * n] = std::sqrt(2.0 * w.k3 * b.e);
    residuals[2 * n + 1] = std::sqrt(2.0 * w.k_clearance * b.clearance);
    return true;
  }

 private:
  Tracker* tracker_;
};

// eps (alpha - alpha_0) for every roll: smooth, so auto-differentiated.
class RollPrior {
 public:
  RollPrior(int first_roll, std::vector<double> reference)
      : first_roll_(first_roll), reference_(std::move(reference)) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residuals) const {
    for (size_t k = 0; k < reference_.size(); ++k) {
      residuals[k] = T(kRollPriorWeight) * (parameters[0][first_roll_ + k] - T(reference_[k]));
    }
    return true;
  }

 private:
  int first_roll_;
  std::vector<double> reference_;
};

class CancelCallback : public ceres::IterationCallback {
 public:
  CancelCallback(const std::atomic<bool>* cancel, const int* evaluations, int budget)
      : cancel_(cancel), evaluations_(evaluations), budget_(budget) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    if (cancel_ != nullptr && cancel_->load(std::memory_order_relaxed)) {
      return ceres::SOLVER_ABORT;
    }
    return *evaluations_ >= budget_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const std::atomic<bool>* cancel_;
  const int* evaluations_;
  int budget_;
};

// Builds the problem over `x` (modified in place by Solve).
void BuildProblem(const CostModel& model, Tracker* tracker, std::vector<double>* x,
                  ceres::Problem* problem) {
  const Scene& scene = model.scene();
  const int n_vars = model.num_variables();
  const int first_roll = 2 * model.num_robots();

  auto* residuals = new ceres::DynamicNumericDiffCostFunction<QResiduals, ceres::CENTRAL>(
      new QResiduals(tracker));
  residuals->AddParameterBlock(n_vars);
  residuals->SetNumResiduals(NumResiduals(model));
  problem->AddResidualBlock(residuals, nullptr, x->data());

  std::vector<double> reference(x->begin() + first_roll, x->end());
  auto* prior =
      new ceres::DynamicAutoDiffCostFunction<RollPrior, 8>(new RollPrior(first_roll, reference));
  prior->AddParameterBlock(n_vars);
  prior->SetNumResiduals(static_cast<int>(reference.size()));
  problem->AddResidualBlock(prior, nullptr, x->data());

  for (int r = 0; r < model.num_robots(); ++r) {
    const Bounds& b = scene.RobotBounds(r);
    problem->SetParameterLowerBound(x->data(), 2 * r, b.x_min);
    problem->SetParameterUpperBound(x->data(), 2 * r, b.x_max);
    problem->SetParameterLowerBound(x->data(), 2 * r + 1, b.y_min);
    problem->SetParameterUpperBound(x->data(), 2 * r + 1, b.y_max);
  }
}

}  // namespace

void RunCeres(const CostModel& model, CostModel::Workspace* workspace,
              const std::vector<double>& x0, int max_evaluations, std::vector<double>* best_x,
              double* best_Q, int* evaluations, std::vector<std::pair<int, double>>* history,
              const std::atomic<bool>* cancel) {
  const int n_vars = model.num_variables();
  if (max_evaluations < 2 * n_vars + 2) return;
  Tracker tracker{&model, workspace, best_x, best_Q, evaluations, history, 0};
  std::vector<double> x = x0;
  for (int r = 0; r < model.num_robots(); ++r) {
    const Bounds& b = model.scene().RobotBounds(r);
    x[2 * r] = std::clamp(x[2 * r], b.x_min, b.x_max);
    x[2 * r + 1] = std::clamp(x[2 * r + 1], b.y_min, b.y_max);
  }
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  BuildProblem(model, &tracker, &x, &problem);

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_QR;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  options.function_tolerance = 1e-10;
  options.gradient_tolerance = 1e-12;
  options.parameter_tolerance = 1e-10;
  // Each iteration costs a Jacobian (2 n evaluations) and a step (1).
  options.max_num_iterations = std::max(1, max_evaluations / (2 * n_vars + 2));
  const int budget = *evaluations + max_evaluations;
  CancelCallback callback(cancel, evaluations, budget);
  options.callbacks.push_back(&callback);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
}

std::vector<double> CeresGradient(const CostModel& model, const std::vector<double>& x) {
  CostModel::WorkspacePtr workspace = model.MakeWorkspace();
  std::vector<double> best_x;
  double best_Q = std::numeric_limits<double>::infinity();
  int evaluations = 0;
  Tracker tracker{&model, workspace.get(), &best_x, &best_Q, &evaluations, nullptr, 0};
  std::vector<double> point = x;
  ceres::Problem::Options problem_options;
  ceres::Problem problem(problem_options);
  BuildProblem(model, &tracker, &point, &problem);
  double cost = 0.0;
  std::vector<double> gradient;
  problem.Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, &gradient, nullptr);
  return gradient;
}

}  // namespace roboplace::planner
