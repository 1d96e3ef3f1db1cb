#include "signals.h"

namespace roboplace::app {
namespace {

// The flag of the cancel guard in place, read by the handler.
std::atomic<bool>* g_cancel = nullptr;

extern "C" void OnCancelSignal(int) {
  if (std::atomic<bool>* flag = g_cancel) flag->store(true);
}

}  // namespace

ScopedSignalHandler::ScopedSignalHandler(int signal, void (*handler)(int)) : signal_(signal) {
  struct sigaction action {};
  action.sa_handler = handler;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(signal_, &action, &previous_);
}

ScopedSignalHandler::~ScopedSignalHandler() { sigaction(signal_, &previous_, nullptr); }

ScopedCancelOnSignals::ScopedCancelOnSignals(std::atomic<bool>* cancel,
                                             std::initializer_list<int> signals) {
  g_cancel = cancel;
  for (const int signal : signals) {
    handlers_.push_back(std::make_unique<ScopedSignalHandler>(signal, OnCancelSignal));
  }
}

ScopedCancelOnSignals::~ScopedCancelOnSignals() {
  while (!handlers_.empty()) handlers_.pop_back();  // The last installed is restored first.
  g_cancel = nullptr;
}

}  // namespace roboplace::app
