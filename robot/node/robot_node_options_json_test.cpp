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
}

TEST(RobotNodeOptionsJsonTest, OverridesNestedAndTopLevelKeys) {
  const nlohmann::json j = nlohmann::json::parse(R"({
    "strategy": "greedy", "replan_period": 3.5, "max_failures": 2,
    "planner": {"inflation_radius": 0.22}, "slam": {"resolution": 0.04},
    "blacklist": {"duration": 30}, "default_time_limit": 600,
    "prediction": "none", "odometry": {"track_separation": 0.26}
  })");
  Result<RobotNodeOptions> o = ParseRobotNodeOptions(j);
  ASSERT_THAT(o, IsOk());
  EXPECT_EQ(o->strategy, "greedy");
  EXPECT_DOUBLE_EQ(o->mission.replan_period, 3.5);
  EXPECT_EQ(o->mission.max_failures, 2);
  EXPECT_DOUBLE_EQ(o->planner.inflation_radius, 0.22);
  EXPECT_DOUBLE_EQ(o->slam.resolution, 0.04);
  EXPECT_EQ(o->blacklist.duration, std::chrono::seconds(30));
  EXPECT_EQ(o->mission.default_time_limit, std::chrono::minutes(10));
  EXPECT_EQ(o->prediction, "none");
  EXPECT_DOUBLE_EQ(o->odometry.track_separation, 0.26);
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
  EXPECT_THAT(error(R"([1, 2])"), HasSubstr("expected an object"));
}

}  // namespace
}  // namespace cartomatic::node
