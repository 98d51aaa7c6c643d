#include "shared/dds/sample_guards.h"

#include <gtest/gtest.h>

#include <string>

namespace cartomatic::dds {
namespace {

TEST(SampleGuardsTest, Utf8SequenceLengthFollowsRfc3629) {
  EXPECT_EQ(Utf8SequenceLength(""), 0u);
  EXPECT_EQ(Utf8SequenceLength("a"), 1u);
  EXPECT_EQ(Utf8SequenceLength("\xC3\xA9"), 2u);          // é
  EXPECT_EQ(Utf8SequenceLength("\xE2\x82\xAC"), 3u);      // €
  EXPECT_EQ(Utf8SequenceLength("\xF0\x9F\x98\x80"), 4u);  // 😀
  EXPECT_EQ(Utf8SequenceLength("\xC0\xAF"), 0u);          // Overlong '/'.
  EXPECT_EQ(Utf8SequenceLength("\xE0\x80\xAF"), 0u);      // Overlong.
  EXPECT_EQ(Utf8SequenceLength("\xED\xA0\x80"), 0u);      // Surrogate.
  EXPECT_EQ(Utf8SequenceLength("\xF4\x90\x80\x80"), 0u);  // Beyond U+10FFFF.
  EXPECT_EQ(Utf8SequenceLength("\xE2\x82"), 0u);          // Truncated.
  EXPECT_EQ(Utf8SequenceLength("\x80"), 0u);              // Lone continuation.
}

TEST(SampleGuardsTest, ToValidUtf8ReplacesEveryBadByte) {
  EXPECT_EQ(ToValidUtf8("ok \xC3\xA9"), "ok \xC3\xA9");
  EXPECT_EQ(ToValidUtf8("a\xFF"
                        "b"),
            "a\xEF\xBF\xBD"
            "b");
  EXPECT_EQ(ToValidUtf8("\xE2\x82"), "\xEF\xBF\xBD\xEF\xBF\xBD");
  char fixed[4] = {'x', '\xC3', '\xA9', 'y'};  // Full, no NUL.
  EXPECT_EQ(ReadString(fixed), "x\xC3\xA9y");
}

TEST(SampleGuardsTest, CopyStringNeverCutsACharacter) {
  char dst[4];
  CopyString(dst, sizeof dst, "ab\xC3\xA9");  // 'é' would straddle the cut.
  EXPECT_EQ(std::string(dst), "ab");
  CopyString(dst, sizeof dst, "abc");
  EXPECT_EQ(std::string(dst), "abc");
  CopyString(dst, sizeof dst, "");
  EXPECT_EQ(std::string(dst), "");
}

TEST(SampleGuardsTest, CheckStampBoundsAtTenBillionSeconds) {
  EXPECT_TRUE(CheckStamp("T", kMaxStampMicros).ok());
  EXPECT_TRUE(CheckStamp("T", -kMaxStampMicros).ok());
  const Status past = CheckStamp("LaserScan", kMaxStampMicros + 1);
  EXPECT_EQ(past.code(), StatusCode::kOutOfRange);
  EXPECT_NE(past.message().find("LaserScan: stamp"), std::string::npos) << past.message();
}

}  // namespace
}  // namespace cartomatic::dds
