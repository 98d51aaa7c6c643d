#include "shared/process/process_group.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "shared/process/poll_deadline.h"
#include "shared/process/shutdown_signal.h"

extern char** environ;  // NOLINT: POSIX declares it nowhere else.

namespace cartomatic::process {
namespace {

// Without pidfds (kernel < 5.3) WaitAny cannot sleep until an exit, so it checks this
// often.
constexpr int kFallbackPollMs = 10;

// A descriptor that becomes readable when `pid` ends, close-on-exec; -1 (ENOSYS) before
// Linux 5.3. The raw system call: glibc 2.36's <sys/pidfd.h> lacks extern "C".
int OpenPidFd(pid_t pid) { return static_cast<int>(::syscall(SYS_pidfd_open, pid, 0)); }

std::string ErrnoText(int error) { return std::strerror(error); }

std::string SignalName(int signal_number) {
  const char* abbrev = ::sigabbrev_np(signal_number);
  return abbrev ? "SIG" + std::string(abbrev) : "signal " + std::to_string(signal_number);
}

// Owns a file descriptor.
class UniqueFd {
 public:
  explicit UniqueFd(int fd = -1) : fd_(fd) {}
  ~UniqueFd() { Reset(); }
  UniqueFd(const UniqueFd&) = delete;
  UniqueFd& operator=(const UniqueFd&) = delete;
  int get() const { return fd_; }
  void Reset(int fd = -1) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = fd;
  }

 private:
  int fd_;
};

// Moves a descriptor to 3 or above (close-on-exec), so that dup2 onto 0, 1 and 2 in the
// child cannot clobber it when the supervisor runs with a standard stream closed.
Status RaiseAboveStdio(UniqueFd& fd) {
  if (fd.get() > STDERR_FILENO) return Status::Ok();
  const int high = ::fcntl(fd.get(), F_DUPFD_CLOEXEC, STDERR_FILENO + 1);
  if (high < 0) return UnavailableError("fcntl(F_DUPFD_CLOEXEC): " + ErrnoText(errno));
  fd.Reset(high);
  return Status::Ok();
}

// The supervisor's environment with `additions` replacing or adding variables; a later
// addition wins over an earlier one of the same name.
std::vector<std::string> ChildEnvironment(
    const std::vector<std::pair<std::string, std::string>>& additions) {
  auto overridden = [&](std::string_view key, size_t from) {
    return std::any_of(additions.begin() + static_cast<std::ptrdiff_t>(from), additions.end(),
                       [&](const auto& a) { return a.first == key; });
  };
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string_view entry(*e);
    if (!overridden(entry.substr(0, entry.find('=')), 0)) env.emplace_back(entry);
  }
  for (size_t i = 0; i < additions.size(); ++i) {
    if (!overridden(additions[i].first, i + 1)) {
      env.push_back(additions[i].first + "=" + additions[i].second);
    }
  }
  return env;
}

// The file execve() runs: `program` itself when it names a path, else the first
// executable regular file called `program` in the child's PATH (execvp's rule, but
// resolved before fork so a missing program is an error here, not an exit code).
Result<std::string> ResolveProgram(const std::string& program,
                                   const std::vector<std::string>& env) {
  if (program.find('/') != std::string::npos) return program;
  std::string path = "/usr/local/bin:/usr/bin:/bin";  // execvp's default.
  for (const std::string& e : env) {
    if (e.starts_with("PATH=")) path = e.substr(5);
  }
  size_t begin = 0;
  while (begin <= path.size()) {
    size_t end = path.find(':', begin);
    if (end == std::string::npos) end = path.size();
    const std::string dir = end == begin ? "." : path.substr(begin, end - begin);
    const std::string candidate = dir + "/" + program;
    struct stat st;
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) &&
        ::access(candidate.c_str(), X_OK) == 0) {
      return candidate;
    }
    begin = end + 1;
  }
  return NotFoundError("program '" + program + "' not found in PATH (" + path + ")");
}

// What the child reports through the exec-status pipe when it cannot exec.
enum ChildStage : int { kStagePdeathsig = 1, kStageProcessGroup, kStageStdio, kStageExec };

struct ChildReport {
  int stage = 0;
  int error = 0;
};

std::string_view StageName(int stage) {
  switch (stage) {
    case kStagePdeathsig:
      return "prctl(PR_SET_PDEATHSIG)";
    case kStageProcessGroup:
      return "setpgid";
    case kStageStdio:
      return "redirecting stdin/stdout/stderr";
    default:
      return "execve";
  }
}

// Everything the child needs, prepared before fork: after fork only async-signal-safe
// calls are allowed, since another thread of the supervisor may hold the malloc lock.
struct ExecPlan {
  const char* path;
  char* const* argv;
  char* const* envp;
  int stdin_fd;   // /dev/null.
  int log_fd;     // -1: inherit stdout and stderr.
  int report_fd;  // Write end of the exec-status pipe, close-on-exec.
  pid_t supervisor;
};

[[noreturn]] void Fail(const ExecPlan& plan, int stage) {
  const ChildReport report{stage, errno};
  [[maybe_unused]] const ssize_t n = ::write(plan.report_fd, &report, sizeof(report));
  ::_exit(127);
}

[[noreturn]] void RunChild(const ExecPlan& plan) {
  if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0) Fail(plan, kStagePdeathsig);
  // The supervisor may have died between fork and prctl; then no death signal would
  // ever come. (Comparing with its pid also covers a reparenting to a subreaper.)
  if (::getppid() != plan.supervisor) ::_exit(127);
  if (::setpgid(0, 0) != 0) Fail(plan, kStageProcessGroup);

  // Default dispositions: a handler of the supervisor must not run in the child before
  // exec (ShutdownSignal's would wake the supervisor), and an ignored SIGTERM or
  // SIGPIPE would be inherited through exec. SIGKILL, SIGSTOP and glibc's internal
  // signals refuse; that is fine. Then unblock what the supervisor blocked for fork.
  struct sigaction default_action = {};
  default_action.sa_handler = SIG_DFL;
  ::sigemptyset(&default_action.sa_mask);
  for (int s = 1; s < NSIG; ++s) ::sigaction(s, &default_action, nullptr);
  sigset_t none;
  ::sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);

  // The plan's descriptors are all above 2 (RaiseAboveStdio), so dup2 cannot clobber one.
  if (::dup2(plan.stdin_fd, STDIN_FILENO) < 0) Fail(plan, kStageStdio);
  if (plan.log_fd >= 0 &&
      (::dup2(plan.log_fd, STDOUT_FILENO) < 0 || ::dup2(plan.log_fd, STDERR_FILENO) < 0)) {
    Fail(plan, kStageStdio);
  }
  // Descriptors the supervisor opened without O_CLOEXEC (sockets, DDS, files) must not
  // leak into the child. Needs Linux 5.11; older kernels keep them.
  ::close_range(STDERR_FILENO + 1, ~0U, CLOSE_RANGE_CLOEXEC);

  ::execve(plan.path, plan.argv, plan.envp);
  Fail(plan, kStageExec);
}

Status ExecError(const std::string& what, const std::string& program, const ChildReport& r) {
  std::string message =
      what + ": " + std::string(StageName(r.stage)) + " " + program + ": " + ErrnoText(r.error);
  if (r.stage == kStageExec && r.error == ENOENT) return NotFoundError(std::move(message));
  if (r.stage == kStageExec && (r.error == EACCES || r.error == ENOEXEC || r.error == EISDIR)) {
    return FailedPreconditionError(std::move(message));
  }
  return InternalError(std::move(message));
}

}  // namespace

std::string ChildExit::ToString() const {
  std::string out = name + " (pid " + std::to_string(pid) + ") ";
  switch (kind) {
    case Kind::kExited:
      return out + "exited with code " + std::to_string(exit_code);
    case Kind::kSignaled:
      return out + "killed by " + SignalName(signal_number);
    case Kind::kLost:
      return out + "ended, status unknown (reaped elsewhere)";
  }
  return out;
}

ProcessGroup::ProcessGroup(ProcessGroupOptions options) : options_(options) {}

ProcessGroup::~ProcessGroup() { StopAll(options_.destructor_grace); }

bool ProcessGroup::Contains(std::string_view name) const {
  return std::any_of(children_.begin(), children_.end(),
                     [&](const Child& c) { return c.name == name; });
}

Result<pid_t> ProcessGroup::Spawn(const ChildSpec& spec) {
  const std::string what = "spawn '" + spec.name + "'";
  if (spec.name.empty()) return InvalidArgumentError("spawn: empty child name");
  if (spec.argv.empty() || spec.argv[0].empty()) {
    return InvalidArgumentError(what + ": empty argv");
  }
  if (Contains(spec.name)) {
    return FailedPreconditionError(what + ": a child of that name is already running");
  }
  for (const auto& [key, value] : spec.env) {
    if (key.empty() || key.find('=') != std::string::npos) {
      return InvalidArgumentError(what + ": bad environment variable name '" + key + "'");
    }
  }

  std::vector<std::string> env = ChildEnvironment(spec.env);
  const Result<std::string> program = ResolveProgram(spec.argv[0], env);
  if (!program.ok()) return program.status().WithContext(what);

  UniqueFd stdin_fd(::open("/dev/null", O_RDONLY | O_CLOEXEC));
  if (stdin_fd.get() < 0) return UnavailableError(what + ": /dev/null: " + ErrnoText(errno));
  CARTO_RETURN_IF_ERROR(RaiseAboveStdio(stdin_fd).WithContext(what));
  UniqueFd log_fd;
  if (!spec.log_path.empty()) {
    log_fd.Reset(
        ::open(spec.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644));
    if (log_fd.get() < 0) {
      const int error = errno;
      std::string message = what + ": log file " + spec.log_path + ": " + ErrnoText(error);
      if (error == ENOENT) return NotFoundError(std::move(message));
      return UnavailableError(std::move(message));
    }
    CARTO_RETURN_IF_ERROR(RaiseAboveStdio(log_fd).WithContext(what));
  }
  int pipe_fds[2];
  if (::pipe2(pipe_fds, O_CLOEXEC) != 0) {
    return UnavailableError(what + ": pipe: " + ErrnoText(errno));
  }
  UniqueFd report_read(pipe_fds[0]);
  UniqueFd report_write(pipe_fds[1]);
  CARTO_RETURN_IF_ERROR(RaiseAboveStdio(report_write).WithContext(what));

  std::vector<char*> argv;
  for (const std::string& a : spec.argv) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  std::vector<char*> envp;
  for (const std::string& e : env) envp.push_back(const_cast<char*>(e.c_str()));
  envp.push_back(nullptr);
  const ExecPlan plan{program->c_str(), argv.data(),        envp.data(), stdin_fd.get(),
                      log_fd.get(),     report_write.get(), ::getpid()};

  // All signals blocked across fork, so no handler of the supervisor runs in the child
  // before it has reset the dispositions. Only this thread's mask changes.
  sigset_t all;
  sigset_t previous;
  ::sigfillset(&all);
  ::pthread_sigmask(SIG_SETMASK, &all, &previous);
  const pid_t pid = ::fork();
  if (pid == 0) RunChild(plan);
  const int fork_error = errno;
  ::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  if (pid < 0) return UnavailableError(what + ": fork: " + ErrnoText(fork_error));

  // The child's copy of the write end closes at exec (or at its exit): end of file
  // then means the program is running; a report means it never started.
  report_write.Reset();
  ChildReport report;
  ssize_t n;
  do {
    n = ::read(report_read.get(), &report, sizeof(report));
  } while (n < 0 && errno == EINTR);
  if (n == static_cast<ssize_t>(sizeof(report))) {
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    return ExecError(what, *program, report);
  }

  Child child;
  child.name = spec.name;
  child.pid = pid;
  child.pidfd = OpenPidFd(pid);
  children_.push_back(std::move(child));
  return pid;
}

Status ProcessGroup::Signal(Child& child, int signal_number) {
  // The whole group: a shell's or a node's helpers go with it. A zombie leader keeps
  // the group id reserved, so this never reaches an unrelated process.
  if (::kill(-child.pid, signal_number) != 0) {
    const int error = errno;
    // The child left its group (setsid): signal it alone.
    if (error != ESRCH || ::kill(child.pid, signal_number) != 0) {
      return InternalError("kill " + child.name + " (pid " + std::to_string(child.pid) + ") with " +
                           SignalName(signal_number) + ": " + ErrnoText(errno));
    }
  }
  if (signal_number != 0) child.signaled = true;
  return Status::Ok();
}

Status ProcessGroup::Kill(std::string_view name, int signal_number) {
  for (Child& c : children_) {
    if (c.name == name) return Signal(c, signal_number);
  }
  return NotFoundError("kill: no running child named '" + std::string(name) + "'");
}

Status ProcessGroup::Kill(pid_t pid, int signal_number) {
  for (Child& c : children_) {
    if (c.pid == pid) return Signal(c, signal_number);
  }
  return NotFoundError("kill: no running child with pid " + std::to_string(pid));
}

std::optional<ChildExit> ProcessGroup::ReapIfEnded(size_t index) {
  Child& child = children_[index];
  ChildExit exit;
  exit.name = child.name;
  exit.pid = child.pid;
  exit.signaled_by_supervisor = child.signaled;

  siginfo_t info = {};
  int rc;
  do {
    rc = ::waitid(P_PID, static_cast<id_t>(child.pid), &info, WEXITED | WNOHANG | WNOWAIT);
  } while (rc < 0 && errno == EINTR);
  if (rc < 0) {
    CARTO_CHECK(errno == ECHILD);
    exit.kind = ChildExit::Kind::kLost;
  } else {
    if (info.si_pid == 0) return std::nullopt;  // Still running.
    // Sweep what the child left in its group while its zombie still reserves the id.
    ::kill(-child.pid, SIGKILL);
    do {
      rc = ::waitid(P_PID, static_cast<id_t>(child.pid), &info, WEXITED);
    } while (rc < 0 && errno == EINTR);
    CARTO_CHECK(rc == 0);
    if (info.si_code == CLD_EXITED) {
      exit.kind = ChildExit::Kind::kExited;
      exit.exit_code = info.si_status;
    } else {
      exit.kind = ChildExit::Kind::kSignaled;
      exit.signal_number = info.si_status;
    }
  }
  if (child.pidfd >= 0) ::close(child.pidfd);
  children_.erase(children_.begin() + static_cast<std::ptrdiff_t>(index));
  return exit;
}

std::optional<ChildExit> ProcessGroup::ReapAnyEnded() {
  for (size_t i = 0; i < children_.size(); ++i) {
    if (std::optional<ChildExit> exit = ReapIfEnded(i)) return exit;
  }
  return std::nullopt;
}

std::optional<ChildExit> ProcessGroup::WaitAny(Duration timeout, const ShutdownSignal* wake) {
  const internal::PollDeadline deadline(timeout);
  std::vector<pollfd> fds;
  while (true) {
    if (std::optional<ChildExit> exit = ReapAnyEnded()) return exit;
    if (children_.empty()) return std::nullopt;
    if (wake != nullptr && wake->requested()) return std::nullopt;
    if (deadline.passed()) return std::nullopt;
    // A pidfd becomes readable when its process ends.
    fds.clear();
    bool all_pidfds = true;
    for (const Child& c : children_) {
      if (c.pidfd >= 0) {
        fds.push_back({.fd = c.pidfd, .events = POLLIN, .revents = 0});
      } else {
        all_pidfds = false;
      }
    }
    if (wake != nullptr) fds.push_back({.fd = wake->wait_fd(), .events = POLLIN, .revents = 0});
    int timeout_ms = deadline.PollTimeoutMs();
    if (!all_pidfds) timeout_ms = std::min(timeout_ms, kFallbackPollMs);
    // EINTR and spurious wake-ups just go round the loop.
    ::poll(fds.data(), fds.size(), timeout_ms);
  }
}

std::vector<ChildExit> ProcessGroup::StopAll(Duration grace) {
  std::vector<ChildExit> exits;
  // Those that already ended are reported as they are, not as stopped by us.
  while (std::optional<ChildExit> exit = ReapAnyEnded()) exits.push_back(*exit);
  // A failure to signal (only EPERM is possible) shows as a child that outlives grace.
  for (Child& c : children_) static_cast<void>(Signal(c, SIGTERM));
  const internal::PollDeadline deadline(grace);
  while (!children_.empty() && !deadline.passed()) {
    if (std::optional<ChildExit> exit = WaitAny(deadline.left())) exits.push_back(*exit);
  }
  for (Child& c : children_) static_cast<void>(Signal(c, SIGKILL));
  while (!children_.empty()) {
    if (std::optional<ChildExit> exit = WaitAny(std::chrono::seconds(1))) exits.push_back(*exit);
  }
  return exits;
}

}  // namespace cartomatic::process
