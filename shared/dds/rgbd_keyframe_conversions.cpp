#include "shared/dds/rgbd_keyframe_conversions.h"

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

std::string Ctx(const cartomatic_msgs_RgbdKeyframe& m) {
  return "RgbdKeyframe robot " + std::to_string(m.robot_id) + " seq " + std::to_string(m.seq);
}

// zlib of `raw` when it is smaller, else the raw bytes.
void Pack(std::span<const uint8_t> raw, uint8_t* encoding, dds_sequence_octet* out) {
  std::vector<uint8_t> packed(compressBound(static_cast<uLong>(raw.size())));
  uLongf packed_size = packed.size();
  // Level 1: the frames are noisy depth and shaded colour; higher levels cost
  // several times the time for a few per cent (docs/protocol.md).
  if (!raw.empty() &&
      compress2(packed.data(), &packed_size, raw.data(), static_cast<uLong>(raw.size()), 1) ==
          Z_OK &&
      packed_size < raw.size()) {
    *encoding = cartomatic_msgs_RGBD_ENCODING_ZLIB;
    AssignSequence(out, std::span<const uint8_t>(packed.data(), packed_size));
    return;
  }
  *encoding = cartomatic_msgs_RGBD_ENCODING_RAW;
  AssignSequence(out, raw);
}

// Unpacks exactly `expected` bytes, or says why not.
Status Unpack(const std::string& ctx, const char* field, uint8_t encoding,
              const dds_sequence_octet& seq, size_t expected, std::vector<uint8_t>* out) {
  const std::span<const uint8_t> data = seq._length == 0 || seq._buffer == nullptr
                                            ? std::span<const uint8_t>()
                                            : std::span<const uint8_t>(seq._buffer, seq._length);
  out->assign(expected, 0);
  if (encoding == cartomatic_msgs_RGBD_ENCODING_RAW) {
    if (data.size() != expected) {
      return DataLossError(ctx + ": " + field + " has " + std::to_string(data.size()) +
                           " raw bytes, expected " + std::to_string(expected));
    }
    std::memcpy(out->data(), data.data(), expected);
    return Status::Ok();
  }
  if (encoding != cartomatic_msgs_RGBD_ENCODING_ZLIB) {
    return DataLossError(ctx + ": unknown " + field + " encoding " + std::to_string(encoding));
  }
  // One spare byte tells "too many" from "exact".
  out->push_back(0);
  z_stream zs{};
  if (inflateInit(&zs) != Z_OK) return InternalError(ctx + ": inflateInit failed");
  zs.next_in = const_cast<Bytef*>(data.data());
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = out->data();
  zs.avail_out = static_cast<uInt>(out->size());
  const int rc = inflate(&zs, Z_FINISH);
  const size_t produced = out->size() - zs.avail_out;
  inflateEnd(&zs);
  out->pop_back();
  if (rc != Z_STREAM_END && produced > expected) {
    return DataLossError(ctx + ": " + field + " zlib data inflates to more than " +
                         std::to_string(expected) + " bytes");
  }
  if (rc != Z_STREAM_END) {
    return DataLossError(ctx + ": " + field + " zlib data is corrupt or truncated");
  }
  if (produced != expected) {
    return DataLossError(ctx + ": " + field + " zlib data inflates to " + std::to_string(produced) +
                         " bytes, expected " + std::to_string(expected));
  }
  return Status::Ok();
}

}  // namespace

Sample<cartomatic_msgs_RgbdKeyframe> ToMessage(int robot_id, const RgbdKeyframe& keyframe) {
  const RgbdFrame& f = keyframe.frame;
  CARTO_CHECK(f.Validate().ok());
  CARTO_CHECK(f.intrinsics.width <= kMaxRgbdWidth && f.intrinsics.height <= kMaxRgbdHeight);
  Sample<cartomatic_msgs_RgbdKeyframe> s;
  s->robot_id = robot_id;
  s->seq = keyframe.seq;
  s->stamp = ToMicros(f.stamp);
  s->x = keyframe.pose.x();
  s->y = keyframe.pose.y();
  s->theta = keyframe.pose.theta();
  const Eigen::Matrix<double, 3, 4> m = keyframe.camera_in_robot.matrix().topRows<3>();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) s->camera_in_robot[4 * r + c] = m(r, c);
  }
  s->lidar_keyframe_seq = keyframe.lidar_keyframe_seq;
  s->width = static_cast<uint16_t>(f.intrinsics.width);
  s->height = static_cast<uint16_t>(f.intrinsics.height);
  s->fx = f.intrinsics.fx;
  s->fy = f.intrinsics.fy;
  s->cx = f.intrinsics.cx;
  s->cy = f.intrinsics.cy;
  s->depth_min = static_cast<float>(f.depth_min);
  s->depth_max = static_cast<float>(f.depth_max);
  std::vector<uint8_t> depth(2 * f.depth_mm.size());
  for (size_t i = 0; i < f.depth_mm.size(); ++i) {
    depth[2 * i] = static_cast<uint8_t>(f.depth_mm[i] & 0xff);
    depth[2 * i + 1] = static_cast<uint8_t>(f.depth_mm[i] >> 8);
  }
  Pack(depth, &s->depth_encoding, &s->depth);
  if (f.HasColour()) {
    Pack(f.rgb, &s->colour_encoding, &s->colour);
  } else {
    s->colour_encoding = cartomatic_msgs_RGBD_ENCODING_NONE;
  }
  return s;
}

Result<RobotSample<RgbdKeyframe>> FromMessage(const cartomatic_msgs_RgbdKeyframe& m,
                                              const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("RgbdKeyframe", m.stamp));
  CARTO_RETURN_IF_ERROR(CheckRobot("RgbdKeyframe", m.robot_id, limits));
  const std::string ctx = Ctx(m);
  CARTO_RETURN_IF_ERROR(CheckPose(ctx, m.x, m.y, m.theta, limits));
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 4; ++c) {
      const double v = m.camera_in_robot[4 * r + c];
      if (!std::isfinite(v)) {
        return DataLossError(ctx + ": camera_in_robot[" + std::to_string(4 * r + c) +
                             "] is not finite");
      }
      mount.matrix()(r, c) = v;
    }
  }
  const Eigen::Matrix3d rot = mount.linear();
  if ((rot * rot.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > 1e-6 ||
      rot.determinant() < 0.0) {
    return DataLossError(ctx + ": camera_in_robot's rotation is not a rotation");
  }
  if (mount.translation().cwiseAbs().maxCoeff() > 5.0) {
    return OutOfRangeError(ctx + ": camera_in_robot's offset is more than 5 m from the robot");
  }
  if (m.width == 0 || m.height == 0 || m.width > kMaxRgbdWidth || m.height > kMaxRgbdHeight) {
    return OutOfRangeError(ctx + ": image " + std::to_string(m.width) + " x " +
                           std::to_string(m.height) + " is outside 1..640 x 1..480");
  }
  RobotSample<RgbdKeyframe> out;
  out.robot_id = m.robot_id;
  RgbdKeyframe& k = out.data;
  k.seq = m.seq;
  k.pose = Pose2(m.x, m.y, m.theta);
  k.camera_in_robot = mount;
  k.lidar_keyframe_seq = m.lidar_keyframe_seq;
  RgbdFrame& f = k.frame;
  f.stamp = FromMicros(m.stamp);
  f.intrinsics.width = m.width;
  f.intrinsics.height = m.height;
  f.intrinsics.fx = m.fx;
  f.intrinsics.fy = m.fy;
  f.intrinsics.cx = m.cx;
  f.intrinsics.cy = m.cy;
  f.depth_min = m.depth_min;
  f.depth_max = m.depth_max;
  if (Status s = f.intrinsics.Validate(); !s.ok()) return DataLossError(ctx + ": " + s.message());
  if (!(f.depth_min > 0.0) || !(f.depth_max > f.depth_min) || !(f.depth_max <= 65.535)) {
    return DataLossError(ctx + ": depth range must satisfy 0 < depth_min < depth_max <= 65.535");
  }
  const size_t pixels = f.intrinsics.PixelCount();
  std::vector<uint8_t> bytes;
  CARTO_RETURN_IF_ERROR(Unpack(ctx, "depth", m.depth_encoding, m.depth, 2 * pixels, &bytes));
  f.depth_mm.resize(pixels);
  for (size_t i = 0; i < pixels; ++i) {
    f.depth_mm[i] = static_cast<uint16_t>(bytes[2 * i] | (bytes[2 * i + 1] << 8));
  }
  if (m.colour_encoding != cartomatic_msgs_RGBD_ENCODING_NONE) {
    CARTO_RETURN_IF_ERROR(Unpack(ctx, "colour", m.colour_encoding, m.colour, 3 * pixels, &f.rgb));
  } else if (m.colour._length != 0) {
    return DataLossError(ctx + ": colour bytes with colour_encoding NONE");
  }
  return out;
}

}  // namespace cartomatic::dds
