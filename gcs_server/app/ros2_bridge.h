// cartomatic-ros2-bridge (issue 19 §3, docs/protocol.md "ROS 2 bridge",
// docs/operations.md "ROS 2"): the fleet's data as ROS 2 topics on a DDS
// domain of the user's choice, exactly as rmw_cyclonedds puts them on the
// wire, so that rviz2 and `ros2 topic echo` see the fleet with no ROS 2 code
// of ours:
//   rt/robotN/scan       sensor_msgs/LaserScan     from cartomatic/LaserScan
//   rt/robotN/pose       geometry_msgs/PoseStamped from cartomatic/RobotState
//   rt/map               nav_msgs/OccupancyGrid    the robots' tiles merged,
//                                                  transient-local, <= 1 per map_period
//   rt/robotN/goal_pose  geometry_msgs/PoseStamped -> cartomatic/GoalCommand
//   rt/tf                tf2_msgs/TFMessage        map -> robotN/base_link, with each pose
//   rt/tf_static         tf2_msgs/TFMessage        robotN/base_link -> robotN/laser
//                                                  (laser_in_robot), transient-local
//   rt/clock             rosgraph_msgs/Clock       the mission clock: cartomatic/SimClock
//                                                  (the simulator), else the newest
//                                                  RobotState stamp (real robots);
//                                                  written when it advances
// Robots appear on the ROS side with their first sample. Types and encoding:
// ros2_messages.h and shared/msgs/ros2_msgs.idl.
//
// It sits with the ground station (gcs_server/app), not on the robots: like the
// station it observes the whole fleet and commands robots, it runs where the
// operators' network is, and it keeps the robots' own domain (and their CPU)
// out of the ROS side's reach; it includes nothing from the station, only the
// shared DDS layer.
//
// Threading: one thread. Run()/RunOnce() take the fleet's samples, write the
// ROS topics and forward goals on the caller's thread.
#ifndef CARTOMATIC_GCS_SERVER_APP_ROS2_BRIDGE_H_
#define CARTOMATIC_GCS_SERVER_APP_ROS2_BRIDGE_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gcs_server/app/ros2_messages.h"
#include "shared/core/status.h"
#include "shared/dds/counters.h"
#include "shared/dds/dds_loop.h"
#include "shared/dds/endpoints.h"
#include "shared/dds/participant.h"

namespace cartomatic::gcs {

struct Ros2BridgeOptions {
  uint32_t fleet_domain = 0;  // The robots' DDS domain.
  uint32_t ros_domain = 0;    // ROS_DOMAIN_ID of the ROS 2 side (may equal fleet_domain).
  dds::ParticipantOptions fleet_participant = {};
  // The ROS side: Cyclone's defaults (or $CYCLONEDDS_URI), i.e. the real network.
  dds::ParticipantOptions ros_participant = {
      .config_file = {}, .use_cyclonedds_uri = true, .loopback = false};
  int max_robots = 0;  // Robot ids accepted: [0, max_robots); 0 = any id >= 0.
  // Issue 17 §1: each robot's scans are a DDS topic of their own
  // (shared/dds/topic_names.h), so the bridge reads robots [0, N) where N is
  // max_robots, or this bound when max_robots is 0.
  int scan_robots_if_unbounded = 32;
  std::chrono::milliseconds map_period{1000};  // At most one rt/map per period (wall).
  std::string map_frame = "map";
  RosScanOptions scan = {};
  Pose2 laser_in_robot;  // The LIDAR mount (the robots' default: at the centre).
};

// What went through, per ROS topic ("rt/robot1/scan": samples, XCDR1 bytes
// with the encapsulation header, as serialised).
struct Ros2BridgeStats {
  std::map<std::string, dds::BytesCounter::Entry, std::less<>> topics;
  uint64_t goals_forwarded = 0;
  uint64_t goals_rejected = 0;
  std::string last_goal_error;  // Why the last goal was rejected.
  uint64_t fleet_drops = 0;     // Malformed fleet samples dropped.
  int robots = 0;               // Robots seen.
};

class Ros2Bridge {
 public:
  static Result<std::unique_ptr<Ros2Bridge>> Create(const Ros2BridgeOptions& options);
  ~Ros2Bridge();
  Ros2Bridge(const Ros2Bridge&) = delete;
  Ros2Bridge& operator=(const Ros2Bridge&) = delete;

  // One round: waits up to `timeout` for fleet samples, republishes them, takes
  // the goals, and writes rt/map when it changed and map_period has passed.
  Status RunOnce(std::chrono::milliseconds timeout);
  // RunOnce until stop() is true; the first error ends it.
  Status Run(const std::function<bool()>& stop);

  Ros2BridgeStats stats() const;

 private:
  struct RobotLink;
  using FleetEndpoints = dds::Endpoints<
      dds::Reads<cartomatic_msgs_RobotState, cartomatic_msgs_MapTile, cartomatic_msgs_SimClock>,
      dds::Writes<cartomatic_msgs_GoalCommand>>;
  // One per robot: the scans are a per-robot topic.
  using ScanEndpoints = dds::Endpoints<dds::Reads<cartomatic_msgs_LaserScan>, dds::Writes<>>;

  explicit Ros2Bridge(const Ros2BridgeOptions& options);
  Result<RobotLink*> Link(int robot_id);
  Status PublishScan(const dds::RobotSample<LaserScan>& scan);
  Status PublishPose(const RobotStatus& status);
  Status OnTile(const dds::RobotSample<MapTile>& tile);
  Status TakeGoals(RobotLink* link);
  Status PublishMap();
  Status PublishStaticTf();
  // rt/clock at `t` if it is later than the last one written; a RobotState's
  // stamp counts only while no simulator clock was seen.
  Status PublishClock(Time t, bool from_simulator);

  Ros2BridgeOptions options_;
  std::optional<dds::Participant> fleet_;
  std::optional<dds::Participant> ros_;
  std::unique_ptr<FleetEndpoints> endpoints_;
  std::vector<std::unique_ptr<ScanEndpoints>> scan_endpoints_;
  dds::DropCounter drops_;
  std::unique_ptr<dds::DdsLoop> loop_;
  std::map<int, std::unique_ptr<RobotLink>> robots_;
  dds_entity_t map_topic_ = 0;
  dds_entity_t map_writer_ = 0;
  dds_entity_t tf_writer_ = 0;
  dds_entity_t tf_static_writer_ = 0;
  dds_entity_t clock_writer_ = 0;
  std::optional<Time> last_clock_;
  bool simulator_clock_ = false;  // A SimClock sample arrived.
  MapMosaic mosaic_;
  bool map_dirty_ = false;
  std::chrono::steady_clock::time_point last_map_{};
  dds::BytesCounter bytes_;
  uint64_t goals_forwarded_ = 0;
  uint64_t goals_rejected_ = 0;
  std::string last_goal_error_;
  Status handler_error_;  // First error of a handler, returned by RunOnce.
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_ROS2_BRIDGE_H_
