#include "gcs_server/http/login_throttle.h"

#include <algorithm>

namespace cartomatic::gcs {
namespace {

using std::chrono::milliseconds;
constexpr std::chrono::minutes kGlobalWindow{1};

}  // namespace

LoginThrottle::LoginThrottle(LoginThrottleOptions options) : options_(options) {}

milliseconds LoginThrottle::DelayFor(int failures) const {
  const int over = failures - options_.free_failures;
  if (over < 0) return milliseconds(0);
  milliseconds delay = options_.base_delay;
  for (int i = 0; i < over && delay < options_.max_delay; ++i) delay *= 2;
  return std::min(delay, options_.max_delay);
}

void LoginThrottle::Touch(const std::string& address, Entry* entry) {
  if (entry->touched != 0) by_touch_.erase(entry->touched);
  entry->touched = next_touch_++;
  by_touch_[entry->touched] = address;
}

ThrottleVerdict LoginThrottle::Check(std::string_view address, TimePoint now) {
  std::lock_guard<std::mutex> lock(mu_);
  ThrottleVerdict verdict;
  if (now - window_start_ < kGlobalWindow &&
      window_failures_ >= options_.global_failures_per_minute) {
    verdict.allowed = false;
    verdict.global = true;
    verdict.retry_after = std::chrono::ceil<milliseconds>(window_start_ + kGlobalWindow - now);
    return verdict;
  }
  auto it = entries_.find(std::string(address));
  if (it == entries_.end()) return verdict;
  Entry& e = it->second;
  if (now - e.last_failure >= options_.forget_after) {
    by_touch_.erase(e.touched);
    entries_.erase(it);
    return verdict;
  }
  if (now < e.allowed_from) {
    verdict.allowed = false;
    verdict.retry_after = std::chrono::ceil<milliseconds>(e.allowed_from - now);
  }
  return verdict;
}

FailureRecord LoginThrottle::RecordFailure(std::string_view address, TimePoint now) {
  std::lock_guard<std::mutex> lock(mu_);
  FailureRecord record;
  if (now - window_start_ >= kGlobalWindow) {
    window_start_ = now;
    window_failures_ = 0;
  }
  ++window_failures_;
  record.global_bound_reached = window_failures_ == options_.global_failures_per_minute;

  const std::string key(address);
  auto [it, inserted] = entries_.try_emplace(key);
  Entry& e = it->second;
  if (!inserted && now - e.last_failure >= options_.forget_after) e.failures = 0;
  ++e.failures;
  e.last_failure = now;
  record.consecutive = e.failures;
  record.next_wait = DelayFor(e.failures);
  e.allowed_from = now + record.next_wait;
  Touch(key, &e);
  while (entries_.size() > options_.max_addresses) {
    auto oldest = by_touch_.begin();
    entries_.erase(oldest->second);
    by_touch_.erase(oldest);
  }
  return record;
}

void LoginThrottle::RecordSuccess(std::string_view address) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(std::string(address));
  if (it == entries_.end()) return;
  by_touch_.erase(it->second.touched);
  entries_.erase(it);
}

size_t LoginThrottle::tracked_addresses() const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_.size();
}

std::string PeerAddress(std::string_view peer) {
  if (!peer.empty() && peer.front() == '[') {
    const size_t close = peer.find(']');
    if (close != std::string_view::npos) return std::string(peer.substr(1, close - 1));
  }
  const size_t colon = peer.rfind(':');
  if (colon != std::string_view::npos && peer.find(':') == colon) {
    return std::string(peer.substr(0, colon));
  }
  return std::string(peer);
}

}  // namespace cartomatic::gcs
