// Signals while a command runs: a handler installed for a scope, and the cancel guard built on it.
// While a ScopedCancelOnSignals lives, the signals it names (Ctrl-C's SIGINT; SIGTERM from
// `kill`, Slurm's scancel or time limit) set a cancel flag that the planner polls, instead of
// ending the process; the previous handlers come back when it goes. Handlers are installed
// without SA_RESTART, so that a blocking call (a terminal read) returns EINTR at once. One cancel
// guard at a time: `sweep`, `merge`, the studies and the REPL's `plan` each hold one around their
// run.
#pragma once

#include <signal.h>

#include <atomic>
#include <initializer_list>
#include <memory>
#include <vector>

namespace roboplace::app {

/// Installs `handler` for `signal` for its lifetime.
class ScopedSignalHandler {
 public:
  ScopedSignalHandler(int signal, void (*handler)(int));
  ~ScopedSignalHandler();
  ScopedSignalHandler(const ScopedSignalHandler&) = delete;
  ScopedSignalHandler& operator=(const ScopedSignalHandler&) = delete;

 private:
  int signal_;
  struct sigaction previous_ {};
};

/// Sets *cancel when one of `signals` arrives, for its lifetime.
class ScopedCancelOnSignals {
 public:
  ScopedCancelOnSignals(std::atomic<bool>* cancel, std::initializer_list<int> signals);
  ~ScopedCancelOnSignals();
  ScopedCancelOnSignals(const ScopedCancelOnSignals&) = delete;
  ScopedCancelOnSignals& operator=(const ScopedCancelOnSignals&) = delete;

 private:
  std::vector<std::unique_ptr<ScopedSignalHandler>> handlers_;
};

}  // namespace roboplace::app
