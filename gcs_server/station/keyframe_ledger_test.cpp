#include "gcs_server/station/keyframe_ledger.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace cartomatic::gcs {
namespace {

using ::testing::ElementsAre;

Time At(double s) { return Time(FromSeconds(s)); }

TEST(KeyframeLedgerTest, StoresEachKeyframeOnceAndOnlyTheMissionsRobots) {
  KeyframeLedger ledger({0, 1});
  EXPECT_TRUE(ledger.Accept(0, 0));
  EXPECT_TRUE(ledger.Accept(0, 1));
  EXPECT_FALSE(ledger.Accept(0, 1));  // A re-sent keyframe.
  EXPECT_TRUE(ledger.Accept(1, 1));   // Seqs are per robot.
  EXPECT_FALSE(ledger.Accept(5, 0));  // Not in the mission.
  EXPECT_EQ(ledger.duplicates(), 1u);
  ledger.OnRecorded(0, 2);
  ledger.OnRecorded(1, 3);
  ledger.OnRecorded(1, 2);  // A late state does not lower the count.
  const std::vector<KeyframeCount> counts = ledger.Counts();
  ASSERT_EQ(counts.size(), 2u);
  EXPECT_EQ(counts[0].recorded, 2u);
  EXPECT_EQ(counts[0].stored, 2u);
  EXPECT_EQ(counts[0].missing, 0u);
  EXPECT_EQ(counts[1].recorded, 3u);
  EXPECT_EQ(counts[1].stored, 1u);
  EXPECT_EQ(counts[1].missing, 2u);
  EXPECT_FALSE(ledger.Complete());
  EXPECT_TRUE(ledger.Accept(1, 0));
  EXPECT_TRUE(ledger.Accept(1, 2));
  EXPECT_TRUE(ledger.Complete());
}

TEST(KeyframeLedgerTest, NotCompleteUntilEveryRobotHasReported) {
  KeyframeLedger ledger({0, 1});
  ledger.OnRecorded(0, 0);
  EXPECT_FALSE(ledger.Complete());
  ledger.OnRecorded(1, 0);
  EXPECT_TRUE(ledger.Complete());
}

TEST(KeyframeLedgerTest, AsksForTheGapsBoundedAndRateLimited) {
  KeyframeLedgerOptions options;
  options.request_period = std::chrono::seconds(2);
  options.max_request_keyframes = 5;
  KeyframeLedger ledger({0, 1}, options);
  for (uint32_t s : {0u, 1u, 4u, 5u}) ledger.Accept(0, s);
  ledger.OnRecorded(0, 10);
  ledger.OnRecorded(1, 0);  // Nothing recorded: nothing to ask.
  std::vector<KeyframeRequest> due = ledger.DueRequests(At(100));
  ASSERT_EQ(due.size(), 1u);
  EXPECT_EQ(due[0].robot, 0);
  // [2, 4) then [6, 10) cut to the 5-keyframe budget.
  EXPECT_THAT(due[0].ranges, ElementsAre(SeqRange{2, 2}, SeqRange{6, 3}));
  EXPECT_TRUE(ledger.DueRequests(At(101)).empty());  // Within the period.
  for (uint32_t s : {2u, 3u, 6u}) ledger.Accept(0, s);
  due = ledger.DueRequests(At(102));
  ASSERT_EQ(due.size(), 1u);
  EXPECT_THAT(due[0].ranges, ElementsAre(SeqRange{7, 3}));
  EXPECT_EQ(ledger.requests(), 2u);
  for (uint32_t s : {7u, 8u, 9u}) ledger.Accept(0, s);
  EXPECT_TRUE(ledger.DueRequests(At(110)).empty());
  EXPECT_TRUE(ledger.Complete());
}

TEST(KeyframeLedgerTest, RequestsHoldAtMostTheProtocolsRanges) {
  KeyframeLedgerOptions options;
  options.max_request_ranges = 100;  // More than the wire holds: capped.
  options.max_request_keyframes = 1000;
  KeyframeLedger ledger({3}, options);
  for (uint32_t s = 0; s < 100; s += 2) ledger.Accept(3, s);
  ledger.OnRecorded(3, 100);
  const std::vector<KeyframeRequest> due = ledger.DueRequests(At(0));
  ASSERT_EQ(due.size(), 1u);
  EXPECT_EQ(due[0].ranges.size(), kMaxRequestRanges);
}

}  // namespace
}  // namespace cartomatic::gcs
