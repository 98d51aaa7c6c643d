// Which RGB-D frames a robot sends to the station, and how small (issue 14
// §4): the Kinect runs at 30 Hz, the station's 3D map needs a frame per bit of
// new view. A frame becomes a keyframe when the robot has moved min_translation
// or turned min_rotation since the last one (the keyframe rule of the LIDAR
// keyframes, and of RGB-D SLAM systems such as Endres et al., "3-D Mapping
// With an RGB-D Camera", IEEE T-RO 2014), at most once per min_period, and
// not while the robot turns faster than max_turn_rate (a 30 Hz frame's pose is
// then least certain) — unless the view turned by fast_turn_rotation since the
// last keyframe: a robot turning in place faster than that would otherwise
// sweep whole walls past the camera with no keyframe (rgbd4 measured 9 % of
// the hospital's wall passed in view but in no keyframe). The simulated
// camera has no motion blur and the frame's pose is interpolated to its
// stamp, so such a frame costs only the pose's turn-rate uncertainty; the
// rate cap (min_period) holds for it too, so the bandwidth's peak does not
// change (docs/protocol.md "RgbdKeyframe"). Its pose is the SLAM pose interpolated to the frame's
// stamp between the two scan poses that bracket it (scans at 40 Hz, frames at
// 30 Hz: a frame waits for the next scan), so the pose error is SLAM's, not a
// frame-to-scan delay's (0.5 m/s x 25 ms = 12 mm otherwise).
//
// Decimation by an integer factor (640 x 480 -> 160 x 120 at 4, the factor
// from max_width): the depth of
// a block is its centre pixel's (or the nearest valid pixel to the centre),
// never a mean, which would invent points between a foreground edge and the
// wall behind it; colour is the block's mean over pixels with depth.
#ifndef CARTOMATIC_ROBOT_NODE_RGBD_KEYFRAMER_H_
#define CARTOMATIC_ROBOT_NODE_RGBD_KEYFRAMER_H_

#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct RgbdKeyframerOptions {
  bool enabled = true;
  double min_translation = 0.3;  // m since the last keyframe...
  double min_rotation = 0.26;    // ...or rad (15°).
  double min_period = 1.0;       // s between keyframes at most once (the rate cap).
  double max_turn_rate = 0.6;    // rad/s: no keyframe while turning faster...
  // ...unless the view turned at least this much (rad, ~half the Kinect's
  // 57° field of view) since the last keyframe; 0 = never.
  double fast_turn_rotation = 0.5;
  double max_pose_gap = 0.2;  // s: bracketing scan poses further apart are not interpolated.
  // Sent image at most this wide: decimated by max(1, width / max_width)
  // on both axes (640 x 480 -> 160 x 120; a 160 x 120 camera is sent as is).
  int max_width = 160;
  size_t max_buffered_frames = 6;     // Frames waiting for their bracketing scan pose.
  size_t max_pending_keyframes = 32;  // Untaken keyframes kept, oldest dropped.
};

Status ValidateRgbdKeyframerOptions(const RgbdKeyframerOptions& options);

// The frame reduced by `factor` (>= 1; 1 = a copy). Size is the integer
// quotient; intrinsics are scaled with CameraIntrinsics::Scaled.
RgbdFrame DecimateRgbdFrame(const RgbdFrame& frame, int factor);

struct RgbdKeyframerStats {
  uint64_t frames = 0;           // Offered.
  uint64_t refused = 0;          // Invalid, or too flat for the decimation.
  uint64_t keyframes = 0;        // Selected.
  uint64_t too_fast = 0;         // Skipped while turning faster than max_turn_rate.
  uint64_t fast_turn = 0;        // Keyframes taken so (fast_turn_rotation).
  uint64_t unbracketed = 0;      // Dropped: no scan pose pair around them.
  uint64_t dropped_pending = 0;  // Keyframes nobody took in time.
};

// Not thread-safe; owned by the node's thread.
class RgbdKeyframer {
 public:
  // REQUIRES: ValidateRgbdKeyframerOptions(options).ok().
  explicit RgbdKeyframer(const RgbdKeyframerOptions& options);

  // A camera frame (any resolution); held until a scan pose at or after its
  // stamp arrives. Frames that do not Validate() are refused.
  Status OnFrame(const RgbdFrame& frame);
  // The SLAM pose at a scan's stamp, the robot's latest LIDAR keyframe seq
  // and the camera's extrinsic (calibrated or nominal). Decides the frames
  // this pose brackets.
  void OnPose(Time stamp, const Pose2& pose, uint32_t lidar_keyframe_seq,
              const Eigen::Isometry3d& camera_in_robot);
  // Forgets the previous pose (after a relocalisation or a clock restart):
  // frames are not interpolated across the jump.
  void ResetPose();

  // The selected keyframes (decimated), oldest first.
  std::vector<RgbdKeyframe> Take();
  // The last keyframe's full-resolution frame, taken (for a local journal);
  // nullopt if none since the last call.
  std::optional<RgbdKeyframe> TakeFullResolution();
  const RgbdKeyframerStats& stats() const { return stats_; }

 private:
  // `fast`: turning faster than max_turn_rate.
  bool Due(const Pose2& pose, Time stamp, bool fast) const;

  RgbdKeyframerOptions options_;
  std::deque<RgbdFrame> frames_;
  std::optional<std::pair<Time, Pose2>> previous_;  // The last scan pose.
  std::optional<std::pair<Time, Pose2>> last_keyframe_;
  std::vector<RgbdKeyframe> pending_;
  std::optional<RgbdKeyframe> full_;
  uint32_t seq_ = 0;
  RgbdKeyframerStats stats_;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_RGBD_KEYFRAMER_H_
