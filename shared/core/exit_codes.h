// The exit codes every `cartomatic` command and every executable (cartomatic-sim,
// minirex-node, gcs-server) follow: one table, documented in docs/operations.md
// "Exit codes" (issue 18 "Contracts"). Scripts and the mission runner may rely
// on them; a new code is added here and there, never invented in a main().
#ifndef CARTOMATIC_SHARED_CORE_EXIT_CODES_H_
#define CARTOMATIC_SHARED_CORE_EXIT_CODES_H_

#include "shared/core/status.h"

namespace cartomatic {

inline constexpr int kExitOk = 0;            // Done; a mission completed.
inline constexpr int kExitFailure = 1;       // Runtime failure: a crash, a timeout, DDS, I/O.
inline constexpr int kExitBadInput = 2;      // Usage error or bad input (flag, file, map, config).
inline constexpr int kExitRobotCrashed = 3;  // The mission completed, but a robot node crashed.
inline constexpr int kExitSignalBase = 128;  // + the signal: interrupted (SIGINT -> 130).

// The exit code of a command that stopped on `status`: bad input for what the
// caller handed in (kInvalidArgument, kNotFound, kDataLoss, kOutOfRange),
// a runtime failure for everything else. REQUIRES: !status.ok().
inline int ExitCodeFor(const Status& status) {
  switch (status.code()) {
    case StatusCode::kInvalidArgument:
    case StatusCode::kNotFound:
    case StatusCode::kDataLoss:
    case StatusCode::kOutOfRange:
      return kExitBadInput;
    default:
      return kExitFailure;
  }
}

// The exit code of a whole mission (`cartomatic mission`), in order of
// precedence: failed (the simulator crashed, startup or DDS failed),
// interrupted by a signal, a robot node crashed, ok.
inline int MissionExitCode(bool failed, int interrupted_by_signal, bool robot_crashed) {
  if (failed) return kExitFailure;
  if (interrupted_by_signal != 0) return kExitSignalBase + interrupted_by_signal;
  return robot_crashed ? kExitRobotCrashed : kExitOk;
}

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_EXIT_CODES_H_
