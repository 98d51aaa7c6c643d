#include "robot/exploration/target_selection.h"

#include <gmock/gmock.h>

#include "robot/exploration/test_maps.h"
#include "shared/testing/matchers.h"

namespace cartomatic::exploration {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;
using namespace ::cartomatic::exploration::testing;

const ExplorationMapOptions kMapOptions{.robot_radius = 0.15};

// A hall with two corridors into the unknown: A to the east (frontier at
// i = 44), B to the north (frontier at j = 54). Both robots are nearer to A,
// but robot 1 is first for B (the allocator_test scene).
ExplorationMap TwoCorridors() {
  Grid2D<uint8_t> g = UnknownMap(60, 70);
  Room(&g, 5, 5, 25, 25);
  Fill(&g, 25, 12, 45, 19, kWallCell);
  Fill(&g, 25, 13, 45, 18, kFreeCell);  // Corridor A.
  Fill(&g, 12, 25, 19, 55, kWallCell);
  Fill(&g, 13, 25, 18, 55, kFreeCell);  // Corridor B.
  return BuildExplorationMap(g, kMapOptions);
}

const std::vector<CellIndex> kRobots = {CellIndex(18, 15), CellIndex(16, 17)};

std::string Corridor(const Result<TargetChoice>& c) {
  if (!c.ok()) return c.status().ToString();
  return c->frontier.target.x() >= 40 ? "A" : "B";
}

std::unique_ptr<FrontierAllocator> Allocator(std::string_view name) {
  auto a = CreateAllocator(name);
  CARTO_CHECK(a.ok());
  return std::move(a).value();
}

TEST(TargetSelectionTest, MinPosSendsTwoCloseRobotsToDifferentCorridors) {
  const ExplorationMap map = TwoCorridors();
  const FrontierBlacklist blacklist;
  const auto minpos = Allocator("minpos");
  const Result<TargetChoice> r0 = ChooseTarget(map, kRobots, 0, blacklist, Time(), *minpos);
  const Result<TargetChoice> r1 = ChooseTarget(map, kRobots, 1, blacklist, Time(), *minpos);
  ASSERT_THAT(r0, IsOk());
  EXPECT_EQ(Corridor(r0), "A");
  EXPECT_EQ(Corridor(r1), "B");
  EXPECT_EQ(r0->frontiers_seen, 2);
  EXPECT_TRUE((r0->frontier.target == r0->assignment.target).all());
  EXPECT_EQ(r0->assignment.rank, 0);
  EXPECT_NEAR(r0->assignment.cost, 2.6, 1e-5);  // 26 straight cells at 0.1 m.
}

TEST(TargetSelectionTest, BlacklistedFrontierIsSkippedUntilItExpires) {
  const ExplorationMap map = TwoCorridors();
  const auto nearest = Allocator("nearest");
  FrontierBlacklist blacklist(FrontierBlacklistOptions{.duration = std::chrono::seconds(10)});
  const Result<TargetChoice> first = ChooseTarget(map, kRobots, 0, blacklist, Time(), *nearest);
  ASSERT_EQ(Corridor(first), "A");
  blacklist.Add(map.passable.limits().CellCenter(first->frontier.target), Time());
  const Result<TargetChoice> second = ChooseTarget(map, kRobots, 0, blacklist, Time(), *nearest);
  EXPECT_EQ(Corridor(second), "B");
  EXPECT_EQ(second->frontiers_seen, 2);
  EXPECT_EQ(second->assignment.frontier, 0);  // Index among the remaining frontier.
  EXPECT_EQ(Corridor(ChooseTarget(map, kRobots, 0, blacklist, TimeFromSeconds(10), *nearest)), "A");
}

TEST(TargetSelectionTest, NotFoundWhenEveryFrontierIsBlacklisted) {
  const ExplorationMap map = TwoCorridors();
  const auto minpos = Allocator("minpos");
  FrontierBlacklist blacklist;
  for (const CellIndex& c : {CellIndex(44, 15), CellIndex(15, 54)}) {
    blacklist.Add(map.passable.limits().CellCenter(c), Time());
  }
  EXPECT_THAT(ChooseTarget(map, kRobots, 0, blacklist, Time(), *minpos),
              StatusIs(StatusCode::kNotFound, HasSubstr("2 of them blacklisted")));
}

TEST(TargetSelectionTest, NotFoundInAClosedRoom) {
  Grid2D<uint8_t> g = UnknownMap(30, 30);
  Room(&g, 5, 5, 25, 25);
  const ExplorationMap map = BuildExplorationMap(g, kMapOptions);
  const std::vector<CellIndex> robots = {CellIndex(15, 15)};
  EXPECT_THAT(ChooseTarget(map, robots, 0, FrontierBlacklist(), Time(), *Allocator("greedy")),
              StatusIs(StatusCode::kNotFound, ::testing::_));
}

TEST(TargetSelectionTest, RobotInsideTheInflationIsSnappedToThePassableMask) {
  const ExplorationMap map = TwoCorridors();
  // (5, 15) is free but one cell from the west wall: inside the 0.15 m inflation.
  const std::vector<CellIndex> robots = {CellIndex(5, 15)};
  ASSERT_FALSE(map.passable.at(robots[0]));
  const Result<TargetChoice> r =
      ChooseTarget(map, robots, 0, FrontierBlacklist(), Time(), *Allocator("nearest"));
  ASSERT_THAT(r, IsOk());
  EXPECT_EQ(Corridor(r), "A");
  TargetSelectionOptions no_snap;
  no_snap.snap_radius = 0.0;
  EXPECT_THAT(
      ChooseTarget(map, robots, 0, FrontierBlacklist(), Time(), *Allocator("nearest"), no_snap),
      StatusIs(StatusCode::kNotFound, ::testing::_));
}

TEST(TargetSelectionTest, SharedRobotWavefrontsChooseAsTheAllocatorsOwnCosts) {
  const ExplorationMap map = TwoCorridors();
  TargetSelectionOptions own_costs;
  own_costs.robot_wavefront_costs = false;
  for (const char* name : {"minpos", "nearest", "greedy"}) {
    const auto allocator = Allocator(name);
    for (int own = 0; own < 2; ++own) {
      const auto shared = ChooseTarget(map, kRobots, own, FrontierBlacklist(), Time(), *allocator);
      const auto alone =
          ChooseTarget(map, kRobots, own, FrontierBlacklist(), Time(), *allocator, own_costs);
      ASSERT_THAT(shared, IsOk());
      ASSERT_THAT(alone, IsOk());
      EXPECT_EQ(shared->assignment.frontier, alone->assignment.frontier) << name << " " << own;
      EXPECT_EQ(shared->assignment.cost, alone->assignment.cost) << name << " " << own;
    }
  }
}

TEST(TargetSelectionTest, OwnIndexOutsideTheRobotsIsInvalid) {
  const ExplorationMap map = TwoCorridors();
  EXPECT_THAT(ChooseTarget(map, kRobots, 2, FrontierBlacklist(), Time(), *Allocator("minpos")),
              StatusIs(StatusCode::kInvalidArgument, ::testing::_));
}

TEST(TargetSelectionTest, ASharedSnapshotChoosesAsTheOneShotCall) {
  const ExplorationMap map = TwoCorridors();
  FrontierBlacklist blacklist;
  blacklist.Add(map.passable.limits().CellCenter(CellIndex(44, 15)), Time());
  const TargetSelectionSnapshot snapshot = PrepareTargetSelection(map, kRobots);
  ASSERT_EQ(snapshot.frontiers.size(), 2u);
  for (const char* name : {"minpos", "nearest", "greedy"}) {
    const auto allocator = Allocator(name);
    for (const FrontierBlacklist& b : {FrontierBlacklist(), blacklist}) {
      for (int own = 0; own < 2; ++own) {
        const auto once = ChooseTarget(map, kRobots, own, b, Time(), *allocator);
        const auto shared = ChooseTarget(map, snapshot, own, b, Time(), *allocator);
        ASSERT_THAT(shared, IsOk());
        EXPECT_EQ(shared->assignment.frontier, once->assignment.frontier) << name;
        EXPECT_EQ(shared->assignment.cost, once->assignment.cost) << name;
        EXPECT_EQ(shared->assignment.rank, once->assignment.rank) << name;
        EXPECT_EQ(shared->frontiers_seen, once->frontiers_seen) << name;
      }
    }
  }
}

// minpos_pruned_labels: the same choices as the full matrix for every robot,
// with and without a blacklist, also where a robot's best rank is >= K (six
// robots, two corridors: the fallback) and for the other allocators on the
// same snapshot (they get the full matrix).
TEST(TargetSelectionTest, PrunedMinPosSnapshotChoosesAsTheFullMatrix) {
  const ExplorationMap map = TwoCorridors();
  const std::vector<CellIndex> robots = {CellIndex(18, 15), CellIndex(16, 17), CellIndex(8, 8),
                                         CellIndex(22, 22), CellIndex(10, 20), CellIndex(20, 9)};
  FrontierBlacklist blacklist;
  blacklist.Add(map.passable.limits().CellCenter(CellIndex(44, 15)), Time());
  const TargetSelectionSnapshot full = PrepareTargetSelection(map, robots);
  TargetSelectionOptions options;
  options.minpos_pruned_labels = 1;
  const TargetSelectionSnapshot pruned = PrepareTargetSelection(map, robots, options);
  ASSERT_EQ(pruned.minpos_passes.size(), 1u);
  ASSERT_TRUE(pruned.robot_waves.empty());
  int beyond_k = 0;
  for (const char* name : {"minpos", "greedy", "hungarian"}) {
    const auto allocator = Allocator(name);
    for (const FrontierBlacklist& b : {FrontierBlacklist(), blacklist}) {
      for (int own = 0; own < static_cast<int>(robots.size()); ++own) {
        SCOPED_TRACE(::testing::Message() << name << " robot " << own);
        const auto want = ChooseTarget(map, full, own, b, Time(), *allocator);
        const auto got = ChooseTarget(map, pruned, own, b, Time(), *allocator);
        ASSERT_EQ(got.ok(), want.ok());
        if (!want.ok()) continue;
        EXPECT_EQ(got->assignment.frontier, want->assignment.frontier);
        EXPECT_EQ(got->assignment.cost, want->assignment.cost);
        EXPECT_EQ(got->assignment.rank, want->assignment.rank);
        beyond_k += std::string_view(name) == "minpos" && want->assignment.rank >= 1;
      }
    }
  }
  EXPECT_GT(beyond_k, 2);  // The fallback was needed and taken.
}

}  // namespace
}  // namespace cartomatic::exploration
