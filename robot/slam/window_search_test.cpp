#include "robot/slam/window_search.h"

#include <gmock/gmock.h>

#include <cmath>

#include "shared/mapping/mapping_test_util.h"

namespace cartomatic::slam {
namespace {

using mapping::testing::EndPoints;
using mapping::testing::PerfectScan;
using mapping::testing::Room;

TEST(WindowSearchTest, RecoversWhatTheLocalMatchCannot) {
  const Grid2D<uint8_t> walls = Room();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
  const mapping::ScanMatcherOptions matcher;
  WindowSearchOptions options;
  options.enabled = true;
  int local_ok = 0, window_ok = 0;
  const int trials = 8;
  for (int k = 0; k < trials; ++k) {
    const Pose2 truth(2.5 + 0.3 * k, 2.5 + 0.1 * k, -1.0 + 0.4 * k);
    const auto points = EndPoints(PerfectScan(caster, truth, 0.0));
    // 0.7 m and 30° off: far outside the 0.3 m basin of Eq. 1.
    const Pose2 predicted(truth.x() + (k % 2 ? 0.7 : -0.6), truth.y() + (k % 3 ? 0.5 : -0.6),
                          truth.theta() + DegToRad(k % 2 ? 30.0 : -28.0));
    const mapping::ScanMatchResult local = mapping::MatchScan(map, points, predicted, matcher);
    const WindowSearchResult r = SearchWindow(map, points, predicted, local, options, matcher);
    auto near = [&](const Pose2& p) {
      return (p.translation() - truth.translation()).norm() < 0.05 &&
             std::abs(NormalizeAngle(p.theta() - truth.theta())) < DegToRad(1.0);
    };
    local_ok += near(local.pose);
    window_ok += near(r.match.pose);
    EXPECT_LE(r.match.score, local.score) << "never worse than the local match";
    EXPECT_GT(r.grid_poses, 1000);
  }
  EXPECT_LE(local_ok, trials / 2) << "the offsets must defeat the local match (4 of 8 today)";
  EXPECT_EQ(window_ok, trials);
}

TEST(WindowSearchTest, KeepsTheLocalMatchWhenNothingIsBetter) {
  const Grid2D<uint8_t> walls = Room();
  const RayCaster caster{Grid2D<uint8_t>(walls)};
  const DistanceMap map = DistanceMap::ComputeExact(walls, 0.3);
  const Pose2 truth(3.0, 3.0, 0.3);
  const auto points = EndPoints(PerfectScan(caster, truth, 0.0));
  const mapping::ScanMatchResult local = mapping::MatchScan(map, points, truth);
  const WindowSearchResult r = SearchWindow(map, points, truth, local, WindowSearchOptions(), {});
  EXPECT_FALSE(r.improved);
  EXPECT_EQ(r.match.pose.x(), local.pose.x());
  EXPECT_EQ(r.match.pose.theta(), local.pose.theta());
}

}  // namespace
}  // namespace cartomatic::slam
