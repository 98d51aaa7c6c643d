#include "shared/core/text_format.h"

#include <gtest/gtest.h>

namespace cartomatic {
namespace {

TEST(TextFormatTest, TwoDecimalsRounded) {
  EXPECT_EQ(FormatFixed2(1.2549), "1.25");
  EXPECT_EQ(FormatFixed2(-3.0), "-3.00");
  EXPECT_EQ(FormatFixed2(0.005), "0.01");
}

TEST(TextFormatTest, PointInParentheses) {
  EXPECT_EQ(FormatPoint2(Eigen::Vector2d(1.2549, -3.0)), "(1.25, -3.00)");
}

}  // namespace
}  // namespace cartomatic
