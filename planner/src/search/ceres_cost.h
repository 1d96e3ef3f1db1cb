// The Ceres formulation of Q (internal to the planner): residuals r with 0.5 |r|^2 = Q.
//
// r = (sqrt(2 k1 c_r) for each robot, sqrt(2 k2 phi_r) for each robot, sqrt(2 k3 e),
// sqrt(2 k_clearance clearance)) when the variables are feasible, and (sqrt(2 Q), 0, ...)
// otherwise. The block depends on IK, so it is differentiated numerically (central differences,
// ceres::DynamicNumericDiffCostFunction); a tiny roll regularisation eps^2/2 |alpha - alpha_0|^2
// (eps = 1e-3, alpha_0 the start), smooth, is auto-differentiated. Bounds of the bases are
// Ceres parameter bounds.
#pragma once

#include <atomic>
#include <utility>
#include <vector>

#include "roboplace/planner/cost.h"

namespace roboplace::planner {

/// Levenberg-Marquardt from x0 within about max_evaluations cost evaluations. Replaces *best_x
/// and *best_Q when it finds a lower Q (by the model's own Q, regularisation excluded); adds the
/// evaluations used to *evaluations and (evaluation, Q) improvements to *history.
void RunCeres(const CostModel& model, CostModel::Workspace* workspace,
              const std::vector<double>& x0, int max_evaluations, std::vector<double>* best_x,
              double* best_Q, int* evaluations,
              std::vector<std::pair<int, double>>* history = nullptr,
              const std::atomic<bool>* cancel = nullptr);

}  // namespace roboplace::planner
