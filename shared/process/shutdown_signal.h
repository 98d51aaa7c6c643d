// Clean shutdown on SIGINT, SIGTERM and SIGHUP for every executable's main loop
// (style guide §12: flags -> options -> wire -> run -> clean shutdown on a signal).
#ifndef CARTOMATIC_SHARED_PROCESS_SHUTDOWN_SIGNAL_H_
#define CARTOMATIC_SHARED_PROCESS_SHUTDOWN_SIGNAL_H_

#include "shared/core/time.h"

namespace cartomatic::process {

// Turns SIGINT, SIGTERM and SIGHUP into a shutdown request the main loop polls or
// waits for:
//
//   ShutdownSignal shutdown;
//   while (!shutdown.requested()) { Step(); shutdown.WaitFor(period); }
//
// The handler only sets atomics and writes one byte to a self-pipe (async-signal-safe),
// so signals are not blocked and any thread may take them: no sigprocmask, and threads
// started before or after need nothing special. Create it early in main() so that an
// early Ctrl-C is not lost, and do not install other handlers for these signals.
// SIGHUP stays ignored if it already was (started under nohup).
//
// A second signal means "now" (the clean shutdown hangs, Ctrl-C pressed twice): the
// default action runs and the process dies; a supervisor's children then die by
// PDEATHSIG. Request() does not count as a signal.
//
// At most one instance exists at a time (CHECK); the destructor restores the previous
// handlers. Every method is safe for concurrent use; Request() is also
// async-signal-safe. The self-pipe is created once and kept for the process lifetime.
class ShutdownSignal {
 public:
  ShutdownSignal();
  ~ShutdownSignal();
  ShutdownSignal(const ShutdownSignal&) = delete;
  ShutdownSignal& operator=(const ShutdownSignal&) = delete;

  // True once a signal arrived or Request() was called; stays true.
  bool requested() const;
  // The first signal that requested shutdown (SIGINT...), 0 if none or Request() only.
  int signal_number() const;
  // Waits until requested() or `timeout` passes; returns requested().
  bool WaitFor(Duration timeout) const;
  // Programmatic shutdown: the mission is over, a fatal error.
  void Request();

  // Readable once requested() (level-triggered, never drained): for poll() or an
  // event loop. Poll it; do not read from it or close it.
  int wait_fd() const;
};

}  // namespace cartomatic::process

#endif  // CARTOMATIC_SHARED_PROCESS_SHUTDOWN_SIGNAL_H_
