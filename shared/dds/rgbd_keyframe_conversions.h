// RgbdKeyframe <-> the core RgbdKeyframe (shared/core/rgbd.h), beside
// conversions.h and in its style: ToMessage packs depth as zlib'd uint16
// little-endian millimetres and colour as zlib'd RGB8 (raw when zlib does not
// shrink it); FromMessage validates every field (robot, pose, extrinsic a
// rotation, intrinsics, sizes, encodings, the inflated sizes) and returns an
// error naming the robot, the seq and the field, so that a malformed sample
// is dropped and counted. docs/protocol.md "RgbdKeyframe".
#ifndef CARTOMATIC_SHARED_DDS_RGBD_KEYFRAME_CONVERSIONS_H_
#define CARTOMATIC_SHARED_DDS_RGBD_KEYFRAME_CONVERSIONS_H_

#include "shared/core/rgbd.h"
#include "shared/core/status.h"
#include "shared/dds/conversions.h"
#include "shared/dds/entities.h"
#include "shared/dds/rgbd_conversions.h"
#include "shared/msgs/cartomatic.h"

namespace cartomatic::dds {

// Image size limits: kMaxRgbdWidth, kMaxRgbdHeight (rgbd_conversions.h, RgbdImage's).

// REQUIRES: keyframe.frame.Validate().ok(), size within kMaxRgbd*.
Sample<cartomatic_msgs_RgbdKeyframe> ToMessage(int robot_id, const RgbdKeyframe& keyframe);

Result<RobotSample<RgbdKeyframe>> FromMessage(const cartomatic_msgs_RgbdKeyframe& m,
                                              const MessageLimits& limits);

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_RGBD_KEYFRAME_CONVERSIONS_H_
