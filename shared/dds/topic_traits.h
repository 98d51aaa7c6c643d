// Compile-time facts about each topic type generated from shared/msgs: its DDS
// name, type descriptor, QoS profile, robot key, and an estimate of its
// serialized size (for BytesCounter). One specialisation per topic.
#ifndef CARTOMATIC_SHARED_DDS_TOPIC_TRAITS_H_
#define CARTOMATIC_SHARED_DDS_TOPIC_TRAITS_H_

#include <cstddef>
#include <cstring>
#include <optional>
#include <string_view>

#include "shared/dds/qos.h"
#include "shared/msgs/cartomatic.h"

namespace cartomatic::dds {

// Size of a CDR stream (XCDR1, the encoding of final types), built field by
// field with CDR alignment. Starts after the 4-byte encapsulation header.
class CdrSize {
 public:
  CdrSize& Add(size_t size, size_t align) {
    offset_ = (offset_ + align - 1) / align * align + size;
    return *this;
  }
  CdrSize& Fixed(size_t n, size_t size) {  // n consecutive primitives.
    for (size_t i = 0; i < n; ++i) Add(size, size);
    return *this;
  }
  CdrSize& Sequence(size_t n, size_t element_size, size_t element_align) {
    Add(4, 4);
    if (n > 0) Add(element_size, element_align).Add((n - 1) * element_size, 1);
    return *this;
  }
  CdrSize& String(const char* s) {
    Add(4, 4);
    return Add(std::strlen(s) + 1, 1);
  }
  size_t bytes() const { return 4 + offset_; }

 private:
  size_t offset_ = 0;
};

template <typename T>
struct TopicTraits;  // Specialised below for each topic type.

template <>
struct TopicTraits<cartomatic_msgs_SimClock> {
  static constexpr std::string_view kName = "cartomatic/SimClock";
  static constexpr QosProfile kProfile = QosProfile::kSimClock;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_SimClock_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_SimClock&) { return std::nullopt; }
  static size_t WireSize(const cartomatic_msgs_SimClock&) {
    return CdrSize().Fixed(2, 8).Add(1, 1).bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_LaserScan> {
  static constexpr std::string_view kName = "cartomatic/LaserScan";
  static constexpr QosProfile kProfile = QosProfile::kSensor;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_LaserScan_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_LaserScan& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_LaserScan& m) {
    return CdrSize()
        .Add(4, 4)
        .Fixed(3, 8)
        .Fixed(2, 4)
        .Sequence(m.ranges._length, 4, 4)
        .Sequence(m.intensities._length, 4, 4)
        .bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_TrackOdometry> {
  static constexpr std::string_view kName = "cartomatic/TrackOdometry";
  static constexpr QosProfile kProfile = QosProfile::kSensor;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_TrackOdometry_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_TrackOdometry& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_TrackOdometry&) {
    return CdrSize().Add(4, 4).Fixed(5, 8).bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_BatteryState> {
  static constexpr std::string_view kName = "cartomatic/BatteryState";
  static constexpr QosProfile kProfile = QosProfile::kSensor;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_BatteryState_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_BatteryState& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_BatteryState&) {
    return CdrSize().Add(4, 4).Add(8, 8).Fixed(3, 4).bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_Proximity> {
  static constexpr std::string_view kName = "cartomatic/Proximity";
  static constexpr QosProfile kProfile = QosProfile::kSensor;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_Proximity_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_Proximity& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_Proximity& m) {
    return CdrSize()
        .Add(4, 4)
        .Add(8, 8)
        .Fixed(2, 4)
        .Sequence(m.sonar_ranges._length, 4, 4)
        .Add(1, 1)
        .bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_TrackCommand> {
  static constexpr std::string_view kName = "cartomatic/TrackCommand";
  static constexpr QosProfile kProfile = QosProfile::kCommand;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_TrackCommand_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_TrackCommand& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_TrackCommand&) {
    return CdrSize().Add(4, 4).Add(8, 8).Fixed(2, 4).bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_RobotState> {
  static constexpr std::string_view kName = "cartomatic/RobotState";
  static constexpr QosProfile kProfile = QosProfile::kState;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_RobotState_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_RobotState& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_RobotState& m) {
    return CdrSize()
        .Add(4, 4)
        .Fixed(4, 8)
        .Fixed(3, 4)
        .Fixed(2, 1)
        .Fixed(2, 4)
        .Sequence(m.path._length, 8, 4)
        .Fixed(3, 4)
        .String(m.detail)
        .Add(4, 4)
        .Add(1, 1)
        .Add(4, 4)
        .Add(1, 1)  // calibration (issue 14 §3).
        .Add(4, 4)  // calibration_residual.
        .bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_MapTile> {
  static constexpr std::string_view kName = "cartomatic/MapTile";
  static constexpr QosProfile kProfile = QosProfile::kMapTile;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_MapTile_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_MapTile& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_MapTile& m) {
    return CdrSize()
        .Add(4, 4)
        .Add(1, 1)
        .Fixed(2, 4)
        .Add(8, 8)
        .Add(4, 4)
        .Add(1, 1)
        .Sequence(m.data._length, 1, 1)
        .Add(8, 8)  // stamp (issue 17 §3).
        .bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_Keyframe> {
  static constexpr std::string_view kName = "cartomatic/Keyframe";
  static constexpr QosProfile kProfile = QosProfile::kKeyframe;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_Keyframe_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_Keyframe& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_Keyframe& m) {
    return CdrSize()
        .Fixed(2, 4)
        .Fixed(6, 8)
        .Fixed(2, 4)
        .Sequence(m.ranges_mm._length, 2, 2)
        .Sequence(m.intensities._length, 1, 1)
        .bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_KeyframeRequest> {
  static constexpr std::string_view kName = "cartomatic/KeyframeRequest";
  static constexpr QosProfile kProfile = QosProfile::kRequest;
  static const dds_topic_descriptor_t* Descriptor() {
    return &cartomatic_msgs_KeyframeRequest_desc;
  }
  static std::optional<int> RobotId(const cartomatic_msgs_KeyframeRequest& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_KeyframeRequest& m) {
    return CdrSize().Add(4, 4).Add(8, 8).Sequence(m.ranges._length, 8, 4).bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_MissionCommand> {
  static constexpr std::string_view kName = "cartomatic/MissionCommand";
  static constexpr QosProfile kProfile = QosProfile::kMission;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_MissionCommand_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_MissionCommand&) { return std::nullopt; }
  static size_t WireSize(const cartomatic_msgs_MissionCommand& m) {
    return CdrSize().Add(4, 4).Add(1, 1).Fixed(2, 4).String(m.strategy).Add(8, 8).bytes();
  }
};

template <>
struct TopicTraits<cartomatic_msgs_GroundTruthPose> {
  static constexpr std::string_view kName = "cartomatic/GroundTruthPose";
  static constexpr QosProfile kProfile = QosProfile::kGroundTruth;
  static const dds_topic_descriptor_t* Descriptor() {
    return &cartomatic_msgs_GroundTruthPose_desc;
  }
  static std::optional<int> RobotId(const cartomatic_msgs_GroundTruthPose& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_GroundTruthPose&) {
    return CdrSize().Add(4, 4).Fixed(4, 8).bytes();
  }
};

// --- RGB-D (issue 14 §2). ---------------------------------------------------
template <>
struct TopicTraits<cartomatic_msgs_RgbdImage> {
  static constexpr std::string_view kName = "cartomatic/RgbdImage";
  static constexpr QosProfile kProfile = QosProfile::kSensor;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_RgbdImage_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_RgbdImage& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_RgbdImage& m) {
    return CdrSize()
        .Add(4, 4)
        .Add(8, 8)
        .Fixed(2, 2)
        .Fixed(4, 8)
        .Fixed(2, 4)
        .Add(1, 1)
        .Sequence(m.depth._length, 1, 1)
        .Add(1, 1)
        .Sequence(m.rgb._length, 1, 1)
        .bytes();
  }
};

// --- RGB-D keyframes (issue 14 §4). ---
template <>
struct TopicTraits<cartomatic_msgs_RgbdKeyframe> {
  static constexpr std::string_view kName = "cartomatic/RgbdKeyframe";
  static constexpr QosProfile kProfile = QosProfile::kKeyframe;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_RgbdKeyframe_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_RgbdKeyframe& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_RgbdKeyframe& m) {
    return CdrSize()
        .Fixed(2, 4)
        .Add(8, 8)
        .Fixed(15, 8)
        .Add(4, 4)
        .Fixed(2, 2)
        .Fixed(4, 8)
        .Fixed(2, 4)
        .Fixed(2, 1)
        .Sequence(m.depth._length, 1, 1)
        .Sequence(m.colour._length, 1, 1)
        .bytes();
  }
};

// --- Objects (issue 16 §4). ---
template <>
struct TopicTraits<cartomatic_msgs_ObjectDetection> {
  static constexpr std::string_view kName = "cartomatic/ObjectDetection";
  static constexpr QosProfile kProfile = QosProfile::kKeyframe;
  static const dds_topic_descriptor_t* Descriptor() {
    return &cartomatic_msgs_ObjectDetection_desc;
  }
  static std::optional<int> RobotId(const cartomatic_msgs_ObjectDetection& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_ObjectDetection& m) {
    return CdrSize()
        .Fixed(2, 4)
        .Add(8, 8)
        .Fixed(3, 8)
        .Add(4, 4)
        .Fixed(7, 4)
        .Sequence(m.class_probabilities._length, 4, 4)
        .Fixed(2, 4)
        .Fixed(4, 1)
        .Fixed(2, 2)
        .Add(1, 1)
        .Sequence(m.crop._length, 1, 1)
        .Add(1, 1)  // top_hidden (objects12).
        .bytes();
  }
};

// --- ROS 2 bridge (issue 19 §3). ---
template <>
struct TopicTraits<cartomatic_msgs_GoalCommand> {
  static constexpr std::string_view kName = "cartomatic/GoalCommand";
  static constexpr QosProfile kProfile = QosProfile::kRequest;
  static const dds_topic_descriptor_t* Descriptor() { return &cartomatic_msgs_GoalCommand_desc; }
  static std::optional<int> RobotId(const cartomatic_msgs_GoalCommand& m) { return m.robot_id; }
  static size_t WireSize(const cartomatic_msgs_GoalCommand&) {
    return CdrSize().Add(4, 4).Add(8, 8).Fixed(3, 8).bytes();
  }
};

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_TOPIC_TRAITS_H_
