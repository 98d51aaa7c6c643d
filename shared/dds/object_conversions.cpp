#include "shared/dds/object_conversions.h"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "shared/dds/sample_checks.h"

namespace cartomatic::dds {
namespace {

std::string Ctx(const cartomatic_msgs_ObjectDetection& m) {
  return "ObjectDetection robot " + std::to_string(m.robot_id) + " seq " + std::to_string(m.seq);
}

bool CropFits(const RgbThumbnail& crop) {
  return !crop.empty() && crop.width > 0 && crop.height > 0 && crop.width <= kMaxObjectCropSide &&
         crop.height <= kMaxObjectCropSide &&
         crop.rgb.size() == static_cast<size_t>(crop.width) * static_cast<size_t>(crop.height) * 3;
}

Status UnpackCrop(const std::string& ctx, const cartomatic_msgs_ObjectDetection& m,
                  RgbThumbnail* crop) {
  const std::span<const uint8_t> data =
      m.crop._length == 0 || m.crop._buffer == nullptr
          ? std::span<const uint8_t>()
          : std::span<const uint8_t>(m.crop._buffer, m.crop._length);
  if (m.crop_encoding == cartomatic_msgs_RGBD_ENCODING_NONE) {
    if (m.crop_width != 0 || m.crop_height != 0 || !data.empty()) {
      return DataLossError(ctx + ": crop size or bytes with crop_encoding NONE");
    }
    return Status::Ok();
  }
  if (m.crop_width == 0 || m.crop_height == 0 || m.crop_width > kMaxObjectCropSide ||
      m.crop_height > kMaxObjectCropSide) {
    return OutOfRangeError(ctx + ": crop " + std::to_string(m.crop_width) + " x " +
                           std::to_string(m.crop_height) + " is outside 1..48 x 1..48");
  }
  const size_t expected = static_cast<size_t>(m.crop_width) * m.crop_height * 3;
  crop->width = m.crop_width;
  crop->height = m.crop_height;
  crop->rgb.assign(expected, 0);
  if (m.crop_encoding == cartomatic_msgs_RGBD_ENCODING_RAW) {
    if (data.size() != expected) {
      return DataLossError(ctx + ": crop has " + std::to_string(data.size()) +
                           " raw bytes, expected " + std::to_string(expected));
    }
    std::memcpy(crop->rgb.data(), data.data(), expected);
    return Status::Ok();
  }
  if (m.crop_encoding != cartomatic_msgs_RGBD_ENCODING_ZLIB) {
    return DataLossError(ctx + ": unknown crop encoding " + std::to_string(m.crop_encoding));
  }
  // One spare byte tells "too many" from "exact".
  std::vector<uint8_t> out(expected + 1);
  uLongf produced = out.size();
  const int rc = uncompress(out.data(), &produced, data.data(), static_cast<uLong>(data.size()));
  if (rc != Z_OK || produced != expected) {
    return DataLossError(ctx + ": crop zlib data is corrupt or does not inflate to " +
                         std::to_string(expected) + " bytes");
  }
  std::memcpy(crop->rgb.data(), out.data(), expected);
  return Status::Ok();
}

}  // namespace

Sample<cartomatic_msgs_ObjectDetection> ToMessage(int robot_id, const ObjectDetection& d) {
  Sample<cartomatic_msgs_ObjectDetection> s;
  s->robot_id = robot_id;
  s->seq = d.seq;
  s->stamp = ToMicros(d.stamp);
  s->x = d.robot_pose.x();
  s->y = d.robot_pose.y();
  s->theta = d.robot_pose.theta();
  s->lidar_keyframe_seq = d.lidar_keyframe_seq;
  s->centre_x = static_cast<float>(d.footprint_centre.x());
  s->centre_y = static_cast<float>(d.footprint_centre.y());
  s->half_x = static_cast<float>(d.footprint_half.x());
  s->half_y = static_cast<float>(d.footprint_half.y());
  s->yaw = static_cast<float>(d.footprint_yaw);
  s->height = static_cast<float>(d.height);
  s->position_sigma = static_cast<float>(d.position_sigma);
  AssignSequence(&s->class_probabilities, std::span<const float>(d.class_probabilities));
  s->objectness = d.objectness;
  s->num_points = d.num_points;
  for (int c = 0; c < 3; ++c) s->mean_rgb[c] = d.mean_rgb[static_cast<size_t>(c)];
  s->truncated = d.truncated;
  s->top_hidden = d.top_hidden;
  s->crop_encoding = cartomatic_msgs_RGBD_ENCODING_NONE;
  if (CropFits(d.crop)) {
    s->crop_width = static_cast<uint16_t>(d.crop.width);
    s->crop_height = static_cast<uint16_t>(d.crop.height);
    std::vector<uint8_t> packed(compressBound(static_cast<uLong>(d.crop.rgb.size())));
    uLongf packed_size = packed.size();
    if (compress2(packed.data(), &packed_size, d.crop.rgb.data(),
                  static_cast<uLong>(d.crop.rgb.size()), 6) == Z_OK &&
        packed_size < d.crop.rgb.size()) {
      s->crop_encoding = cartomatic_msgs_RGBD_ENCODING_ZLIB;
      AssignSequence(&s->crop, std::span<const uint8_t>(packed.data(), packed_size));
    } else {
      s->crop_encoding = cartomatic_msgs_RGBD_ENCODING_RAW;
      AssignSequence(&s->crop, std::span<const uint8_t>(d.crop.rgb));
    }
  }
  return s;
}

Result<RobotSample<ObjectDetection>> FromMessage(const cartomatic_msgs_ObjectDetection& m,
                                                 const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("ObjectDetection", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("ObjectDetection", m.robot_id, limits));
  const std::string ctx = Ctx(m);
  CARTO_RETURN_IF_ERROR(CheckPose(ctx, m.x, m.y, m.theta, limits));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "centre_x", m.centre_x, -kMaxObjectRange, kMaxObjectRange));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "centre_y", m.centre_y, -kMaxObjectRange, kMaxObjectRange));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "half_x", m.half_x, 0.0, kMaxObjectHalfExtent));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "half_y", m.half_y, 0.0, kMaxObjectHalfExtent));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "yaw", m.yaw, -4 * std::numbers::pi, 4 * std::numbers::pi));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "height", m.height, 0.0, kMaxObjectHeight));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "position_sigma", m.position_sigma, 0.0, 10.0));
  CARTO_RETURN_IF_ERROR(CheckRange(ctx, "objectness", m.objectness, 0.0, 1.0));
  if (m.num_points < 0) return OutOfRangeError(ctx + ": num_points is negative");
  if (m.class_probabilities._length != static_cast<uint32_t>(kNumObjectClasses) ||
      m.class_probabilities._buffer == nullptr) {
    return DataLossError(ctx + ": class_probabilities has " +
                         std::to_string(m.class_probabilities._length) + " entries, expected " +
                         std::to_string(kNumObjectClasses) + " (shared/core/objects.h)");
  }
  RobotSample<ObjectDetection> out;
  out.robot_id = m.robot_id;
  ObjectDetection& d = out.data;
  double sum = 0.0;
  for (int k = 0; k < kNumObjectClasses; ++k) {
    const float p = m.class_probabilities._buffer[k];
    const std::string field = "class_probabilities[" + std::to_string(k) + "]";
    CARTO_RETURN_IF_ERROR(CheckRange(ctx, field.c_str(), p, 0.0, 1.0));
    d.class_probabilities[static_cast<size_t>(k)] = p;
    sum += p;
  }
  if (std::abs(sum - 1.0) > 1e-3) {
    return DataLossError(ctx + ": class_probabilities sum to " + std::to_string(sum) +
                         ", expected 1");
  }
  d.seq = m.seq;
  d.stamp = FromMicros(m.stamp);
  d.robot_pose = Pose2(m.x, m.y, m.theta);
  d.lidar_keyframe_seq = m.lidar_keyframe_seq;
  d.footprint_centre = Eigen::Vector2d(m.centre_x, m.centre_y);
  d.footprint_half = Eigen::Vector2d(m.half_x, m.half_y);
  d.footprint_yaw = m.yaw;
  d.height = m.height;
  d.position_sigma = m.position_sigma;
  d.objectness = m.objectness;
  d.num_points = m.num_points;
  for (int c = 0; c < 3; ++c) d.mean_rgb[static_cast<size_t>(c)] = m.mean_rgb[c];
  d.truncated = m.truncated;
  d.top_hidden = m.top_hidden;
  CARTO_RETURN_IF_ERROR(UnpackCrop(ctx, m, &d.crop));
  return out;
}

}  // namespace cartomatic::dds
