#include "shared/mapping/loop_closure.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <utility>

namespace cartomatic::mapping {
namespace {

double Since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

bool IsClosure(const PoseGraphEdge& e) { return e.kind != EdgeKind::kOdometry; }

}  // namespace

Status ValidateLoopClosureOptions(const LoopClosureOptions& o) {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  auto bad = [](const char* field, const char* why) {
    return InvalidArgumentError(std::string("loop_closure.") + field + ": " + why);
  };
  if (o.submap_keyframes < 1) return bad("submap_keyframes", "must be at least 1");
  if (!positive(o.resolution)) return bad("resolution", "must be > 0");
  if (!positive(o.distance_radius)) return bad("distance_radius", "must be > 0");
  if (!positive(o.insertion.max_insert_range)) {
    return bad("insertion.max_insert_range", "must be > 0");
  }
  if (!(o.min_linear_window >= 0.0) || !(o.max_linear_window >= o.min_linear_window)) {
    return bad("min_linear_window", "windows must satisfy 0 <= min <= max");
  }
  if (!(o.min_angular_window >= 0.0) || !(o.max_angular_window >= o.min_angular_window) ||
      o.max_angular_window > 3.15) {
    return bad("min_angular_window", "windows must satisfy 0 <= min <= max <= pi");
  }
  if (!(o.linear_window_growth >= 0.0) || !(o.angular_window_growth >= 0.0)) {
    return bad("linear_window_growth", "growth must be >= 0");
  }
  if (!(o.candidate_distance >= 0.0)) return bad("candidate_distance", "must be >= 0");
  if (o.min_sequence_gap < 0) return bad("min_sequence_gap", "must be >= 0");
  if (o.max_searches_per_keyframe < 0) return bad("max_searches_per_keyframe", "must be >= 0");
  if (o.search_every < 1) return bad("search_every", "must be at least 1");
  if (!positive(o.max_refined_distance)) return bad("max_refined_distance", "must be > 0");
  for (auto [name, v] : {std::pair{"odometry_sigma_xy", o.odometry_sigma_xy},
                         {"odometry_sigma_theta", o.odometry_sigma_theta},
                         {"closure_sigma_xy", o.closure_sigma_xy},
                         {"closure_sigma_theta", o.closure_sigma_theta},
                         {"max_closure_chi2", o.max_closure_chi2}}) {
    if (!positive(v)) return bad(name, "must be > 0");
  }
  if (!(o.low_confidence_factor >= 1.0)) return bad("low_confidence_factor", "must be >= 1");
  if (o.optimize_every < 1) return bad("optimize_every", "must be at least 1");
  if (o.max_built_submap_bytes < 0) return bad("max_built_submap_bytes", "must be >= 0");
  if (!(o.solve_on_correction >= 0.0)) return bad("solve_on_correction", "must be >= 0");
  if (Status s = ValidateSearchOptions(o.search); !s.ok()) {
    return s.WithContext("loop_closure.search");
  }
  if (Status s = ValidateSearchFieldOptions(o.field); !s.ok()) {
    return s.WithContext("loop_closure.field");
  }
  return Status::Ok();
}

LoopClosure::LoopClosure(const LoopClosureOptions& options) : options_(options) {}
LoopClosure::~LoopClosure() = default;

Eigen::Matrix3d LoopClosure::Information(double sigma_xy, double sigma_theta) const {
  const double ixy = 1.0 / (sigma_xy * sigma_xy);
  return Eigen::Vector3d(ixy, ixy, 1.0 / (sigma_theta * sigma_theta)).asDiagonal();
}

std::optional<int> LoopClosure::node(int trajectory, int64_t sequence) const {
  const auto t = trajectories_.find(trajectory);
  if (t == trajectories_.end()) return std::nullopt;
  const auto n = t->second.nodes.find(sequence);
  if (n == t->second.nodes.end()) return std::nullopt;
  return n->second;
}

Result<bool> LoopClosure::AddKeyframe(const LoopClosureKeyframe& keyframe) {
  if (node(keyframe.trajectory, keyframe.sequence)) {
    return InvalidArgumentError("keyframe " + std::to_string(keyframe.sequence) +
                                " of trajectory " + std::to_string(keyframe.trajectory) +
                                " was already added");
  }
  const bool first_trajectory = trajectories_.empty();
  Trajectory& t = trajectories_[keyframe.trajectory];
  const bool first_of_trajectory = t.nodes.empty();
  const bool extends = first_of_trajectory || keyframe.sequence > t.last_sequence;

  // Neighbours in sequence order: the prediction and the odometry edges.
  const auto next = t.nodes.upper_bound(keyframe.sequence);
  std::optional<int> before, after;
  if (next != t.nodes.begin()) before = std::prev(next)->second;
  if (next != t.nodes.end()) after = next->second;
  Pose2 initial = keyframe.pose;
  if (before) {
    initial = pose(*before) * Between(keyframes_[*before].pose, keyframe.pose);
  } else if (after) {
    initial = pose(*after) * Between(keyframes_[*after].pose, keyframe.pose);
  }
  const bool fixed = first_of_trajectory && (options_.anchor_trajectories || first_trajectory);
  const int id = graph_.AddNode(initial, fixed);
  keyframes_.push_back(keyframe);
  t.nodes[keyframe.sequence] = id;
  ++stats_.keyframes;

  // before -> keyframe and keyframe -> after, each weighted by the
  // confidence of the later keyframe's match.
  const std::pair<std::optional<int>, std::optional<int>> pairs[2] = {{before, id}, {id, after}};
  for (const auto& [from, to] : pairs) {
    if (!from || !to) continue;
    const LoopClosureKeyframe& a = keyframes_[*from];
    const LoopClosureKeyframe& b = keyframes_[*to];
    const double factor = b.low_confidence ? options_.low_confidence_factor : 1.0;
    PoseGraphEdge e;
    e.from = *from;
    e.to = *to;
    e.measurement = Between(a.pose, b.pose);
    e.information =
        Information(options_.odometry_sigma_xy * factor, options_.odometry_sigma_theta * factor);
    e.kind = EdgeKind::kOdometry;
    if (Status st = graph_.AddEdge(e); !st.ok()) return st;
  }
  if (extends) {
    if (before)
      t.travelled += Between(keyframes_[*before].pose, keyframe.pose).translation().norm();
    t.last_sequence = keyframe.sequence;
  }

  const auto t0 = std::chrono::steady_clock::now();
  if (!extends || t.extended % options_.search_every == 0) SearchClosures(id);
  if (extends) {
    ++t.extended;
    AddToSubmap(t, id);
  }
  stats_.search_seconds += Since(t0);

  if (pending_closures_ >= options_.optimize_every || solve_now_) {
    Solve();
    return true;
  }
  return false;
}

void LoopClosure::AddToSubmap(Trajectory& t, int node) {
  t.open_submap.push_back(node);
  if (static_cast<int>(t.open_submap.size()) < options_.submap_keyframes) return;
  auto submap = std::make_unique<Submap>();
  submap->trajectory = keyframes_[node].trajectory;
  submap->nodes = std::move(t.open_submap);
  t.open_submap.clear();
  submap->first_sequence = keyframes_[submap->nodes.front()].sequence;
  submap->last_sequence = keyframes_[submap->nodes.back()].sequence;
  submaps_.push_back(std::move(submap));
  ++stats_.submaps;
}

void LoopClosure::Build(Submap& submap) {
  if (submap.built) return;
  const auto t0 = std::chrono::steady_clock::now();
  submap.built = true;
  submap.anchor_at_build = pose(submap.nodes.front());
  Grid2D<uint8_t> obstacles;
  if (options_.submap_free_space) {
    const Eigen::Vector2d c = submap.anchor_at_build.translation();
    OccupancyGrid grid = OccupancyGrid::Covering(options_.resolution, c.array() - 1.0,
                                                 c.array() + 1.0, options_.occupancy);
    for (int n : submap.nodes) {
      const LoopClosureKeyframe& k = keyframes_[n];
      InsertScan(pose(n) * k.sensor_in_robot, k.scan, options_.insertion, &grid);
    }
    obstacles = Grid2D<uint8_t>(grid.limits(), 0);
    for (int j = 0; j < obstacles.height(); ++j) {
      for (int i = 0; i < obstacles.width(); ++i) {
        obstacles.at(i, j) = grid.IsObstacle(CellIndex(i, j)) ? 1 : 0;
      }
    }
  } else {
    std::vector<Eigen::Vector2d> world;
    Eigen::Vector2d lo = submap.anchor_at_build.translation(), hi = lo;
    for (int n : submap.nodes) {
      const Pose2 p = pose(n);
      for (const Eigen::Vector2f& q : keyframes_[n].points) {
        world.push_back(p * q.cast<double>());
        lo = lo.cwiseMin(world.back());
        hi = hi.cwiseMax(world.back());
      }
    }
    const double margin = options_.distance_radius + 2 * options_.resolution;
    const Eigen::Vector2d origin = lo.array() - margin;
    const int w = static_cast<int>(std::ceil((hi.x() - origin.x() + margin) / options_.resolution));
    const int h = static_cast<int>(std::ceil((hi.y() - origin.y() + margin) / options_.resolution));
    obstacles = Grid2D<uint8_t>(MapLimits(options_.resolution, origin, w, h), 0);
    for (const Eigen::Vector2d& q : world) {
      const CellIndex c = obstacles.limits().WorldToCell(q);
      if (obstacles.limits().Contains(c)) obstacles.at(c.x(), c.y()) = 1;
    }
  }
  submap.distance.emplace(DistanceMap::ComputeExact(obstacles, options_.distance_radius));
  submap.field.emplace(SearchField::FromDistanceMap(*submap.distance, options_.field));
  // The distance map's floats and obstacle bytes, and the field's levels.
  submap.bytes = obstacles.limits().num_cells() * static_cast<int64_t>(sizeof(float) + 1);
  for (int h = 0; h < submap.field->levels(); ++h) {
    submap.bytes += submap.field->level(h).limits().num_cells();
  }
  if (submap.last_used == 0) {  // The first build (a rebuild was searched before).
    stats_.submap_cells += obstacles.limits().num_cells();
  }
  ++stats_.submap_builds;
  stats_.built_submap_bytes += submap.bytes;
  stats_.peak_built_submap_bytes =
      std::max(stats_.peak_built_submap_bytes, stats_.built_submap_bytes);
  ReleaseSubmaps(submap);
  stats_.submap_seconds += Since(t0);
}

void LoopClosure::ReleaseSubmaps(const Submap& keep) {
  if (options_.max_built_submap_bytes <= 0) return;
  while (stats_.built_submap_bytes > options_.max_built_submap_bytes) {
    Submap* oldest = nullptr;
    for (const std::unique_ptr<Submap>& s : submaps_) {
      if (!s->built || s.get() == &keep) continue;
      if (oldest == nullptr || s->last_used < oldest->last_used) oldest = s.get();
    }
    if (oldest == nullptr) return;  // `keep` alone is over the bound.
    oldest->built = false;
    oldest->field.reset();
    oldest->distance.reset();
    stats_.built_submap_bytes -= oldest->bytes;
    oldest->bytes = 0;
    ++stats_.submap_releases;
  }
}

void LoopClosure::SearchClosures(int node) {
  const LoopClosureKeyframe& kf = keyframes_[node];
  if (kf.points.empty() || options_.max_searches_per_keyframe == 0) return;
  Trajectory& t = trajectories_[kf.trajectory];
  const Pose2 estimate = pose(node);
  const double linear =
      std::min(options_.max_linear_window,
               options_.min_linear_window + options_.linear_window_growth * t.travelled);
  const double angular =
      std::min(options_.max_angular_window,
               options_.min_angular_window + options_.angular_window_growth * t.travelled);

  // Candidate submaps, nearest first (ties: finishing order).
  std::vector<std::pair<double, int>> candidates;
  for (int s = 0; s < static_cast<int>(submaps_.size()); ++s) {
    const Submap& sub = *submaps_[s];
    if (sub.trajectory == kf.trajectory &&
        kf.sequence - sub.last_sequence < options_.min_sequence_gap &&
        sub.first_sequence - kf.sequence < options_.min_sequence_gap) {
      continue;
    }
    double nearest = 1e300;
    for (int n : sub.nodes) {
      nearest = std::min(nearest, (pose(n).translation() - estimate.translation()).norm());
    }
    if (nearest <= options_.candidate_distance + linear) candidates.emplace_back(nearest, s);
  }
  std::sort(candidates.begin(), candidates.end());
  if (static_cast<int>(candidates.size()) > options_.max_searches_per_keyframe) {
    candidates.resize(options_.max_searches_per_keyframe);
  }

  CorrelativeSearchOptions search = options_.search;
  search.linear_window = linear;
  search.angular_window = angular;
  for (const auto& [distance, s] : candidates) {
    Submap& sub = *submaps_[s];
    Build(sub);
    sub.last_used = stats_.searches + 1;
    const int anchor = sub.nodes.front();
    // The keyframe's estimate in the submap's frame.
    const Pose2 center = sub.anchor_at_build * Between(pose(anchor), estimate);
    const CorrelativeMatch match = SearchPose(*sub.field, kf.points, center, search);
    ++stats_.searches;
    if (!match.found) continue;
    const ScanMatchResult refined =
        MatchScan(*sub.distance, kf.points, match.pose, options_.refine);
    const Pose2 off = Between(center, refined.pose);
    if (refined.score > options_.max_refined_distance || refined.low_confidence ||
        off.translation().norm() > linear * std::sqrt(2.0) + 1e-9 ||
        std::abs(off.theta()) > angular + 1e-9) {
      ++stats_.rejected_score;
      continue;
    }
    PoseGraphEdge e;
    e.from = anchor;
    e.to = node;
    e.measurement = Between(sub.anchor_at_build, refined.pose);
    e.information = Information(options_.closure_sigma_xy, options_.closure_sigma_theta);
    e.kind = sub.trajectory == kf.trajectory ? EdgeKind::kLoopClosure : EdgeKind::kInterRobot;
    e.robust = true;
    if (!graph_.AddEdge(e).ok()) continue;  // Cannot fail: nodes exist, information is SPD.
    ++stats_.closures_found;
    ++pending_closures_;
    t.closed = true;
    if (off.translation().norm() > options_.solve_on_correction ||
        std::abs(off.theta()) > 0.1 * options_.solve_on_correction) {
      solve_now_ = true;
    }
  }
}

PoseGraphSummary LoopClosure::Solve() {
  const auto t0 = std::chrono::steady_clock::now();
  PoseGraphSummary summary = graph_.Optimize(options_.solver);
  for (;;) {
    // Drop every closure the solution cannot explain, then solve again.
    int removed = 0;
    for (int e = static_cast<int>(graph_.edges().size()) - 1; e >= 0; --e) {
      if (IsClosure(graph_.edges()[e]) && graph_.ChiSquared(e) > options_.max_closure_chi2) {
        graph_.RemoveEdge(e);
        ++removed;
      }
    }
    if (removed == 0) break;
    stats_.rejected_residual += removed;
    const PoseGraphSummary again = graph_.Optimize(options_.solver);
    summary.iterations += again.iterations;
    summary.final_cost = again.final_cost;
    summary.converged = again.converged;
  }
  summary.edges = static_cast<int>(graph_.edges().size());
  const double seconds = Since(t0);
  summary.seconds = seconds;
  stats_.solve_seconds += seconds;
  stats_.max_solve_seconds = std::max(stats_.max_solve_seconds, seconds);
  ++stats_.optimizations;
  stats_.closures = 0;
  for (const PoseGraphEdge& e : graph_.edges()) stats_.closures += IsClosure(e);
  pending_closures_ = 0;
  solve_now_ = false;
  // The estimates now include the closures: the windows start small again.
  for (auto& [id, t] : trajectories_) {
    if (t.closed) t.travelled = 0.0;
    t.closed = false;
  }
  return summary;
}

PoseGraphSummary LoopClosure::Optimize() { return Solve(); }

}  // namespace cartomatic::mapping
