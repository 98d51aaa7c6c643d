#include "gcs_server/station/station_map3d.h"

#include <algorithm>
#include <chrono>
#include <string>

namespace cartomatic::gcs {

StationMap3d::StationMap3d(const StationMap3dOptions& options, const Clock* clock)
    : options_(options), clock_(clock), map_(options.map) {}

Result<bool> StationMap3d::Add(int robot, const RgbdKeyframe& keyframe) {
  const std::string what =
      "RGB-D keyframe " + std::to_string(keyframe.seq) + " of robot " + std::to_string(robot);
  std::lock_guard<std::mutex> lock(mu_);
  if (Status s = keyframe.frame.Validate(); !s.ok()) {
    ++stats_.refused;
    return InvalidArgumentError(what + ": " + s.message());
  }
  const std::tuple<int, uint32_t, int64_t> key{robot, keyframe.seq,
                                               keyframe.frame.stamp.time_since_epoch().count()};
  const auto it = std::lower_bound(seen_.begin(), seen_.end(), key);
  if (it != seen_.end() && *it == key) return Replace(robot, keyframe, what);
  if (held_.size() >= options_.max_keyframes) {
    ++stats_.refused;
    return OutOfRangeError(what + ": the mission's 3D map holds its maximum of " +
                           std::to_string(options_.max_keyframes) + " keyframes");
  }
  seen_.insert(it, key);
  held_.push_back(Held{robot, keyframe});
  held_count_.store(held_.size(), std::memory_order_relaxed);
  return true;
}

Result<bool> StationMap3d::Replace(int robot, const RgbdKeyframe& keyframe,
                                   const std::string& what) {
  const auto h = std::find_if(held_.begin(), held_.end(), [&](const Held& held) {
    return held.robot == robot && held.keyframe.seq == keyframe.seq &&
           held.keyframe.frame.stamp == keyframe.frame.stamp;
  });
  if (h == held_.end() || keyframe.frame.intrinsics.width <= h->keyframe.frame.intrinsics.width) {
    return false;  // A repeat.
  }
  const size_t bytes = keyframe.frame.depth_mm.size() * 2 + keyframe.frame.rgb.size();
  if (full_bytes_ + bytes > options_.max_full_resolution_bytes) {
    ++stats_.full_resolution_refused;
    return OutOfRangeError(what + ": its full-resolution copy is over the 3D map's budget of " +
                           std::to_string(options_.max_full_resolution_bytes >> 20) +
                           " MB of copies; the decimated keyframe stays");
  }
  full_bytes_ += bytes;
  h->keyframe = keyframe;
  replaced_ = true;
  ++stats_.full_resolution;
  return true;
}

void StationMap3d::Insert(const Held& held, const Placer& placer) {
  const RgbdKeyframe& k = held.keyframe;
  const Pose2 pose = placer(held.robot, k.frame.stamp, k.pose);
  // Validated in Add and the pose is finite: Insert cannot fail.
  CARTO_CHECK(map_.Insert(k.frame, LiftPose2(pose) * k.camera_in_robot).ok());
}

Result<std::vector<mapping::ColorVoxelPoint>> StationMap3d::Points(
    const Placer& placer, int optimization, mapping::ColorMap3d::PointKind kind) {
  std::lock_guard<std::mutex> lock(mu_);
  if (held_.empty()) {
    return NotFoundError("no RGB-D keyframes for this mission (RGB-D off, or none arrived yet)");
  }
  const Time now = clock_->Now();
  const auto start = std::chrono::steady_clock::now();
  size_t inserted_now = 0;
  const bool moved = optimization >= 0 && optimization != stats_.built_for_optimization;
  const bool may_rebuild = !last_rebuild_ || now - *last_rebuild_ >= options_.min_rebuild_interval;
  if ((moved || replaced_) && may_rebuild) {
    map_.Clear();
    inserted_ = 0;
    last_rebuild_ = now;
    if (optimization >= 0) stats_.built_for_optimization = optimization;
    replaced_ = false;
    ++stats_.rebuilds;
  }
  for (; inserted_ < held_.size(); ++inserted_) {
    Insert(held_[inserted_], placer);
    ++inserted_now;
  }
  if (inserted_now > 0) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    stats_.last_build_ms = ms;
    stats_.frames_per_second = ms > 0.0 ? inserted_now / (ms * 1e-3) : 0.0;
  }
  stats_.inserted = inserted_;
  return map_.Points(options_.max_points, kind);
}

StationMap3dStats StationMap3d::Stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  StationMap3dStats s = stats_;
  s.keyframes = held_.size();
  s.map = map_.Stats();
  return s;
}

}  // namespace cartomatic::gcs
