#include "shared/core/map_limits.h"

#include <gmock/gmock.h>

#include "shared/testing/matchers.h"

namespace cartomatic {
namespace {

using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

TEST(MapLimitsTest, WorldCellRoundTrip) {
  const MapLimits l(0.05, Eigen::Vector2d(-1.0, 2.0), 100, 50);
  EXPECT_TRUE((l.WorldToCell(Eigen::Vector2d(-1.0, 2.0)) == CellIndex(0, 0)).all());
  EXPECT_TRUE((l.WorldToCell(Eigen::Vector2d(-0.951, 2.049)) == CellIndex(0, 0)).all());
  EXPECT_TRUE((l.WorldToCell(Eigen::Vector2d(-0.949, 2.051)) == CellIndex(1, 1)).all());
  EXPECT_TRUE((l.WorldToCell(Eigen::Vector2d(-1.01, 2.0)) == CellIndex(-1, 0)).all());
  const Eigen::Vector2d c = l.CellCenter(CellIndex(10, 20));
  EXPECT_NEAR(c.x(), -1.0 + 0.525, 1e-12);
  EXPECT_NEAR(c.y(), 2.0 + 1.025, 1e-12);
  EXPECT_TRUE((l.WorldToCell(c) == CellIndex(10, 20)).all());
  EXPECT_EQ(l.Index(CellIndex(3, 2)), 203);
  EXPECT_TRUE((l.IndexToCell(203) == CellIndex(3, 2)).all());
}

TEST(MapLimitsTest, BoundsChecks) {
  const MapLimits l(0.1, Eigen::Vector2d::Zero(), 10, 5);
  EXPECT_TRUE(l.Contains(CellIndex(9, 4)));
  EXPECT_FALSE(l.Contains(CellIndex(10, 4)));
  EXPECT_FALSE(l.Contains(CellIndex(0, -1)));
  EXPECT_TRUE(l.Contains(Eigen::Vector2d(0.99, 0.49)));
  EXPECT_FALSE(l.Contains(Eigen::Vector2d(1.0, 0.2)));
  EXPECT_NEAR(l.max().x(), 1.0, 1e-12);
}

TEST(MapLimitsTest, CreateRejectsBadSizes) {
  EXPECT_THAT(MapLimits::Create(0.0, Eigen::Vector2d::Zero(), 10, 10, 1000),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("resolution")));
  EXPECT_THAT(MapLimits::Create(0.05, Eigen::Vector2d::Zero(), 0, 10, 1000),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("positive")));
  EXPECT_THAT(MapLimits::Create(0.05, Eigen::Vector2d::Zero(), 40000, 40000, 100'000'000),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("exceeds")));
  EXPECT_TRUE(MapLimits::Create(0.05, Eigen::Vector2d::Zero(), 100, 100, 100'000).ok());
}

}  // namespace
}  // namespace cartomatic
