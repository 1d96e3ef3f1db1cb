// The planner's Nelder-Mead is NLopt's LN_NELDERMEAD: MinimizeNelderMead evaluates the points a
// direct NLopt run evaluates, in the same order, bit for bit, on smooth, flat, bounded and held
// variables (so the settings reach NLopt as meant); it clamps the start, stops when asked, passes
// the objective's exceptions on, and runs the implementation installed in its place.
#include <gtest/gtest.h>
#include <nlopt.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <vector>

#include "search/nelder_mead_nlopt.h"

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

// NLopt called directly, the settings spelled out here.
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

Trace RunPlanners(const Function& f, const NelderMeadSettings& s, std::vector<double> x) {
  Trace trace;
  const int n = static_cast<int>(x.size());
  const int calls = MinimizeNelderMead(
      [&](const double* v, double bound, bool* /*stop*/) {
        EXPECT_EQ(bound, HUGE_VAL);  // NLopt needs every value exactly
        std::vector<double> p(v, v + n);
        trace.points.push_back(p);
        return f(p);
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
  const Trace planners = RunPlanners(f, s, x0);
  ASSERT_EQ(planners.points.size(), reference.points.size());
  for (size_t k = 0; k < planners.points.size(); ++k) {
    ASSERT_EQ(planners.points[k], reference.points[k]) << "evaluation " << k;
  }
  EXPECT_EQ(planners.x, reference.x);
}

double Rosenbrock(const std::vector<double>& x) {
  double sum = 0.0;
  for (size_t i = 0; i + 1 < x.size(); ++i) {
    sum += 100.0 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1.0 - x[i], 2);
  }
  return sum;
}

TEST(NelderMead, RunsNloptsSearch) {
  // Smooth, unbounded, until the tolerances stop it.
  ExpectSameSearch(Rosenbrock, Settings(2, -HUGE_VAL, HUGE_VAL, 0.3, 2000), {-1.2, 1.0});
  // Six variables, out of budget first.
  ExpectSameSearch(Rosenbrock, Settings(6, -HUGE_VAL, HUGE_VAL, 0.2, 700),
                   {0.1, -0.4, 0.9, 1.3, -0.2, 0.5});
  // The optimum beyond a bound, the start at it: first steps turned back, points pinned.
  ExpectSameSearch(
      [](const std::vector<double>& x) { return std::pow(x[0] - 3.0, 2) + x[1] * x[1]; },
      Settings(2, -1.0, 1.0, 0.5, 300), {1.0, 0.7});
  // A staircase: equal values and shrinks.
  ExpectSameSearch(
      [](const std::vector<double>& x) {
        double sum = 0.0;
        for (const double v : x) sum += std::floor(4.0 * std::abs(v - 0.3));
        return sum;
      },
      Settings(4, -2.0, 2.0, 0.4, 400), {1.5, -1.0, 0.2, 1.9});
  // A loose f tolerance and a coarse x tolerance stop it early, as they stop NLopt.
  NelderMeadSettings loose = Settings(3, -5.0, 5.0, 0.25, 2000);
  loose.ftol_rel = 1e-3;
  loose.xtol_abs = 1e-2;
  ExpectSameSearch(Rosenbrock, loose, {-1.0, 0.5, 2.0});
}

TEST(NelderMead, HoldsVariablesWithEqualBoundsAsNloptDoes) {
  NelderMeadSettings s = Settings(3, -5.0, 5.0, 0.25, 500);
  s.lower[1] = s.upper[1] = 0.5;
  ExpectSameSearch(Rosenbrock, s, {-1.0, 0.5, 2.0});
}

TEST(NelderMead, ClampsTheStartIntoTheBounds) {
  std::vector<double> x = {3.0, -7.0};
  std::vector<double> first;
  MinimizeNelderMead(
      [&](const double* v, double /*bound*/, bool* /*stop*/) {
        if (first.empty()) first.assign(v, v + 2);
        return Rosenbrock({v[0], v[1]});
      },
      Settings(2, -2.0, 2.0, 0.3, 50), &x);
  EXPECT_EQ(first, (std::vector<double>{2.0, -2.0}));
  EXPECT_LE(x[0], 2.0);
  EXPECT_GE(x[1], -2.0);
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

TEST(NelderMead, PassesTheObjectivesExceptionOn) {
  std::vector<double> x = {-1.2, 1.0};
  int calls = 0;
  EXPECT_THROW(MinimizeNelderMead(
                   [&](const double* v, double /*bound*/, bool* /*stop*/) {
                     if (++calls == 9) throw std::runtime_error("objective failed");
                     return Rosenbrock({v[0], v[1]});
                   },
                   Settings(2, -HUGE_VAL, HUGE_VAL, 0.3, 1000), &x),
               std::runtime_error);
  EXPECT_EQ(calls, 9);
}

int CountingImplementation(const BoundedObjective& /*f*/, const NelderMeadSettings& settings,
                           std::vector<double>* /*x*/) {
  return settings.max_evaluations + 1000;
}

TEST(NelderMead, RunsTheImplementationInstalled) {
  std::vector<double> x = {-1.2, 1.0};
  const NelderMeadSettings s = Settings(2, -HUGE_VAL, HUGE_VAL, 0.3, 40);
  auto f = [](const double* v, double /*bound*/, bool* /*stop*/) {
    return Rosenbrock({v[0], v[1]});
  };
  SetNelderMeadImplementation(&CountingImplementation);
  const int installed = MinimizeNelderMead(f, s, &x);
  SetNelderMeadImplementation(nullptr);
  EXPECT_EQ(installed, 1040);
  EXPECT_EQ(MinimizeNelderMead(f, s, &x), 40);
}

}  // namespace
}  // namespace roboplace::planner
