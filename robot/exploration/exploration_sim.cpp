#include "robot/exploration/exploration_sim.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <random>
#include <utility>

#include "robot/evaluation/coverage.h"
#include "shared/core/grid_traversal.h"
#include "shared/core/map_tiles.h"
#include "shared/core/wavefront.h"

namespace cartomatic::exploration {
namespace {

constexpr uint8_t kFreeCell = 0;
constexpr uint8_t kOccupiedCell = 100;
constexpr int kMaxRobots = 64;  // One bit per robot in the observation masks.

// The shared map and what the run measures on it.
class SharedMap {
 public:
  SharedMap(const ExplorationScene& scene, int robots)
      : weights_(scene.weights()),
        encoded_(scene.map_limits(), kUnknownCell),
        observers_(scene.map_limits(), 0),
        discovered_(static_cast<size_t>(robots), 0) {}

  const Grid2D<uint8_t>& encoded() const { return encoded_; }
  uint64_t version() const { return version_; }
  int64_t known_weight() const { return known_weight_; }
  // Per robot, the reachable weight of the cells it was the first to map.
  const std::vector<int64_t>& discovered() const { return discovered_; }

  // One beam of robot `robot` from `origin` to `end` (world); `hit`: it ended
  // on a wall, so the end cell is occupied.
  void InsertBeam(int robot, const Eigen::Vector2d& origin, const Eigen::Vector2d& end, bool hit) {
    const MapLimits& limits = encoded_.limits();
    const CellIndex last = limits.WorldToCell(end);
    const uint64_t bit = uint64_t{1} << robot;
    TraverseWorldSegment(limits, origin, end, [&](const CellIndex& c) {
      if (!limits.Contains(c)) return false;
      observers_.at(c) |= bit;
      const bool end_cell = (c == last).all();
      if (end_cell && hit) {
        Set(c, kOccupiedCell, robot);
      } else if (encoded_.at(c) == kUnknownCell) {
        Set(c, kFreeCell, robot);
      }
      return true;
    });
  }

  // Over the observed reachable area, the fraction observed by two robots or more.
  double Overlap() const {
    int64_t seen = 0, shared = 0;
    for (size_t k = 0; k < observers_.data().size(); ++k) {
      const uint64_t m = observers_.data()[k];
      if (m == 0) continue;
      seen += weights_.data()[k];
      if (std::popcount(m) >= 2) shared += weights_.data()[k];
    }
    return seen > 0 ? double(shared) / double(seen) : 0.0;
  }

 private:
  void Set(const CellIndex& c, uint8_t value, int robot) {
    uint8_t& v = encoded_.at(c);
    if (v == value) return;
    if (v == kUnknownCell) {
      known_weight_ += weights_.at(c);
      discovered_[robot] += weights_.at(c);
    }
    v = value;
    ++version_;
  }

  const Grid2D<int32_t>& weights_;
  Grid2D<uint8_t> encoded_;
  Grid2D<uint64_t> observers_;
  std::vector<int64_t> discovered_;
  uint64_t version_ = 0;
  int64_t known_weight_ = 0;
};

bool IsFrontierCell(const Grid2D<uint8_t>& encoded, const CellIndex& c) {
  if (encoded.ValueOr(c, kUnknownCell) != kFreeCell) return false;
  for (const CellIndex& d :
       {CellIndex(1, 0), CellIndex(-1, 0), CellIndex(0, 1), CellIndex(0, -1)}) {
    if (encoded.ValueOr(c + d, kUnknownCell) == kUnknownCell) return true;
  }
  return false;
}

// True when an occupied map cell lies within `radius_cells` of c (centres).
bool NearObstacle(const Grid2D<uint8_t>& encoded, const CellIndex& c, double radius_cells) {
  const int r = static_cast<int>(std::floor(radius_cells));
  const double r2 = radius_cells * radius_cells;
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      if (dx * dx + dy * dy > r2) continue;
      const uint8_t v = encoded.ValueOr(CellIndex(c.x() + dx, c.y() + dy), kUnknownCell);
      if (v != kUnknownCell && v >= kOccupiedCell) return true;
    }
  }
  return false;
}

struct Robot {
  Pose2 pose;
  double distance = 0.0;
  bool has_goal = false;
  CellIndex target = CellIndex(0, 0);
  std::vector<Eigen::Vector2d> path;  // Waypoints still ahead (world).
  size_t next = 0;                    // Index of the next waypoint.
  bool turned = false;                // Turned around at the current target already.
  bool turning = false;               // Spends this step turning.
  std::optional<uint64_t> failed_at;  // Map version at which ChooseTarget last found nothing.
};

Result<std::vector<Pose2>> DrawStartPoses(const ExplorationScene& scene,
                                          const ExplorationSimOptions& options) {
  const sim::World& world = scene.world();
  const Eigen::Vector2d centre = scene.start();
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  const double clearance = scene.options().robot_radius + 0.05;
  std::vector<Pose2> poses;
  for (int tries = 0; static_cast<int>(poses.size()) < options.robots; ++tries) {
    if (tries > 200000) {
      return FailedPreconditionError("cannot place " + std::to_string(options.robots) + " robots " +
                                     std::to_string(options.start_spacing) + " m apart within " +
                                     std::to_string(options.start_radius) +
                                     " m of the start point");
    }
    const Eigen::Vector2d d(unit(rng), unit(rng));
    if (d.squaredNorm() > 1.0) continue;
    const Eigen::Vector2d p = centre + options.start_radius * d;
    const double heading = angle(rng);
    if (world.Clearance(p) < clearance) continue;
    const Eigen::Vector2d to_p = p - centre;
    if (to_p.norm() > 0 &&
        world.ray_caster().Cast(centre, std::atan2(to_p.y(), to_p.x()), to_p.norm()).hit) {
      continue;  // Not in the start point's room.
    }
    const bool apart = std::all_of(poses.begin(), poses.end(), [&](const Pose2& q) {
      return (q.translation() - p).norm() >= options.start_spacing;
    });
    if (apart) poses.emplace_back(p, heading);
  }
  return poses;
}

}  // namespace

// ---------------------------------------------------------------------------

ExplorationScene::ExplorationScene(sim::World world, const ExplorationSceneOptions& options)
    : world_(std::move(world)), options_(options) {}

Result<ExplorationScene> ExplorationScene::Create(Grid2D<uint8_t> floor_plan,
                                                  const ExplorationSceneOptions& options) {
  if (options.map_subsample < 1 || options.robot_radius <= 0) {
    return InvalidArgumentError("map_subsample must be >= 1 and robot_radius > 0");
  }
  ExplorationScene scene(sim::World(std::move(floor_plan)), options);
  const sim::World& world = scene.world_;
  scene.start_ = options.start ? *options.start : world.MostClearPoint();
  const CellIndex start_cell = world.limits().WorldToCell(scene.start_);
  const CellIndex starts[] = {start_cell};
  scene.reachable_ = evaluation::ReachableArea(world.occupancy(), starts, options.robot_radius);
  const MapLimits& fine = world.limits();
  if (!scene.reachable_.ValueOr(start_cell, 0) ||
      world.Clearance(scene.start_) <= options.robot_radius) {
    return FailedPreconditionError("start point (" + std::to_string(scene.start_.x()) + ", " +
                                   std::to_string(scene.start_.y()) +
                                   ") is not where a robot fits");
  }
  const int f = options.map_subsample;
  const MapLimits map_limits(fine.resolution() * f, fine.origin(), (fine.width() + f - 1) / f,
                             (fine.height() + f - 1) / f);
  scene.weights_ = evaluation::CoverageWeights(scene.reachable_, map_limits);
  for (int32_t w : scene.weights_.data()) scene.reachable_cells_ += w;
  return scene;
}

Status ValidateExplorationSimOptions(const ExplorationSimOptions& o) {
  if (o.robots < 1 || o.robots > kMaxRobots) {
    return InvalidArgumentError("robots must be in 1.." + std::to_string(kMaxRobots) + ", got " +
                                std::to_string(o.robots));
  }
  if (!(o.speed > 0) || !(o.time_step > 0) || !(o.max_time > 0) || !(o.sensor_range > 0) ||
      !(o.beam_increment > 0) || !(o.field_of_view > 0) || !(o.coverage_period > 0) ||
      !(o.replan_period > 0)) {
    return InvalidArgumentError(
        "speed, time_step, max_time, sensor_range, beam_increment, field_of_view, "
        "coverage_period and replan_period must be positive");
  }
  if (o.start_radius < 0 || o.start_spacing < 0) {
    return InvalidArgumentError("start_radius and start_spacing must not be negative");
  }
  for (size_t k = 0; k < o.snapshot_coverage.size(); ++k) {
    const double f = o.snapshot_coverage[k];
    if (!(f > 0) || (k > 0 && !(f > o.snapshot_coverage[k - 1]))) {
      return InvalidArgumentError("snapshot_coverage must be positive and ascending, got " +
                                  std::to_string(f) + " at " + std::to_string(k));
    }
  }
  return CreateAllocator(o.strategy, o.allocator).status();
}

std::string_view SimEndName(SimEnd end) {
  switch (end) {
    case SimEnd::kCoverageReached:
      return "coverage";
    case SimEnd::kNoFrontier:
      return "no_frontier";
    case SimEnd::kTimeLimit:
      return "time_limit";
  }
  return "?";
}

namespace {

// Cells from `start` down the wave to one of its sources (both included): each
// step goes to a neighbour on a shortest path (d(n) + step = d(c)), the
// cheapest on ties. Empty when `start` is not reached.
std::vector<CellIndex> DescendWave(const Wavefront& wave, const Grid2D<uint8_t>& passable,
                                   const CellIndex& start) {
  if (wave.Distance(start) == Wavefront::kUnreached) return {};
  const double res = passable.limits().resolution();
  std::vector<CellIndex> path = {start};
  CellIndex c = start;
  while (wave.Distance(c) > 0.0f) {
    CellIndex best = c;
    double best_total = std::numeric_limits<double>::infinity();
    const double here = wave.Distance(c);
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0) continue;
        const CellIndex n(c.x() + dx, c.y() + dy);
        const double d = wave.Distance(n);
        if (d == Wavefront::kUnreached || d >= here) continue;
        // Wavefront's rule: a diagonal is allowed unless both cells it passes
        // between are blocked.
        if (dx != 0 && dy != 0 && !passable.ValueOr(CellIndex(c.x() + dx, c.y()), 0) &&
            !passable.ValueOr(CellIndex(c.x(), c.y() + dy), 0)) {
          continue;
        }
        const double total = d + res * (dx != 0 && dy != 0 ? std::numbers::sqrt2 : 1.0);
        if (total < best_total) {
          best_total = total;
          best = n;
        }
      }
    }
    CARTO_CHECK(!(best == c).all());  // Distances strictly decrease towards the source.
    c = best;
    path.push_back(c);
  }
  return path;
}

}  // namespace

std::vector<CellIndex> ShortestPath(const Grid2D<uint8_t>& passable, const CellIndex& from,
                                    const CellIndex& to) {
  if (!passable.ValueOr(from, 0) || !passable.ValueOr(to, 0)) return {};
  // The wave from the goal, stopped at the start: every cell closer than the
  // start is exact, and so is every cell of a shortest path.
  const CellIndex sources[] = {to};
  const Wavefront wave = Wavefront::Propagate(passable, sources, {}, from);
  return DescendWave(wave, passable, from);
}

std::vector<CellIndex> ShortestPathFromWave(const Wavefront& from_wave,
                                            const Grid2D<uint8_t>& passable, const CellIndex& to) {
  if (!passable.ValueOr(to, 0)) return {};
  std::vector<CellIndex> path = DescendWave(from_wave, passable, to);
  std::reverse(path.begin(), path.end());
  return path;
}

Result<ExplorationSimResult> RunExplorationSim(const ExplorationScene& scene,
                                               const ExplorationSimOptions& options) {
  CARTO_RETURN_IF_ERROR(ValidateExplorationSimOptions(options));
  Result<std::unique_ptr<FrontierAllocator>> allocator =
      CreateAllocator(options.strategy, options.allocator);
  CARTO_RETURN_IF_ERROR(allocator.status());
  Result<std::vector<Pose2>> starts = DrawStartPoses(scene, options);
  CARTO_RETURN_IF_ERROR(starts.status());

  const sim::World& world = scene.world();
  const MapLimits& limits = scene.map_limits();
  const int n = options.robots;
  const double res = limits.resolution();
  const double radius_cells = scene.options().robot_radius / res;
  const int replan_steps =
      std::max(1, static_cast<int>(std::lround(options.replan_period / options.time_step)));
  const double total_weight = static_cast<double>(std::max<int64_t>(1, scene.reachable_cells()));
  ExplorationMapOptions map_options;
  map_options.robot_radius = scene.options().robot_radius;

  ExplorationSimResult result;
  result.start_poses = *starts;
  SharedMap map(scene, n);
  std::vector<Robot> robots(n);
  std::vector<FrontierBlacklist> blacklists(n, FrontierBlacklist(options.blacklist));
  for (int i = 0; i < n; ++i) robots[i].pose = (*starts)[i];

  const int beams =
      std::max(1, static_cast<int>(options.field_of_view / options.beam_increment) + 1);
  // A hit ends where the beam enters the wall cell; half a floor-plan cell
  // further is inside it, so the end cell is the wall's.
  const double into_wall = 0.5 * world.limits().resolution();
  // Noise-free sensing of a static world: the same pose gives the same beams,
  // and inserting them again changes nothing (map or observers), so a robot
  // that has not moved or turned since its last scan is skipped.
  std::vector<std::optional<Pose2>> sensed_at(n);
  auto sense = [&](int i) {
    const Pose2& pose = robots[i].pose;
    if (sensed_at[i] && sensed_at[i]->translation() == pose.translation() &&
        sensed_at[i]->theta() == pose.theta()) {
      return;
    }
    sensed_at[i] = pose;
    const Eigen::Vector2d origin = pose.translation();
    const double first = pose.theta() - 0.5 * options.field_of_view;
    for (int k = 0; k < beams; ++k) {
      const double a = first + k * options.beam_increment;
      const RayHit hit = world.ray_caster().Cast(origin, a, options.sensor_range);
      const double range = hit.hit ? hit.range + into_wall : hit.range;
      map.InsertBeam(i, origin, origin + range * Eigen::Vector2d(std::cos(a), std::sin(a)),
                     hit.hit);
    }
  };
  auto coverage = [&] { return static_cast<double>(map.known_weight()) / total_weight; };

  double now = 0.0;
  int step = 0;
  double next_sample = 0.0;
  auto record = [&](bool force) {
    const double c = coverage();
    if (!result.time_to_90 && c >= 0.90) {
      result.time_to_90 = now;
      result.steps_to_90 = step;
    }
    if (!result.time_to_99 && c >= 0.99) {
      result.time_to_99 = now;
      result.steps_to_99 = step;
    }
    if (force || now >= next_sample - 1e-9) {
      result.coverage.push_back({now, c});
      next_sample += options.coverage_period;
    }
  };

  for (int i = 0; i < n; ++i) sense(i);
  record(false);

  std::optional<ExplorationMap> exploration_map;
  uint64_t exploration_map_version = 0;
  std::vector<CellIndex> cells(n);
  auto robot_cell = [&](int i) { return limits.WorldToCell(robots[i].pose.translation()); };
  auto drop_goal = [&](Robot& r) {
    r.has_goal = false;
    r.path.clear();
    r.next = 0;
    r.turned = false;
  };
  auto blacklist = [&](int i) {
    blacklists[i].Add(limits.CellCenter(robots[i].target), TimeFromSeconds(now));
    ++result.blacklisted;
    drop_goal(robots[i]);
  };

  // Kept where a run with that stop_coverage stops (the check just below).
  auto keep_map = [&] {
    const double f = options.snapshot_coverage[result.snapshots.size()];
    result.snapshots.push_back({f, coverage() >= f, now, map.encoded()});
  };

  result.end = SimEnd::kTimeLimit;
  while (true) {
    while (result.snapshots.size() < options.snapshot_coverage.size() &&
           coverage() >= options.snapshot_coverage[result.snapshots.size()]) {
      keep_map();
    }
    if (coverage() >= options.stop_coverage) {
      result.end = SimEnd::kCoverageReached;
      break;
    }
    if (now >= options.max_time - 1e-9) break;
    const Grid2D<uint8_t>& encoded = map.encoded();

    // Decisions, in robot order, each with everyone's current position. A
    // goal explored meanwhile is replaced at decision ticks only, so the
    // robots that re-decide share one snapshot (frontiers, robot wavefronts).
    const bool tick = step % replan_steps == 0;
    std::vector<int> deciders;
    for (int i = 0; i < n; ++i) {
      Robot& r = robots[i];
      r.turning = false;
      if (r.has_goal && r.next >= r.path.size()) {  // Arrived.
        if (!IsFrontierCell(encoded, r.target)) {
          drop_goal(r);
        } else if (!r.turned) {  // Still open: look into the blind sector once.
          r.turned = true;
          r.turning = true;
          r.pose = Pose2(r.pose.translation(), r.pose.theta() + std::numbers::pi);
          continue;
        } else {
          blacklist(i);
        }
      }
      if (r.has_goal && tick && !IsFrontierCell(encoded, r.target)) drop_goal(r);
      if (r.has_goal) continue;
      if (r.failed_at && (*r.failed_at == map.version() || !tick)) continue;  // Idle.
      deciders.push_back(i);
    }
    if (!deciders.empty()) {
      if (!exploration_map || exploration_map_version != map.version()) {
        exploration_map = BuildExplorationMap(encoded, map_options);
        exploration_map_version = map.version();
      }
      for (int k = 0; k < n; ++k) cells[k] = robot_cell(k);
      TargetSelectionOptions selection = options.selection;
      selection.keep_robot_wavefronts = true;  // The chosen paths come from them.
      const TargetSelectionSnapshot snapshot =
          PrepareTargetSelection(*exploration_map, cells, selection);
      for (int i : deciders) {
        Robot& r = robots[i];
        const Result<TargetChoice> choice = ChooseTarget(
            *exploration_map, snapshot, i, blacklists[i], TimeFromSeconds(now), **allocator);
        if (!choice.ok()) {
          r.failed_at = map.version();
          continue;
        }
        r.failed_at.reset();
        const CellIndex from = snapshot.robot_cells[i];
        const std::vector<CellIndex> path =
            snapshot.robot_waves.empty()
                ? ShortestPath(exploration_map->passable, from, choice->frontier.target)
                : ShortestPathFromWave(snapshot.robot_waves[i], exploration_map->passable,
                                       choice->frontier.target);
        ++result.decisions;
        r.target = choice->frontier.target;
        r.has_goal = true;
        if (path.empty()) {  // Cannot happen with a finite cost; be safe.
          blacklist(i);
          continue;
        }
        r.path.clear();
        for (const CellIndex& c : path) r.path.push_back(limits.CellCenter(c));
        // The first waypoint is the robot's own cell: skip it unless snapped.
        r.next = (path.front() == cells[i]).all() ? 1 : 0;
      }
    }

    // Motion at constant speed along the waypoints.
    for (int i = 0; i < n; ++i) {
      Robot& r = robots[i];
      if (!r.has_goal || r.turning) continue;
      double budget = options.speed * options.time_step;
      while (budget > 1e-12 && r.next < r.path.size()) {
        const Eigen::Vector2d& w = r.path[r.next];
        const Eigen::Vector2d d = w - r.pose.translation();
        const double len = d.norm();
        if (len < 1e-12) {
          ++r.next;
          continue;
        }
        if (NearObstacle(encoded, limits.WorldToCell(w), radius_cells)) {
          drop_goal(r);  // A newly mapped obstacle is in the way: choose again.
          break;
        }
        const double heading = std::atan2(d.y(), d.x());
        const double move = std::min(budget, len);
        if (world.ray_caster().Cast(r.pose.translation(), heading, move).hit) {
          blacklist(i);  // The map let the path through a wall.
          break;
        }
        r.pose = Pose2(r.pose.translation() + (move / len) * d, heading);
        r.distance += move;
        budget -= move;
        if (move >= len) ++r.next;
      }
    }

    for (int i = 0; i < n; ++i) sense(i);
    now += options.time_step;
    ++step;
    record(false);

    const bool idle = std::all_of(robots.begin(), robots.end(), [&](const Robot& r) {
      return !r.has_goal && r.failed_at && *r.failed_at == map.version();
    });
    if (idle) {
      result.end = SimEnd::kNoFrontier;
      break;
    }
  }

  if (result.coverage.empty() || result.coverage.back().time != now) record(true);
  result.end_time = now;
  result.steps = step;
  result.final_coverage = coverage();
  for (const Robot& r : robots) {
    result.robot_distances.push_back(r.distance);
    result.total_distance += r.distance;
  }
  result.overlap = map.Overlap();
  for (int64_t w : map.discovered()) result.robot_discovered.push_back(double(w) / total_weight);
  result.map = map.encoded();
  while (result.snapshots.size() < options.snapshot_coverage.size()) keep_map();
  return result;
}

}  // namespace cartomatic::exploration
