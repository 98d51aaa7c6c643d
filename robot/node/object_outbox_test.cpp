#include "robot/node/object_outbox.h"

#include <gtest/gtest.h>

namespace cartomatic::node {
namespace {

ObjectDetection WithCrop(double t) {
  ObjectDetection d;
  d.stamp = TimeFromSeconds(t);
  d.crop.width = 2;
  d.crop.height = 2;
  d.crop.rgb.assign(12, 9);
  return d;
}

TEST(ObjectOutboxTest, NumbersDetectionsAndDrainsOldestFirst) {
  ObjectOutbox box;
  for (int i = 0; i < 5; ++i) box.Push(ObjectDetection{});
  const std::vector<ObjectDetection> out = box.Take();
  ASSERT_EQ(out.size(), 5u);
  for (uint32_t i = 0; i < 5; ++i) EXPECT_EQ(out[i].seq, i);
  EXPECT_TRUE(box.Take().empty());
  box.Push(ObjectDetection{});
  EXPECT_EQ(box.Take().front().seq, 5u);  // Numbering goes on.
}

TEST(ObjectOutboxTest, DropsTheOldestBeyondCapacity) {
  ObjectOutbox box({.capacity = 3});
  for (int i = 0; i < 5; ++i) box.Push(ObjectDetection{});
  const std::vector<ObjectDetection> out = box.Take();
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out.front().seq, 2u);
  EXPECT_EQ(box.stats().dropped, 2);
}

TEST(ObjectOutboxTest, CropsAreHeldToTheRate) {
  ObjectOutbox box({.crop_rate = 0.5, .crop_burst = 2.0});
  // 10 s of a crop every 0.1 s: the burst, then one per 2 s.
  int kept = 0;
  for (int i = 0; i < 100; ++i) {
    box.Push(WithCrop(0.1 * i));
    for (const ObjectDetection& d : box.Take()) kept += d.crop.empty() ? 0 : 1;
  }
  EXPECT_GE(kept, 6);
  EXPECT_LE(kept, 7);
  EXPECT_EQ(box.stats().crops, kept);
  EXPECT_EQ(box.stats().crops_stripped, 100 - kept);
}

TEST(ObjectOutboxTest, RefusesBadOptions) {
  EXPECT_FALSE(ValidateObjectOutboxOptions({.capacity = 0}).ok());
  EXPECT_FALSE(ValidateObjectOutboxOptions({.crop_rate = -1.0}).ok());
  EXPECT_FALSE(ValidateObjectOutboxOptions({.crop_burst = 0.5}).ok());
}

}  // namespace
}  // namespace cartomatic::node
