#include "shared/process/shutdown_signal.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "shared/core/status.h"
#include "shared/process/poll_deadline.h"

namespace cartomatic::process {
namespace {

// Everything the handler touches is a lock-free atomic: async-signal-safe.
static_assert(std::atomic<int>::is_always_lock_free);
static_assert(std::atomic<bool>::is_always_lock_free);

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};
constexpr int kSignalCount = sizeof(kSignals) / sizeof(kSignals[0]);

std::atomic<bool> g_installed{false};
std::atomic<bool> g_requested{false};
std::atomic<int> g_first_signal{0};
std::atomic<int> g_signals_seen{0};
// The self-pipe, created once and never closed, so a handler running on another thread
// while an instance is destroyed can never write into a reused descriptor.
std::atomic<int> g_read_fd{-1};
std::atomic<int> g_write_fd{-1};

// Handlers in place before the constructor, restored by the destructor. Only the
// owning instance's constructor and destructor touch them.
struct sigaction g_previous[kSignalCount];
bool g_replaced[kSignalCount];

void Notify() {
  const int fd = g_write_fd.load();
  if (fd < 0) return;
  const char byte = 1;
  // One byte is written per request, so the pipe cannot fill up; EAGAIN is harmless.
  [[maybe_unused]] const ssize_t n = ::write(fd, &byte, 1);
}

void RequestShutdown() {
  if (!g_requested.exchange(true)) Notify();
}

extern "C" void OnShutdownSignal(int signal_number) {
  const int saved_errno = errno;
  if (g_signals_seen.fetch_add(1) > 0) {
    // Second signal: the default action (terminate) once this handler returns, as the
    // signal stays blocked until then.
    struct sigaction default_action = {};
    default_action.sa_handler = SIG_DFL;
    ::sigemptyset(&default_action.sa_mask);
    ::sigaction(signal_number, &default_action, nullptr);
    ::raise(signal_number);
  } else {
    int none = 0;
    g_first_signal.compare_exchange_strong(none, signal_number);
    RequestShutdown();
  }
  errno = saved_errno;
}

void CreatePipeOnce() {
  if (g_read_fd.load() >= 0) return;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC | O_NONBLOCK) != 0) {
    std::perror("ShutdownSignal: cannot create the self-pipe");
    std::abort();
  }
  g_write_fd.store(fds[1]);
  g_read_fd.store(fds[0]);
}

void DrainPipe() {
  char buffer[64];
  while (::read(g_read_fd.load(), buffer, sizeof(buffer)) > 0) {
  }
}

}  // namespace

ShutdownSignal::ShutdownSignal() {
  if (g_installed.exchange(true)) {
    std::fprintf(stderr, "ShutdownSignal: only one ShutdownSignal may exist at a time\n");
    std::abort();
  }
  CreatePipeOnce();
  DrainPipe();  // A previous instance may have been requested.
  g_requested.store(false);
  g_first_signal.store(0);
  g_signals_seen.store(0);

  struct sigaction action = {};
  action.sa_handler = OnShutdownSignal;
  // SA_RESTART: other code's blocking calls are not cut short by EINTR. The three
  // signals are blocked during the handler so they do not nest.
  action.sa_flags = SA_RESTART;
  ::sigemptyset(&action.sa_mask);
  for (int s : kSignals) ::sigaddset(&action.sa_mask, s);
  for (int i = 0; i < kSignalCount; ++i) {
    g_replaced[i] = false;
    CARTO_CHECK(::sigaction(kSignals[i], nullptr, &g_previous[i]) == 0);
    // nohup: a supervisor started to survive the terminal keeps ignoring SIGHUP.
    if (kSignals[i] == SIGHUP && g_previous[i].sa_handler == SIG_IGN &&
        !(g_previous[i].sa_flags & SA_SIGINFO)) {
      continue;
    }
    CARTO_CHECK(::sigaction(kSignals[i], &action, nullptr) == 0);
    g_replaced[i] = true;
  }
}

ShutdownSignal::~ShutdownSignal() {
  for (int i = 0; i < kSignalCount; ++i) {
    if (g_replaced[i]) ::sigaction(kSignals[i], &g_previous[i], nullptr);
  }
  g_installed.store(false);
}

bool ShutdownSignal::requested() const { return g_requested.load(); }

int ShutdownSignal::signal_number() const { return g_first_signal.load(); }

void ShutdownSignal::Request() { RequestShutdown(); }

int ShutdownSignal::wait_fd() const { return g_read_fd.load(); }

bool ShutdownSignal::WaitFor(Duration timeout) const {
  const internal::PollDeadline deadline(timeout);
  while (!requested()) {
    if (deadline.passed()) return false;
    pollfd fd = {.fd = wait_fd(), .events = POLLIN, .revents = 0};
    // EINTR and spurious wake-ups just go round the loop.
    ::poll(&fd, 1, deadline.PollTimeoutMs());
  }
  return true;
}

}  // namespace cartomatic::process
