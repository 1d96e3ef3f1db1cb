// The planner's Nelder-Mead against NLopt's LN_NELDERMEAD, whose rules it follows: the same
// points evaluated in the same order, bit for bit, on smooth, flat, bounded and held variables;
// and with a bounded objective (values above the bound replaced by the bound) the same search.
#include "search/nelder_mead.h"

#include <gtest/gtest.h>
#include <nlopt.h>

#include <cmath>
#include <functional>
#include <vector>

namespace roboplace::planner {
namespace {

using Function = std::function<double(const std::vector<double>&)>;

struct Trace {
  std::vector<std::vector<double>> points;
  std::vector<double> x;
};

struct NloptData {
  const Function* f;
  Trace* trace;
};

double NloptObjective(unsigned n, const double* x, double* /*grad*/, void* data) {
  auto* d = static_cast<NloptData*>(data);
  std::vector<double> v(x, x + n);
  d->trace->points.push_back(v);
  return (*d->f)(v);
}

Trace RunNlopt(const Function& f, const NelderMeadSettings& s, std::vector<double> x) {
  Trace trace;
  NloptData data{&f, &trace};
  nlopt_opt opt = nlopt_create(NLOPT_LN_NELDERMEAD, static_cast<unsigned>(x.size()));
  nlopt_set_lower_bounds(opt, s.lower.data());
  nlopt_set_upper_bounds(opt, s.upper.data());
  nlopt_set_min_objective(opt, NloptObjective, &data);
  nlopt_set_initial_step(opt, s.steps.data());
  nlopt_set_xtol_abs1(opt, s.xtol_abs);
  nlopt_set_ftol_rel(opt, s.ftol_rel);
  nlopt_set_maxeval(opt, s.max_evaluations);
  double value = 0.0;
  nlopt_optimize(opt, x.data(), &value);
  nlopt_destroy(opt);
  trace.x = x;
  return trace;
}

// bounded: above the bound, the objective answers the bound (the loosest answer allowed).
Trace RunOwn(const Function& f, const NelderMeadSettings& s, std::vector<double> x, bool bounded) {
  Trace trace;
  const int n = static_cast<int>(x.size());
  const int calls = MinimizeNelderMead(
      [&](const double* v, double bound, bool* /*stop*/) {
        std::vector<double> p(v, v + n);
        trace.points.push_back(p);
        const double value = f(p);
        return bounded && value >= bound ? bound : value;
      },
      s, &x);
  EXPECT_EQ(calls, static_cast<int>(trace.points.size()));
  trace.x = x;
  return trace;
}

NelderMeadSettings Settings(int n, double lower, double upper, double step, int evaluations) {
  NelderMeadSettings s;
  s.lower.assign(n, lower);
  s.upper.assign(n, upper);
  s.steps.assign(n, step);
  s.max_evaluations = evaluations;
  s.ftol_rel = 1e-10;
  return s;
}

void ExpectSameSearch(const Function& f, const NelderMeadSettings& s,
                      const std::vector<double>& x0) {
  const Trace reference = RunNlopt(f, s, x0);
  ASSERT_GT(reference.points.size(), 5u);
  for (const bool bounded : {false, true}) {
    SCOPED_TRACE(bounded ? "bounded objective" : "exact objective");
    const Trace own = RunOwn(f, s, x0, bounded);
    ASSERT_EQ(own.points.size(), reference.points.size());
    for (size_t k = 0; k < own.points.size(); ++k) {
      ASSERT_EQ(own.points[k], reference.points[k]) << "evaluation " << k;
    }
    if (!bounded) {
      EXPECT_EQ(own.x, reference.x);
    }
  }
}

double Rosenbrock(const std::vector<double>& x) {
  double sum = 0.0;
  for (size_t i = 0; i + 1 < x.size(); ++i) {
    sum += 100.0 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1.0 - x[i], 2);
  }
  return sum;
}

TEST(NelderMead, TakesNloptsStepsExactly) {
  // Smooth, unbounded, until the tolerances stop it.
  ExpectSameSearch(Rosenbrock, Settings(2, -HUGE_VAL, HUGE_VAL, 0.3, 2000), {-1.2, 1.0});
  // Six variables, out of budget first.
  ExpectSameSearch(Rosenbrock, Settings(6, -HUGE_VAL, HUGE_VAL, 0.2, 700),
                   {0.1, -0.4, 0.9, 1.3, -0.2, 0.5});
  // The optimum beyond a bound, the start at it: first steps turned back, points pinned.
  ExpectSameSearch(
      [](const std::vector<double>& x) { return std::pow(x[0] - 3.0, 2) + x[1] * x[1]; },
      Settings(2, -1.0, 1.0, 0.5, 300), {1.0, 0.7});
  // A staircase: equal values (ties to the lower vertex) and shrinks.
  ExpectSameSearch(
      [](const std::vector<double>& x) {
        double sum = 0.0;
        for (const double v : x) sum += std::floor(4.0 * std::abs(v - 0.3));
        return sum;
      },
      Settings(4, -2.0, 2.0, 0.4, 400), {1.5, -1.0, 0.2, 1.9});
}

TEST(NelderMead, HoldsVariablesWithEqualBoundsAsNloptDoes) {
  NelderMeadSettings s = Settings(3, -5.0, 5.0, 0.25, 500);
  s.lower[1] = s.upper[1] = 0.5;
  ExpectSameSearch(Rosenbrock, s, {-1.0, 0.5, 2.0});
}

TEST(NelderMead, EndsWhenTheObjectiveAsks) {
  std::vector<double> x = {-1.2, 1.0};
  int calls = 0;
  const int returned = MinimizeNelderMead(
      [&](const double* v, double /*bound*/, bool* stop) {
        *stop = ++calls == 17;
        return Rosenbrock({v[0], v[1]});
      },
      Settings(2, -HUGE_VAL, HUGE_VAL, 0.3, 1000), &x);
  EXPECT_EQ(returned, 17);
  EXPECT_EQ(calls, 17);
}

}  // namespace
}  // namespace roboplace::planner
