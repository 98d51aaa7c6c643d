#include "robot/node/rgbd_keyframer.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace cartomatic::node {
namespace {

// SE(2) interpolation: translation linearly, heading along the short arc.
Pose2 Interpolate(const Pose2& a, const Pose2& b, double t) {
  const Eigen::Vector2d p = a.translation() + t * (b.translation() - a.translation());
  return Pose2(p.x(), p.y(), NormalizeAngle(a.theta() + t * NormalizeAngle(b.theta() - a.theta())));
}

}  // namespace

Status ValidateRgbdKeyframerOptions(const RgbdKeyframerOptions& o) {
  if (!(o.min_translation >= 0.0) || !(o.min_rotation >= 0.0)) {
    return InvalidArgumentError("rgbd keyframes: min_translation and min_rotation must be >= 0");
  }
  if (!(o.min_period >= 0.0)) {
    return InvalidArgumentError("rgbd keyframes: min_period must be >= 0");
  }
  if (!(o.max_turn_rate > 0.0)) {
    return InvalidArgumentError("rgbd keyframes: max_turn_rate must be positive");
  }
  if (!(o.fast_turn_rotation >= 0.0) || !std::isfinite(o.fast_turn_rotation)) {
    return InvalidArgumentError("rgbd keyframes: fast_turn_rotation must be >= 0 (0 = never)");
  }
  if (!(o.max_pose_gap > 0.0)) {
    return InvalidArgumentError("rgbd keyframes: max_pose_gap must be positive");
  }
  if (o.max_width < 16 || o.max_width > 640) {
    return InvalidArgumentError("rgbd keyframes: max_width must be in 16..640, got " +
                                std::to_string(o.max_width));
  }
  if (o.max_buffered_frames < 1 || o.max_pending_keyframes < 1) {
    return InvalidArgumentError("rgbd keyframes: buffer sizes must be >= 1");
  }
  return Status::Ok();
}

RgbdFrame DecimateRgbdFrame(const RgbdFrame& frame, int factor) {
  CARTO_CHECK(factor >= 1);
  if (factor == 1) return frame;
  const CameraIntrinsics& k = frame.intrinsics;
  const int w = k.width / factor;
  const int h = k.height / factor;
  RgbdFrame out;
  out.stamp = frame.stamp;
  out.depth_min = frame.depth_min;
  out.depth_max = frame.depth_max;
  // The kept blocks start at pixel 0: the block of pixel u spans
  // [u f - 0.5, (u + 1) f - 0.5), so centres map as (x + 0.5) / f - 0.5.
  out.intrinsics.width = w;
  out.intrinsics.height = h;
  out.intrinsics.fx = k.fx / factor;
  out.intrinsics.fy = k.fy / factor;
  out.intrinsics.cx = (k.cx + 0.5) / factor - 0.5;
  out.intrinsics.cy = (k.cy + 0.5) / factor - 0.5;
  out.depth_mm.assign(static_cast<size_t>(w) * h, 0);
  const bool colour = frame.HasColour();
  if (colour) out.rgb.assign(3 * static_cast<size_t>(w) * h, 0);
  // Block pixels by distance from the block's centre (the nearest first).
  std::vector<std::pair<int, int>> order;
  for (int dv = 0; dv < factor; ++dv) {
    for (int du = 0; du < factor; ++du) order.emplace_back(du, dv);
  }
  const double c = 0.5 * (factor - 1);
  std::stable_sort(order.begin(), order.end(), [c](const auto& a, const auto& b) {
    return std::hypot(a.first - c, a.second - c) < std::hypot(b.first - c, b.second - c);
  });
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const size_t o = static_cast<size_t>(v) * w + u;
      for (const auto& [du, dv] : order) {
        const uint16_t d = frame.DepthMm(u * factor + du, v * factor + dv);
        if (d != 0) {
          out.depth_mm[o] = d;
          break;
        }
      }
      if (!colour) continue;
      uint32_t sum[3] = {0, 0, 0};
      uint32_t n = 0;
      for (int dv = 0; dv < factor; ++dv) {
        for (int du = 0; du < factor; ++du) {
          const int su = u * factor + du, sv = v * factor + dv;
          if (frame.DepthMm(su, sv) == 0 && out.depth_mm[o] != 0) continue;
          const size_t i = 3 * (static_cast<size_t>(sv) * k.width + su);
          for (int ch = 0; ch < 3; ++ch) sum[ch] += frame.rgb[i + ch];
          ++n;
        }
      }
      for (int ch = 0; ch < 3; ++ch) {
        out.rgb[3 * o + ch] = static_cast<uint8_t>((sum[ch] + n / 2) / std::max(n, 1u));
      }
    }
  }
  return out;
}

RgbdKeyframer::RgbdKeyframer(const RgbdKeyframerOptions& options) : options_(options) {
  CARTO_CHECK(ValidateRgbdKeyframerOptions(options).ok());
}

Status RgbdKeyframer::OnFrame(const RgbdFrame& frame) {
  if (Status s = frame.Validate(); !s.ok()) {
    ++stats_.refused;
    return s;
  }
  const int factor = std::max(1, frame.intrinsics.width / options_.max_width);
  if (frame.intrinsics.height < factor) {
    ++stats_.refused;
    return InvalidArgumentError("rgbd keyframes: frame too flat for its decimation");
  }
  if (!options_.enabled) return Status::Ok();
  ++stats_.frames;
  if (previous_ && frame.stamp < previous_->first) {
    ++stats_.unbracketed;  // Older than the last scan pose: its bracket has passed.
    return Status::Ok();
  }
  frames_.push_back(frame);
  while (frames_.size() > options_.max_buffered_frames) {
    frames_.pop_front();
    ++stats_.unbracketed;
  }
  return Status::Ok();
}

bool RgbdKeyframer::Due(const Pose2& pose, Time stamp, bool fast) const {
  if (fast && !(options_.fast_turn_rotation > 0.0)) return false;
  if (!last_keyframe_) return !fast;
  if (ToSeconds(stamp) - ToSeconds(last_keyframe_->first) < options_.min_period) return false;
  const Pose2& last = last_keyframe_->second;
  const double turned = std::abs(NormalizeAngle(pose.theta() - last.theta()));
  if (fast) return turned >= options_.fast_turn_rotation;
  return (pose.translation() - last.translation()).norm() >= options_.min_translation ||
         turned >= options_.min_rotation;
}

void RgbdKeyframer::OnPose(Time stamp, const Pose2& pose, uint32_t lidar_keyframe_seq,
                           const Eigen::Isometry3d& camera_in_robot) {
  if (!options_.enabled) return;
  const std::optional<std::pair<Time, Pose2>> before = previous_;
  previous_ = {stamp, pose};
  if (!before || stamp <= before->first) return;
  const double gap = ToSeconds(stamp) - ToSeconds(before->first);
  const double turn_rate = NormalizeAngle(pose.theta() - before->second.theta()) / gap;
  // Frames in (before, stamp]; the latest due one becomes the keyframe.
  std::optional<size_t> chosen;
  Pose2 chosen_pose;
  bool chosen_fast = false;
  size_t consumed = 0;
  for (size_t i = 0; i < frames_.size(); ++i) {
    const RgbdFrame& f = frames_[i];
    if (f.stamp > stamp) break;
    consumed = i + 1;
    if (f.stamp < before->first || gap > options_.max_pose_gap) {
      ++stats_.unbracketed;
      continue;
    }
    const double t = (ToSeconds(f.stamp) - ToSeconds(before->first)) / gap;
    const Pose2 at = Interpolate(before->second, pose, t);
    const bool fast = std::abs(turn_rate) > options_.max_turn_rate;
    if (!chosen && Due(at, f.stamp, fast)) {
      chosen = i;
      chosen_pose = at;
      chosen_fast = fast;
    } else if (fast) {
      ++stats_.too_fast;
    }
  }
  if (chosen) {
    RgbdKeyframe k;
    k.seq = seq_++;
    k.pose = chosen_pose;
    k.camera_in_robot = camera_in_robot;
    k.lidar_keyframe_seq = lidar_keyframe_seq;
    k.frame = std::move(frames_[*chosen]);
    k.fast_turn = chosen_fast;
    last_keyframe_ = {k.frame.stamp, chosen_pose};
    ++stats_.keyframes;
    stats_.fast_turn += chosen_fast;
    RgbdKeyframe small = k;
    small.frame =
        DecimateRgbdFrame(k.frame, std::max(1, k.frame.intrinsics.width / options_.max_width));
    full_ = std::move(k);
    pending_.push_back(std::move(small));
    if (pending_.size() > options_.max_pending_keyframes) {
      pending_.erase(pending_.begin());
      ++stats_.dropped_pending;
    }
  }
  frames_.erase(frames_.begin(), frames_.begin() + static_cast<std::ptrdiff_t>(consumed));
}

void RgbdKeyframer::ResetPose() {
  previous_.reset();
  frames_.clear();
}

std::vector<RgbdKeyframe> RgbdKeyframer::Take() {
  std::vector<RgbdKeyframe> out;
  out.swap(pending_);
  return out;
}

std::optional<RgbdKeyframe> RgbdKeyframer::TakeFullResolution() {
  std::optional<RgbdKeyframe> out;
  out.swap(full_);
  return out;
}

}  // namespace cartomatic::node
