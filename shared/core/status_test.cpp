#include "shared/core/status.h"

#include <gmock/gmock.h>

#include "shared/testing/matchers.h"

namespace cartomatic {
namespace {

using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

Result<int> ParsePositive(int v) {
  if (v <= 0) return InvalidArgumentError("value " + std::to_string(v) + " is not positive");
  return v;
}

TEST(StatusTest, OkByDefault) {
  EXPECT_TRUE(Status().ok());
  EXPECT_EQ(Status().ToString(), "OK");
}

TEST(StatusTest, ToStringNamesCodeAndMessage) {
  const Status s = DataLossError("map.yaml:3: field 'resolution': not a number");
  EXPECT_EQ(s.ToString(), "DATA_LOSS: map.yaml:3: field 'resolution': not a number");
  EXPECT_EQ(s.WithContext("scenario.json").message(),
            "scenario.json: map.yaml:3: field 'resolution': not a number");
  EXPECT_EQ(s.WithContext("x").code(), StatusCode::kDataLoss);
}

TEST(ResultTest, HoldsValueOrStatus) {
  const Result<int> good = ParsePositive(3);
  ASSERT_TRUE(good.ok());
  EXPECT_EQ(*good, 3);
  const Result<int> bad = ParsePositive(-1);
  EXPECT_FALSE(bad.ok());
  EXPECT_THAT(bad, StatusIs(StatusCode::kInvalidArgument, HasSubstr("-1 is not positive")));
}

TEST(ResultDeathTest, ValueOfErrorAborts) {
  const Result<int> bad = ParsePositive(0);
  EXPECT_DEATH((void)bad.value(), "Result::value\\(\\) on error");
}

}  // namespace
}  // namespace cartomatic
