#include "robot/sim/scenario.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "robot/exploration/allocator.h"
#include "robot/sim/geometry.h"
#include "robot/sim/test_worlds.h"
#include "shared/testing/matchers.h"

namespace cartomatic::sim {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using nlohmann::json;
using ::testing::HasSubstr;

TEST(ParseScenarioTest, DefaultsNeedOnlyTheRobots) {
  Result<Scenario> s = ParseScenario(json{{"robots", 3}});
  ASSERT_THAT(s.status(), IsOk());
  EXPECT_TRUE(s->map_path.empty());
  EXPECT_EQ(s->robots, 3);
  EXPECT_TRUE(s->starts.empty());
  EXPECT_FALSE(s->start_near.has_value());
  EXPECT_EQ(s->time_limit, std::chrono::minutes(30));
  EXPECT_EQ(s->speed, 0.0);
  EXPECT_EQ(s->strategy, "minpos");
  EXPECT_EQ(s->generated.rooms, BuildingOptions().rooms);
}

TEST(ParseScenarioTest, ReadsEveryKey) {
  const json j = json::parse(R"({
    "building": {"seed": 9, "rooms": 4, "length": 16, "resolution": 0.04, "wall_cells": 2,
                 "corridor_width": 2.0, "min_room_depth": 3, "max_room_depth": 4,
                 "min_room_width": 3.5, "door_width": 1.0, "door_inset": 0.2, "margin": 0.2},
    "starts": [[1.5, 2.0, 0.0], {"x": 2.1, "y": 2.0, "theta": 1.0}],
    "time_limit_s": 120, "speed": 20, "seed": 7, "strategy": "nearest"})");
  Result<Scenario> s = ParseScenario(j);
  ASSERT_THAT(s.status(), IsOk());
  EXPECT_EQ(s->robots, 2);
  ASSERT_EQ(s->starts.size(), 2u);
  EXPECT_DOUBLE_EQ(s->starts[1].x(), 2.1);
  EXPECT_DOUBLE_EQ(s->starts[1].theta(), 1.0);
  EXPECT_EQ(s->generated.seed, 9u);
  EXPECT_EQ(s->generated.rooms, 4);
  EXPECT_DOUBLE_EQ(s->generated.resolution, 0.04);
  EXPECT_EQ(s->generated.wall_cells, 2);
  EXPECT_DOUBLE_EQ(s->generated.door_inset, 0.2);
  EXPECT_EQ(s->time_limit, std::chrono::seconds(120));
  EXPECT_EQ(s->speed, 20.0);
  EXPECT_EQ(s->seed, 7u);
  EXPECT_EQ(s->strategy, "nearest");
}

// A mission may use every strategy bench-explore has (the allocator factory's
// names), and only those.
TEST(ParseScenarioTest, AcceptsEveryStrategyOfTheAllocatorFactory) {
  for (const char* name : {"minpos", "nearest", "greedy", "hungarian"}) {
    SCOPED_TRACE(name);
    ASSERT_THAT(exploration::CreateAllocator(name).status(), IsOk());
    Result<Scenario> s = ParseScenario(json{{"robots", 2}, {"strategy", name}});
    ASSERT_THAT(s.status(), IsOk());
    EXPECT_EQ(s->strategy, name);
    Result<Scenario> back = ParseScenario(ScenarioToJson(*s));
    ASSERT_THAT(back.status(), IsOk());
    EXPECT_EQ(back->strategy, name);
  }
  EXPECT_FALSE(exploration::CreateAllocator("random").ok());
  EXPECT_THAT(ParseScenario(json{{"robots", 2}, {"strategy", "random"}}).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("strategy")));
}

TEST(ParseScenarioTest, BuildingSeedDefaultsToTheScenarioSeed) {
  Result<Scenario> s = ParseScenario(json{{"robots", 1}, {"seed", 42}});
  ASSERT_THAT(s.status(), IsOk());
  EXPECT_EQ(s->generated.seed, 42u);
}

TEST(ParseScenarioTest, MapAndStartNear) {
  Result<Scenario> s =
      ParseScenario(json{{"map", "maps/floor.yaml"}, {"robots", 2}, {"start_near", {3.0, 4.5}}});
  ASSERT_THAT(s.status(), IsOk());
  EXPECT_EQ(s->map_path, "maps/floor.yaml");
  ASSERT_TRUE(s->start_near.has_value());
  EXPECT_DOUBLE_EQ(s->start_near->y(), 4.5);
}

TEST(ParseScenarioTest, RoundTripsThroughJson) {
  Scenario s;
  s.robots = 2;
  s.starts = {Pose2(1.0, 2.0, 0.5), Pose2(1.6, 2.0, -0.5)};
  s.time_limit = std::chrono::seconds(90);
  s.speed = 5.0;
  s.seed = 123;
  s.generated.rooms = 6;
  s.generated.seed = 4;
  s.generated.wings = 3;  // Issue 17 §4.
  s.strategy = "greedy";
  s.kidnaps = {KidnapFault{1, std::chrono::seconds(30), Pose2(3.0, 4.0, 1.0)}};
  Result<Scenario> back = ParseScenario(ScenarioToJson(s));
  ASSERT_THAT(back.status(), IsOk());
  EXPECT_EQ(ScenarioToJson(*back), ScenarioToJson(s));
  EXPECT_EQ(back->generated.seed, 4u);
  EXPECT_EQ(back->generated.wings, 3);
  EXPECT_EQ(back->starts.size(), 2u);
  ASSERT_EQ(back->kidnaps.size(), 1u);
  EXPECT_EQ(back->kidnaps[0].robot, 1);
  EXPECT_EQ(back->kidnaps[0].at, std::chrono::seconds(30));
}

TEST(ParseScenarioTest, KidnapFaultsAreCheckedKeyByKey) {
  EXPECT_THAT(ParseScenario(json::parse(R"({"robots": 2, "kidnap": [{"robot": 2, "at_s": 5,
                                            "to": [1, 1, 0]}]})"))
                  .status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("kidnap[0].robot")));
  EXPECT_THAT(
      ParseScenario(json::parse(R"({"robots": 1, "kidnap": [{"robot": 0, "at_s": 5}]})")).status(),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("needs robot, at_s and to")));
  EXPECT_THAT(ParseScenario(json::parse(R"({"robots": 1, "kidnap": {"robot": 0}})")).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("kidnap")));
}

struct BadCase {
  std::string json_text;
  std::string message;  // A substring of the error.
};

class ParseScenarioErrorTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(ParseScenarioErrorTest, NamesTheKey) {
  Result<Scenario> s = ParseScenario(json::parse(GetParam().json_text));
  EXPECT_THAT(s.status(), StatusIs(StatusCode::kInvalidArgument, HasSubstr(GetParam().message)));
}

INSTANTIATE_TEST_SUITE_P(
    EveryKey, ParseScenarioErrorTest,
    ::testing::Values(
        BadCase{R"([1, 2])", "scenario: must be an object"},
        BadCase{R"({"robots": 40})", "scenario: robots must be 1..32, got 40"},
        BadCase{R"({"robots": 0})", "robots must be 1..32, got 0"},
        BadCase{R"({"robots": 2.5})", "robots must be an integer"},
        BadCase{R"({"robots": "3"})", "robots must be an integer, got a string"},
        BadCase{R"({"seed": 1})", "robots is missing"},
        BadCase{R"({"robot": 3})", "unknown key 'robot'"},
        BadCase{R"({"robots": 1, "map": 3})", "map must be a non-empty path"},
        BadCase{R"({"robots": 1, "map": ""})", "map must be a non-empty path"},
        BadCase{R"({"robots": 1, "map": "a.yaml", "building": {}})", "either map or building"},
        BadCase{R"({"robots": 1, "building": 4})", "building must be an object"},
        BadCase{R"({"robots": 1, "building": {"room": 4}})", "unknown key 'building.room'"},
        BadCase{R"({"robots": 1, "building": {"rooms": 0}})", "building.rooms must be 1..64"},
        BadCase{R"({"robots": 1, "building": {"rooms": 14, "length": 10}})",
                "building.rooms (14, 7 per side of 4 m) do not fit"},
        BadCase{R"({"robots": 1, "building": {"resolution": 0}})", "building.resolution must be"},
        BadCase{R"({"robots": 1, "building": {"min_room_depth": 5, "max_room_depth": 4}})",
                "building.min_room_depth"},
        BadCase{R"({"robots": 1, "building": {"door_width": 3.5, "min_room_width": 4}})",
                "building.door_width"},
        BadCase{R"({"robots": 1, "building": {"wall_cells": 0}})", "building.wall_cells"},
        BadCase{R"({"robots": 1, "building": {"wings": 0}})", "building.wings must be 1..16"},
        BadCase{R"({"robots": 1, "building": {"wings": 16, "length": 500}})", "more than 5e+07"},
        BadCase{R"({"robots": 1, "building": {"resolution": 0.01, "length": 500}})",
                "cells, more than"},
        BadCase{R"({"robots": 1, "building": {"seed": -1}})", "building.seed must be"},
        BadCase{R"({"robots": 2, "starts": [[0, 0, 0]]})", "starts has 1 poses for 2 robots"},
        BadCase{R"({"starts": []})", "starts must have 1..32 poses"},
        BadCase{R"({"starts": 3})", "starts must be an array"},
        BadCase{R"({"starts": [[0, 0]]})", "starts[0] must be [x, y, theta]"},
        BadCase{R"({"starts": [[0, "a", 0]]})", "starts[0][1] must be a number"},
        BadCase{R"({"starts": [{"x": 0, "y": 0}]})", "starts[0] is missing 'theta'"},
        BadCase{R"({"starts": [{"x": 0, "y": 0, "yaw": 0}]})", "unknown key 'starts[0].yaw'"},
        BadCase{R"({"starts": [[1e9, 0, 0]]})", "starts[0][0] must be in"},
        BadCase{R"({"starts": [[1, 1, 0]], "start_near": [1, 1]})", "either starts or start_near"},
        BadCase{R"({"robots": 1, "start_near": [1]})", "start_near must be [x, y]"},
        BadCase{R"({"robots": 1, "start_near": [1, null]})", "start_near[1] must be a number"},
        BadCase{R"({"robots": 1, "time_limit_s": 0})", "time_limit_s must be positive"},
        BadCase{R"({"robots": 1, "time_limit_s": 1e6})", "time_limit_s must be in 0..86400"},
        BadCase{R"({"robots": 1, "speed": -1})", "speed must be in 0..1000, got -1"},
        BadCase{R"({"robots": 1, "speed": "fast"})", "speed must be a number, got a string"},
        BadCase{R"({"robots": 1, "seed": -3})", "seed must be 0.."},
        BadCase{R"({"robots": 1, "strategy": "random"})",
                "strategy must be minpos, nearest, greedy or hungarian, got \"random\""}));

TEST(ResolveStartsTest, ExplicitStartsAreKept) {
  const World world(testing::BoxRoom(4.0, 4.0, 0.05));
  Scenario s;
  s.robots = 2;
  s.starts = {Pose2(1.0, 1.0, 0.0), Pose2(2.0, 1.0, 0.3)};
  Result<std::vector<Pose2>> starts = ResolveStarts(world, s);
  ASSERT_THAT(starts.status(), IsOk());
  ASSERT_EQ(starts->size(), 2u);
  EXPECT_DOUBLE_EQ((*starts)[1].theta(), 0.3);
}

TEST(ResolveStartsTest, StartOffTheMapIsOutOfRange) {
  const World world(testing::BoxRoom(4.0, 4.0, 0.05));
  Scenario s;
  s.robots = 1;
  s.starts = {Pose2(10.0, 1.0, 0.0)};
  EXPECT_THAT(ResolveStarts(world, s).status(),
              StatusIs(StatusCode::kOutOfRange, HasSubstr("start of robot 0 (10, 1) is off")));
}

TEST(ResolveStartsTest, StartInAWallIsRejected) {
  const World world(testing::BoxRoom(4.0, 4.0, 0.05));
  Scenario s;
  s.robots = 1;
  s.starts = {Pose2(0.1, 1.0, 0.0)};  // The west wall is the first cell.
  EXPECT_THAT(ResolveStarts(world, s).status(),
              StatusIs(StatusCode::kFailedPrecondition, HasSubstr("overlaps a wall")));
}

TEST(ResolveStartsTest, OverlappingStartsAreRejected) {
  const World world(testing::BoxRoom(4.0, 4.0, 0.05));
  Scenario s;
  s.robots = 2;
  s.starts = {Pose2(1.0, 1.0, 0.0), Pose2(1.2, 1.0, 0.0)};
  EXPECT_THAT(ResolveStarts(world, s).status(),
              StatusIs(StatusCode::kFailedPrecondition,
                       HasSubstr("start of robot 1 (1.2, 1) overlaps the start of robot 0")));
}

TEST(ResolveStartsTest, StartAreaNearTheRequestedPoint) {
  const World world(testing::BoxRoom(6.0, 4.0, 0.05));
  Scenario s;
  s.robots = 3;
  s.start_near = Eigen::Vector2d(1.5, 2.0);
  Result<std::vector<Pose2>> starts = ResolveStarts(world, s);
  ASSERT_THAT(starts.status(), IsOk());
  ASSERT_EQ(starts->size(), 3u);
  for (const Pose2& p : *starts) {
    EXPECT_FALSE(world.SquareHitsWall(p, 0.25));
    EXPECT_LT((p.translation() - *s.start_near).norm(), 1.5);
  }
  EXPECT_FALSE(SquaresOverlap((*starts)[0], 0.25, (*starts)[1], 0.25));
}

TEST(ResolveStartsTest, DefaultNearIsUsedWithoutStartNear) {
  const World world(testing::BoxRoom(8.0, 4.0, 0.05));
  Scenario s;
  s.robots = 1;
  ResolveStartsOptions options;
  options.default_near = Eigen::Vector2d(7.0, 2.0);
  Result<std::vector<Pose2>> starts = ResolveStarts(world, s, options);
  ASSERT_THAT(starts.status(), IsOk());
  EXPECT_LT(((*starts)[0].translation() - *options.default_near).norm(), 0.5);
}

TEST(ResolveStartsTest, TooManyRobotsForTheRoomIsNotFound) {
  const World world(testing::BoxRoom(1.0, 1.0, 0.05));
  Scenario s;
  s.robots = 16;
  EXPECT_THAT(ResolveStarts(world, s).status(),
              StatusIs(StatusCode::kNotFound, HasSubstr("placing the start area")));
}

// Issue 17 §6: `cartomatic mission --start x,y,theta` gives start_near a heading.
TEST(ResolveStartsTest, StartNearWithAHeadingTurnsTheRobots) {
  Result<Scenario> s = ParseScenario(json{{"robots", 2}, {"start_near", {2.0, 2.0, 1.5}}});
  ASSERT_THAT(s, IsOk());
  ASSERT_TRUE(s->start_heading.has_value());
  EXPECT_DOUBLE_EQ(*s->start_heading, 1.5);
  EXPECT_EQ(ScenarioToJson(*s)["start_near"], json({2.0, 2.0, 1.5}));
  const World world(testing::BoxRoom(4.0, 4.0, 0.05));
  Result<std::vector<Pose2>> starts = ResolveStarts(world, *s);
  ASSERT_THAT(starts.status(), IsOk());
  ASSERT_EQ(starts->size(), 2u);
  for (const Pose2& p : *starts) {
    EXPECT_NEAR(p.theta(), 1.5, 1e-9);
    EXPECT_LT((p.translation() - Eigen::Vector2d(2.0, 2.0)).norm(), 1.0);
  }
  EXPECT_THAT(ParseScenario(json{{"robots", 2}, {"start_near", {2.0, 2.0, 1.5, 0.0}}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("[x, y, theta]")));
  EXPECT_THAT(ParseScenario(json{{"robots", 2}, {"start_near", {2.0, 2.0, 99.0}}}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("start_near[2]")));
}

}  // namespace
}  // namespace cartomatic::sim
