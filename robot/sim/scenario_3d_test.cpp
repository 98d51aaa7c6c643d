#include "robot/sim/scenario_3d.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "robot/sim/scenario.h"
#include "robot/sim/test_worlds.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/core/rgbd.h"
#include "shared/testing/matchers.h"

namespace cartomatic::sim {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using nlohmann::json;
using ::testing::HasSubstr;

TEST(Scenario3DTest, ReadsWorld3DAndRgbdAndWritesThemBack) {
  const json j = json::parse(R"({
    "robots": 2,
    "world3d": {"wall_height": 2.8, "wall": {"colour": [10, 20, 30], "texture": "bricks"},
                "floor": {"colour": [90, 80, 70], "remission": 0.2},
                "glass": [[0, 0, 1, 1]], "objects_per_room": [1, 3], "scatter_objects": 4,
                "objects": [{"class": "chair", "at": [1.0, 1.5], "yaw_deg": 30}]},
    "rgbd": {"rate_hz": 5, "width": 320, "height": 240, "noise": false,
             "mounts": [{"robot": 1, "roll_deg": 2, "pitch_deg": -3, "yaw_deg": 4,
                         "dx_cm": 1, "dy_cm": -2, "dz_cm": 0.5}]}})");
  Result<Scenario> s = ParseScenario(j);
  ASSERT_THAT(s.status(), IsOk());
  EXPECT_DOUBLE_EQ(s->world3d.wall_height, 2.8);
  ASSERT_TRUE(s->world3d.wall.has_value());
  EXPECT_EQ(s->world3d.wall->texture, Texture::kBricks);
  EXPECT_EQ(s->world3d.objects.size(), 1u);
  EXPECT_TRUE(s->rgbd.enabled);
  EXPECT_EQ(s->rgbd.width, 320);
  ASSERT_EQ(s->rgbd.mounts.size(), 2u);
  const MountAngles a = MountAnglesOf(s->rgbd.mounts[1].CameraInRobot());
  EXPECT_NEAR(a.roll, 2 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(a.pitch, -3 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(a.yaw, 4 * std::numbers::pi / 180, 1e-12);
  EXPECT_NEAR(s->rgbd.mounts[1].CameraInRobot().translation().y(), -0.02, 1e-12);
  // Round trip.
  Result<Scenario> back = ParseScenario(ScenarioToJson(*s));
  ASSERT_THAT(back.status(), IsOk());
  EXPECT_EQ(ScenarioToJson(*back), ScenarioToJson(*s));
  // Defaults stay out of the written scenario (today's files unchanged).
  const json plain = ScenarioToJson(*ParseScenario(json{{"robots", 1}}));
  EXPECT_FALSE(plain.contains("world3d"));
  EXPECT_FALSE(plain.contains("rgbd"));
}

TEST(Scenario3DTest, BadKeysAreNamed) {
  const auto error = [](const char* text) { return ParseScenario(json::parse(text)).status(); };
  EXPECT_THAT(error(R"({"robots": 1, "world3d": {"wall_hieght": 2}})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("'world3d.wall_hieght'")));
  EXPECT_THAT(error(R"({"robots": 1, "world3d": {"objects": [{"class": "sofa", "at": [1, 1]}]}})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("world3d.objects[0].class")));
  EXPECT_THAT(error(R"({"robots": 1, "world3d": {"wall": {"texture": "marble"}}})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("world3d.wall.texture")));
  EXPECT_THAT(error(R"({"robots": 2, "rgbd": {"mounts": [{"robot": 2}]}})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("rgbd.mounts[0].robot")));
  EXPECT_THAT(error(R"({"robots": 1, "rgbd": {"width": 2000}})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("rgbd.width")));
  EXPECT_THAT(error(R"({"robots": 1, "rgbd": {"mounts": [{"robot": 0, "roll": 1}]}})"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("'rgbd.mounts[0].roll'")));
}

TEST(Scenario3DTest, BuildsTheWorldWithOverrides) {
  const World world(testing::BoxRoom(6.0, 4.0, 0.05));
  World3DSpec spec;
  spec.wall = Material{"wall", {10, 20, 30}, Texture::kPlain, 0.5, false, "plaster"};
  spec.glass.emplace_back(Eigen::Vector2d(-1, -1), Eigen::Vector2d(7, 0.05));  // South wall.
  spec.objects.push_back(MakeObject(*FindObjectClass("bin"), {3.0, 2.0}, 0.0));
  spec.scatter_objects = 3;
  Result<World3D> w = BuildWorld3D(world, spec, nullptr, 1);
  ASSERT_THAT(w.status(), IsOk());
  EXPECT_TRUE(w->has_glass());
  EXPECT_EQ(w->objects().size(), 4u);
  for (const WallFace& f : w->faces()) {
    if (!w->materials()[f.material].glass) {
      EXPECT_EQ(w->materials()[f.material].colour, (Rgb{10, 20, 30}));
    }
  }
  spec.objects.front().position = Eigen::Vector2d(0.01, 2.0);  // In the west wall.
  EXPECT_THAT(BuildWorld3D(world, spec, nullptr, 1).status(),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("world3d.objects[0].at")));
}

}  // namespace
}  // namespace cartomatic::sim
