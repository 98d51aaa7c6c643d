// Typed time and an injectable clock (style guide §3, §8; after Cartographer's
// common/time.h). Mission time is counted in microseconds from an arbitrary epoch:
// simulated time in the simulator and in tests, wall time on hardware.
#ifndef CARTOMATIC_SHARED_CORE_TIME_H_
#define CARTOMATIC_SHARED_CORE_TIME_H_

#include <atomic>
#include <chrono>
#include <cstdint>

namespace cartomatic {

struct MissionClockTag {
  using rep = int64_t;
  using period = std::micro;
  using duration = std::chrono::duration<rep, period>;
  using time_point = std::chrono::time_point<MissionClockTag>;
  static constexpr bool is_steady = true;
};

using Duration = MissionClockTag::duration;
using Time = MissionClockTag::time_point;

// Saturating: seconds beyond Duration's range (about +-2.9e5 years, or inf) give
// Duration::max() / min(), NaN gives zero. A plain duration_cast of such a
// double is undefined behaviour (float-to-integer overflow, issue 18); readers
// of untrusted input reject implausible times before they get here.
inline Duration FromSeconds(double seconds) {
  // 2^63 microseconds, exactly representable; anything >= it does not fit.
  constexpr double kLimitUs = 9223372036854775808.0;
  const double us = seconds * 1e6;
  if (!(us == us)) return Duration::zero();
  if (us >= kLimitUs) return Duration::max();
  if (us <= -kLimitUs) return Duration::min();
  return Duration(static_cast<Duration::rep>(us));
}
inline double ToSeconds(Duration d) { return std::chrono::duration<double>(d).count(); }
inline Time TimeFromSeconds(double seconds) { return Time(FromSeconds(seconds)); }
inline double ToSeconds(Time t) { return ToSeconds(t.time_since_epoch()); }

// A source of "now". Implementations state their own threading contract.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual Time Now() const = 0;
};

// Monotonic wall time since construction. Safe for concurrent use.
class WallClock final : public Clock {
 public:
  WallClock() : start_(std::chrono::steady_clock::now()) {}
  Time Now() const override {
    return Time(std::chrono::duration_cast<Duration>(std::chrono::steady_clock::now() - start_));
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Time that moves only when told to: simulated time and tests. Safe for
// concurrent use (one writer advances, any thread reads).
class ManualClock final : public Clock {
 public:
  explicit ManualClock(Time start = Time()) : now_us_(start.time_since_epoch().count()) {}
  Time Now() const override { return Time(Duration(now_us_.load(std::memory_order_acquire))); }
  void Set(Time t) { now_us_.store(t.time_since_epoch().count(), std::memory_order_release); }
  void Advance(Duration d) { now_us_.fetch_add(d.count(), std::memory_order_acq_rel); }

 private:
  std::atomic<int64_t> now_us_;
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_TIME_H_
