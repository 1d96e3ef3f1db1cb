// NLopt's Nelder-Mead (LN_NELDERMEAD, the paper's fminsearch) behind a callback (internal).
#pragma once

#include <functional>
#include <vector>

namespace roboplace::planner {

struct NelderMeadSettings {
  std::vector<double> lower, upper;  ///< Bounds, one per variable (+-HUGE_VAL: none).
  std::vector<double> steps;         ///< Edge lengths of the first simplex.
  int max_evaluations = 100;
  double ftol_rel = 1e-8;
  double xtol_abs = 1e-6;
};

/// Minimises f from *x (clamped into the bounds first); *x receives NLopt's final point. f may
/// return false in *stop to end the search at once. Returns the number of calls of f.
int MinimizeNelderMead(const std::function<double(const double* x, bool* stop)>& f,
                       const NelderMeadSettings& settings, std::vector<double>* x);

}  // namespace roboplace::planner
