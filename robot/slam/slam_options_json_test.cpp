#include "robot/slam/slam_options_json.h"

#include <gmock/gmock.h>

#include "shared/testing/matchers.h"

namespace cartomatic::slam {
namespace {

using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

TEST(SlamOptionsJsonTest, OverridesOnlyWhatIsGiven) {
  const auto j = nlohmann::json::parse(
      R"({"resolution": 0.025, "matcher": {"restarts": 3, "nelder_mead": {"max_iterations": 9}}})");
  const Result<SlamOptions> o = ParseSlamOptions(j);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_DOUBLE_EQ(o->resolution, 0.025);
  EXPECT_EQ(o->matcher.restarts, 3);
  EXPECT_EQ(o->matcher.nelder_mead.max_iterations, 9);
  EXPECT_DOUBLE_EQ(o->distance_radius, SlamOptions{}.distance_radius);
}

TEST(SlamOptionsJsonTest, InsertionKeysStayAtTheTopLevel) {
  const auto j = nlohmann::json::parse(
      R"({"hit_free_gap": 0.2, "grazing_free_cells": 0, "clear_range": 6, "grow_margin": 3})");
  const Result<SlamOptions> o = ParseSlamOptions(j);
  ASSERT_TRUE(o.ok()) << o.status().ToString();
  EXPECT_DOUBLE_EQ(o->insertion.hit_free_gap, 0.2);
  EXPECT_DOUBLE_EQ(o->insertion.grazing_free_cells, 0.0);
  EXPECT_DOUBLE_EQ(o->insertion.clear_range, 6.0);
  EXPECT_DOUBLE_EQ(o->insertion.grow_margin, 3.0);
  EXPECT_DOUBLE_EQ(o->insertion.max_free_gap, mapping::ScanInsertionOptions{}.max_free_gap);
  EXPECT_DOUBLE_EQ(SlamOptionsToJson(*o)["hit_free_gap"].get<double>(), 0.2);
}

TEST(SlamOptionsJsonTest, RoundTripsThroughJson) {
  SlamOptions a;
  a.keyframe_distance = 0.2;
  a.matcher.truncation = 0.4;
  a.hold_weak_axis = false;
  a.recovery.enabled = false;
  a.recovery.max_linear_window = 0.6;
  a.recovery.search.max_points = 90;
  a.insertion.max_hit_range = 12.0;
  const Result<SlamOptions> b = ParseSlamOptions(SlamOptionsToJson(a));
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(SlamOptionsToJson(*b), SlamOptionsToJson(a));
}

TEST(SlamOptionsJsonTest, IntegersBeyond32BitsAreRefusedNotWrapped) {
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"matcher": {"restarts": 4294967298}})")),
              StatusIs(StatusCode::kInvalidArgument,
                       HasSubstr("matcher.restarts: 4294967298 is beyond a 32-bit integer")));
}

TEST(SlamOptionsJsonTest, RejectsUnknownKeysWrongTypesAndBadRanges) {
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"resolutoin": 0.05})")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("resolutoin: unknown option")));
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"matcher": {"restarts": "two"}})")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("matcher.restarts")));
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"matcher": {"nelder_mead": 3}})")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("matcher.nelder_mead")));
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"resolution": -1})")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("resolution")));
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"occupancy": {"hit_probability": 0.3}})")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("hit_probability")));
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"hold_weak_axis": 1})")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("hold_weak_axis: expected true")));
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"window": {"xy_step": 0.1}})")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("window: unknown option")));
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse(R"({"recovery": {"max_linear_window": -1}})")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("max_linear_window")));
  EXPECT_THAT(
      ParseSlamOptions(nlohmann::json::parse(R"({"recovery": {"search": {"min_score": 2}}})")),
      StatusIs(StatusCode::kInvalidArgument,
               HasSubstr("recovery.search: correlative search: min_score")));
  EXPECT_THAT(
      ParseSlamOptions(nlohmann::json::parse(R"({"recovery": {"field": {"radius": 0.5}}})")),
      StatusIs(StatusCode::kInvalidArgument, HasSubstr("recovery.field.radius")));
  EXPECT_THAT(ParseSlamOptions(nlohmann::json::parse("[1, 2]")),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("expected an object")));
}

}  // namespace
}  // namespace cartomatic::slam
