// Writes the binary seeds of the fuzz targets, so they start past the first
// checks: corpus/dds_conversions, one valid XCDR1 sample per topic (the
// selector byte, then what dds_stream_write makes of the C struct), and
// corpus/keyframe_journal, journal records (EncodeJournalPayload). Run by hand:
//   build/bin/fuzz_seed_writer tests/fuzz/corpus
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/io/keyframe_journal.h"
#include "shared/msgs/cartomatic.h"

namespace {

std::string g_dir;

template <typename Msg>
void Write(int selector, const char* name, const dds_topic_descriptor_t& desc, const Msg& m) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, /*xcdr_version=*/1);
  dds_stream_write(&os, reinterpret_cast<const char*>(&m), desc.m_ops);
  std::ofstream out(g_dir + "/" + name, std::ios::binary);
  out.put(static_cast<char>(selector));
  out.write(reinterpret_cast<const char*>(os.m_buffer), os.m_index);
  dds_ostream_fini(&os);
}

template <typename T>
T Zero() {
  T m;
  std::memset(&m, 0, sizeof(m));
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_ROOT\n", argv[0]);
    return 2;
  }
  const std::string root = argv[1];
  {
    cartomatic::Keyframe keyframe;
    keyframe.seq = 7;
    keyframe.stamp = cartomatic::Time(cartomatic::Duration(1'500'000));
    keyframe.pose = cartomatic::Pose2(1.0, -2.0, 0.5);
    keyframe.sensor_in_robot = cartomatic::Pose2(0.145, 0.0, 0.0);
    keyframe.scan.angle_min = -1.5;
    keyframe.scan.angle_increment = 0.25;
    keyframe.scan.range_min = 0.1;
    keyframe.scan.range_max = 30.0;
    keyframe.scan.ranges = {1.0f, 2.5f, 30.0f, 4.25f, 0.5f};
    std::ofstream(root + "/keyframe_journal/five_beams", std::ios::binary)
        << cartomatic::io::EncodeJournalPayload(keyframe);
    keyframe.scan.ranges.clear();
    std::ofstream(root + "/keyframe_journal/no_beams", std::ios::binary)
        << cartomatic::io::EncodeJournalPayload(keyframe);
  }
  g_dir = root + "/dds_conversions";
  std::vector<float> ranges(16, 2.0f);
  std::vector<uint16_t> ranges_mm(16, 2000);
  std::vector<uint8_t> cells(4096, 50);
  std::vector<uint8_t> depth(4 * 3 * 2, 0x10);
  std::vector<uint8_t> rgb(4 * 3 * 3, 0x80);

  auto clock = Zero<cartomatic_msgs_SimClock>();
  clock.stamp = 1'000'000;
  clock.speed_factor = 1.0;
  Write(0, "sim_clock", cartomatic_msgs_SimClock_desc, clock);

  auto scan = Zero<cartomatic_msgs_LaserScan>();
  scan.robot_id = 1;
  scan.stamp = 1'000'000;
  scan.angle_min = -1.5;
  scan.angle_increment = 0.2;
  scan.range_min = 0.1f;
  scan.range_max = 30.0f;
  scan.ranges = {16, 16, ranges.data(), false};
  Write(1, "laser_scan", cartomatic_msgs_LaserScan_desc, scan);

  auto odometry = Zero<cartomatic_msgs_TrackOdometry>();
  odometry.robot_id = 1;
  odometry.stamp = 1'000'000;
  odometry.left_ticks = 100;
  odometry.right_ticks = 120;
  odometry.left_speed = 0.2;
  odometry.right_speed = 0.25;
  Write(2, "track_odometry", cartomatic_msgs_TrackOdometry_desc, odometry);

  auto battery = Zero<cartomatic_msgs_BatteryState>();
  battery.robot_id = 1;
  battery.stamp = 1'000'000;
  battery.voltage = 12.0f;
  battery.state_of_charge = 0.8f;
  battery.current = 1.0f;
  Write(3, "battery", cartomatic_msgs_BatteryState_desc, battery);

  auto proximity = Zero<cartomatic_msgs_Proximity>();
  proximity.robot_id = 1;
  proximity.stamp = 1'000'000;
  proximity.range_min = 0.05f;
  proximity.range_max = 3.0f;
  proximity.sonar_ranges = {8, 8, ranges.data(), false};
  Write(4, "proximity", cartomatic_msgs_Proximity_desc, proximity);

  auto command = Zero<cartomatic_msgs_TrackCommand>();
  command.robot_id = 1;
  command.stamp = 1'000'000;
  command.left_speed = 0.3f;
  command.right_speed = 0.3f;
  Write(5, "track_command", cartomatic_msgs_TrackCommand_desc, command);

  auto state = Zero<cartomatic_msgs_RobotState>();
  state.robot_id = 1;
  state.stamp = 1'000'000;
  state.x = 1.0;
  state.battery_soc = 0.8f;
  state.mode = cartomatic_msgs_ROBOT_MODE_EXPLORING;
  std::vector<cartomatic_msgs_Point2f> path = {{1.0f, 1.0f}, {2.0f, 1.5f}};
  state.path = {2, 2, path.data(), false};
  std::strcpy(state.detail, "exploring");
  Write(6, "robot_state", cartomatic_msgs_RobotState_desc, state);

  auto tile = Zero<cartomatic_msgs_MapTile>();
  tile.robot_id = 1;
  tile.version = 3;
  tile.resolution = 0.05f;
  tile.encoding = cartomatic_msgs_TILE_ENCODING_RAW;
  tile.data = {4096, 4096, cells.data(), false};
  Write(7, "map_tile", cartomatic_msgs_MapTile_desc, tile);

  auto keyframe = Zero<cartomatic_msgs_Keyframe>();
  keyframe.robot_id = 1;
  keyframe.seq = 4;
  keyframe.stamp = 1'000'000;
  keyframe.angle_min = -1.5;
  keyframe.angle_increment = 0.2;
  keyframe.range_min = 0.1f;
  keyframe.range_max = 30.0f;
  keyframe.ranges_mm = {16, 16, ranges_mm.data(), false};
  Write(8, "keyframe", cartomatic_msgs_Keyframe_desc, keyframe);

  auto mission = Zero<cartomatic_msgs_MissionCommand>();
  mission.mission_id = 1;
  mission.command = cartomatic_msgs_MISSION_START;
  mission.robot_id = cartomatic_msgs_ALL_ROBOTS;
  mission.time_limit_s = 600.0f;
  std::strcpy(mission.strategy, "minpos");
  mission.stamp = 1'000'000;
  Write(9, "mission_command", cartomatic_msgs_MissionCommand_desc, mission);

  auto truth = Zero<cartomatic_msgs_GroundTruthPose>();
  truth.robot_id = 1;
  truth.stamp = 1'000'000;
  truth.x = 1.0;
  Write(10, "ground_truth", cartomatic_msgs_GroundTruthPose_desc, truth);

  auto request = Zero<cartomatic_msgs_KeyframeRequest>();
  request.robot_id = 1;
  std::vector<cartomatic_msgs_SeqRange> seq_ranges = {{0, 3}, {5, 2}};
  request.ranges = {2, 2, seq_ranges.data(), false};
  Write(11, "keyframe_request", cartomatic_msgs_KeyframeRequest_desc, request);

  auto image = Zero<cartomatic_msgs_RgbdImage>();
  image.robot_id = 1;
  image.stamp = 1'000'000;
  image.width = 4;
  image.height = 3;
  image.fx = image.fy = 3.0;
  image.cx = 2.0;
  image.cy = 1.5;
  image.depth_min = 0.3f;
  image.depth_max = 6.0f;
  image.depth = {24, 24, depth.data(), false};
  image.colour_encoding = 1;
  image.rgb = {36, 36, rgb.data(), false};
  Write(12, "rgbd_image", cartomatic_msgs_RgbdImage_desc, image);

  auto rgbd = Zero<cartomatic_msgs_RgbdKeyframe>();
  rgbd.robot_id = 1;
  rgbd.seq = 2;
  rgbd.stamp = 1'000'000;
  const double extrinsic[12] = {0, 0, 1, 0.1, -1, 0, 0, 0, 0, -1, 0, 0.3};
  std::memcpy(rgbd.camera_in_robot, extrinsic, sizeof(extrinsic));
  rgbd.width = 4;
  rgbd.height = 3;
  rgbd.fx = rgbd.fy = 3.0;
  rgbd.cx = 2.0;
  rgbd.cy = 1.5;
  rgbd.depth_min = 0.3f;
  rgbd.depth_max = 6.0f;
  rgbd.depth_encoding = cartomatic_msgs_RGBD_ENCODING_RAW;
  rgbd.colour_encoding = cartomatic_msgs_RGBD_ENCODING_RAW;
  rgbd.depth = {24, 24, depth.data(), false};
  rgbd.colour = {36, 36, rgb.data(), false};
  Write(13, "rgbd_keyframe", cartomatic_msgs_RgbdKeyframe_desc, rgbd);
  std::printf("fuzz_seed_writer: 14 DDS and 2 journal seeds under %s\n", root.c_str());
  return 0;
}
