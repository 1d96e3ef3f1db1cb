// A hand-written Nelder-Mead with bound constraints, for roboplace_search_bench only: the rules of
// NLopt's LN_NELDERMEAD step for step (the bench counts whether both evaluate the same points,
// counter same_points), plus what NLopt's interface cannot say: the value below which the search
// needs an evaluation exactly. A reflected or contracted point worse than the simplex's worst is
// only rejected, and an expansion worse than the reflection only discarded, so the objective may
// stop as soon as it has proved that (the cost skips the rest of its clearance pairs). The search
// then takes the same steps as with exact values. The planner runs NLopt's
// (planner/src/search/nelder_mead_nlopt.h); the bench measures what this loop would save.
//
// Rules (Nelder and Mead 1965; bounds by pinning, Richardson and Kuester 1973, as NLopt does):
// reflection 1, expansion 2, contraction 1/2 (inside when the reflection is no better than the
// worst, else outside), shrink 1/2 towards the best; vertices ordered by value, ties by their
// index; stops when the best and worst values agree within ftol_rel, when every vertex is within
// xtol_abs of the centroid in every variable, when a step would coincide with the centroid or
// the vertex it replaces, after max_evaluations, or when the objective asks. Variables whose
// bounds are equal are held at them.
#pragma once

#include <vector>

#include "search/nelder_mead_nlopt.h"

namespace roboplace::planner::reference {

/// MinimizeNelderMead's contract (nelder_mead_nlopt.h), by this loop; *x receives the best point
/// (the last of equal values).
int MinimizeNelderMeadHandWritten(const BoundedObjective& f, const NelderMeadSettings& settings,
                                  std::vector<double>* x);

}  // namespace roboplace::planner::reference
