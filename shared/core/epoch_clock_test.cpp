#include "shared/core/epoch_clock.h"

#include <gtest/gtest.h>

#include <chrono>

namespace cartomatic {
namespace {

Duration SinceEpoch() {
  return std::chrono::duration_cast<Duration>(std::chrono::system_clock::now().time_since_epoch());
}

TEST(EpochClockTest, ReadsUnixTimeAndNeverGoesBack) {
  const Duration before = SinceEpoch();
  EpochClock clock;
  Time previous = clock.Now();
  EXPECT_GE(previous.time_since_epoch(), before);
  for (int i = 0; i < 1000; ++i) {
    const Time now = clock.Now();
    EXPECT_GE(now, previous);
    previous = now;
  }
  EXPECT_LE(previous.time_since_epoch(), SinceEpoch() + std::chrono::milliseconds(50));
}

}  // namespace
}  // namespace cartomatic
