// Nelder-Mead with bound constraints (internal): the rules of NLopt's LN_NELDERMEAD (the paper's
// fminsearch), step for step, plus what NLopt's interface cannot say: the value below which the
// search needs an evaluation exactly. A reflected or contracted point worse than the simplex's
// worst is only rejected, and an expansion worse than the reflection only discarded, so the
// objective may stop as soon as it has proved that (the cost skips the rest of its clearance
// pairs). The search then takes the same steps as with exact values.
//
// Rules (Nelder and Mead 1965; bounds by pinning, Richardson and Kuester 1973, as NLopt does):
// reflection 1, expansion 2, contraction 1/2 (inside when the reflection is no better than the
// worst, else outside), shrink 1/2 towards the best; vertices ordered by value, ties by their
// index; stops when the best and worst values agree within ftol_rel, when every vertex is within
// xtol_abs of the centroid in every variable, when a step would coincide with the centroid or
// the vertex it replaces, after max_evaluations, or when the objective asks. Variables whose
// bounds are equal are held at them. Test: NelderMead.TakesNloptsStepsExactly.
#pragma once

#include <functional>
#include <limits>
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
/// exactly). Setting *stop ends the search after this call.
using BoundedObjective = std::function<double(const double* x, double bound, bool* stop)>;

/// Minimises f from *x (clamped into the bounds first); *x receives the best point (the last of
/// equal values). Returns the number of calls of f.
int MinimizeNelderMead(const BoundedObjective& f, const NelderMeadSettings& settings,
                       std::vector<double>* x);

/// The same search by this file's loop, whatever SetNelderMeadImplementation installed.
int MinimizeNelderMeadOwn(const BoundedObjective& f, const NelderMeadSettings& settings,
                          std::vector<double>* x);

/// An implementation of MinimizeNelderMead's contract.
using NelderMeadImplementation = int (*)(const BoundedObjective& f,
                                         const NelderMeadSettings& settings,
                                         std::vector<double>* x);

/// Makes MinimizeNelderMead run `implementation` (null: MinimizeNelderMeadOwn), so that a
/// benchmark can plan with another implementation in the same process
/// (bench/search_bench.cc). Call it when no search is running.
void SetNelderMeadImplementation(NelderMeadImplementation implementation);

}  // namespace roboplace::planner
