// RgbdImage <-> RgbdFrame (issue 14 §2), beside conversions.h and with its
// conventions: ToMessage returns an owned sample, FromMessage validates and
// names the topic, robot and field of what is wrong, so that a malformed
// frame is dropped and counted, never trusted. Pure functions; safe from any
// thread.
#ifndef CARTOMATIC_SHARED_DDS_RGBD_CONVERSIONS_H_
#define CARTOMATIC_SHARED_DDS_RGBD_CONVERSIONS_H_

#include <cstdint>

#include "shared/core/rgbd.h"
#include "shared/core/status.h"
#include "shared/dds/conversions.h"
#include "shared/dds/entities.h"
#include "shared/msgs/cartomatic.h"

namespace cartomatic::dds {

enum class DepthEncoding : uint8_t {
  kRaw = cartomatic_msgs_DEPTH_ENCODING_RAW,
  kZlib = cartomatic_msgs_DEPTH_ENCODING_ZLIB,
};

inline constexpr int kMaxRgbdWidth = cartomatic_msgs_MAX_RGBD_WIDTH;
inline constexpr int kMaxRgbdHeight = cartomatic_msgs_MAX_RGBD_HEIGHT;

// kZlib deflates the depth (fastest level: the Kinect's depth is smooth, so
// it halves it; the noisy colour does not shrink and travels raw) and falls
// back to kRaw when that is not smaller. REQUIRES: frame.Validate().ok() and
// the size within kMaxRgbdWidth x kMaxRgbdHeight.
Sample<cartomatic_msgs_RgbdImage> ToMessage(int robot_id, const RgbdFrame& frame,
                                            DepthEncoding encoding = DepthEncoding::kZlib);

// Size within the bounds, intrinsics valid, depth exactly width * height
// values after inflating, colour empty or 3 bytes per pixel, depth range sane.
Result<RobotSample<RgbdFrame>> FromMessage(const cartomatic_msgs_RgbdImage& m,
                                           const MessageLimits& limits);

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_RGBD_CONVERSIONS_H_
