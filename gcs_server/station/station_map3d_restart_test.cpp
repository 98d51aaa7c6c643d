// The 3D map survives a station restart (issue 14 §4): the RGB-D keyframes are
// in the SQLite store (rgbd_keyframes), so a station started again on the same
// file serves the same points for a finished mission, and a resumed mission's
// map holds the stored keyframes and the ones that arrive after the restart.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/testing/wall_keyframe.h"
#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

using testing::WallKeyframe;

RobotStatus State(int id, RobotMode mode, double t) {
  RobotStatus s;
  s.robot = id;
  s.mode = mode;
  s.stamp = Time(std::chrono::round<Duration>(std::chrono::duration<double>(t)));
  s.pose = Pose2(0.0, 0.0, 0.0);
  return s;
}

class Map3dRestartTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = ::testing::TempDir() + "gcs_map3d_restart_" + std::to_string(::getpid());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::unique_ptr<GroundStation> OpenStation() {
    Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(dir_ + "/missions.db");
    EXPECT_TRUE(store.ok()) << store.status().ToString();
    if (!store.ok()) return nullptr;
    return std::make_unique<GroundStation>(
        std::move(store).value(), [](const MissionCommand&) { return Status::Ok(); }, &clock_);
  }

  // Starts a mission of robot 0 and sends it `count` keyframes of the wall x = 3.
  int64_t RunMission(GroundStation& station, uint32_t count) {
    station.OnRobotState(State(0, RobotMode::kIdle, 1.0));
    StartMissionRequest request;
    request.time_limit = std::chrono::seconds(1800);
    Result<MissionInfo> started = station.StartMission(request, "test");
    EXPECT_TRUE(started.ok()) << started.status().ToString();
    station.OnRobotState(State(0, RobotMode::kExploring, 2.0));
    for (uint32_t k = 0; k < count; ++k) SendKeyframe(station, k);
    return started.ok() ? started->id : 0;
  }
  static void SendKeyframe(GroundStation& station, uint32_t k) {
    station.OnRgbdKeyframe(
        0, WallKeyframe(k, Pose2(0.25 * k, 0.4 * (k % 3), 0.05 * k), 3.0, 2.0 + 0.5 * k));
  }

  ManualClock clock_{Time(std::chrono::seconds(100))};
  std::string dir_;
};

void ExpectSamePoints(const std::vector<mapping::ColorVoxelPoint>& a,
                      const std::vector<mapping::ColorVoxelPoint>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].position, b[i].position) << "point " << i;
    ASSERT_EQ(a[i].r, b[i].r) << "point " << i;
    ASSERT_EQ(a[i].g, b[i].g) << "point " << i;
    ASSERT_EQ(a[i].b, b[i].b) << "point " << i;
    ASSERT_EQ(a[i].hits, b[i].hits) << "point " << i;
  }
}

TEST_F(Map3dRestartTest, FinishedMissionServesTheSameMapAfterARestart) {
  std::vector<mapping::ColorVoxelPoint> before;
  int64_t id = 0;
  {
    std::unique_ptr<GroundStation> station = OpenStation();
    ASSERT_NE(station, nullptr);
    id = RunMission(*station, 6);
    SendKeyframe(*station, 2);  // A repeat: held and stored once.
    ASSERT_TRUE(station->AbortMission(id, "test").ok());
    Result<std::vector<mapping::ColorVoxelPoint>> points = station->Map3dPoints(id);
    ASSERT_TRUE(points.ok()) << points.status().ToString();
    ASSERT_GT(points->size(), 500u);
    before = std::move(points).value();
    ASSERT_TRUE(station->FlushStore().ok());
    EXPECT_EQ(station->Map3dStats(id)->keyframes, 6u);
  }
  std::unique_ptr<GroundStation> station = OpenStation();
  ASSERT_NE(station, nullptr);
  ASSERT_TRUE(station->Resume().ok());
  EXPECT_FALSE(station->Map3dStats(id).has_value());  // Not loaded until asked for.
  Result<std::vector<mapping::ColorVoxelPoint>> after = station->Map3dPoints(id);
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  ExpectSamePoints(*after, before);
  ASSERT_TRUE(station->Map3dStats(id).has_value());
  EXPECT_EQ(station->Map3dStats(id)->keyframes, 6u);
  // A mission without RGB-D keyframes says so, after a restart too.
  Result<std::vector<mapping::ColorVoxelPoint>> none = station->Map3dPoints(id + 5);
  EXPECT_EQ(none.status().code(), StatusCode::kNotFound);
  EXPECT_NE(none.status().message().find("no RGB-D keyframe"), std::string::npos)
      << none.status().ToString();
}

TEST_F(Map3dRestartTest, ResumedMissionKeepsTheStoredKeyframesAndTakesNewOnes) {
  int64_t id = 0;
  {
    std::unique_ptr<GroundStation> station = OpenStation();
    ASSERT_NE(station, nullptr);
    id = RunMission(*station, 4);
    // Destroyed with the mission running: its store is committed, as after a
    // kill past the batch window.
  }
  std::unique_ptr<GroundStation> station = OpenStation();
  ASSERT_NE(station, nullptr);
  ASSERT_TRUE(station->Resume().ok());
  ASSERT_EQ(station->live_mission(), std::optional<int64_t>(id));
  ASSERT_TRUE(station->Map3dStats(id).has_value());  // Loaded by the resume.
  EXPECT_EQ(station->Map3dStats(id)->keyframes, 4u);
  SendKeyframe(*station, 3);  // Re-sent after the restart: a repeat.
  SendKeyframe(*station, 4);  // New.
  EXPECT_EQ(station->Map3dStats(id)->keyframes, 5u);
  Result<std::vector<mapping::ColorVoxelPoint>> points = station->Map3dPoints(id);
  ASSERT_TRUE(points.ok()) << points.status().ToString();
  EXPECT_GT(points->size(), 500u);
  ASSERT_TRUE(station->FlushStore().ok());
  // Each keyframe stored once.
  Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(dir_ + "/missions.db");
  ASSERT_TRUE(store.ok());
  Result<std::vector<RgbdKeyframeRow>> rows = (*store)->RgbdKeyframes(id);
  ASSERT_TRUE(rows.ok());
  EXPECT_EQ(rows->size(), 5u);
}

}  // namespace
}  // namespace cartomatic::gcs
