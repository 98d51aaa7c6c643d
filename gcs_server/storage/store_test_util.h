// Test helpers of gcs_server/storage: a temporary folder removed after the
// test, and rows with every field set to a value that tells them apart.
#ifndef CARTOMATIC_GCS_SERVER_STORAGE_STORE_TEST_UTIL_H_
#define CARTOMATIC_GCS_SERVER_STORAGE_STORE_TEST_UTIL_H_

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "gcs_server/storage/mission_store.h"
#include "shared/testing/test_data.h"

namespace cartomatic::gcs::testing {

// A fresh folder for the running test (under $TMPDIR, named after the test
// and the process), removed with everything in it on destruction.
class ScopedTempDir {
 public:
  ScopedTempDir() : path_(::cartomatic::testing::TempDir()) {}
  ~ScopedTempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
    // The per-process parent goes too once the last test's folder is gone.
    std::filesystem::remove(std::filesystem::path(path_).parent_path(), ec);
  }
  ScopedTempDir(const ScopedTempDir&) = delete;
  ScopedTempDir& operator=(const ScopedTempDir&) = delete;

  const std::string& path() const { return path_; }
  std::string File(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

inline MissionRow SampleMission() {
  MissionRow m;
  m.state = "running";
  m.robots = {3, 1, 2};  // Not sorted: the order is kept.
  m.time_limit_s = 1800.5;
  m.strategy = "minpos";
  m.created_wall_ms = 1700000000123;
  m.started_t = 0.25;
  m.explored_m2 = 12.75;
  return m;
}

// 1081 beams (Hokuyo UTM-30LX) including the extremes 0 (invalid) and 65535.
inline KeyframeRow SampleKeyframe(int64_t mission, int robot, uint32_t seq) {
  KeyframeRow k;
  k.mission = mission;
  k.robot = robot;
  k.seq = seq;
  k.t = 10.0 + 0.125 * seq;
  k.pose = Pose2(1.5 + seq, -2.25 * robot, 0.1 * seq - 1.0);
  k.sensor_in_robot = Pose2(0.125, -0.0625 * robot, 0.01 * seq);  // Schema version 5.
  k.angle_min = -2.356194490192345;
  k.angle_increment = 0.004363323129985824;
  k.range_min = 0.1f;
  k.range_max = 30.0f;
  k.ranges_mm.resize(1081);
  for (size_t i = 0; i < k.ranges_mm.size(); ++i) {
    k.ranges_mm[i] = static_cast<uint16_t>((i * 7919 + seq * 31 + robot) % 30000);
  }
  k.ranges_mm[0] = 0;
  k.ranges_mm[1] = 65535;
  k.intensities.resize(k.ranges_mm.size());  // Issue 15 §1: one code per beam.
  for (size_t i = 0; i < k.intensities.size(); ++i) {
    k.intensities[i] = static_cast<uint8_t>((i * 13 + seq) % 256);
  }
  return k;
}

// Cells that depend on the tile and the version, so versions are told apart.
inline TileRow SampleTile(int64_t mission, const std::string& layer, int tx, int ty,
                          uint64_t version, double t) {
  TileRow tile;
  tile.mission = mission;
  tile.layer = layer;
  tile.level = 0;
  tile.tx = tx;
  tile.ty = ty;
  tile.version = version;
  tile.t = t;
  tile.resolution = 0.05;
  tile.cells.fill(kUnknownCell);
  for (int i = 0; i < kTileCells; i += 3) {
    tile.cells[i] = static_cast<uint8_t>((i + 13 * tx + 7 * ty + static_cast<int>(version)) % 101);
  }
  return tile;
}

inline void ExpectSamePose(const Pose2& actual, const Pose2& expected) {
  EXPECT_EQ(actual.x(), expected.x());
  EXPECT_EQ(actual.y(), expected.y());
  // Pose2 normalises the angle on construction, which may move the last bit.
  EXPECT_NEAR(actual.theta(), expected.theta(), 1e-15);
}

inline void ExpectSameMission(const MissionRow& actual, const MissionRow& expected) {
  EXPECT_EQ(actual.id, expected.id);
  EXPECT_EQ(actual.state, expected.state);
  EXPECT_EQ(actual.robots, expected.robots);
  EXPECT_EQ(actual.time_limit_s, expected.time_limit_s);
  EXPECT_EQ(actual.strategy, expected.strategy);
  EXPECT_EQ(actual.created_wall_ms, expected.created_wall_ms);
  EXPECT_EQ(actual.started_t, expected.started_t);
  EXPECT_EQ(actual.ended_t, expected.ended_t);
  EXPECT_EQ(actual.end_reason, expected.end_reason);
  EXPECT_EQ(actual.explored_m2, expected.explored_m2);
  EXPECT_EQ(actual.coverage, expected.coverage);
  EXPECT_EQ(actual.adopted_t, expected.adopted_t);
}

inline void ExpectSameKeyframe(const KeyframeRow& actual, const KeyframeRow& expected) {
  EXPECT_EQ(actual.mission, expected.mission);
  EXPECT_EQ(actual.robot, expected.robot);
  EXPECT_EQ(actual.seq, expected.seq);
  EXPECT_EQ(actual.t, expected.t);
  ExpectSamePose(actual.pose, expected.pose);
  ExpectSamePose(actual.sensor_in_robot, expected.sensor_in_robot);
  EXPECT_EQ(actual.angle_min, expected.angle_min);
  EXPECT_EQ(actual.angle_increment, expected.angle_increment);
  EXPECT_EQ(actual.range_min, expected.range_min);
  EXPECT_EQ(actual.range_max, expected.range_max);
  EXPECT_EQ(actual.ranges_mm, expected.ranges_mm);
  EXPECT_EQ(actual.intensities, expected.intensities);
}

// A small RGB-D keyframe (4 x 3), with colour unless `colour` is false;
// every field differs from its default.
inline RgbdKeyframeRow SampleRgbdKeyframe(int64_t mission, int robot, uint32_t seq, double t,
                                          bool colour = true) {
  RgbdKeyframeRow r;
  r.mission = mission;
  r.robot = robot;
  r.seq = seq;
  r.t = t;
  r.pose = Pose2(1.5, -2.25, 0.75);
  r.camera_in_robot = {0.0, -0.1, 0.99, 0.12, -1.0, 0.0, 0.0, -0.03, 0.0, -0.99, -0.1, 0.31};
  r.lidar_keyframe_seq = seq + 40;
  r.width = 4;
  r.height = 3;
  r.fx = 5.1;
  r.fy = 5.2;
  r.cx = 1.5;
  r.cy = 1.25;
  r.depth_min = 0.5;
  r.depth_max = 4.5;
  for (int i = 0; i < 12; ++i)
    r.depth_mm.push_back(static_cast<uint16_t>(i == 5 ? 0 : 600 + 311 * i));
  if (colour) {
    for (int i = 0; i < 36; ++i) r.rgb.push_back(static_cast<uint8_t>(7 * i + seq));
  }
  return r;
}

inline void ExpectSameRgbdKeyframe(const RgbdKeyframeRow& actual, const RgbdKeyframeRow& expected) {
  EXPECT_EQ(actual.mission, expected.mission);
  EXPECT_EQ(actual.robot, expected.robot);
  EXPECT_EQ(actual.seq, expected.seq);
  EXPECT_EQ(actual.t, expected.t);
  ExpectSamePose(actual.pose, expected.pose);
  EXPECT_EQ(actual.camera_in_robot, expected.camera_in_robot);
  EXPECT_EQ(actual.lidar_keyframe_seq, expected.lidar_keyframe_seq);
  EXPECT_EQ(actual.width, expected.width);
  EXPECT_EQ(actual.height, expected.height);
  EXPECT_EQ(actual.fx, expected.fx);
  EXPECT_EQ(actual.fy, expected.fy);
  EXPECT_EQ(actual.cx, expected.cx);
  EXPECT_EQ(actual.cy, expected.cy);
  EXPECT_EQ(actual.depth_min, expected.depth_min);
  EXPECT_EQ(actual.depth_max, expected.depth_max);
  EXPECT_EQ(actual.depth_mm, expected.depth_mm);
  EXPECT_EQ(actual.rgb, expected.rgb);
}

inline void ExpectSameTile(const TileRow& actual, const TileRow& expected) {
  EXPECT_EQ(actual.mission, expected.mission);
  EXPECT_EQ(actual.layer, expected.layer);
  EXPECT_EQ(actual.level, expected.level);
  EXPECT_EQ(actual.tx, expected.tx);
  EXPECT_EQ(actual.ty, expected.ty);
  EXPECT_EQ(actual.version, expected.version);
  EXPECT_EQ(actual.t, expected.t);
  EXPECT_EQ(actual.resolution, expected.resolution);
  EXPECT_TRUE(actual.cells == expected.cells) << "cells of tile " << actual.tx << "," << actual.ty;
}

}  // namespace cartomatic::gcs::testing

#endif  // CARTOMATIC_GCS_SERVER_STORAGE_STORE_TEST_UTIL_H_
