#include "shared/core/range_encoding.h"

#include <gmock/gmock.h>

#include <limits>

namespace cartomatic {
namespace {

TEST(RangeEncodingTest, RoundTripWithinHalfAMillimetre) {
  for (double r = 0.1; r < 30.0; r += 0.0123) {
    const uint16_t mm = EncodeRangeMm(r, 0.1, 30.0);
    EXPECT_NEAR(DecodeRangeMm(mm, 30.0f), r, 0.0005 + 1e-6) << r;
  }
  // Rounds to the nearest millimetre (a truncation would give 1234).
  EXPECT_EQ(EncodeRangeMm(1.2349, 0.1, 30.0), 1235);
  EXPECT_EQ(EncodeRangeMm(1.2344, 0.1, 30.0), 1234);
}

TEST(RangeEncodingTest, DecodedReadingsEncodeToTheSameCount) {
  // What the station stores is what the message carried.
  for (int mm = 1; mm <= 65535; ++mm) {
    const auto count = static_cast<uint16_t>(mm);
    ASSERT_EQ(EncodeRangeMm(DecodeRangeMm(count, 65.535f), 0.0, 65.535), count) << mm;
  }
}

TEST(RangeEncodingTest, InvalidReadingsAreZero) {
  EXPECT_EQ(EncodeRangeMm(0.05, 0.1, 30.0), kInvalidRangeMm);  // Below range_min.
  EXPECT_EQ(EncodeRangeMm(std::numeric_limits<double>::quiet_NaN(), 0.1, 30.0), kInvalidRangeMm);
  EXPECT_EQ(EncodeRangeMm(std::numeric_limits<double>::infinity(), 0.1, 30.0), kInvalidRangeMm);
  EXPECT_EQ(DecodeRangeMm(kInvalidRangeMm, 30.0f), 0.0f);
}

TEST(RangeEncodingTest, ClampsOutOfRangeReadings) {
  // Beyond range_max: a no-return reading, encoded as range_max.
  EXPECT_EQ(EncodeRangeMm(45.0, 0.1, 30.0), 30000);
  // Beyond what uint16 millimetres hold.
  EXPECT_EQ(EncodeRangeMm(100.0, 0.0, 1000.0), 65535);
  // Never 0 (that is the invalid mark), even for a valid reading below 0.5 mm.
  EXPECT_EQ(EncodeRangeMm(0.0001, 0.0, 30.0), 1);
  // Decoding never goes beyond range_max.
  EXPECT_EQ(DecodeRangeMm(30001, 30.0f), 30.0f);
}

}  // namespace
}  // namespace cartomatic
