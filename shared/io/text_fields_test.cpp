#include "shared/io/text_fields.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace cartomatic::io {
namespace {

using ::testing::ElementsAre;
using ::testing::IsEmpty;
using ::testing::Optional;

TEST(SplitFieldsTest, SplitsOnAnyWhitespace) {
  std::vector<std::string_view> fields;
  SplitFields("  FLASER\t3  1.0 2\r", &fields);
  EXPECT_THAT(fields, ElementsAre("FLASER", "3", "1.0", "2"));
  SplitFields(" \t\r", &fields);
  EXPECT_THAT(fields, IsEmpty());
}

TEST(FieldLinesTest, SkipsBlankLinesAndCommentsAndCountsLines) {
  FieldLines lines("a b\r\n\n# only a comment\n  c  # trailing\nd");
  ASSERT_TRUE(lines.Next());
  EXPECT_EQ(lines.line_number(), 1u);
  EXPECT_THAT(lines.fields(), ElementsAre("a", "b"));
  ASSERT_TRUE(lines.Next());
  EXPECT_EQ(lines.line_number(), 4u);
  EXPECT_THAT(lines.fields(), ElementsAre("c"));
  ASSERT_TRUE(lines.Next());
  EXPECT_EQ(lines.line_number(), 5u);
  EXPECT_THAT(lines.fields(), ElementsAre("d"));
  EXPECT_FALSE(lines.Next());
  EXPECT_FALSE(FieldLines("").Next());
}

TEST(ParseNumberTest, WholeTokensOnly) {
  EXPECT_THAT(ParseDouble("81.91"), Optional(81.91));
  EXPECT_THAT(ParseDouble("-2.5e-3"), Optional(-2.5e-3));
  EXPECT_THAT(ParseDouble("+1"), Optional(1.0));
  EXPECT_EQ(ParseDouble("1.5m"), std::nullopt);
  EXPECT_EQ(ParseDouble(""), std::nullopt);
  EXPECT_EQ(ParseDouble("1e999"), std::nullopt);
  EXPECT_TRUE(std::isnan(ParseDouble("nan").value()));
  EXPECT_THAT(ParseInt("-42"), Optional(-42));
  EXPECT_EQ(ParseInt("4.2"), std::nullopt);
  EXPECT_EQ(ParseInt("99999999999999999999"), std::nullopt);
}

TEST(FormatDoubleTest, RoundTripsExactly) {
  for (double v : {0.04, 0.1 + 0.2, -3.2, 1e-300, std::numeric_limits<double>::max()}) {
    EXPECT_THAT(ParseDouble(FormatDouble(v)), Optional(v));
  }
  EXPECT_EQ(FormatDouble(0.05), "0.05");
}

}  // namespace
}  // namespace cartomatic::io
