#include "gcs_server/station/station_objects.h"

#include <algorithm>
#include <chrono>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <utility>

namespace cartomatic::gcs {

Status ValidateStationObjectsOptions(const StationObjectsOptions& o) {
  CARTO_RETURN_IF_ERROR(ValidateObjectFusionOptions(o.fusion));
  if (o.max_detections == 0) {
    return InvalidArgumentError("station objects: max_detections must be positive");
  }
  if (o.min_refuse_interval < Duration::zero()) {
    return InvalidArgumentError("station objects: min_refuse_interval must be >= 0");
  }
  return Status::Ok();
}

StationObjects::StationObjects(const StationObjectsOptions& options, const Clock* clock)
    : options_(options), clock_(clock), fuser_(options.fusion) {
  CARTO_CHECK(ValidateStationObjectsOptions(options).ok());
}

Status StationObjects::Add(int robot, const ObjectDetection& detection) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto key =
      std::make_tuple(robot, detection.seq, detection.stamp.time_since_epoch().count());
  if (seen_.contains(key)) {
    ++stats_.duplicates;
    return Status::Ok();
  }
  if (held_.size() >= options_.max_detections) {
    ++stats_.refused;
    return UnavailableError("objects: more than " + std::to_string(options_.max_detections) +
                            " detections in this mission; robot " + std::to_string(robot) +
                            " seq " + std::to_string(detection.seq) + " refused");
  }
  seen_.insert(key);
  Held h;
  h.robot = robot;
  h.detection = detection;
  if (!detection.crop.empty()) {
    h.crop = std::make_shared<const RgbThumbnail>(std::move(h.detection.crop));
    h.detection.crop = RgbThumbnail{};
    ++stats_.crops;
  }
  held_.push_back(std::move(h));
  ++version_;
  return Status::Ok();
}

void StationObjects::Fuse(const Held& held, const Placer& placer) {
  const ObjectDetection& d = held.detection;
  const Pose2 pose = placer(held.robot, d.stamp, d.robot_pose);
  PlacedView v;
  v.robot = held.robot;
  v.seq = d.seq;
  v.stamp = d.stamp;
  v.centre = pose * d.footprint_centre;
  v.viewpoint = pose.translation();
  v.half = d.footprint_half;
  v.yaw = pose.theta() + d.footprint_yaw;
  v.height = d.height;
  v.sigma = d.position_sigma;
  v.class_probabilities = d.class_probabilities;
  v.objectness = d.objectness;
  v.num_points = d.num_points;
  v.truncated = d.truncated;
  v.top_hidden = d.top_hidden;
  v.crop = held.crop;
  fuser_.Add(v);
}

ObjectsSnapshot StationObjects::Snapshot(const Placer& placer, int optimization) {
  std::lock_guard<std::mutex> lock(mu_);
  const Time now = clock_->Now();
  const auto start = std::chrono::steady_clock::now();
  const bool moved = optimization >= 0 && optimization != stats_.fused_for_optimization;
  // The rate limit bounds the cost of re-fusing everything; below
  // kCheapRefusion detections that costs ≲ 20 ms (≈ 1 µs a detection,
  // docs/benchmarks.md), so every optimisation is followed at once (objects4:
  // otherwise a snapshot taken within the interval after the final
  // optimisation, e.g. the bundle's, keeps views at superseded poses).
  constexpr size_t kCheapRefusion = 20000;
  const bool may_refuse = !last_refusion_ || held_.size() <= kCheapRefusion ||
                          now - *last_refusion_ >= options_.min_refuse_interval;
  if (moved && may_refuse) {
    fuser_.Clear();
    fused_ = 0;
    last_refusion_ = now;
    stats_.fused_for_optimization = optimization;
    ++stats_.refusions;
    ++version_;
  }
  const size_t before = fused_;
  for (; fused_ < held_.size(); ++fused_) Fuse(held_[fused_], placer);
  if (fused_ > before) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    stats_.last_fusion_ms = ms;
    stats_.views_per_second = ms > 0.0 ? (fused_ - before) / (ms * 1e-3) : 0.0;
  }
  ObjectsSnapshot snap;
  snap.version = version_;
  std::vector<FusedObject> objects = fuser_.Objects();
  const std::vector<int> ids = AssignIds(objects);
  for (size_t i = 0; i < objects.size(); ++i)
    snap.objects.push_back({ids[i], std::move(objects[i])});
  snap.stats = stats_;
  snap.stats.detections = held_.size();
  snap.stats.fusion = fuser_.stats();
  return snap;
}

std::vector<int> StationObjects::AssignIds(const std::vector<FusedObject>& objects) {
  // (votes, object, previous id): the largest vote first, then the older id.
  std::vector<std::tuple<int, size_t, int>> votes;
  for (size_t i = 0; i < objects.size(); ++i) {
    std::map<int, int> count;
    for (const ViewKey& key : objects[i].members) {
      if (const auto it = view_ids_.find(key); it != view_ids_.end()) ++count[it->second];
    }
    for (const auto& [id, n] : count) votes.emplace_back(n, i, id);
  }
  std::sort(votes.begin(), votes.end(), [](const auto& a, const auto& b) {
    if (std::get<0>(a) != std::get<0>(b)) return std::get<0>(a) > std::get<0>(b);
    if (std::get<2>(a) != std::get<2>(b)) return std::get<2>(a) < std::get<2>(b);
    return std::get<1>(a) < std::get<1>(b);
  });
  std::vector<int> ids(objects.size(), 0);
  std::set<int> taken;
  for (const auto& [n, i, id] : votes) {
    if (ids[i] != 0 || taken.contains(id)) continue;
    ids[i] = id;
    taken.insert(id);
  }
  for (size_t i = 0; i < objects.size(); ++i) {
    if (ids[i] == 0) ids[i] = next_id_++;
    for (const ViewKey& key : objects[i].members) view_ids_[key] = ids[i];
  }
  return ids;
}

uint64_t StationObjects::version() const {
  std::lock_guard<std::mutex> lock(mu_);
  return version_;
}

StationObjectsStats StationObjects::Stats() const {
  std::lock_guard<std::mutex> lock(mu_);
  StationObjectsStats s = stats_;
  s.detections = held_.size();
  s.fusion = fuser_.stats();
  return s;
}

}  // namespace cartomatic::gcs
