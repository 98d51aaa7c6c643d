#include "robot/node/keyframe_uploader.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace cartomatic::node {
namespace {

using ::testing::ElementsAre;

Time At(double s) { return Time(FromSeconds(s)); }

TEST(KeyframeUploaderTest, QueuesEachSeqOnceAndOnlyWhatWasRecorded) {
  KeyframeUploader up;
  RequestOutcome r = up.OnRequest({{2, 3}, {8, 4}}, /*recorded=*/10);
  EXPECT_EQ(r.queued, 5u);         // 2, 3, 4, 8, 9.
  EXPECT_EQ(r.beyond, 2u);         // 10, 11: not recorded.
  r = up.OnRequest({{3, 2}}, 10);  // Asked again before it went out.
  EXPECT_EQ(r.queued, 0u);
  EXPECT_EQ(r.duplicates, 2u);
  EXPECT_EQ(up.queued(), 5u);
}

TEST(KeyframeUploaderTest, SendsAtTheBoundedRate) {
  KeyframeUploaderOptions o;
  o.rate = 10.0;
  o.burst = 3.0;
  KeyframeUploader up(o);
  up.OnRequest({{0, 40}}, 40);
  EXPECT_THAT(up.Take(At(0.0)), ElementsAre(0u, 1u, 2u));  // The burst.
  EXPECT_TRUE(up.Take(At(0.05)).empty());                  // Half a token.
  EXPECT_THAT(up.Take(At(0.10)), ElementsAre(3u));
  // Over two seconds at 10/s: 20 more, give or take the bucket's rounding,
  // and never more than the burst at once.
  size_t sent = 0;
  for (int k = 1; k <= 200; ++k) {
    const size_t n = up.Take(At(0.10 + 0.01 * k)).size();
    EXPECT_LE(n, 3u);
    sent += n;
  }
  EXPECT_NEAR(static_cast<double>(sent), 20.0, 1.0);
  // A long pause does not bank more than the burst.
  EXPECT_EQ(up.Take(At(100.0)).size(), 3u);
  EXPECT_EQ(up.sent(), 4u + sent + 3u);
}

TEST(KeyframeUploaderTest, ASentSeqCanBeAskedForAgain) {
  KeyframeUploader up;
  up.OnRequest({{5, 1}}, 6);
  EXPECT_THAT(up.Take(At(0)), ElementsAre(5u));
  EXPECT_EQ(up.OnRequest({{5, 1}}, 6).queued, 1u);  // Lost on the way: sent again.
}

TEST(KeyframeUploaderTest, TheQueueIsBounded) {
  KeyframeUploaderOptions o;
  o.max_queue = 4;
  KeyframeUploader up(o);
  const RequestOutcome r = up.OnRequest({{0, 10}}, 10);
  EXPECT_EQ(r.queued, 4u);
  EXPECT_EQ(r.overflow, 6u);
}

TEST(KeyframeUploaderTest, BadOptionsAreNamed) {
  KeyframeUploaderOptions o;
  o.rate = 0.0;
  EXPECT_FALSE(ValidateKeyframeUploaderOptions(o).ok());
  o = {};
  o.burst = 0.5;
  EXPECT_FALSE(ValidateKeyframeUploaderOptions(o).ok());
  EXPECT_TRUE(ValidateKeyframeUploaderOptions({}).ok());
}

}  // namespace
}  // namespace cartomatic::node
