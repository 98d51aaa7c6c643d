// Scenario files: YAML and JSON text to the scenario, command-line overrides
// checked like file keys, a map path relative to the file, and the world loaded.
#include "robot/sim_dds/scenario_loading.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "robot/sim/test_worlds.h"
#include "shared/io/file_util.h"
#include "shared/io/ros_map.h"
#include "shared/testing/matchers.h"
#include "shared/testing/test_data.h"

namespace cartomatic::sim_dds {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

TEST(ScenarioLoading, YamlScalarsBecomeTheJsonValuesTheyDenote) {
  auto j = ParseScenarioText(
      "robots: 3\nspeed: 1.5\nname: 'quoted 7'\nflag: true\nnothing: ~\nstarts: [[1, 2, 0]]\n",
      "s.yaml");
  ASSERT_THAT(j, IsOk());
  EXPECT_EQ((*j)["robots"], 3);
  EXPECT_DOUBLE_EQ((*j)["speed"].get<double>(), 1.5);
  EXPECT_EQ((*j)["name"], "quoted 7");
  EXPECT_EQ((*j)["flag"], true);
  EXPECT_TRUE((*j)["nothing"].is_null());
  EXPECT_EQ((*j)["starts"][0][1], 2);
}

TEST(ScenarioLoading, TextThatDoesNotParseNamesTheFileAndLine) {
  EXPECT_THAT(ParseScenarioText("robots: 3\n  bad: [\n", "s.yaml"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("s.yaml:")));
  EXPECT_THAT(ParseScenarioText("{\"robots\": }", "s.json"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("s.json")));
  EXPECT_THAT(ParseScenarioText("robots: 3", "s.txt"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr(".json, .yaml or .yml")));
}

// The scenario fuzz target's finding (2026-12-21): a number that overflows a
// double is an out_of_range exception of the JSON parser, not a parse_error,
// and escaped as std::terminate.
TEST(ScenarioLoading, ANumberBeyondADoubleIsAnErrorNotACrash) {
  EXPECT_THAT(ParseScenarioText("{\"map\":22E2222222}", "s.json"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("number overflow")));
  EXPECT_THAT(ParseScenarioText("{\"robots\": 1e999}", "s.json"),
              StatusIs(StatusCode::kDataLoss, HasSubstr("s.json")));
}

// Issue 18 §3 probes. A value nested 100k deep parses (nlohmann's parser is
// iterative) but its error message used json::dump(), which recursed once per
// level and overflowed the stack; a YAML string that is not UTF-8 made dump()
// throw type_error 316 out of the parser (std::terminate).
TEST(ScenarioLoading, DeeplyNestedAndNonUtf8ValuesGiveAnErrorNotACrash) {
  constexpr int kDepth = 100000;
  const std::string deep = std::string(kDepth, '[') + std::string(kDepth, ']');
  for (const char* key : {"map", "strategy", "start_near"}) {
    SCOPED_TRACE(key);
    Result<nlohmann::json> j = ParseScenarioText(
        std::string(R"({"building": {"rooms": 4}, "robots": 2, ")") + key + "\": " + deep + "}",
        "deep.json");
    ASSERT_THAT(j, IsOk());
    EXPECT_THAT(sim::ParseScenario(*j),
                StatusIs(StatusCode::kInvalidArgument, HasSubstr("got an array of 1")));
  }
  Result<nlohmann::json> world3d = ParseScenarioText(
      R"({"building": {"rooms": 4}, "robots": 2, "world3d": {"floor": )" + deep + "}}",
      "deep.json");
  ASSERT_THAT(world3d, IsOk());
  EXPECT_FALSE(sim::ParseScenario(*world3d).ok());

  Result<nlohmann::json> yaml = ParseScenarioText(
      "building:\n  rooms: 4\nrobots: 2\nstrategy: \"\xff\xfeminpos\"\n", "s.yaml");
  ASSERT_THAT(yaml, IsOk());
  EXPECT_THAT(
      sim::ParseScenario(*yaml),
      StatusIs(
          StatusCode::kInvalidArgument,
          HasSubstr("strategy must be minpos, nearest, greedy or hungarian, got \"\xEF\xBF\xBD")));
}

TEST(ScenarioLoading, FileMapPathIsRelativeToTheFileAndTheWorldLoads) {
  const std::string dir = cartomatic::testing::TempDir();
  ASSERT_THAT(io::WriteRosMap(dir, "room", sim::testing::BoxRoom(4.0, 3.0, 0.05)), IsOk());
  ASSERT_THAT(io::WriteFileAtomically(dir + "/mission.yaml",
                                      "map: room.yaml\nrobots: 2\ntime_limit_s: 60\n"),
              IsOk());
  auto scenario = LoadScenarioFile(dir + "/mission.yaml");
  ASSERT_THAT(scenario, IsOk());
  EXPECT_EQ(scenario->map_path, dir + "/room.yaml");
  EXPECT_EQ(scenario->robots, 2);
  EXPECT_EQ(scenario->time_limit, std::chrono::seconds(60));

  auto world = LoadScenarioWorld(*scenario);
  ASSERT_THAT(world, IsOk());
  EXPECT_EQ(world->source, dir + "/room.yaml");
  EXPECT_EQ(world->occupancy.width(), 82);
  ASSERT_EQ(world->starts.size(), 2u);
  for (const Pose2& p : world->starts) {
    EXPECT_TRUE(
        world->occupancy.limits().Contains(world->occupancy.limits().WorldToCell(p.translation())));
  }
}

TEST(ScenarioLoading, OverridesAreCheckedLikeFileKeys) {
  const std::string dir = cartomatic::testing::TempDir();
  ASSERT_THAT(io::WriteFileAtomically(dir + "/s.json",
                                      R"({"robots": 2, "starts": [[1, 1, 0], [2, 1, 0]]})"),
              IsOk());
  ScenarioOverrides o;
  o.scenario_file = dir + "/s.json";
  o.robots = 3;  // The file's two starts are for another fleet: dropped.
  o.strategy = "nearest";
  o.time_limit_s = 120.0;
  auto scenario = ScenarioWithOverrides(o);
  ASSERT_THAT(scenario, IsOk());
  EXPECT_EQ(scenario->robots, 3);
  EXPECT_TRUE(scenario->starts.empty());
  EXPECT_EQ(scenario->strategy, "nearest");
  EXPECT_EQ(scenario->time_limit, std::chrono::seconds(120));

  o.drop_mismatched_starts = false;  // The simulator runs what it is given: an error.
  EXPECT_THAT(ScenarioWithOverrides(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("command-line overrides")));
  o.drop_mismatched_starts = true;
  o.strategy = "random";
  EXPECT_THAT(ScenarioWithOverrides(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("strategy")));
}

TEST(ScenarioLoading, ScenarioFileRoundTrips) {
  const std::string dir = cartomatic::testing::TempDir();
  sim::Scenario s;
  s.robots = 2;
  s.starts = {Pose2(1, 1, 0), Pose2(2, 1, 0.5)};
  s.speed = 2.0;
  s.seed = 7;
  ASSERT_THAT(WriteScenarioFile(dir + "/scenario.json", s), IsOk());
  auto back = LoadScenarioFile(dir + "/scenario.json");
  ASSERT_THAT(back, IsOk());
  EXPECT_EQ(back->robots, 2);
  ASSERT_EQ(back->starts.size(), 2u);
  EXPECT_DOUBLE_EQ(back->starts[1].theta(), 0.5);
  EXPECT_DOUBLE_EQ(back->speed, 2.0);
  EXPECT_EQ(back->seed, 7u);
}

}  // namespace
}  // namespace cartomatic::sim_dds
