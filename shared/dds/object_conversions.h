// ObjectDetection <-> the core ObjectDetection (shared/core/objects.h), beside
// conversions.h and in its style (issue 16 §4). ToMessage packs the optional
// crop as zlib'd RGB8 when that is smaller, else raw; FromMessage validates
// every field (robot, pose, footprint, height, uncertainty, a probability
// vector of exactly kNumObjectClasses entries summing to 1, the crop's size
// and encoding) and returns an error naming the robot, the seq and the field,
// so that a malformed sample is dropped and counted, never trusted.
// docs/protocol.md "ObjectDetection".
#ifndef CARTOMATIC_SHARED_DDS_OBJECT_CONVERSIONS_H_
#define CARTOMATIC_SHARED_DDS_OBJECT_CONVERSIONS_H_

#include "shared/core/objects.h"
#include "shared/core/status.h"
#include "shared/dds/conversions.h"
#include "shared/dds/entities.h"
#include "shared/msgs/cartomatic.h"

namespace cartomatic::dds {

// Largest crop side (pixels) and the largest distance of a footprint centre
// from its robot (m; no RGB-D camera sees an object farther than this).
inline constexpr int kMaxObjectCropSide = cartomatic_msgs_MAX_OBJECT_CROP_SIDE;
inline constexpr double kMaxObjectRange = 20.0;
inline constexpr double kMaxObjectHalfExtent = 5.0;  // m, per footprint axis.
inline constexpr double kMaxObjectHeight = 5.0;      // m.

// REQUIRES: the crop empty or at most kMaxObjectCropSide a side with
// width * height * 3 bytes (a larger crop is not sent: the detection goes
// without it).
Sample<cartomatic_msgs_ObjectDetection> ToMessage(int robot_id, const ObjectDetection& detection);

Result<RobotSample<ObjectDetection>> FromMessage(const cartomatic_msgs_ObjectDetection& m,
                                                 const MessageLimits& limits);

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_OBJECT_CONVERSIONS_H_
