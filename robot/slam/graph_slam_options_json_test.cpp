#include "robot/slam/graph_slam_options_json.h"

#include <gmock/gmock.h>

#include "shared/testing/matchers.h"

namespace cartomatic::slam {
namespace {

using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

TEST(GraphSlamOptionsJsonTest, ReadsKeysAndRoundTrips) {
  const Result<GraphSlamOptions> o = ParseGraphSlamOptions(
      nlohmann::json::parse(R"({"enabled": false, "submap_keyframes": 7, "min_score": 0.6})"));
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_FALSE(o->loop_closure);
  EXPECT_EQ(o->closure.submap_keyframes, 7);
  EXPECT_EQ(o->closure.search.min_score, 0.6);
  const Result<GraphSlamOptions> back = ParseGraphSlamOptions(GraphSlamOptionsToJson(*o));
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(GraphSlamOptionsToJson(*back), GraphSlamOptionsToJson(*o));
}

TEST(GraphSlamOptionsJsonTest, ReadsTheRefinementAndSearchKeys) {
  const GraphSlamOptions defaults;
  EXPECT_TRUE(defaults.refinement.enabled);
  EXPECT_EQ(defaults.closure.insertion.max_insert_range, 15.0);
  EXPECT_EQ(defaults.closure.max_refined_distance, 0.045);
  const Result<GraphSlamOptions> o = ParseGraphSlamOptions(nlohmann::json::parse(
      R"({"refinement.enabled": false, "refinement.max_iterations": 8, "refinement.icp_edges": true,
          "search_every": 2, "submap_max_insert_range": 10})"));
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_FALSE(o->refinement.enabled);
  EXPECT_EQ(o->refinement.icp.max_iterations, 8);
  EXPECT_TRUE(o->refinement.icp_edges);
  EXPECT_EQ(o->closure.search_every, 2);
  EXPECT_EQ(o->closure.insertion.max_insert_range, 10.0);
  EXPECT_THAT(
      ParseGraphSlamOptions(nlohmann::json::parse(R"({"refinement.cauchy_scale": 0})")).status(),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("refine.cauchy_scale")));
  EXPECT_THAT(ParseGraphSlamOptions(nlohmann::json::parse(R"({"search_every": 0})")).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("search_every")));
  EXPECT_THAT(
      ParseGraphSlamOptions(nlohmann::json::parse(R"({"refinement.icp_edge_sigma_xy": -1})"))
          .status(),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("refinement.icp_edge_sigma_xy")));
}

TEST(GraphSlamOptionsJsonTest, IntegersBeyond32BitsAreRefusedNotWrapped) {
  EXPECT_THAT(
      ParseGraphSlamOptions(nlohmann::json::parse(R"({"submap_keyframes": 4294967306})")).status(),
      StatusIs(StatusCode::kInvalidArgument,
               HasSubstr("submap_keyframes: 4294967306 is beyond a 32-bit integer")));
}

TEST(GraphSlamOptionsJsonTest, BadKeysAndValuesNameTheKey) {
  EXPECT_THAT(ParseGraphSlamOptions(nlohmann::json::parse(R"({"submaps": 3})")).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("loop_closure.submaps: unknown")));
  EXPECT_THAT(ParseGraphSlamOptions(nlohmann::json::parse(R"({"enabled": 1})")).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("loop_closure.enabled")));
  EXPECT_THAT(ParseGraphSlamOptions(nlohmann::json::parse(R"({"submap_keyframes": 0})")).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("submap_keyframes")));
  EXPECT_THAT(ParseGraphSlamOptions(nlohmann::json::parse(R"({"min_score": 2})")).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("min_score")));
  EXPECT_THAT(ParseGraphSlamOptions(nlohmann::json::parse("[1]")).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("expected an object")));
}

}  // namespace
}  // namespace cartomatic::slam
