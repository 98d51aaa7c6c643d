#include "shared/core/keyframe_ranges.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace cartomatic {
namespace {

using ::testing::ElementsAre;

TEST(SeqSetTest, InsertReportsDuplicatesAndMergesIntervals) {
  SeqSet s;
  EXPECT_TRUE(s.Insert(3));
  EXPECT_TRUE(s.Insert(5));
  EXPECT_FALSE(s.Insert(3));
  EXPECT_TRUE(s.Insert(4));  // Joins [3,4) and [5,6).
  EXPECT_TRUE(s.Insert(0));
  EXPECT_EQ(s.size(), 4u);
  EXPECT_TRUE(s.Contains(4));
  EXPECT_FALSE(s.Contains(1));
  EXPECT_FALSE(s.Contains(6));
  EXPECT_THAT(s.Missing(8, 16, 100), ElementsAre(SeqRange{1, 2}, SeqRange{6, 2}));
  EXPECT_EQ(s.MissingCount(8), 4u);
  EXPECT_EQ(s.MissingCount(4), 2u);
}

TEST(SeqSetTest, MissingIsBoundedInRangesAndNumbers) {
  SeqSet s;
  for (uint32_t k = 0; k < 40; k += 2) s.Insert(k);  // Every odd number is missing.
  EXPECT_EQ(s.Missing(40, 3, 100).size(), 3u);
  EXPECT_THAT(s.Missing(40, 3, 100), ElementsAre(SeqRange{1, 1}, SeqRange{3, 1}, SeqRange{5, 1}));
  SeqSet empty;
  EXPECT_THAT(empty.Missing(100, 16, 30), ElementsAre(SeqRange{0, 30}));
  EXPECT_TRUE(empty.Missing(0, 16, 30).empty());
  // Nothing is missing once everything below `end` is there.
  SeqSet full;
  for (uint32_t k = 0; k < 10; ++k) full.Insert(k);
  EXPECT_TRUE(full.Missing(10, 16, 30).empty());
  EXPECT_EQ(full.MissingCount(10), 0u);
  EXPECT_THAT(full.Missing(12, 16, 30), ElementsAre(SeqRange{10, 2}));
}

TEST(SeqSetTest, LargestSequenceNumber) {
  SeqSet s;
  EXPECT_TRUE(s.Insert(UINT32_MAX));
  EXPECT_TRUE(s.Contains(UINT32_MAX));
  EXPECT_TRUE(s.Insert(UINT32_MAX - 1));
  EXPECT_EQ(s.size(), 2u);
}

}  // namespace
}  // namespace cartomatic
