#include "search/nelder_mead_nlopt.h"

#include <nlopt.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>

namespace roboplace::planner {
namespace {

std::atomic<NelderMeadImplementation> installed{nullptr};

struct Call {
  const BoundedObjective* f;
  nlopt_opt opt;
  int calls;
  std::exception_ptr error;
};

// NLopt's objective: f exactly, a stop or an exception turned into NLopt's forced stop (an
// exception must not cross NLopt's C frames).
double NloptObjective(unsigned /*n*/, const double* x, double* /*gradient*/, void* data) {
  auto* call = static_cast<Call*>(data);
  ++call->calls;
  bool stop = false;
  double value = HUGE_VAL;
  try {
    value = (*call->f)(x, HUGE_VAL, &stop);
  } catch (...) {
    call->error = std::current_exception();
    stop = true;
  }
  if (stop) nlopt_force_stop(call->opt);
  return value;
}

}  // namespace

int MinimizeNelderMead(const BoundedObjective& f, const NelderMeadSettings& settings,
                       std::vector<double>* x) {
  const NelderMeadImplementation implementation = installed.load(std::memory_order_relaxed);
  return implementation != nullptr ? implementation(f, settings, x)
                                   : MinimizeNelderMeadNlopt(f, settings, x);
}

void SetNelderMeadImplementation(NelderMeadImplementation implementation) {
  installed.store(implementation);
}

int MinimizeNelderMeadNlopt(const BoundedObjective& f, const NelderMeadSettings& settings,
                            std::vector<double>* x) {
  if (settings.max_evaluations < 1 || x->empty()) return 0;
  const auto n = static_cast<unsigned>(x->size());
  for (unsigned i = 0; i < n; ++i) {
    (*x)[i] = std::clamp((*x)[i], settings.lower[i], settings.upper[i]);
  }
  nlopt_opt opt = nlopt_create(NLOPT_LN_NELDERMEAD, n);
  Call call{&f, opt, 0, nullptr};
  nlopt_set_lower_bounds(opt, settings.lower.data());
  nlopt_set_upper_bounds(opt, settings.upper.data());
  nlopt_set_initial_step(opt, settings.steps.data());
  nlopt_set_xtol_abs1(opt, settings.xtol_abs);
  nlopt_set_ftol_rel(opt, settings.ftol_rel);
  nlopt_set_maxeval(opt, settings.max_evaluations);
  nlopt_set_min_objective(opt, NloptObjective, &call);
  double value = 0.0;
  // The result code (why it stopped) is not needed: the objective keeps what the caller uses.
  nlopt_optimize(opt, x->data(), &value);
  nlopt_destroy(opt);
  if (call.error) std::rethrow_exception(call.error);
  return call.calls;
}

}  // namespace roboplace::planner
