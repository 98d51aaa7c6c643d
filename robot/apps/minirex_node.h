// minirex-node's wiring: one RobotNode (robot/node) on Cyclone DDS
// (docs/protocol.md). Everything runs on the caller's thread: the DDS loop is
// driven with RunOnce, so RobotNode stays single-threaded.
#ifndef CARTOMATIC_ROBOT_APPS_MINIREX_NODE_H_
#define CARTOMATIC_ROBOT_APPS_MINIREX_NODE_H_

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "robot/node/robot_node.h"
#include "shared/core/status.h"
#include "shared/dds/counters.h"
#include "shared/dds/dds_loop.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"
#include "shared/io/trajectory_file.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::apps {

struct MinirexNodeOptions {
  int robot = 0;                // This robot's id (the topics' robot_id key).
  Pose2 start;                  // Known start pose in the mission frame.
  node::RobotNodeOptions node;  // SLAM, exploration, planning, control.
  uint32_t domain = 0;          // DDS domain id.
  int max_robots = 16;          // Samples of robot ids outside 0..max_robots-1 are dropped.
  std::string out_dir;          // If set: map, trajectory and stats written here at exit.
  double state_period = 0.2;    // RobotState every this many simulated seconds.
};

class MinirexNode {
 public:
  static Result<std::unique_ptr<MinirexNode>> Create(const MinirexNodeOptions& options);
  MinirexNode(const MinirexNode&) = delete;
  MinirexNode& operator=(const MinirexNode&) = delete;
  ~MinirexNode();

  // Runs until `shutdown` is requested. Then disposes the robot's state (the
  // others drop it from their ranks at once) and writes the out_dir files.
  Status Run(const process::ShutdownSignal& shutdown);

 private:
  explicit MinirexNode(const MinirexNodeOptions& options);
  Status Subscribe();
  void OnClock(Time stamp);
  void PublishState(Time now);
  Status WriteOutputs() const;

  MinirexNodeOptions options_;
  node::RobotNode node_;
  dds::DropCounter drops_;
  dds::BytesCounter bytes_;
  std::optional<dds::Participant> participant_;

  std::optional<dds::Topic<cartomatic_msgs_SimClock>> clock_topic_;
  std::optional<dds::Topic<cartomatic_msgs_LaserScan>> scan_topic_;
  std::optional<dds::Topic<cartomatic_msgs_BatteryState>> battery_topic_;
  std::optional<dds::Topic<cartomatic_msgs_TrackOdometry>> odometry_topic_;
  std::optional<dds::Topic<cartomatic_msgs_Proximity>> proximity_topic_;
  std::optional<dds::Topic<cartomatic_msgs_TrackCommand>> command_topic_;
  std::optional<dds::Topic<cartomatic_msgs_RobotState>> state_topic_;
  std::optional<dds::Topic<cartomatic_msgs_MapTile>> tile_topic_;
  std::optional<dds::Topic<cartomatic_msgs_Keyframe>> keyframe_topic_;
  std::optional<dds::Topic<cartomatic_msgs_MissionCommand>> mission_topic_;

  std::optional<dds::Reader<cartomatic_msgs_SimClock>> clock_reader_;
  std::optional<dds::Reader<cartomatic_msgs_LaserScan>> scan_reader_;
  std::optional<dds::Reader<cartomatic_msgs_BatteryState>> battery_reader_;
  std::optional<dds::Reader<cartomatic_msgs_TrackOdometry>> odometry_reader_;
  std::optional<dds::Reader<cartomatic_msgs_Proximity>> proximity_reader_;
  std::optional<dds::Reader<cartomatic_msgs_RobotState>> state_reader_;
  std::optional<dds::Reader<cartomatic_msgs_MapTile>> tile_reader_;
  std::optional<dds::Reader<cartomatic_msgs_MissionCommand>> mission_reader_;
  std::optional<dds::Writer<cartomatic_msgs_TrackCommand>> command_writer_;
  std::optional<dds::Writer<cartomatic_msgs_RobotState>> state_writer_;
  std::optional<dds::Writer<cartomatic_msgs_MapTile>> tile_writer_;
  std::optional<dds::Writer<cartomatic_msgs_Keyframe>> keyframe_writer_;
  std::unique_ptr<dds::DdsLoop> loop_;

  std::optional<Time> last_clock_;
  Time last_state_{};
  std::vector<io::TrajectoryPose> trajectory_;
  int64_t scans_ = 0;
  int64_t clock_regressions_ = 0;
  int64_t write_errors_ = 0;
  uint32_t last_mission_id_ = 0;
  double wall_seconds_ = 0.0;
};

}  // namespace cartomatic::apps

#endif  // CARTOMATIC_ROBOT_APPS_MINIREX_NODE_H_
