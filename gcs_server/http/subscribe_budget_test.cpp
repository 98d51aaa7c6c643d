// The live socket's subscribe budget (subscribe_budget.h): a burst, then a
// steady rate, refusals in between, and a retry time that is honest.
#include "gcs_server/http/subscribe_budget.h"

#include <gtest/gtest.h>

#include <chrono>

namespace cartomatic::gcs {
namespace {

using namespace std::chrono_literals;

TEST(SubscribeBudgetTest, BurstThenRateThenRefusals) {
  SubscribeBudget budget(/*burst=*/3, /*per_second=*/2.0);
  const SubscribeBudget::Clock::time_point t0{};
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(budget.Take(t0)) << k;
  EXPECT_FALSE(budget.Take(t0));
  EXPECT_FALSE(budget.Take(t0 + 400ms));  // 0.8 of a token.
  EXPECT_EQ(budget.RetryAfterSeconds(), 1);
  EXPECT_TRUE(budget.Take(t0 + 500ms));  // One token per 0.5 s.
  EXPECT_FALSE(budget.Take(t0 + 500ms));
  // A long pause refills to the burst, not beyond.
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(budget.Take(t0 + 60s)) << k;
  EXPECT_FALSE(budget.Take(t0 + 60s));
  // A clock that goes back (it cannot: steady) would not add tokens.
  EXPECT_FALSE(budget.Take(t0 + 10s));
}

TEST(SubscribeBudgetTest, SlowRatesSayHowLongToWait) {
  SubscribeBudget budget(1, 0.25);  // One per 4 s.
  const SubscribeBudget::Clock::time_point t0{};
  EXPECT_TRUE(budget.Take(t0));
  EXPECT_FALSE(budget.Take(t0 + 1s));
  EXPECT_EQ(budget.RetryAfterSeconds(), 3);
  EXPECT_TRUE(budget.Take(t0 + 4s));
  SubscribeBudget nonsense(0, 0.0);  // Clamped: one, then one per 1000 s.
  EXPECT_TRUE(nonsense.Take(t0));
  EXPECT_FALSE(nonsense.Take(t0 + 1s));
}

}  // namespace
}  // namespace cartomatic::gcs
