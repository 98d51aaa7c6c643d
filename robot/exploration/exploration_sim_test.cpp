#include "robot/exploration/exploration_sim.h"

#include <gmock/gmock.h>

#include "robot/evaluation/coverage.h"
#include "robot/exploration/test_maps.h"
#include "robot/sim/building_generator.h"
#include "shared/testing/matchers.h"

namespace cartomatic::exploration {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;
using namespace ::cartomatic::exploration::testing;

// The test building: 6 rooms off a 16 m corridor (~15 x 16 m, 0.03 m).
const ExplorationScene& SixRooms() {
  static const ExplorationScene* scene = [] {
    sim::BuildingOptions b;
    b.rooms = 6;
    b.length = 16.0;
    sim::Building building = sim::GenerateBuilding(b);
    ExplorationSceneOptions options;
    options.start = building.start;
    auto s = ExplorationScene::Create(std::move(building.occupancy), options);
    CARTO_CHECK(s.ok());
    return new ExplorationScene(std::move(s).value());
  }();
  return *scene;
}

ExplorationSimOptions Options(const std::string& strategy, int robots, uint64_t seed = 1) {
  ExplorationSimOptions o;
  o.strategy = strategy;
  o.robots = robots;
  o.seed = seed;
  o.start_radius = 1.0;
  return o;
}

TEST(ExplorationSimTest, FourRobotsExploreASixRoomBuildingTo99Percent) {
  for (const char* strategy : {"minpos", "nearest", "greedy"}) {
    const Result<ExplorationSimResult> r = RunExplorationSim(SixRooms(), Options(strategy, 4));
    ASSERT_THAT(r, IsOk());
    EXPECT_EQ(r->end, SimEnd::kCoverageReached) << strategy;
    ASSERT_TRUE(r->time_to_99.has_value()) << strategy;
    EXPECT_LT(*r->time_to_99, 300.0) << strategy;  // Simulated seconds.
    EXPECT_LE(*r->time_to_90, *r->time_to_99);
    EXPECT_GE(r->final_coverage, 0.99);
    EXPECT_EQ(r->robot_distances.size(), 4u);
    EXPECT_GT(r->total_distance, 0.0);
    EXPECT_GT(r->overlap, 0.0);
    EXPECT_LT(r->overlap, 1.0);
  }
}

TEST(ExplorationSimTest, IncrementalCoverageMatchesTheEvaluationOnTheFinalMap) {
  const Result<ExplorationSimResult> r = RunExplorationSim(SixRooms(), Options("minpos", 2));
  ASSERT_THAT(r, IsOk());
  EXPECT_DOUBLE_EQ(r->final_coverage, evaluation::Coverage(SixRooms().reachable(), r->map));
  // The robots' first observations share out exactly what was mapped.
  ASSERT_EQ(r->robot_discovered.size(), 2u);
  EXPECT_NEAR(r->robot_discovered[0] + r->robot_discovered[1], r->final_coverage, 1e-12);
  EXPECT_GT(r->robot_discovered[0], 0.05);
  EXPECT_GT(r->robot_discovered[1], 0.05);
  EXPECT_EQ(r->coverage.front().time, 0.0);
  for (size_t k = 1; k < r->coverage.size(); ++k) {
    EXPECT_GT(r->coverage[k].time, r->coverage[k - 1].time);
    EXPECT_GE(r->coverage[k].coverage, r->coverage[k - 1].coverage);
  }
  EXPECT_DOUBLE_EQ(r->coverage.back().time, r->end_time);
}

TEST(ExplorationSimTest, DeterministicGivenTheSeed) {
  const auto a = RunExplorationSim(SixRooms(), Options("greedy", 3, 7));
  const auto b = RunExplorationSim(SixRooms(), Options("greedy", 3, 7));
  const auto c = RunExplorationSim(SixRooms(), Options("greedy", 3, 8));
  ASSERT_THAT(a, IsOk());
  EXPECT_EQ(a->steps, b->steps);
  EXPECT_EQ(a->total_distance, b->total_distance);
  EXPECT_EQ(a->map.data(), b->map.data());
  EXPECT_NE(a->start_poses[0].translation(), c->start_poses[0].translation());
}

TEST(ExplorationSimTest, SnapshotsAreTheMapsOfRunsStoppedThere) {
  ExplorationSimOptions o = Options("minpos", 3);
  o.stop_coverage = 0.8;
  o.snapshot_coverage = {0.3, 0.55, 0.8, 1.5};  // 1.5: never reached, the final map.
  const auto r = RunExplorationSim(SixRooms(), o);
  ASSERT_THAT(r, IsOk());
  ASSERT_EQ(r->snapshots.size(), 4u);
  for (int k = 0; k < 3; ++k) {
    ExplorationSimOptions stop = Options("minpos", 3);
    stop.stop_coverage = o.snapshot_coverage[k];
    const auto s = RunExplorationSim(SixRooms(), stop);
    ASSERT_THAT(s, IsOk());
    EXPECT_TRUE(r->snapshots[k].reached) << k;
    EXPECT_EQ(r->snapshots[k].stop_coverage, stop.stop_coverage);
    EXPECT_EQ(r->snapshots[k].time, s->end_time) << k;
    EXPECT_EQ(r->snapshots[k].map.data(), s->map.data()) << k;
    if (k > 0) {
      EXPECT_GT(r->snapshots[k].time, r->snapshots[k - 1].time);
    }
  }
  EXPECT_FALSE(r->snapshots[3].reached);
  EXPECT_EQ(r->snapshots[3].time, r->end_time);
  EXPECT_EQ(r->snapshots[3].map.data(), r->map.data());
  o.snapshot_coverage = {0.5, 0.5};
  EXPECT_THAT(RunExplorationSim(SixRooms(), o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("snapshot_coverage")));
}

TEST(ExplorationSimTest, StartPosesAreApartNearTheStartPoint) {
  ExplorationSimOptions o = Options("nearest", 8);
  o.max_time = 0.2;
  const auto r = RunExplorationSim(SixRooms(), o);
  ASSERT_THAT(r, IsOk());
  ASSERT_EQ(r->start_poses.size(), 8u);
  for (size_t a = 0; a < 8; ++a) {
    EXPECT_LE((r->start_poses[a].translation() - SixRooms().start()).norm(), o.start_radius);
    EXPECT_GT(SixRooms().world().Clearance(r->start_poses[a].translation()), 0.18);
    for (size_t b = 0; b < a; ++b) {
      EXPECT_GE((r->start_poses[a].translation() - r->start_poses[b].translation()).norm(),
                o.start_spacing);
    }
  }
  EXPECT_EQ(r->end, SimEnd::kTimeLimit);
  EXPECT_EQ(r->steps, 1);
}

TEST(ExplorationSimTest, OneRobotHasNoOverlapAndEndsWhenNoFrontierIsLeft) {
  // A closed 4 x 3 m room with a pillar: everything is seen, then nothing is left.
  Grid2D<uint8_t> g(MapLimits(0.05, Eigen::Vector2d::Zero(), 100, 80), kUnknownCell);
  Fill(&g, 9, 9, 91, 71, kWallCell);
  Fill(&g, 10, 10, 90, 70, kFreeCell);
  Fill(&g, 45, 35, 55, 45, kWallCell);
  ExplorationSceneOptions scene_options;
  scene_options.start = Eigen::Vector2d(1.0, 1.0);
  auto scene = ExplorationScene::Create(std::move(g), scene_options);
  ASSERT_THAT(scene, IsOk());
  ExplorationSimOptions o = Options("minpos", 1);
  o.start_radius = 0.0;
  o.stop_coverage = 1.1;  // Run until no frontier is left.
  const auto r = RunExplorationSim(*scene, o);
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(r->end, SimEnd::kNoFrontier);
  EXPECT_EQ(r->overlap, 0.0);
  EXPECT_GE(r->final_coverage, 0.99);
  EXPECT_GT(r->decisions, 0);
}

TEST(ExplorationSimTest, RejectsBadOptionsAndAStartInAWall) {
  EXPECT_THAT(RunExplorationSim(SixRooms(), Options("minpos", 0)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("robots")));
  EXPECT_THAT(RunExplorationSim(SixRooms(), Options("random", 2)),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("strategy")));
  Grid2D<uint8_t> g(MapLimits(0.05, Eigen::Vector2d::Zero(), 40, 40), kWallCell);
  EXPECT_THAT(ExplorationScene::Create(std::move(g)),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("start point")));
}

TEST(ShortestPathTest, FollowsTheWavefrontAroundAWall) {
  Grid2D<uint8_t> passable(MapLimits(0.1, Eigen::Vector2d::Zero(), 20, 20), 1);
  for (int j = 0; j < 15; ++j) passable.at(10, j) = 0;  // Wall with a gap at the top.
  const CellIndex from(5, 5), to(15, 5);
  const std::vector<CellIndex> path = ShortestPath(passable, from, to);
  ASSERT_FALSE(path.empty());
  EXPECT_TRUE((path.front() == from).all());
  EXPECT_TRUE((path.back() == to).all());
  double length = 0.0;
  for (size_t k = 1; k < path.size(); ++k) {
    const CellIndex d = path[k] - path[k - 1];
    ASSERT_LE(d.abs().maxCoeff(), 1);
    EXPECT_TRUE(passable.at(path[k]));
    length += 0.1 * std::sqrt(double(d.x() * d.x() + d.y() * d.y()));
  }
  const CellIndex sources[] = {to};
  EXPECT_NEAR(length, Wavefront::Propagate(passable, sources).Distance(from), 1e-5);
  // The same length from the start's own wave (the simulation's shortcut).
  const CellIndex starts[] = {from};
  const Wavefront from_wave = Wavefront::Propagate(passable, starts);
  const std::vector<CellIndex> reused = ShortestPathFromWave(from_wave, passable, to);
  ASSERT_FALSE(reused.empty());
  EXPECT_TRUE((reused.front() == from).all());
  EXPECT_TRUE((reused.back() == to).all());
  double reused_length = 0.0;
  for (size_t k = 1; k < reused.size(); ++k) {
    const CellIndex d = reused[k] - reused[k - 1];
    ASSERT_LE(d.abs().maxCoeff(), 1);
    EXPECT_TRUE(passable.at(reused[k]));
    reused_length += 0.1 * std::sqrt(double(d.x() * d.x() + d.y() * d.y()));
  }
  EXPECT_NEAR(reused_length, length, 1e-5);
  passable.at(10, 15) = passable.at(10, 16) = passable.at(10, 17) = passable.at(10, 18) =
      passable.at(10, 19) = 0;
  EXPECT_TRUE(ShortestPath(passable, from, to).empty());
}

}  // namespace
}  // namespace cartomatic::exploration
