#include "shared/core/time.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace cartomatic {
namespace {

TEST(TimeTest, SecondsRoundTrip) {
  EXPECT_EQ(FromSeconds(1.5).count(), 1'500'000);
  EXPECT_EQ(FromSeconds(-0.25).count(), -250'000);
  EXPECT_DOUBLE_EQ(ToSeconds(TimeFromSeconds(1234.5)), 1234.5);
}

// Issue 18: a log timestamp of 1e300 reached duration_cast<int64>, which is
// undefined behaviour (float-to-integer overflow); it now saturates.
TEST(TimeTest, OutOfRangeSecondsSaturate) {
  EXPECT_EQ(FromSeconds(1e300), Duration::max());
  EXPECT_EQ(FromSeconds(-1e300), Duration::min());
  EXPECT_EQ(FromSeconds(std::numeric_limits<double>::infinity()), Duration::max());
  EXPECT_EQ(FromSeconds(-std::numeric_limits<double>::infinity()), Duration::min());
  EXPECT_EQ(FromSeconds(std::nan("")), Duration::zero());
  // 9.3e12 s is just past int64 microseconds (9.22e12 s).
  EXPECT_EQ(FromSeconds(9.3e12), Duration::max());
  EXPECT_LT(FromSeconds(9.2e12), Duration::max());
  EXPECT_EQ(TimeFromSeconds(1e300).time_since_epoch(), Duration::max());
}

}  // namespace
}  // namespace cartomatic
