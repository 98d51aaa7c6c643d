#include "robot/exploration/frontier_blacklist.h"

#include <gmock/gmock.h>

#include "robot/exploration/test_maps.h"

namespace cartomatic::exploration {
namespace {

using ::testing::SizeIs;

const FrontierBlacklistOptions kOptions{.duration = std::chrono::seconds(60), .radius = 0.5};

TEST(FrontierBlacklistTest, MatchesWithinTheRadiusUntilItExpires) {
  FrontierBlacklist blacklist(kOptions);
  blacklist.Add(Eigen::Vector2d(2.0, 3.0), TimeFromSeconds(100));
  EXPECT_TRUE(blacklist.Contains(Eigen::Vector2d(2.3, 3.3), TimeFromSeconds(130)));
  EXPECT_FALSE(blacklist.Contains(Eigen::Vector2d(2.4, 3.4), TimeFromSeconds(130)));  // 0.57 m.
  EXPECT_TRUE(blacklist.Contains(Eigen::Vector2d(2.0, 3.0), TimeFromSeconds(159.9)));
  EXPECT_FALSE(blacklist.Contains(Eigen::Vector2d(2.0, 3.0), TimeFromSeconds(160)));
  EXPECT_EQ(blacklist.size(TimeFromSeconds(130)), 1);
  EXPECT_EQ(blacklist.size(TimeFromSeconds(160)), 0);
}

TEST(FrontierBlacklistTest, FilterDropsAFailedFrontierAndItComesBack) {
  const MapLimits limits(testing::kTestResolution, Eigen::Vector2d::Zero(), 100, 100);
  std::vector<Frontier> frontiers(2);
  frontiers[0].target = CellIndex(10, 10);  // Centre (1.05, 1.05).
  frontiers[1].target = CellIndex(50, 50);
  FrontierBlacklist blacklist(kOptions);
  // The frontier moved a little since the failure: still the same one.
  blacklist.Add(Eigen::Vector2d(1.2, 1.0), TimeFromSeconds(0));
  const std::vector<Frontier> soon = blacklist.Filter(frontiers, limits, TimeFromSeconds(10));
  ASSERT_THAT(soon, SizeIs(1));
  EXPECT_EQ(soon[0].target.x(), 50);
  EXPECT_THAT(blacklist.Filter(frontiers, limits, TimeFromSeconds(61)), SizeIs(2));
}

TEST(FrontierBlacklistTest, AddingAgainExtendsTheWindow) {
  FrontierBlacklist blacklist(kOptions);
  const Eigen::Vector2d p(0.0, 0.0);
  blacklist.Add(p, TimeFromSeconds(0));
  blacklist.Add(p, TimeFromSeconds(50));  // Second strike: twice the duration from now.
  EXPECT_TRUE(blacklist.Contains(p, TimeFromSeconds(100)));
  EXPECT_TRUE(blacklist.Contains(p, TimeFromSeconds(169)));
  EXPECT_FALSE(blacklist.Contains(p, TimeFromSeconds(171)));
  EXPECT_EQ(blacklist.size(TimeFromSeconds(100)), 1);
}

TEST(FrontierBlacklistTest, APlaceThatKeepsFailingStaysOutLongerUpToACap) {
  FrontierBlacklist blacklist(kOptions);
  const Eigen::Vector2d p(1.0, 1.0);
  double t = 0.0;
  for (int k = 0; k < 8; ++k) {
    blacklist.Add(p, TimeFromSeconds(t));
    t += 1.0;
  }
  // Capped at 32 x the 60 s duration after the last add (t = 7).
  EXPECT_TRUE(blacklist.Contains(p, TimeFromSeconds(7 + 32 * 60 - 1)));
  EXPECT_FALSE(blacklist.Contains(p, TimeFromSeconds(7 + 32 * 60 + 1)));
  // Elsewhere is unaffected.
  EXPECT_FALSE(blacklist.Contains(Eigen::Vector2d(5.0, 5.0), TimeFromSeconds(8)));
}

}  // namespace
}  // namespace cartomatic::exploration
