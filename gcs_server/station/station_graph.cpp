#include "gcs_server/station/station_graph.h"

#include <algorithm>
#include <chrono>

namespace cartomatic::gcs {
namespace {

// Keyframes taken from the queue per step: the final request and the sink's
// view of what is pending stay fresh while a long backlog (a resumed mission)
// is worked through.
constexpr size_t kBatch = 16;
constexpr int kBusyShare = 4;

double MillisSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

StationGraph::StationGraph(const StationGraphOptions& options, const Clock* clock, MapSink sink)
    : options_(options), clock_(clock), sink_(std::move(sink)), worker_([this] { Run(); }) {}

StationGraph::~StationGraph() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void StationGraph::Add(int robot, const Keyframe& keyframe) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    queue_.emplace_back(robot, keyframe);
    ++added_;
    if (finish_requested_) {
      final_outstanding_ = true;
      status_.final = false;
    }
  }
  cv_.notify_all();
}

void StationGraph::Finish() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    finish_requested_ = true;
    final_outstanding_ = true;
  }
  cv_.notify_all();
}

bool StationGraph::WaitFinal(Duration timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  if (!finish_requested_) return true;
  // Every keyframe added before the call, not those that come while waiting.
  const uint64_t target = added_;
  cv_.wait_for(lock, timeout, [&] { return final_through_ >= target || stop_; });
  return final_through_ >= target;
}

bool StationGraph::FinalApplied() const {
  std::lock_guard<std::mutex> lock(mu_);
  return finish_requested_ && final_through_ >= added_;
}

Pose2 StationGraph::Corrected(int robot, const Keyframe& keyframe) const {
  return CorrectedAt(robot, keyframe.stamp, keyframe.pose);
}

Pose2 StationGraph::CorrectedAt(int robot, Time stamp, const Pose2& front_end) const {
  std::lock_guard<std::mutex> lock(mu_);
  return corrections_.CorrectedAt(robot, stamp, front_end);
}

std::vector<std::pair<int, Keyframe>> StationGraph::Pending() const {
  std::lock_guard<std::mutex> lock(mu_);
  return {queue_.begin(), queue_.end()};
}

MapOptimization StationGraph::status() const {
  std::lock_guard<std::mutex> lock(mu_);
  return status_;
}

void StationGraph::Run() {
  mapping::FleetGraphMap graph(options_.graph);
  auto last = std::chrono::steady_clock::now() - options_.min_interval;
  bool changed = false;  // Keyframes added since the last optimisation.
  Duration interval = options_.min_interval;
  for (;;) {
    std::vector<std::pair<int, Keyframe>> batch;
    bool final_now = false;
    {
      std::unique_lock<std::mutex> lock(mu_);
      // Wake for work, or when a live optimisation comes due.
      cv_.wait_for(lock, std::chrono::milliseconds(200),
                   [this] { return stop_ || !queue_.empty() || final_outstanding_; });
      if (stop_) return;
      while (!queue_.empty() && batch.size() < kBatch) {
        batch.push_back(std::move(queue_.front()));
        queue_.pop_front();
        ++taken_;
      }
      final_now = final_outstanding_ && queue_.empty();
    }
    for (const auto& [robot, keyframe] : batch) {
      // A keyframe the graph refuses was refused by the live map too.
      if (graph.Add(robot, keyframe).ok()) changed = true;
    }
    if (final_now) {
      Optimize(graph, /*final=*/true);
      changed = false;
      last = std::chrono::steady_clock::now();
    } else if (changed && std::chrono::steady_clock::now() - last >= interval) {
      const auto t0 = std::chrono::steady_clock::now();
      Optimize(graph, /*final=*/false);
      changed = false;
      last = std::chrono::steady_clock::now();
      // The worker spends at most 1 / kBusyShare of its time on live
      // optimisations: the searches keep up with the robots.
      interval = std::max<Duration>(options_.min_interval,
                                    std::chrono::duration_cast<Duration>(kBusyShare * (last - t0)));
    }
  }
}

void StationGraph::Optimize(mapping::FleetGraphMap& graph, bool final) {
  if (graph.num_keyframes() == 0) {
    std::lock_guard<std::mutex> lock(mu_);
    if (final) final_through_ = taken_;
    if (final && queue_.empty()) {
      final_outstanding_ = false;
      status_.final = true;
    }
    cv_.notify_all();
    return;
  }
  const auto t0 = std::chrono::steady_clock::now();
  graph.Optimize();
  const double solve_ms = MillisSince(t0);
  const auto t1 = std::chrono::steady_clock::now();
  mapping::GlobalMap map = graph.BuildMap();
  const double rebuild_ms = MillisSince(t1);

  PoseCorrections corrections = PoseCorrections::FromTrajectories(graph.Trajectories());
  const mapping::FleetGraphStats stats = graph.stats();
  MapOptimization status;
  uint64_t through = 0;  // Keyframes taken from the queue: all in this map.
  {
    std::lock_guard<std::mutex> lock(mu_);
    through = taken_;
    corrections_ = std::move(corrections);
    status_.keyframes = stats.keyframes;
    status_.closures = stats.closures;
    status_.inter_robot_closures = stats.inter_robot_closures;
    ++status_.optimizations;
    status_.last_solve_ms = solve_ms;
    status_.max_solve_ms = std::max(status_.max_solve_ms, solve_ms);
    status_.last_rebuild_ms = rebuild_ms;
    if (stats.last_optimized_t) status_.last_t = TimeFromSeconds(*stats.last_optimized_t);
    status_.last_wall = clock_->Now();
    status_.queued = static_cast<int>(queue_.size());
    status_.submap_mb = static_cast<double>(stats.built_submap_bytes) / (1 << 20);
    status_.peak_submap_mb = static_cast<double>(stats.peak_built_submap_bytes) / (1 << 20);
    status_.submap_releases = stats.submap_releases;
    status = status_;
    status.final = final;
  }
  sink_(std::move(map), status);
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (final) final_through_ = through;
    if (final && queue_.empty()) {
      final_outstanding_ = false;
      status_.final = true;
    }
  }
  cv_.notify_all();
}

}  // namespace cartomatic::gcs
