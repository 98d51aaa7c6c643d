// Internal to shared/process: timeouts for poll() loops that restart on EINTR.
#ifndef CARTOMATIC_SHARED_PROCESS_POLL_DEADLINE_H_
#define CARTOMATIC_SHARED_PROCESS_POLL_DEADLINE_H_

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdint>

#include "shared/core/time.h"

namespace cartomatic::process::internal {

// A steady-clock deadline `timeout` from now. Negative timeouts are zero; very long
// ones (Duration::max()) are capped at ten years so the addition cannot overflow.
class PollDeadline {
 public:
  explicit PollDeadline(Duration timeout)
      : deadline_(std::chrono::steady_clock::now() +
                  std::clamp(timeout, Duration::zero(), Duration(std::chrono::hours(24 * 3650)))) {}

  // Milliseconds left for poll(), rounded up so a wait never ends early; 0 once passed.
  int PollTimeoutMs() const {
    const auto left =
        std::chrono::ceil<std::chrono::milliseconds>(deadline_ - std::chrono::steady_clock::now());
    return static_cast<int>(std::clamp<int64_t>(left.count(), 0, INT_MAX));
  }
  // Time left, zero once passed.
  Duration left() const {
    return std::max(Duration::zero(),
                    std::chrono::ceil<Duration>(deadline_ - std::chrono::steady_clock::now()));
  }
  bool passed() const { return std::chrono::steady_clock::now() >= deadline_; }

 private:
  std::chrono::steady_clock::time_point deadline_;
};

}  // namespace cartomatic::process::internal

#endif  // CARTOMATIC_SHARED_PROCESS_POLL_DEADLINE_H_
