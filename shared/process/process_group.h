// Child processes of a supervisor (the `cartomatic mission` launcher: simulator,
// robot nodes, ground station) that never outlive it and never linger as zombies.
// Linux only (prctl, pidfd).
#ifndef CARTOMATIC_SHARED_PROCESS_PROCESS_GROUP_H_
#define CARTOMATIC_SHARED_PROCESS_PROCESS_GROUP_H_

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::process {

class ShutdownSignal;

// What to start. Every field has a default so designated initializers may skip any.
struct ChildSpec {
  // Unique among the children a ProcessGroup currently tracks ("sim", "robot_2").
  std::string name = {};
  // argv[0] is the program: a path (contains '/') or a name looked up in PATH.
  std::vector<std::string> argv = {};
  // Added to the supervisor's environment; an existing variable is replaced.
  std::vector<std::pair<std::string, std::string>> env = {};
  // stdout and stderr both go to this file (created or truncated) when set; inherited
  // from the supervisor when empty. stdin is always /dev/null.
  std::string log_path = {};
};

// How a child ended.
struct ChildExit {
  enum class Kind {
    kExited,    // exit() or return from main: see exit_code.
    kSignaled,  // Killed by a signal: see signal_number (SIGKILL for kill -9,
                //   SIGSEGV for a crash...).
    kLost,      // Reaped by someone else (waitpid(-1) elsewhere, SIGCHLD ignored).
  };
  std::string name;
  pid_t pid = 0;
  Kind kind = Kind::kExited;
  int exit_code = 0;      // Valid for kExited.
  int signal_number = 0;  // Valid for kSignaled.
  // Kill() or StopAll() sent it a signal before it ended, so a kSignaled exit is
  // (probably) ours rather than a crash.
  bool signaled_by_supervisor = false;

  bool clean() const { return kind == Kind::kExited && exit_code == 0; }
  // "robot_1 (pid 4242) killed by SIGKILL", "sim (pid 4240) exited with code 0".
  std::string ToString() const;
};

struct ProcessGroupOptions {
  Duration destructor_grace = std::chrono::seconds(2);  // StopAll() grace of the destructor.
};

// Starts children and tracks them until their exit is reported (WaitAny, StopAll).
//
// Guarantees:
// - A child gets PR_SET_PDEATHSIG(SIGKILL): it is killed when the supervisor dies,
//   even by kill -9. The death signal is bound to the *thread* that called Spawn, so
//   spawn from a thread that lives as long as the children (the main thread). It
//   does not reach grandchildren: a child that spawns its own uses a ProcessGroup too.
// - Each child leads its own process group; signals go to the whole group, so a
//   shell's or a node's own helpers are stopped with it, and a terminal's Ctrl-C
//   reaches only the supervisor, which then stops the children in order. When a
//   child's exit is reported, whatever it left in its group is SIGKILLed.
// - The child starts with default signal dispositions, an empty signal mask, and
//   (Linux >= 5.11) none of the supervisor's file descriptors but 0, 1 and 2.
// - Every child is reaped: by WaitAny, StopAll or the destructor.
//
// REQUIRES: SIGCHLD is not ignored and nothing else in the process reaps these
// children (waitpid(-1, ...)); a child reaped elsewhere is reported as kLost.
//
// Not thread-safe: one thread owns the group and makes every call. Spawn is safe in a
// multi-threaded process (only async-signal-safe calls between fork and exec), but it
// reads the environment, so no thread may setenv() meanwhile.
class ProcessGroup {
 public:
  explicit ProcessGroup(ProcessGroupOptions options = {});
  // StopAll(options.destructor_grace).
  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

  // Starts a child and returns its pid once it has exec'd the program. Errors name
  // the child and the program: kNotFound (no such program, no folder for the log),
  // kInvalidArgument (empty name or argv), kFailedPrecondition (name in use, program
  // not executable), kUnavailable (fork failed, log file not writable).
  Result<pid_t> Spawn(const ChildSpec& spec);

  // Sends `signal` to a tracked child's process group; marks it signaled_by_supervisor
  // (unless signal is 0). kNotFound if no tracked child has that name or pid.
  Status Kill(std::string_view name, int signal);
  Status Kill(pid_t pid, int signal);

  // The next child exit, reaped. Waits up to `timeout`; returns nullopt when it runs
  // out, when no child is tracked, or early once `wake` (if given; borrowed) is
  // requested. Exits are reported in spawn order when several are pending.
  std::optional<ChildExit> WaitAny(Duration timeout, const ShutdownSignal* wake = nullptr);
  std::optional<ChildExit> Poll() { return WaitAny(Duration::zero()); }

  // SIGTERM to every tracked child, up to `grace` for them to exit, then SIGKILL to the
  // rest; returns once all are reaped, with every exit not yet reported.
  std::vector<ChildExit> StopAll(Duration grace);

  // Children spawned and not yet reported (running, or ended and not yet reaped).
  size_t size() const { return children_.size(); }
  bool Contains(std::string_view name) const;

 private:
  struct Child {
    std::string name;
    pid_t pid = 0;
    int pidfd = -1;  // -1 when the kernel has no pidfd_open: WaitAny then polls.
    bool signaled = false;
  };

  // The exit of children_[index] if it has ended, reaped and removed from children_.
  std::optional<ChildExit> ReapIfEnded(size_t index);
  std::optional<ChildExit> ReapAnyEnded();
  Status Signal(Child& child, int signal);

  ProcessGroupOptions options_;
  std::vector<Child> children_;
};

}  // namespace cartomatic::process

#endif  // CARTOMATIC_SHARED_PROCESS_PROCESS_GROUP_H_
