// Conversions between the DDS messages (shared/msgs) and the core types, in one
// place. To-message conversions return an owned Sample<T>; from-message
// conversions validate and return Result<...> with an error naming the topic,
// the robot and the field ("LaserScan robot 3: range[17] is NaN"), so that a
// malformed or out-of-range sample is dropped and counted (DropCounter), never
// trusted. Pure functions; safe from any thread.
#ifndef CARTOMATIC_SHARED_DDS_CONVERSIONS_H_
#define CARTOMATIC_SHARED_DDS_CONVERSIONS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "shared/core/fleet.h"
#include "shared/core/keyframe_ranges.h"
#include "shared/core/map_tiles.h"
#include "shared/core/pose2.h"
#include "shared/core/sensor_data.h"
#include "shared/core/status.h"
#include "shared/core/time.h"
#include "shared/dds/entities.h"
#include "shared/msgs/cartomatic.h"

namespace cartomatic::dds {

// What a receiver accepts.
struct MessageLimits {
  int max_robots = 0;             // Robot ids must be in [0, max_robots); 0 = any id >= 0.
  size_t max_scan_beams = 8192;   // LaserScan / Keyframe beams.
  double max_range = 1000.0;      // m, for range_max and positions' sanity.
  double max_track_speed = 5.0;   // m/s, |TrackCommand| and |TrackOdometry| speeds.
  int max_tile_level = 8;         // MapTile.level.
  double max_coordinate = 1.0e5;  // m, |x|, |y| of poses and targets.
};

// A core value and the robot it belongs to (the topic's robot_id key).
template <typename T>
struct RobotSample {
  int robot_id = 0;
  T data;
};

struct SimClockState {
  Time stamp;
  double speed_factor = 1.0;
  bool paused = false;
};

// Ultrasonic ring and bumper (Proximity).
struct ProximityReading {
  Time stamp;
  double range_min = 0.0;
  double range_max = 0.0;
  std::vector<float> sonar_ranges;  // m, in mount order.
  bool bumper_pressed = false;
};

struct TrackCommand {
  Time stamp;
  double left_speed = 0.0;  // m/s.
  double right_speed = 0.0;
};

inline constexpr size_t kMaxPathPoints = cartomatic_msgs_MAX_PATH_POINTS;
inline constexpr size_t kMaxDetailLength = cartomatic_msgs_MAX_DETAIL_LENGTH;
inline constexpr size_t kMaxStrategyLength = cartomatic_msgs_MAX_STRATEGY_LENGTH;
inline constexpr size_t kMaxSonars = cartomatic_msgs_MAX_SONARS;

struct StampedPose {
  Time stamp;
  Pose2 pose;
};

enum class TileEncoding : uint8_t {
  kRaw = cartomatic_msgs_TILE_ENCODING_RAW,
  kZlib = cartomatic_msgs_TILE_ENCODING_ZLIB,
};

// --- To messages. -----------------------------------------------------------
Sample<cartomatic_msgs_SimClock> ToMessage(const SimClockState& clock);
Sample<cartomatic_msgs_LaserScan> ToMessage(int robot_id, const LaserScan& scan);
Sample<cartomatic_msgs_TrackOdometry> ToMessage(int robot_id, const TrackOdometry& odometry);
Sample<cartomatic_msgs_BatteryState> ToMessage(int robot_id, const BatteryState& battery);
Sample<cartomatic_msgs_Proximity> ToMessage(int robot_id, const ProximityReading& proximity);
Sample<cartomatic_msgs_TrackCommand> ToMessage(int robot_id, const TrackCommand& command);
Sample<cartomatic_msgs_RobotState> ToMessage(const RobotStatus& status);
// kZlib deflates the cells, and falls back to kRaw when that is not smaller.
Sample<cartomatic_msgs_MapTile> ToMessage(int robot_id, const MapTile& tile,
                                          TileEncoding encoding = TileEncoding::kZlib);
Sample<cartomatic_msgs_Keyframe> ToMessage(int robot_id, const Keyframe& keyframe);
Sample<cartomatic_msgs_MissionCommand> ToMessage(const MissionCommand& command);
Sample<cartomatic_msgs_GroundTruthPose> ToMessage(int robot_id, const StampedPose& pose);
// At most kMaxRequestRanges ranges travel (REQUIRES: request.ranges.size() <= that).
Sample<cartomatic_msgs_KeyframeRequest> ToMessage(const KeyframeRequest& request, Time stamp);

// --- From messages: validate, then convert. --------------------------------
Result<SimClockState> FromMessage(const cartomatic_msgs_SimClock& m, const MessageLimits& limits);
Result<RobotSample<LaserScan>> FromMessage(const cartomatic_msgs_LaserScan& m,
                                           const MessageLimits& limits);
Result<RobotSample<TrackOdometry>> FromMessage(const cartomatic_msgs_TrackOdometry& m,
                                               const MessageLimits& limits);
Result<RobotSample<BatteryState>> FromMessage(const cartomatic_msgs_BatteryState& m,
                                              const MessageLimits& limits);
Result<RobotSample<ProximityReading>> FromMessage(const cartomatic_msgs_Proximity& m,
                                                  const MessageLimits& limits);
Result<RobotSample<TrackCommand>> FromMessage(const cartomatic_msgs_TrackCommand& m,
                                              const MessageLimits& limits);
Result<RobotStatus> FromMessage(const cartomatic_msgs_RobotState& m, const MessageLimits& limits);
// Inflates zlib tiles; exactly kTileCells cells of 0..100 or kUnknownCell.
Result<RobotSample<MapTile>> FromMessage(const cartomatic_msgs_MapTile& m,
                                         const MessageLimits& limits);
Result<RobotSample<Keyframe>> FromMessage(const cartomatic_msgs_Keyframe& m,
                                          const MessageLimits& limits);
Result<MissionCommand> FromMessage(const cartomatic_msgs_MissionCommand& m,
                                   const MessageLimits& limits);
Result<RobotSample<StampedPose>> FromMessage(const cartomatic_msgs_GroundTruthPose& m,
                                             const MessageLimits& limits);
// Ranges non-empty, ascending, disjoint, within 32-bit sequence numbers.
Result<KeyframeRequest> FromMessage(const cartomatic_msgs_KeyframeRequest& m,
                                    const MessageLimits& limits);

// Microseconds of the mission clock <-> Time.
inline int64_t ToMicros(Time t) { return t.time_since_epoch().count(); }
inline Time FromMicros(int64_t us) { return Time(Duration(us)); }

}  // namespace cartomatic::dds

// --- RGB-D (issue 14 §2): RgbdImage <-> RgbdFrame, declared here too so that
// DdsLoop's FromMessage lookup sees them.
#include "shared/dds/rgbd_conversions.h"  // IWYU pragma: export

#endif  // CARTOMATIC_SHARED_DDS_CONVERSIONS_H_
