// The 3D map survives a station restart (issue 14 §4): the RGB-D keyframes are
// in the SQLite store (rgbd_keyframes), so a station started again on the same
// file serves the same points for a finished mission, and a resumed mission's
// map holds the stored keyframes and the ones that arrive after the restart.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/testing/wall_keyframe.h"
#include "gcs_server/storage/mission_store.h"
#include "shared/mapping/fleet_test_util.h"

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
    EXPECT_EQ(station->Mission(id)->rgbd_keyframes, std::optional<size_t>(6));  // The API's.
  }
  std::unique_ptr<GroundStation> station = OpenStation();
  ASSERT_NE(station, nullptr);
  ASSERT_TRUE(station->Resume().ok());
  EXPECT_FALSE(station->Map3dStats(id).has_value());               // Not loaded until asked for.
  EXPECT_FALSE(station->Mission(id)->rgbd_keyframes.has_value());  // Not known until then.
  Result<std::vector<mapping::ColorVoxelPoint>> after = station->Map3dPoints(id);
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  ExpectSamePoints(*after, before);
  ASSERT_TRUE(station->Map3dStats(id).has_value());
  EXPECT_EQ(station->Map3dStats(id)->keyframes, 6u);
  EXPECT_EQ(station->Mission(id)->rgbd_keyframes, std::optional<size_t>(6));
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

// Mean distance from every 16th point of `a` to its nearest point of `b`.
double MeanNearest(const std::vector<mapping::ColorVoxelPoint>& a,
                   const std::vector<mapping::ColorVoxelPoint>& b) {
  double sum = 0.0;
  size_t n = 0;
  for (size_t i = 0; i < a.size(); i += 16, ++n) {
    double best = 1e18;
    for (const auto& q : b) {
      best = std::min(best, static_cast<double>((a[i].position - q.position).squaredNorm()));
    }
    sum += std::sqrt(best);
  }
  return n > 0 ? sum / static_cast<double>(n) : 0.0;
}

// Issue 14 §4: a finished mission's 3D map after a restart is placed at the
// best poses the store gives (its LIDAR keyframes' graph replayed), not at
// the robots' drifting own poses. Two robots cross a hall with drifting
// front ends (shared/mapping/fleet_test_util.h); robot 0's RGB-D keyframes
// are rendered at its true poses and carry its front-end poses.
TEST_F(Map3dRestartTest, FinishedMissionKeepsTheGraphsPosesAfterARestart) {
  const Grid2D<uint8_t> world = mapping::testing::Hall();
  const RayCaster caster(world);
  const std::vector<mapping::testing::Drive> drives = mapping::testing::CrossingDrives(caster);
  std::vector<RgbdKeyframe> rgbd;
  for (size_t k = 0; k < drives[0].keyframes.size(); ++k) {
    const Keyframe& lidar = drives[0].keyframes[k];
    RgbdKeyframe frame = WallKeyframe(static_cast<uint32_t>(k), drives[0].truth[k],
                                      drives[0].truth[k].x() + 2.5, ToSeconds(lidar.stamp));
    frame.pose = lidar.pose;
    frame.lidar_keyframe_seq = lidar.seq;
    rgbd.push_back(std::move(frame));
  }
  std::vector<mapping::ColorVoxelPoint> before;
  int64_t id = 0;
  {
    std::unique_ptr<GroundStation> station = OpenStation();
    ASSERT_NE(station, nullptr);
    station->OnRobotState(State(1, RobotMode::kIdle, 1.0));
    id = RunMission(*station, 0);
    station->OnRobotState(State(1, RobotMode::kExploring, 2.0));
    for (size_t k = 0; k < drives[0].keyframes.size(); ++k) {
      for (const auto& d : drives) station->OnKeyframe(d.robot, d.keyframes[k]);
      station->OnRgbdKeyframe(0, rgbd[k]);
    }
    ASSERT_TRUE(station->AbortMission(id, "test").ok());
    // The final optimisation (its worker), waited for as a state, capped.
    for (int i = 0; i < 1200; ++i) {
      station->Tick();
      Result<MissionInfo> info = station->Mission(id);
      ASSERT_TRUE(info.ok());
      if (info->optimization && info->optimization->final && info->optimization->keyframes == 70) {
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    Result<MissionInfo> info = station->Mission(id);
    ASSERT_TRUE(info.ok() && info->optimization && info->optimization->final);
    Result<std::vector<mapping::ColorVoxelPoint>> points = station->Map3dPoints(id);
    ASSERT_TRUE(points.ok()) << points.status().ToString();
    before = std::move(points).value();
    ASSERT_GT(before.size(), 2000u);
    ASSERT_TRUE(station->FlushStore().ok());
  }
  // The same keyframes at the robot's own poses: what a restart served before.
  StationMap3d raw({}, &clock_);
  for (const RgbdKeyframe& k : rgbd) ASSERT_TRUE(raw.Add(0, k).ok());
  Result<std::vector<mapping::ColorVoxelPoint>> at_own =
      raw.Points([](int, Time, const Pose2& p) { return p; }, -1);
  ASSERT_TRUE(at_own.ok());
  const double own_gap = MeanNearest(*at_own, before);
  EXPECT_GT(own_gap, 0.05);  // The drift the graph took out.

  std::unique_ptr<GroundStation> station = OpenStation();
  ASSERT_NE(station, nullptr);
  ASSERT_TRUE(station->Resume().ok());
  Result<std::vector<mapping::ColorVoxelPoint>> after = station->Map3dPoints(id);
  ASSERT_TRUE(after.ok()) << after.status().ToString();
  const double gap = MeanNearest(*after, before);
  EXPECT_LT(gap, 0.01) << "at the robot's own poses: " << own_gap;
  std::printf("restart: mean gap %.4f m to the map before (own poses: %.4f m), %zu / %zu points\n",
              gap, own_gap, after->size(), before.size());
}

}  // namespace
}  // namespace cartomatic::gcs
