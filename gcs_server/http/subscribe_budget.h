// How often one live-socket client may subscribe (issue 18, harden5's
// leftover "subscribe storms"): every `subscribe` makes the station build a
// snapshot of the mission (its hello, every tile batch since `tiles_since`,
// the fleet) under the station's lock, so a client that sends them in a loop
// made the station work for it alone, even while the write queue's cap
// bounded the memory. A token bucket: `burst` subscribes at once, then one per
// 1 / `per_second` s; a subscribe beyond it is answered with an error and
// builds nothing. The dashboard subscribes on connecting and when the
// operator opens another mission, far below the default budget. Pure; the
// session calls it on its strand.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_SUBSCRIBE_BUDGET_H_
#define CARTOMATIC_GCS_SERVER_HTTP_SUBSCRIBE_BUDGET_H_

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>

namespace cartomatic::gcs {

class SubscribeBudget {
 public:
  using Clock = std::chrono::steady_clock;

  // A burst below 1 counts as 1, a rate below 0.001 per second as 0.001.
  SubscribeBudget(int burst, double per_second)
      : burst_(std::max(1, burst)), per_second_(std::max(1e-3, per_second)) {}

  // True when a subscribe at `now` may be served (it takes one token); false
  // when it must be refused.
  bool Take(Clock::time_point now) {
    Refill(now);
    if (tokens_ < 1.0) return false;
    tokens_ -= 1.0;
    return true;
  }

  // Whole seconds until Take would succeed (after a refusal; at least 1).
  int RetryAfterSeconds() const {
    return std::max(1, static_cast<int>(std::ceil((1.0 - tokens_) / per_second_)));
  }

 private:
  void Refill(Clock::time_point now) {
    if (last_) {
      const double elapsed = std::chrono::duration<double>(now - *last_).count();
      tokens_ =
          std::min(static_cast<double>(burst_), tokens_ + std::max(0.0, elapsed) * per_second_);
    }
    last_ = now;
  }

  int burst_;
  double per_second_;
  double tokens_ = static_cast<double>(burst_);
  std::optional<Clock::time_point> last_;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_SUBSCRIBE_BUDGET_H_
