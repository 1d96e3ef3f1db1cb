#include "nelder_mead.h"

#include <nlopt.h>

#include <algorithm>

namespace roboplace::planner {
namespace {

struct Callback {
  const std::function<double(const double*, bool*)>* f = nullptr;
  nlopt_opt opt = nullptr;
  int calls = 0;
};

double Objective(unsigned /*n*/, const double* x, double* /*grad*/, void* data) {
  auto* callback = static_cast<Callback*>(data);
  bool stop = false;
  const double value = (*callback->f)(x, &stop);
  ++callback->calls;
  // NLopt has no stop callback; the objective asks it to stop.
  if (stop) nlopt_force_stop(callback->opt);
  return value;
}

}  // namespace

int MinimizeNelderMead(const std::function<double(const double* x, bool* stop)>& f,
                       const NelderMeadSettings& settings, std::vector<double>* x) {
  if (settings.max_evaluations < 1 || x->empty()) return 0;
  const size_t n = x->size();
  for (size_t i = 0; i < n; ++i) {
    (*x)[i] = std::clamp((*x)[i], settings.lower[i], settings.upper[i]);
  }
  nlopt_opt opt = nlopt_create(NLOPT_LN_NELDERMEAD, static_cast<unsigned>(n));
  Callback callback{&f, opt, 0};
  nlopt_set_lower_bounds(opt, settings.lower.data());
  nlopt_set_upper_bounds(opt, settings.upper.data());
  nlopt_set_min_objective(opt, Objective, &callback);
  nlopt_set_initial_step(opt, settings.steps.data());
  nlopt_set_xtol_abs1(opt, settings.xtol_abs);
  nlopt_set_ftol_rel(opt, settings.ftol_rel);
  nlopt_set_maxeval(opt, settings.max_evaluations);
  double value = 0.0;
  nlopt_optimize(opt, x->data(), &value);
  nlopt_destroy(opt);
  return callback.calls;
}

}  // namespace roboplace::planner
