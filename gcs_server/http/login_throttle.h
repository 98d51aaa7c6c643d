// Login throttling (issue 18 §4): a client address that keeps sending wrong
// tokens waits longer and longer before its next attempt (exponential
// backoff after a few free failures), and all addresses together may fail
// only so often per minute (a guesser with many addresses gains nothing
// from them). The bearer token on any route counts like a login.
//
// The 128-bit token makes guessing hopeless today (about 15,000 guesses/s
// were possible before); the throttle keeps it so and makes the guessing
// visible: the caller logs each failure as a mission event (no secret in it).
// Backoff after repeated failures is the usual defence (OWASP "Blocking
// Brute Force Attacks"; RFC 6585 §4 for the 429 answer and Retry-After).
//
// Time is passed in (steady clock), so tests need no sleeping.
// Thread-safety: safe for concurrent use (one mutex inside).
#ifndef CARTOMATIC_GCS_SERVER_HTTP_LOGIN_THROTTLE_H_
#define CARTOMATIC_GCS_SERVER_HTTP_LOGIN_THROTTLE_H_

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>

namespace cartomatic::gcs {

struct LoginThrottleOptions {
  int free_failures = 5;  // Consecutive failures of an address before it waits.
  std::chrono::milliseconds base_delay{1000};      // The first wait; doubles per further failure.
  std::chrono::milliseconds max_delay{300000};     // At most 5 minutes.
  std::chrono::milliseconds forget_after{900000};  // An address quiet for 15 min starts over.
  size_t max_addresses = 10000;          // Addresses tracked; the least recent is forgotten beyond.
  int global_failures_per_minute = 600;  // All addresses together, then everyone waits.
};

// What the caller does with an attempt.
struct ThrottleVerdict {
  bool allowed = true;
  std::chrono::milliseconds retry_after{0};  // When refused: the wait (Retry-After).
  bool global = false;                       // Refused because of the global bound.
};

// What one failure changed, for the event the caller records.
struct FailureRecord {
  int consecutive = 0;                     // Failures of this address in a row.
  std::chrono::milliseconds next_wait{0};  // Zero while still free.
  bool global_bound_reached = false;       // This failure made everyone wait.
};

class LoginThrottle {
 public:
  using TimePoint = std::chrono::steady_clock::time_point;

  explicit LoginThrottle(LoginThrottleOptions options = {});
  LoginThrottle(const LoginThrottle&) = delete;
  LoginThrottle& operator=(const LoginThrottle&) = delete;

  // Whether `address` may try a token now (refused attempts are not checked
  // and do not extend the wait).
  ThrottleVerdict Check(std::string_view address, TimePoint now);
  FailureRecord RecordFailure(std::string_view address, TimePoint now);
  void RecordSuccess(std::string_view address);

  size_t tracked_addresses() const;

 private:
  struct Entry {
    int failures = 0;
    TimePoint last_failure{};
    TimePoint allowed_from{};
    uint64_t touched = 0;  // Key in by_touch_.
  };
  std::chrono::milliseconds DelayFor(int failures) const;
  void Touch(const std::string& address, Entry* entry);  // REQUIRES: mu_ held.

  const LoginThrottleOptions options_;
  mutable std::mutex mu_;
  std::unordered_map<std::string, Entry> entries_;  // Guarded by mu_.
  std::map<uint64_t, std::string> by_touch_;        // Guarded by mu_: least recent first.
  uint64_t next_touch_ = 1;                         // Guarded by mu_.
  TimePoint window_start_{};                        // Guarded by mu_: the global minute.
  int window_failures_ = 0;                         // Guarded by mu_.
};

// "127.0.0.1:53412" -> "127.0.0.1", "[::1]:8080" -> "::1": the client
// address a peer's port does not change.
std::string PeerAddress(std::string_view peer);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_LOGIN_THROTTLE_H_
