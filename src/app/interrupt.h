// Ctrl-C for long commands: a clean stop instead of a kill.
#pragma once

#include <atomic>

namespace ps::app {

/// While one lives, SIGINT and SIGTERM set flag() instead of ending the process, so that a long command
/// (build) can stop at its next safe point, leave nothing half-written and say how to resume. A second
/// signal of the same kind ends the process at once (the handler is installed with SA_RESETHAND).
/// The previous dispositions are restored on destruction. One at a time per process.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  const std::atomic<bool>& flag() const;
  /// The signal that raised the flag (SIGINT or SIGTERM), 0 while none has.
  int signal() const;
};

/// The exit status of a process stopped by `signal` (128 + its number, as shells report it).
inline int exit_status_for_signal(int signal) { return 128 + signal; }

}  // namespace ps::app
