// DDS topic names, in one place (issue 17 §1, docs/protocol.md "Per-robot
// data paths"). The fleet topics (RobotState, MapTile, Keyframe, ...) are one
// DDS topic each, `cartomatic/<Topic>`, keyed by robot_id: every node and the
// station read every robot's samples. The on-robot sensor topics (the
// simulator's or driver's LaserScan, TrackOdometry, BatteryState, Proximity
// and RgbdImage) are one DDS topic per robot, `cartomatic/robot_<N>/<Topic>`:
// a node's readers match only its own robot's writers, so the 40 Hz scans and
// 50 Hz odometry of the others are never sent to it (Cyclone matches writers
// to readers by topic name at discovery and sends nothing to a reader it has
// not matched; a content filter would still deliver and deserialize every
// sample before dropping it, and partitions would need a publisher per robot
// for the same effect).
//
// Pure: no DDS calls.
#ifndef CARTOMATIC_SHARED_DDS_TOPIC_NAMES_H_
#define CARTOMATIC_SHARED_DDS_TOPIC_NAMES_H_

#include <optional>
#include <string>

#include "shared/dds/topic_traits.h"
#include "shared/msgs/cartomatic.h"

namespace cartomatic::dds {

// Whether T is one DDS topic per robot (an on-robot sensor topic).
template <typename T>
inline constexpr bool kPerRobotTopic = false;
template <>
inline constexpr bool kPerRobotTopic<cartomatic_msgs_LaserScan> = true;
template <>
inline constexpr bool kPerRobotTopic<cartomatic_msgs_TrackOdometry> = true;
template <>
inline constexpr bool kPerRobotTopic<cartomatic_msgs_BatteryState> = true;
template <>
inline constexpr bool kPerRobotTopic<cartomatic_msgs_Proximity> = true;
template <>
inline constexpr bool kPerRobotTopic<cartomatic_msgs_RgbdImage> = true;

// The DDS topic name of T: TopicTraits<T>::kName for a fleet topic;
// `cartomatic/robot_<robot>/<Topic>` for a per-robot topic when `robot` is
// set, and TopicTraits<T>::kName without (a process-local test topic).
template <typename T>
std::string TopicName(std::optional<int> robot = std::nullopt) {
  const std::string base(TopicTraits<T>::kName);
  if (!kPerRobotTopic<T> || !robot) return base;
  const size_t slash = base.find('/');
  return base.substr(0, slash + 1) + "robot_" + std::to_string(*robot) + base.substr(slash);
}

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_TOPIC_NAMES_H_
