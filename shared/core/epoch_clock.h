// Wall time since the Unix epoch as a Clock (time.h): what the ground
// station's `wall_ms` fields carry (event times, a mission's creation, the
// fleet state's stamp), and its liveliness timers.
#ifndef CARTOMATIC_SHARED_CORE_EPOCH_CLOCK_H_
#define CARTOMATIC_SHARED_CORE_EPOCH_CLOCK_H_

#include <chrono>

#include "shared/core/time.h"

namespace cartomatic {

// Read once from the system clock at construction, then advanced by the
// steady clock, so it never jumps (NTP steps) while the process runs: timers
// and "silent for 3 s" stay monotonic. Safe for concurrent use.
class EpochClock final : public Clock {
 public:
  EpochClock()
      : epoch_at_start_(std::chrono::duration_cast<Duration>(
            std::chrono::system_clock::now().time_since_epoch())) {}
  Time Now() const override { return Time(epoch_at_start_) + steady_.Now().time_since_epoch(); }

 private:
  Duration epoch_at_start_;
  WallClock steady_;  // Since construction.
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_EPOCH_CLOCK_H_
