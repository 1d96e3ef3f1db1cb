// Nelder-Mead with bound constraints (internal): NLopt's LN_NELDERMEAD, the paper's fminsearch,
// behind the objective type the search's steps share.
//
// Rules (NLopt's; Nelder and Mead 1965, bounds by pinning as Richardson and Kuester 1973):
// reflection 1, expansion 2, contraction 1/2, shrink 1/2 towards the best; the first simplex has
// edges `steps` from the start, turned back or shortened at a bound; stops when the best and worst
// values agree within ftol_rel, when every vertex is within xtol_abs of the centroid in every
// variable, after max_evaluations, or when the objective asks. Variables whose bounds are equal
// are held at them. NLopt's search is deterministic: the same start, the same points.
//
// The objective's `bound` lets an implementation say that it needs f(x) exactly only below it
// (a reflected point worse than the worst vertex is only rejected, so the cost could skip the
// rest of its clearance pairs). NLopt cannot use such a value, so it asks every value exactly
// (bound +inf). A loop that takes NLopt's steps bit for bit and uses the bound saves at most 4 %
// of a plan's time on the shipped scenes, so the planner runs NLopt's (docs/method.md, "What
// Ceres, CGAL and Nelder-Mead contribute"; that loop is in bench/reference/, for
// roboplace_search_bench). Test: NelderMead.RunsNloptsSearch.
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

/// The objective at x. `bound`: the search needs f(x) exactly only when f(x) < bound; when
/// f(x) >= bound the objective may return any value v with bound <= v <= f(x) (+inf: always
/// exactly). Setting *stop ends the search after this call. An exception thrown by the objective
/// ends the search and is rethrown to the caller.
using BoundedObjective = std::function<double(const double* x, double bound, bool* stop)>;

/// Minimises f from *x (clamped into the bounds first) by the installed implementation (NLopt's
/// unless SetNelderMeadImplementation chose another); *x receives the best point. Returns the
/// number of calls of f.
int MinimizeNelderMead(const BoundedObjective& f, const NelderMeadSettings& settings,
                       std::vector<double>* x);

/// The same search by NLopt, whatever is installed.
int MinimizeNelderMeadNlopt(const BoundedObjective& f, const NelderMeadSettings& settings,
                            std::vector<double>* x);

/// An implementation of MinimizeNelderMead's contract.
using NelderMeadImplementation = int (*)(const BoundedObjective& f,
                                         const NelderMeadSettings& settings,
                                         std::vector<double>* x);

/// Makes MinimizeNelderMead run `implementation` (null: MinimizeNelderMeadNlopt), so that a
/// benchmark can plan with another implementation in the same process (bench/search_bench.cc).
/// Call it when no search is running.
void SetNelderMeadImplementation(NelderMeadImplementation implementation);

}  // namespace roboplace::planner
