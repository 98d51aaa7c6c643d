// The fleet's data as ROS 2 messages (issue 19 §3, docs/protocol.md "ROS 2
// bridge"): conversions between the core types of the fleet's DDS topics and
// the idlc types of shared/msgs/ros2_msgs.idl, the merge of the robots' map
// tiles into one nav_msgs/OccupancyGrid, and the validation of a goal pose.
// Pure functions over values (no DDS entities); the bridge that wires them to
// DDS is ros2_bridge.h.
//
// Message definitions followed: ros2/common_interfaces at
// e1887cca9ef2346ce8c7226e1e3856cecbb33114 and ros2/rcl_interfaces
// (builtin_interfaces) at 7f745935bc1588c81cb71bfa9da0deb05da26f5f. Frames:
// REP 105 names ("map"), one TF prefix per robot ("robot3/laser").
#ifndef CARTOMATIC_GCS_SERVER_APP_ROS2_MESSAGES_H_
#define CARTOMATIC_GCS_SERVER_APP_ROS2_MESSAGES_H_

#include <dds/dds.h>

#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <tuple>
#include <utility>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/map_tiles.h"
#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/msgs/ros2_msgs.h"

namespace cartomatic::gcs {

using RosTime = builtin_interfaces_msg_dds__Time_;
using RosLaserScan = sensor_msgs_msg_dds__LaserScan_;
using RosPoseStamped = geometry_msgs_msg_dds__PoseStamped_;
using RosOccupancyGrid = nav_msgs_msg_dds__OccupancyGrid_;
using RosTfMessage = tf2_msgs_msg_dds__TFMessage_;
using RosClock = rosgraph_msgs_msg_dds__Clock_;

// The idlc descriptor of a ROS type (its DDS type name is m_typename).
template <typename T>
const dds_topic_descriptor_t* RosDescriptor();
template <>
inline const dds_topic_descriptor_t* RosDescriptor<RosLaserScan>() {
  return &sensor_msgs_msg_dds__LaserScan__desc;
}
template <>
inline const dds_topic_descriptor_t* RosDescriptor<RosPoseStamped>() {
  return &geometry_msgs_msg_dds__PoseStamped__desc;
}
template <>
inline const dds_topic_descriptor_t* RosDescriptor<RosOccupancyGrid>() {
  return &nav_msgs_msg_dds__OccupancyGrid__desc;
}

template <>
inline const dds_topic_descriptor_t* RosDescriptor<RosTfMessage>() {
  return &tf2_msgs_msg_dds__TFMessage__desc;
}
template <>
inline const dds_topic_descriptor_t* RosDescriptor<RosClock>() {
  return &rosgraph_msgs_msg_dds__Clock__desc;
}

// An owned ROS message whose strings and sequences (dds_alloc'ed) it frees.
// Move-only.
template <typename T>
class RosSample {
 public:
  RosSample() = default;
  RosSample(RosSample&& o) noexcept : value_(std::exchange(o.value_, T{})) {}
  RosSample& operator=(RosSample&& o) noexcept {
    if (this != &o) {
      Free();
      value_ = std::exchange(o.value_, T{});
    }
    return *this;
  }
  RosSample(const RosSample&) = delete;
  RosSample& operator=(const RosSample&) = delete;
  ~RosSample() { Free(); }

  T& get() { return value_; }
  const T& get() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }

 private:
  void Free() {
    dds_sample_free(&value_, RosDescriptor<T>(), DDS_FREE_CONTENTS);
    value_ = T{};
  }
  T value_{};
};

// Mission time (us) as builtin_interfaces/Time: nanosec in [0, 1e9) also for
// negative times (-1.7 s = {-2, 3e8}), seconds saturated to int32.
RosTime ToRosTime(Time t);
Time FromRosTime(const RosTime& t);
// rosgraph_msgs/Clock of mission time `t` (no strings: a plain value).
RosClock ToRosClock(Time t);

// "rt/robot<id>/<leaf>": a ROS 2 topic name on DDS (rmw's "rt/" prefix).
std::string RosRobotTopic(int robot_id, std::string_view leaf);
// "robot<id>/<frame>": the robot's TF frame.
std::string RosRobotFrame(int robot_id, std::string_view frame);

struct RosScanOptions {
  double scan_period = 0.025;  // scan_time (s): the UTM-30LX's 40 Hz.
};

// sensor_msgs/LaserScan in `frame_id`: angle_max = angle_min + (n - 1) *
// increment; time_increment 0 (the beams are taken as simultaneous, as the
// simulator's are); ranges and intensities as they are (a range at or beyond
// range_max is "no return" in both conventions).
RosSample<RosLaserScan> ToRosScan(const LaserScan& scan, std::string_view frame_id,
                                  const RosScanOptions& options = {});

// geometry_msgs/PoseStamped of the robot's estimated pose in `frame_id`
// (z = 0, a yaw-only quaternion).
RosSample<RosPoseStamped> ToRosPose(const RobotStatus& status, std::string_view frame_id);

// One planar transform of the TF tree: `child` in `parent` at `stamp`.
struct RosTransform {
  Time stamp;
  std::string parent;
  std::string child;
  Pose2 pose;
};
// tf2_msgs/TFMessage of `transforms` (z = 0, yaw-only rotations).
RosSample<RosTfMessage> ToRosTf(const std::vector<RosTransform>& transforms);

// A goal pose from the ROS side: finite, in `expected_frame` ("map"; an empty
// frame_id is taken as it), |x|, |y| <= max_coordinate, a unit-length (to 1e-3)
// quaternion whose yaw is kept (roll and pitch must be ~0: the robots drive on
// the floor).
struct RosGoal {
  Time stamp;
  Pose2 pose;
};
Result<RosGoal> FromRosGoal(const RosPoseStamped& msg, std::string_view expected_frame,
                            double max_coordinate = 1.0e5);

// The robots' level-0 tiles merged into one grid. A cell is unknown until a
// robot has observed it; where several robots did, the highest occupancy wins
// (an obstacle any robot sees stays in the map). Tiles at other levels and
// older versions of a tile are ignored. Not thread-safe.
class MapMosaic {
 public:
  // Keeps the tile if it is newer than the robot's version of it; returns
  // whether anything changed. A level-0 tile whose resolution differs from the
  // first one's is an InvalidArgument error (one grid has one resolution).
  Result<bool> Update(int robot_id, const MapTile& tile);
  bool empty() const { return tiles_.empty(); }
  size_t num_tiles() const { return tiles_.size(); }

  // nav_msgs/OccupancyGrid over the bounding box of the tiles (origin at the
  // lowest tile's corner, identity orientation), cells 0..100 or -1.
  // REQUIRES: !empty().
  RosSample<RosOccupancyGrid> ToRosGrid(Time stamp, std::string_view frame_id) const;

 private:
  struct Key {
    int tx;
    int ty;
    int robot;
    bool operator<(const Key& o) const {
      return std::tie(tx, ty, robot) < std::tie(o.tx, o.ty, o.robot);
    }
  };
  std::map<Key, MapTile> tiles_;
  double resolution_ = 0.0;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_APP_ROS2_MESSAGES_H_
