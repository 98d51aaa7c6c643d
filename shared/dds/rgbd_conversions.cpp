#include "shared/dds/rgbd_conversions.h"

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "shared/dds/sample_checks.h"

namespace cartomatic::dds {
namespace {

template <typename E, typename Seq>
std::span<const E> View(const Seq& seq) {
  if (seq._buffer == nullptr) return {};
  return std::span<const E>(seq._buffer, seq._length);
}

}  // namespace

Sample<cartomatic_msgs_RgbdImage> ToMessage(int robot_id, const RgbdFrame& frame,
                                            DepthEncoding encoding) {
  CARTO_CHECK(frame.Validate().ok());
  const CameraIntrinsics& k = frame.intrinsics;
  CARTO_CHECK(k.width <= kMaxRgbdWidth && k.height <= kMaxRgbdHeight);
  Sample<cartomatic_msgs_RgbdImage> s;
  s->robot_id = robot_id;
  s->stamp = ToMicros(frame.stamp);
  s->width = static_cast<uint16_t>(k.width);
  s->height = static_cast<uint16_t>(k.height);
  s->fx = k.fx;
  s->fy = k.fy;
  s->cx = k.cx;
  s->cy = k.cy;
  s->depth_min = static_cast<float>(frame.depth_min);
  s->depth_max = static_cast<float>(frame.depth_max);
  // Little-endian uint16 bytes.
  std::vector<uint8_t> raw(2 * frame.depth_mm.size());
  for (size_t i = 0; i < frame.depth_mm.size(); ++i) {
    raw[2 * i] = static_cast<uint8_t>(frame.depth_mm[i] & 0xFF);
    raw[2 * i + 1] = static_cast<uint8_t>(frame.depth_mm[i] >> 8);
  }
  s->depth_encoding = cartomatic_msgs_DEPTH_ENCODING_RAW;
  bool packed_ok = false;
  if (encoding == DepthEncoding::kZlib) {
    std::vector<uint8_t> packed(compressBound(raw.size()));
    uLongf size = packed.size();
    if (compress2(packed.data(), &size, raw.data(), raw.size(), Z_BEST_SPEED) == Z_OK &&
        size < raw.size()) {
      s->depth_encoding = cartomatic_msgs_DEPTH_ENCODING_ZLIB;
      AssignSequence(&s->depth, std::span<const uint8_t>(packed.data(), size));
      packed_ok = true;
    }
  }
  if (!packed_ok) AssignSequence(&s->depth, std::span<const uint8_t>(raw));
  s->colour_encoding = frame.HasColour() ? cartomatic_msgs_COLOUR_ENCODING_RGB8
                                         : cartomatic_msgs_COLOUR_ENCODING_NONE;
  AssignSequence(&s->rgb, std::span<const uint8_t>(frame.rgb));
  return s;
}

Result<RobotSample<RgbdFrame>> FromMessage(const cartomatic_msgs_RgbdImage& m,
                                           const MessageLimits& limits) {
  CARTO_RETURN_IF_ERROR(CheckStamp("RgbdImage", m.stamp));
  const std::string ctx = "RgbdImage robot " + std::to_string(m.robot_id);
  if (m.robot_id < 0 || (limits.max_robots > 0 && m.robot_id >= limits.max_robots)) {
    return OutOfRangeError(ctx + ": robot_id out of range");
  }
  if (m.width == 0 || m.height == 0 || m.width > kMaxRgbdWidth || m.height > kMaxRgbdHeight) {
    return OutOfRangeError(
        ctx + ": size " + std::to_string(m.width) + " x " + std::to_string(m.height) +
        " outside 1.." + std::to_string(kMaxRgbdWidth) + " x 1.." + std::to_string(kMaxRgbdHeight));
  }
  RobotSample<RgbdFrame> out;
  out.robot_id = m.robot_id;
  RgbdFrame& f = out.data;
  f.stamp = FromMicros(m.stamp);
  f.intrinsics = CameraIntrinsics{m.width, m.height, m.fx, m.fy, m.cx, m.cy};
  f.depth_min = m.depth_min;
  f.depth_max = m.depth_max;
  const size_t pixels = f.intrinsics.PixelCount();
  const std::span<const uint8_t> depth = View<uint8_t>(m.depth);
  std::vector<uint8_t> raw;
  if (m.depth_encoding == cartomatic_msgs_DEPTH_ENCODING_RAW) {
    raw.assign(depth.begin(), depth.end());
  } else if (m.depth_encoding == cartomatic_msgs_DEPTH_ENCODING_ZLIB) {
    // One spare byte tells "too many" from "exact".
    raw.resize(2 * pixels + 1);
    z_stream zs{};
    if (inflateInit(&zs) != Z_OK) return InternalError(ctx + ": inflateInit failed");
    zs.next_in = const_cast<Bytef*>(depth.data());
    zs.avail_in = static_cast<uInt>(depth.size());
    zs.next_out = raw.data();
    zs.avail_out = static_cast<uInt>(raw.size());
    const int rc = inflate(&zs, Z_FINISH);
    raw.resize(raw.size() - zs.avail_out);
    inflateEnd(&zs);
    if (rc != Z_STREAM_END) {
      return DataLossError(ctx + ": corrupt or truncated zlib depth (" + std::to_string(rc) + ", " +
                           std::to_string(raw.size()) + " bytes inflated)");
    }
  } else {
    return DataLossError(ctx + ": unknown depth_encoding " + std::to_string(m.depth_encoding));
  }
  if (raw.size() != 2 * pixels) {
    return DataLossError(ctx + ": " + std::to_string(raw.size()) + " depth bytes for " +
                         std::to_string(m.width) + " x " + std::to_string(m.height) +
                         " pixels, expected " + std::to_string(2 * pixels));
  }
  f.depth_mm.resize(pixels);
  for (size_t i = 0; i < pixels; ++i) {
    f.depth_mm[i] = static_cast<uint16_t>(raw[2 * i] | (raw[2 * i + 1] << 8));
  }
  const std::span<const uint8_t> rgb = View<uint8_t>(m.rgb);
  if (m.colour_encoding == cartomatic_msgs_COLOUR_ENCODING_RGB8) {
    f.rgb.assign(rgb.begin(), rgb.end());
    if (f.rgb.size() != 3 * pixels) {
      return DataLossError(ctx + ": " + std::to_string(rgb.size()) + " colour bytes, expected " +
                           std::to_string(3 * pixels));
    }
  } else if (m.colour_encoding == cartomatic_msgs_COLOUR_ENCODING_NONE) {
    if (!rgb.empty()) return DataLossError(ctx + ": colour bytes with colour_encoding NONE");
  } else {
    return DataLossError(ctx + ": unknown colour_encoding " + std::to_string(m.colour_encoding));
  }
  if (!std::isfinite(m.depth_min) || !std::isfinite(m.depth_max) || m.depth_max > 100.0f) {
    return OutOfRangeError(ctx + ": depth range not finite or beyond 100 m");
  }
  if (Status st = f.Validate(); !st.ok()) return OutOfRangeError(ctx + ": " + st.message());
  return out;
}

}  // namespace cartomatic::dds
