#include "robot/node/rgbd_journal.h"

#include <gtest/gtest.h>

#include <chrono>

namespace cartomatic::node {
namespace {

// A keyframe whose frame is width x (3/4 width) with colour: 5 B a pixel.
RgbdKeyframe Full(uint32_t seq, int width) {
  RgbdKeyframe k;
  k.seq = seq;
  const int height = width * 3 / 4;
  k.frame.intrinsics = CameraIntrinsics::FromFieldOfView(width, height, 1.0, 0.75);
  k.frame.depth_mm.assign(k.frame.intrinsics.PixelCount(), 1000);
  k.frame.rgb.assign(3 * k.frame.intrinsics.PixelCount(), 7);
  return k;
}

Time At(double s) { return TimeFromSeconds(s); }

TEST(RgbdJournalTest, KeepsOnlyWhatTheStationGotDecimated) {
  RgbdJournal journal;
  journal.Keep(Full(0, 160), 160);  // Sent as is: nothing more to give.
  journal.Keep(Full(1, 640), 160);
  EXPECT_EQ(journal.stats().kept, 1u);
  EXPECT_EQ(journal.stats().held_bytes, 640u * 480u * 5u);
  RgbdJournalOptions off;
  off.enabled = false;
  RgbdJournal disabled(off);
  disabled.Keep(Full(1, 640), 160);
  EXPECT_TRUE(disabled.empty());
}

TEST(RgbdJournalTest, DropsTheOldestBeyondItsMemoryBound) {
  RgbdJournalOptions o;
  o.max_bytes = 3 * 320 * 240 * 5;  // Three 320 x 240 frames.
  RgbdJournal journal(o);
  for (uint32_t k = 0; k < 5; ++k) journal.Keep(Full(k, 320), 160);
  EXPECT_EQ(journal.stats().held, 3u);
  EXPECT_EQ(journal.stats().dropped, 2u);
  std::vector<RgbdKeyframe> out = journal.TakeUpload(At(0));
  ASSERT_FALSE(out.empty());
  EXPECT_EQ(out.front().seq, 2u);  // 0 and 1 went.
}

// The upload's average rate is the budget, whatever the frame size; a
// frame bigger than the burst still goes out.
TEST(RgbdJournalTest, UploadHoldsItsByteRate) {
  RgbdJournalOptions o;
  o.upload_bytes_per_s = 2.0e6;
  o.burst_bytes = 1.0e6;  // Below one 640 x 480 frame (1.536 MB).
  RgbdJournal journal(o);
  const int n = 40;
  for (int k = 0; k < n; ++k) journal.Keep(Full(static_cast<uint32_t>(k), 640), 160);
  double t = 0.0;
  size_t sent = 0;
  uint32_t next = 0;
  while (!journal.empty()) {
    for (const RgbdKeyframe& k : journal.TakeUpload(At(t))) {
      EXPECT_EQ(k.seq, next++);  // Oldest first, each once.
      ++sent;
    }
    ASSERT_LT(t, 100.0);
    t += 0.01;
  }
  EXPECT_EQ(sent, static_cast<size_t>(n));
  EXPECT_EQ(journal.stats().uploaded, static_cast<uint64_t>(n));
  const double bytes = n * 1.536e6;
  // Ended within 2 % of bytes / rate (the first frame goes at once).
  const double expected = (bytes - 1.536e6 - o.burst_bytes) / o.upload_bytes_per_s;
  EXPECT_NEAR(t, expected, 0.02 * expected + 0.05);
  // Nothing more, and a clock that steps back gives nothing extra.
  EXPECT_TRUE(journal.TakeUpload(At(t - 5)).empty());
}

TEST(RgbdJournalTest, RefusesBadOptions) {
  RgbdJournalOptions o;
  o.upload_bytes_per_s = 0.0;
  EXPECT_FALSE(ValidateRgbdJournalOptions(o).ok());
  o = {};
  o.max_bytes = 0;
  EXPECT_FALSE(ValidateRgbdJournalOptions(o).ok());
  o = {};
  o.burst_bytes = -1.0;
  EXPECT_NE(ValidateRgbdJournalOptions(o).message().find("burst_bytes"), std::string::npos);
  EXPECT_TRUE(ValidateRgbdJournalOptions({}).ok());
}

}  // namespace
}  // namespace cartomatic::node
