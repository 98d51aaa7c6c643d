#include "robot/node/robot_node_options_json.h"

#include <gmock/gmock.h>

#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using ::cartomatic::testing::IsOk;
using ::testing::HasSubstr;

TEST(RobotNodeOptionsJsonTest, EmptyObjectGivesTheDefaults) {
  Result<RobotNodeOptions> o = ParseRobotNodeOptions(nlohmann::json::object());
  ASSERT_THAT(o, IsOk());
  EXPECT_EQ(o->strategy, "minpos");
  EXPECT_DOUBLE_EQ(o->mission.replan_period, RobotNodeOptions().mission.replan_period);
  EXPECT_FALSE(o->mission.keep_clear_path);
}

TEST(RobotNodeOptionsJsonTest, OverridesNestedAndTopLevelKeys) {
  const nlohmann::json j = nlohmann::json::parse(R"({
    "strategy": "greedy", "replan_period": 3.5, "keep_clear_path": true, "max_failures": 2,
    "planner": {"inflation_radius": 0.22}, "slam": {"resolution": 0.04},
    "blacklist": {"duration": 30}, "default_time_limit": 600,
    "prediction": "none", "odometry": {"track_separation": 0.26}
  })");
  Result<RobotNodeOptions> o = ParseRobotNodeOptions(j);
  ASSERT_THAT(o, IsOk());
  EXPECT_EQ(o->strategy, "greedy");
  EXPECT_DOUBLE_EQ(o->mission.replan_period, 3.5);
  EXPECT_TRUE(o->mission.keep_clear_path);
  EXPECT_EQ(o->mission.max_failures, 2);
  EXPECT_DOUBLE_EQ(o->planner.inflation_radius, 0.22);
  EXPECT_DOUBLE_EQ(o->slam.resolution, 0.04);
  EXPECT_EQ(o->blacklist.duration, std::chrono::seconds(30));
  EXPECT_EQ(o->mission.default_time_limit, std::chrono::minutes(10));
  EXPECT_EQ(o->prediction, "none");
  EXPECT_DOUBLE_EQ(o->odometry.track_separation, 0.26);
}

TEST(RobotNodeOptionsJsonTest, LocalisationAndRelocalisationKeys) {
  const nlohmann::json j = nlohmann::json::parse(R"({
    "localisation": {"lost_after": 20, "max_jump": 0.8, "near_distance": 0.12},
    "relocalisation": {"max_window": 8, "ambiguity_margin": 0.08, "max_time_lost": 30,
                       "confirm_scans": 5}
  })");
  Result<RobotNodeOptions> o = ParseRobotNodeOptions(j);
  ASSERT_THAT(o, IsOk());
  EXPECT_EQ(o->localisation.lost_after, 20);
  EXPECT_DOUBLE_EQ(o->localisation.max_jump, 0.8);
  EXPECT_DOUBLE_EQ(o->localisation.near_distance, 0.12);
  EXPECT_DOUBLE_EQ(o->relocalisation.max_window, 8.0);
  EXPECT_DOUBLE_EQ(o->relocalisation.ambiguity_margin, 0.08);
  EXPECT_DOUBLE_EQ(o->relocalisation.max_time_lost, 30.0);
  EXPECT_EQ(o->relocalisation.confirm_scans, 5);
  // Untouched keys keep their defaults.
  EXPECT_DOUBLE_EQ(o->relocalisation.initial_window, RelocaliserOptions{}.initial_window);
  EXPECT_EQ(o->localisation.recover_after, LocalisationMonitorOptions{}.recover_after);
}

// Issue 14 §3.
TEST(RobotNodeOptionsJsonTest, RgbdAndCalibrationKeys) {
  const nlohmann::json j = nlohmann::json::parse(
      R"({"rgbd": true, "calibration": {"views": 8, "budget": 20, "turn_rate": 0.4}})");
  Result<RobotNodeOptions> o = ParseRobotNodeOptions(j);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_TRUE(o->rgbd);
  EXPECT_EQ(o->calibration.views, 8);
  EXPECT_EQ(o->calibration.budget, std::chrono::seconds(20));
  EXPECT_DOUBLE_EQ(o->calibration.turn_rate, 0.4);
  EXPECT_FALSE(ParseRobotNodeOptions(nlohmann::json::object())->rgbd);
  EXPECT_THAT(ParseRobotNodeOptions(nlohmann::json::parse(R"({"rgbd": 1})")).status().message(),
              ::testing::HasSubstr("rgbd: expected true or false"));
  EXPECT_THAT(ParseRobotNodeOptions(nlohmann::json::parse(R"({"calibration": {"views": 0}})"))
                  .status()
                  .message(),
              ::testing::HasSubstr("calibration: views must be >= 1"));
}

TEST(RobotNodeOptionsJsonTest, ErrorsNameTheKey) {
  auto error = [](const char* text) {
    return ParseRobotNodeOptions(nlohmann::json::parse(text)).status().message();
  };
  EXPECT_THAT(error(R"({"replan_perod": 1})"), HasSubstr("replan_perod: unknown option"));
  EXPECT_THAT(error(R"({"planner": {"inflation_radius": "big"}})"),
              HasSubstr("planner.inflation_radius: expected a number"));
  EXPECT_THAT(error(R"({"strategy": "random"})"), HasSubstr("random"));
  EXPECT_THAT(error(R"({"max_failures": 0})"), HasSubstr("max_failures"));
  EXPECT_THAT(error(R"({"slam": {"resolutio": 0.05}})"), HasSubstr("slam.resolutio"));
  EXPECT_THAT(error(R"({"prediction": "gps"})"), HasSubstr("prediction \"gps\""));
  EXPECT_THAT(error(R"({"odometry": {"track_separation": 0}})"),
              HasSubstr("odometry.track_separation"));
  EXPECT_THAT(error(R"({"localisation": {"lost_afterr": 3}})"),
              HasSubstr("localisation.lost_afterr: unknown option"));
  EXPECT_THAT(error(R"({"relocalisation": {"window": 3}})"),
              HasSubstr("relocalisation.window: unknown option"));
  EXPECT_THAT(error(R"({"relocalisation": {"max_time_lost": -1}})"), HasSubstr("max_time_lost"));
  EXPECT_THAT(error(R"({"relocalisation": {"ambiguity_margin": 2}})"),
              HasSubstr("ambiguity_margin"));
  EXPECT_THAT(error(R"({"localisation": {"lost_after": 1.5}})"),
              HasSubstr("localisation.lost_after: expected an integer"));
  EXPECT_THAT(error(R"([1, 2])"), HasSubstr("expected an object"));
}

// Issue 18 §3 probe: an integer beyond 32 bits used to wrap silently
// (4294967298 -> max_failures 2, a valid value).
TEST(RobotNodeOptionsJsonTest, IntegersBeyond32BitsAreRefusedNotWrapped) {
  auto error = [](const char* text) {
    return ParseRobotNodeOptions(nlohmann::json::parse(text)).status().message();
  };
  EXPECT_THAT(error(R"({"max_failures": 4294967298})"),
              HasSubstr("max_failures: 4294967298 is beyond a 32-bit integer"));
  EXPECT_THAT(error(R"({"max_failures": -4294967294})"), HasSubstr("beyond a 32-bit integer"));
  EXPECT_THAT(error(R"({"max_failures": 18446744073709551615})"),
              HasSubstr("beyond a 32-bit integer"));
}

}  // namespace
}  // namespace cartomatic::node
