#include "shared/io/keyframe_journal.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "shared/io/io_test_util.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::io {
namespace {

using ::cartomatic::io::testing::ReadAll;
using ::cartomatic::io::testing::WriteBytes;
using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

Keyframe MakeKeyframe(uint32_t seq, size_t beams = 181) {
  Keyframe k;
  k.seq = seq;
  k.stamp = Time(std::chrono::milliseconds(1000 + 500 * seq));
  k.pose = Pose2(1.0 + seq, -2.5, 0.25 * seq);
  k.sensor_in_robot = Pose2(0.1, 0.0, 0.0);
  k.scan.stamp = k.stamp;
  k.scan.angle_min = -1.5;
  k.scan.angle_increment = 3.0 / static_cast<double>(beams - 1);
  k.scan.range_min = 0.1;
  k.scan.range_max = 30.0;
  for (size_t b = 0; b < beams; ++b) {
    // A mix of returns, a no-return and an invalid reading.
    k.scan.ranges.push_back(b == 7 ? 30.0f : b == 9 ? 0.0f : 0.5f + 0.013f * b + 0.1f * seq);
  }
  return k;
}

void ExpectSame(const Keyframe& a, const Keyframe& b) {
  EXPECT_EQ(a.seq, b.seq);
  EXPECT_EQ(a.stamp, b.stamp);
  EXPECT_EQ(a.pose.x(), b.pose.x());
  EXPECT_EQ(a.pose.theta(), b.pose.theta());
  EXPECT_EQ(a.sensor_in_robot.x(), b.sensor_in_robot.x());
  EXPECT_EQ(a.scan.angle_increment, b.scan.angle_increment);
  ASSERT_EQ(a.scan.ranges.size(), b.scan.ranges.size());
  for (size_t k = 0; k < a.scan.ranges.size(); ++k) {
    // Millimetres, as on the wire.
    EXPECT_NEAR(a.scan.ranges[k], b.scan.ranges[k], 0.0006) << "beam " << k;
  }
}

std::string Fresh(const std::string& name) {
  const std::string path = ::cartomatic::testing::TempDir() + "/" + name;
  std::filesystem::remove(path);
  return path;
}

TEST(KeyframeJournalTest, RoundTripAndReopenAppends) {
  const std::string path = Fresh("round_trip.kfj");
  {
    auto j = KeyframeJournal::Open(path, {.sync_each_append = false});
    ASSERT_THAT(j, IsOk());
    EXPECT_EQ((*j)->size(), 0u);
    EXPECT_EQ((*j)->next_seq(), 0u);
    for (uint32_t s = 0; s < 5; ++s) ASSERT_THAT((*j)->Append(MakeKeyframe(s)), IsOk());
    EXPECT_EQ((*j)->size(), 5u);
    auto k3 = (*j)->Read(3);
    ASSERT_THAT(k3, IsOk());
    ExpectSame(*k3, MakeKeyframe(3));
    EXPECT_THAT((*j)->Read(9), StatusIs(StatusCode::kNotFound, HasSubstr("keyframe 9")));
  }
  auto j = KeyframeJournal::Open(path);
  ASSERT_THAT(j, IsOk());
  EXPECT_FALSE((*j)->recovery().damaged()) << (*j)->recovery().detail;
  EXPECT_EQ((*j)->recovery().records, 5u);
  EXPECT_EQ((*j)->next_seq(), 5u);
  ASSERT_THAT((*j)->Append(MakeKeyframe(5)), IsOk());
  for (uint32_t s = 0; s < 6; ++s) {
    auto k = (*j)->Read(s);
    ASSERT_THAT(k, IsOk());
    ExpectSame(*k, MakeKeyframe(s));
  }
}

// Issue 15 §1: intensities ride after the ranges; records without stay valid.
TEST(KeyframeJournalTest, IntensitiesAreKeptWhenTheScanHasThem) {
  Keyframe with = MakeKeyframe(0);
  for (size_t b = 0; b < with.scan.ranges.size(); ++b) {
    with.scan.intensities.push_back(b == 9 ? 0.0f : 10.0f + 20.0f * static_cast<float>(b));
  }
  const Keyframe without = MakeKeyframe(1);
  auto back = DecodeJournalPayload(EncodeJournalPayload(with));
  ASSERT_THAT(back, IsOk());
  ASSERT_EQ(back->scan.intensities.size(), with.scan.intensities.size());
  for (size_t b = 0; b < with.scan.intensities.size(); ++b) {
    EXPECT_NEAR(back->scan.intensities[b], with.scan.intensities[b],
                0.02 * with.scan.intensities[b]);
  }
  auto plain = DecodeJournalPayload(EncodeJournalPayload(without));
  ASSERT_THAT(plain, IsOk());
  EXPECT_TRUE(plain->scan.intensities.empty());
  std::string cut = EncodeJournalPayload(with);
  cut.pop_back();
  EXPECT_THAT(DecodeJournalPayload(cut), StatusIs(StatusCode::kDataLoss, HasSubstr("beams")));
}

TEST(KeyframeJournalTest, TornTailIsCutOffAndTheRecordsBeforeKept) {
  const std::string path = Fresh("torn.kfj");
  {
    auto j = KeyframeJournal::Open(path, {.sync_each_append = false});
    ASSERT_THAT(j, IsOk());
    for (uint32_t s = 0; s < 4; ++s) ASSERT_THAT((*j)->Append(MakeKeyframe(s)), IsOk());
  }
  const std::string whole = ReadAll(path);
  // A crash in the middle of the fourth record's append.
  const size_t record = (whole.size() - 8) / 4;
  WriteBytes(path, whole.substr(0, whole.size() - record / 2));
  {
    auto j = KeyframeJournal::Open(path);
    ASSERT_THAT(j, IsOk());
    const JournalRecovery& r = (*j)->recovery();
    EXPECT_EQ(r.records, 3u);
    EXPECT_EQ(r.corrupt_records, 0u);
    EXPECT_EQ(r.torn_bytes, record - record / 2);
    EXPECT_THAT(r.detail, HasSubstr("torn tail"));
    EXPECT_EQ((*j)->next_seq(), 3u);
    // The file is cut back, so that the next append follows a good record.
    ASSERT_THAT((*j)->Append(MakeKeyframe(3)), IsOk());
  }
  auto j = KeyframeJournal::Open(path);
  ASSERT_THAT(j, IsOk());
  EXPECT_FALSE((*j)->recovery().damaged()) << (*j)->recovery().detail;
  EXPECT_EQ((*j)->size(), 4u);
  EXPECT_EQ(ReadAll(path), whole);
}

TEST(KeyframeJournalTest, CorruptRecordInTheMiddleIsSkippedAndTheRestKept) {
  const std::string path = Fresh("corrupt.kfj");
  {
    auto j = KeyframeJournal::Open(path, {.sync_each_append = false});
    ASSERT_THAT(j, IsOk());
    for (uint32_t s = 0; s < 5; ++s) ASSERT_THAT((*j)->Append(MakeKeyframe(s)), IsOk());
  }
  std::string bytes = ReadAll(path);
  const size_t record = (bytes.size() - 8) / 5;
  bytes[8 + 2 * record + 100] ^= 0x5A;  // A flipped byte in keyframe 2's scan.
  WriteBytes(path, bytes);
  auto j = KeyframeJournal::Open(path);
  ASSERT_THAT(j, IsOk());
  const JournalRecovery& r = (*j)->recovery();
  EXPECT_EQ(r.records, 4u);
  EXPECT_EQ(r.corrupt_records, 1u);
  EXPECT_EQ(r.corrupt_bytes, record);
  EXPECT_EQ(r.torn_bytes, 0u);
  EXPECT_THAT(r.detail, HasSubstr("corrupt record at byte " + std::to_string(8 + 2 * record)));
  EXPECT_FALSE((*j)->Contains(2));
  for (uint32_t s : {0u, 1u, 3u, 4u}) {
    auto k = (*j)->Read(s);
    ASSERT_THAT(k, IsOk()) << s;
    ExpectSame(*k, MakeKeyframe(s));
  }
  EXPECT_EQ((*j)->next_seq(), 5u);
}

TEST(KeyframeJournalTest, CorruptLengthResynchronisesOnTheNextRecord) {
  const std::string path = Fresh("corrupt_length.kfj");
  {
    auto j = KeyframeJournal::Open(path, {.sync_each_append = false});
    ASSERT_THAT(j, IsOk());
    for (uint32_t s = 0; s < 3; ++s) ASSERT_THAT((*j)->Append(MakeKeyframe(s)), IsOk());
  }
  std::string bytes = ReadAll(path);
  const size_t record = (bytes.size() - 8) / 3;
  bytes[8 + 4 + 3] = 0x7F;  // Keyframe 0's length: far beyond the file.
  WriteBytes(path, bytes);
  auto j = KeyframeJournal::Open(path);
  ASSERT_THAT(j, IsOk());
  EXPECT_EQ((*j)->recovery().records, 2u);
  EXPECT_EQ((*j)->recovery().corrupt_bytes, record);
  EXPECT_FALSE((*j)->Contains(0));
  EXPECT_TRUE((*j)->Contains(1));
  EXPECT_TRUE((*j)->Contains(2));
}

TEST(KeyframeJournalTest, NotAJournalIsAnError) {
  const std::string path = Fresh("not_a_journal.kfj");
  WriteBytes(path, "P5\n2 2\n255\n....");
  EXPECT_THAT(KeyframeJournal::Open(path),
              StatusIs(StatusCode::kDataLoss, HasSubstr("not a keyframe journal")));
  EXPECT_THAT(KeyframeJournal::Open(::cartomatic::testing::TempDir() + "/no/such/dir/j.kfj"),
              StatusIs(StatusCode::kUnavailable, HasSubstr("cannot open")));
}

}  // namespace
}  // namespace cartomatic::io
