#include "robot/planning/lattice_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>

#include "shared/core/wavefront.h"

namespace cartomatic::planning {
namespace {

constexpr uint32_t kNoNode = std::numeric_limits<uint32_t>::max();
constexpr uint8_t kClear = 0;    // Every point of the cell is clear.
constexpr uint8_t kMixed = 1;    // Some points are: test the samples one by one.
constexpr uint8_t kBlocked = 2;  // No point of the cell is clear.
// Worst ratio of the 8-connected (octile) length to the Euclidean length, at
// 22.5°: sqrt(4 - 2 sqrt(2)). Dividing the wavefront distance by it keeps the
// heuristic below the length of any path at any heading.
const double kOctileRatio = std::sqrt(4.0 - 2.0 * std::numbers::sqrt2);

std::string Where(const Eigen::Vector2d& p) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "(%.2f, %.2f)", p.x(), p.y());
  return buffer;
}

double Ms(Duration d) { return ToSeconds(d) * 1e3; }

}  // namespace

double MinTravelTime(double distance, double speed, double top_speed, double acceleration) {
  if (distance <= 0.0) return 0.0;
  const double stop = speed * speed / (2.0 * acceleration);
  if (distance <= stop) return distance / top_speed;  // Overshoots; D / top is still a bound.
  // Accelerate to a peak, then brake to rest at the goal (trapezoid or triangle).
  const double peak = std::sqrt(acceleration * distance + 0.5 * speed * speed);
  if (peak <= top_speed) return (2.0 * peak - speed) / acceleration;
  const double ramps = (2.0 * top_speed * top_speed - speed * speed) / (2.0 * acceleration);
  return (2.0 * top_speed - speed) / acceleration + (distance - ramps) / top_speed;
}

std::string_view HeuristicName(Heuristic heuristic) {
  switch (heuristic) {
    case Heuristic::kNone:
      return "none";
    case Heuristic::kEuclidean:
      return "euclidean";
    case Heuristic::kWavefront:
      return "wavefront";
  }
  return "?";
}

std::string_view PlanOutcomeName(PlanOutcome outcome) {
  switch (outcome) {
    case PlanOutcome::kOk:
      return "ok";
    case PlanOutcome::kStartOccupied:
      return "start_occupied";
    case PlanOutcome::kGoalOccupied:
      return "goal_occupied";
    case PlanOutcome::kNoPath:
      return "no_path";
    case PlanOutcome::kBudgetExceeded:
      return "budget_exceeded";
  }
  return "?";
}

Status PlanResult::status() const {
  switch (outcome) {
    case PlanOutcome::kOk:
      return Status::Ok();
    case PlanOutcome::kStartOccupied:
    case PlanOutcome::kGoalOccupied:
      return FailedPreconditionError(message);
    case PlanOutcome::kNoPath:
      return NotFoundError(message);
    case PlanOutcome::kBudgetExceeded:
      return Status(StatusCode::kDeadlineExceeded, message);
  }
  return InternalError(message);
}

Grid2D<uint8_t> PlanningObstacles(const Grid2D<uint8_t>& occupancy, uint8_t free_threshold) {
  Grid2D<uint8_t> obstacles(occupancy.limits(), 0);
  for (size_t i = 0; i < occupancy.data().size(); ++i) {
    obstacles.data()[i] = occupancy.data()[i] > free_threshold ? 1 : 0;
  }
  return obstacles;
}

LatticePlanner::LatticePlanner(const DistanceMap& distance_map,
                               const LatticePlannerOptions& options, const Clock* clock)
    : options_(options),
      clock_(clock),
      primitives_(MotionPrimitiveSet::Build(options.lattice)),
      fine_distance_(distance_map.distances()) {
  CARTO_CHECK(distance_map.max_distance() >= options.inflation_radius);
  CARTO_CHECK(options.penalty_weight >= 0.0 && options.penalty_distance > 0.0);
  if (clock_ == nullptr) clock_ = &own_clock_.emplace();
  CARTO_CHECK(options.free_space_table_radius >= 0);
  CARTO_CHECK(primitives_.all().size() <= 32767);  // Node::primitive is 16 bits.
  if (options.free_space_table_radius > 0) {
    free_space_ = SharedFreeSpaceCostTable(primitives_, options.free_space_table_radius);
  }

  const MapLimits& fine = fine_distance_.limits();
  const double res = options.lattice.resolution;
  const int width = static_cast<int>(std::ceil(fine.width() * fine.resolution() / res - 1e-9));
  const int height = static_cast<int>(std::ceil(fine.height() * fine.resolution() / res - 1e-9));
  lattice_limits_ = MapLimits(res, fine.origin(), width, height);
  passable_ = Grid2D<uint8_t>(lattice_limits_, 0);
  wave_passable_ = Grid2D<uint8_t>(lattice_limits_, 0);
  cell_class_ = Grid2D<uint8_t>(lattice_limits_, kBlocked);
  penalty_rate_ = Grid2D<float>(lattice_limits_, 0.0f);

  const double radius = options.inflation_radius;
  // The fine look-up is piecewise constant: within a lattice cell it can drop
  // by half the cell's diagonal plus one fine cell diagonal below its centre's.
  const double relax = std::numbers::sqrt2 * (0.5 * res + fine.resolution());
  const double eps = 1e-6 * fine.resolution();
  for (int j = 0; j < height; ++j) {
    for (int i = 0; i < width; ++i) {
      const CellIndex c(i, j);
      const Eigen::Vector2d centre = lattice_limits_.CellCenter(c);
      const CellIndex fc = fine.WorldToCell(centre);
      const double d = fine.Contains(fc) ? fine_distance_.at(fc) : -1.0;
      passable_.at(c) = d >= radius ? 1 : 0;
      wave_passable_.at(c) = d >= radius - relax ? 1 : 0;
      const double clamped = std::max(d, 0.5 * radius);
      penalty_rate_.at(c) = static_cast<float>(
          options.penalty_weight * std::max(0.0, 1.0 / clamped - 1.0 / options.penalty_distance));
      // Min and max of the fine look-up over the fine cells overlapping this cell.
      const Eigen::Vector2d lo =
          fine.WorldToGrid(lattice_limits_.origin() + Eigen::Vector2d(i * res, j * res));
      const Eigen::Vector2d hi = fine.WorldToGrid(lattice_limits_.origin() +
                                                  Eigen::Vector2d((i + 1) * res, (j + 1) * res));
      float lo_d = std::numeric_limits<float>::infinity();
      float hi_d = -1.0f;
      for (int fj = static_cast<int>(std::floor(lo.y() - eps));
           fj <= static_cast<int>(std::floor(hi.y() + eps)); ++fj) {
        for (int fi = static_cast<int>(std::floor(lo.x() - eps));
             fi <= static_cast<int>(std::floor(hi.x() + eps)); ++fi) {
          const CellIndex f(fi, fj);
          const float v = fine.Contains(f) ? fine_distance_.at(f) : -1.0f;
          lo_d = std::min(lo_d, v);
          hi_d = std::max(hi_d, v);
        }
      }
      cell_class_.at(c) = lo_d >= radius ? kClear : (hi_d < radius ? kBlocked : kMixed);
    }
  }
  cell_block_.assign(static_cast<size_t>(lattice_limits_.num_cells()), 0);
  cell_stamp_.assign(static_cast<size_t>(lattice_limits_.num_cells()), 0);
  if (options.heading_bound) {
    heading_bound_ = std::make_unique<HeadingBound>(primitives_, heading_bound_grids());
  }
}

HeadingBoundGrids LatticePlanner::heading_bound_grids() const {
  return {&passable_, &cell_class_, kBlocked, &penalty_rate_, &wave_passable_};
}

bool LatticePlanner::IsClear(const Eigen::Vector2d& point) const {
  const CellIndex f = fine_distance_.limits().WorldToCell(point);
  return fine_distance_.Contains(f) && fine_distance_.at(f) >= options_.inflation_radius;
}

std::optional<CellIndex> LatticePlanner::SnapToLattice(const Eigen::Vector2d& p) const {
  const CellIndex home = lattice_limits_.WorldToCell(p);
  if (passable_.ValueOr(home, 0)) return home;
  std::optional<CellIndex> best;
  double best_distance = std::numeric_limits<double>::infinity();
  for (int dj = -1; dj <= 1; ++dj) {
    for (int di = -1; di <= 1; ++di) {
      const CellIndex c = home + CellIndex(di, dj);
      if (!passable_.ValueOr(c, 0)) continue;
      const double d = (lattice_limits_.CellCenter(c) - p).norm();
      if (d < best_distance) {
        best_distance = d;
        best = c;
      }
    }
  }
  return best;
}

std::optional<double> LatticePlanner::PrimitiveCost(const CellIndex& cell,
                                                    const MotionPrimitive& p) const {
  const Eigen::Vector2d base = lattice_limits_.CellCenter(cell);
  double penalty = 0.0;
  for (const CellVisit& v : p.visits) {
    const CellIndex c = cell + CellIndex(v.dx, v.dy);
    if (!lattice_limits_.Contains(c)) return std::nullopt;
    const uint8_t cls = cell_class_.at(c);
    if (cls == kBlocked) return std::nullopt;
    if (cls == kMixed) {
      for (int s = v.first_sample; s < v.first_sample + v.num_samples; ++s) {
        if (!IsClear(base + Eigen::Vector2d(p.samples[s].x, p.samples[s].y))) return std::nullopt;
      }
    }
    penalty += v.dt * penalty_rate_.at(c);
  }
  return p.duration + penalty;
}

uint32_t LatticePlanner::StateOf(uint32_t node) const {
  const uint32_t per_cell = static_cast<uint32_t>(kNumHeadings * primitives_.num_speeds());
  return block_cell_[node / per_cell] * per_cell + node % per_cell;
}

uint32_t LatticePlanner::FindOrAddNode(uint32_t state) {
  const uint32_t per_cell = static_cast<uint32_t>(kNumHeadings * primitives_.num_speeds());
  const uint32_t cell = state / per_cell;
  if (cell_stamp_[cell] != generation_) {  // First state of this cell: add its block.
    cell_stamp_[cell] = generation_;
    cell_block_[cell] = static_cast<uint32_t>(nodes_.size());
    block_cell_.push_back(cell);
    nodes_.resize(nodes_.size() + per_cell,
                  Node{std::numeric_limits<double>::infinity(), kNoNode, -1, false});
    h_cache_.insert(h_cache_.end(), primitives_.num_speeds(),
                    std::numeric_limits<double>::quiet_NaN());
  }
  return cell_block_[cell] + state % per_cell;
}

PlanResult LatticePlanner::Plan(const PlanRequest& request, Heuristic heuristic) {
  const Time t0 = clock_->Now();
  PlanResult result;
  const auto fail = [&](PlanOutcome outcome, std::string message) {
    result.outcome = outcome;
    result.message = std::move(message);
    result.stats.total_ms = Ms(clock_->Now() - t0);
    return result;
  };
  const double radius = options_.inflation_radius;
  const char* why_inflated = " is off the map or closer than the inflation radius to an obstacle";
  if (!IsClear(request.start.translation())) {
    return fail(PlanOutcome::kStartOccupied, "start " + Where(request.start.translation()) +
                                                 why_inflated + " (" + std::to_string(radius) +
                                                 " m)");
  }
  if (!IsClear(request.goal)) {
    return fail(PlanOutcome::kGoalOccupied, "goal " + Where(request.goal) + why_inflated + " (" +
                                                std::to_string(radius) + " m)");
  }
  const std::optional<CellIndex> start_cell = SnapToLattice(request.start.translation());
  if (!start_cell) {
    return fail(PlanOutcome::kStartOccupied, "start " + Where(request.start.translation()) +
                                                 " has no clear lattice cell nearby");
  }
  const std::optional<CellIndex> goal_cell = SnapToLattice(request.goal);
  if (!goal_cell) {
    return fail(PlanOutcome::kGoalOccupied,
                "goal " + Where(request.goal) + " has no clear lattice cell nearby");
  }

  const int num_speeds = primitives_.num_speeds();
  const int start_heading = NearestHeading(request.start.theta());
  int start_speed = 0;
  for (int i = 1; i < num_speeds; ++i) {
    if (std::abs(primitives_.speed(i) - request.start_speed) <
        std::abs(primitives_.speed(start_speed) - request.start_speed)) {
      start_speed = i;
    }
  }
  const int goal_heading = request.goal_heading ? NearestHeading(*request.goal_heading) : -1;
  const int width = lattice_limits_.width();
  const auto state_of = [&](const CellIndex& c, int heading, int speed) {
    return static_cast<uint32_t>((lattice_limits_.Index(c) * kNumHeadings + heading) * num_speeds +
                                 speed);
  };

  // Heuristic: a lower bound on the time to the goal.
  std::optional<Wavefront> wave;
  float start_wave = 0.0f;
  if (heuristic == Heuristic::kWavefront) {
    const Time w0 = clock_->Now();
    const CellIndex sources[] = {*goal_cell};
    wave = Wavefront::Propagate(wave_passable_, sources, {}, *start_cell);
    result.stats.wavefront_ms = Ms(clock_->Now() - w0);
    result.stats.wavefront_cells = wave->settled_cells();
    start_wave = wave->Distance(*start_cell);
    if (start_wave == Wavefront::kUnreached) {
      return fail(PlanOutcome::kNoPath, "goal " + Where(request.goal) +
                                            " is not connected to the start " +
                                            Where(request.start.translation()) + " (wavefront)");
    }
  }
  HeadingBound* const heading_bound =
      heuristic == Heuristic::kWavefront ? heading_bound_.get() : nullptr;
  if (heading_bound) heading_bound->Start(*goal_cell, goal_heading, *start_cell);
  const double res = lattice_limits_.resolution();
  const double scale = options_.octile_correction ? 1.0 / kOctileRatio : 1.0;
  const uint32_t per_cell = static_cast<uint32_t>(kNumHeadings * num_speeds);
  // h of a state; `node` is its node (the distance bound is cached per cell and speed).
  const auto h_of = [&](const CellIndex& c, int heading, int speed, uint32_t node) -> double {
    if (heuristic == Heuristic::kNone) return 0.0;
    double& cached = h_cache_[node / per_cell * num_speeds + speed];
    if (std::isnan(cached)) {
      double distance = res * std::hypot(c.x() - goal_cell->x(), c.y() - goal_cell->y());
      if (heuristic == Heuristic::kWavefront) {
        float d = wave->Distance(c);
        // The wavefront stopped at the start: unsettled cells are at least that far.
        if (d == Wavefront::kUnreached) d = start_wave;
        distance = std::max(distance, scale * d);
      }
      cached = MinTravelTime(distance, primitives_.speed(speed), primitives_.top_speed(),
                             options_.lattice.limits.max_track_acceleration);
    }
    double seconds = cached;
    if (free_space_) {
      seconds = std::max(seconds, free_space_->LowerBound(c.x() - goal_cell->x(),
                                                          c.y() - goal_cell->y(), heading, speed));
    }
    if (heading_bound) {  // What the backward search knows already; never advances it.
      const double excess = (c == *goal_cell).all() ? 0.0 : heading_bound->SpeedExcess(speed);
      seconds = std::max(
          seconds,
          heading_bound->Bound(c, heading, -std::numeric_limits<double>::infinity()) + excess);
    }
    return options_.heuristic_weight * seconds;
  };

  // A* over the lattice; states are popped by f, ties to the deeper one.
  if (++generation_ == 0) {
    std::fill(cell_stamp_.begin(), cell_stamp_.end(), 0u);
    generation_ = 1;
  }
  nodes_.clear();
  block_cell_.clear();
  h_cache_.clear();
  open_.clear();
  const auto worse = [](const OpenEntry& a, const OpenEntry& b) {
    return a.f > b.f || (a.f == b.f && a.g < b.g);
  };
  const Time search_start = clock_->Now();
  const uint32_t start_node = FindOrAddNode(state_of(*start_cell, start_heading, start_speed));
  nodes_[start_node].g = 0.0;
  open_.push_back({h_of(*start_cell, start_heading, start_speed, start_node), 0.0, start_node});
  const int64_t time_check_every = 256;
  uint32_t goal_node = kNoNode;
  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), worse);
    const OpenEntry top = open_.back();
    open_.pop_back();
    Node& node = nodes_[top.node];
    if (node.closed || top.g > node.g) continue;  // Stale entry.
    const uint32_t state = StateOf(top.node);
    const double g = node.g;
    const int speed = static_cast<int>(state % num_speeds);
    const int heading = static_cast<int>(state / num_speeds % kNumHeadings);
    const uint32_t cell_index = state / num_speeds / kNumHeadings;
    const CellIndex cell(static_cast<int>(cell_index % width),
                         static_cast<int>(cell_index / width));
    if (speed == 0 && (cell == *goal_cell).all() && (goal_heading < 0 || heading == goal_heading)) {
      goal_node = top.node;
      break;
    }
    if (heading_bound) {
      // Advance the backward search until this state's bound is exact or lifts
      // its f above the one it was popped with; then put it back (heading_bound.h).
      const double weight = options_.heuristic_weight;
      const double excess = (cell == *goal_cell).all() ? 0.0 : heading_bound->SpeedExcess(speed);
      const double bound =
          heading_bound->Bound(cell, heading, (top.f - g) / weight - excess) + excess;
      if (g + weight * bound > top.f) {
        ++result.stats.reevaluations;
        if (bound != std::numeric_limits<double>::infinity()) {
          open_.push_back({g + weight * bound, g, top.node});
          std::push_heap(open_.begin(), open_.end(), worse);
        }
        continue;
      }
    }
    node.closed = true;
    if (++result.stats.expansions > options_.max_expansions) {
      result.stats.search_ms = Ms(clock_->Now() - search_start);
      return fail(PlanOutcome::kBudgetExceeded,
                  "expansion budget (" + std::to_string(options_.max_expansions) +
                      ") exceeded planning " + Where(request.start.translation()) + " -> " +
                      Where(request.goal));
    }
    if (result.stats.expansions % time_check_every == 0 &&
        clock_->Now() - t0 > options_.time_budget) {
      result.stats.search_ms = Ms(clock_->Now() - search_start);
      return fail(PlanOutcome::kBudgetExceeded,
                  "time budget (" + std::to_string(Ms(options_.time_budget)) +
                      " ms) exceeded after " + std::to_string(result.stats.expansions) +
                      " expansions planning " + Where(request.start.translation()) + " -> " +
                      Where(request.goal));
    }
    const uint32_t parent = top.node;
    for (const int id : primitives_.From(heading, speed)) {
      const MotionPrimitive& p = primitives_.primitive(id);
      const CellIndex next = cell + CellIndex(p.dx, p.dy);
      if (!lattice_limits_.Contains(next) || !passable_.at(next)) continue;
      const uint32_t next_state = state_of(next, p.end_heading, p.end_speed);
      const std::optional<double> cost = PrimitiveCost(cell, p);
      if (!cost) continue;
      const double next_g = g + *cost;
      const uint32_t n = FindOrAddNode(next_state);
      if (next_g >= nodes_[n].g) continue;
      Node& child = nodes_[n];
      child.g = next_g;
      child.parent = parent;
      child.primitive = static_cast<int16_t>(id);
      child.closed = false;  // Reopened if the heuristic was not consistent here.
      ++result.stats.generated;
      const double h = h_of(next, p.end_heading, p.end_speed, n);
      if (h == std::numeric_limits<double>::infinity()) continue;  // Cannot reach the goal.
      open_.push_back({next_g + h, next_g, n});
      std::push_heap(open_.begin(), open_.end(), worse);
    }
  }
  result.stats.search_ms = Ms(clock_->Now() - search_start);
  if (heading_bound) result.stats.heading_expansions = heading_bound->expansions();
  if (goal_node == kNoNode) {
    return fail(PlanOutcome::kNoPath, "no path from " + Where(request.start.translation()) +
                                          " to " + Where(request.goal) + " after " +
                                          std::to_string(result.stats.expansions) + " expansions");
  }
  result.cost = nodes_[goal_node].g;
  result.trajectory = Reconstruct(goal_node);
  result.stats.total_ms = Ms(clock_->Now() - t0);
  return result;
}

Trajectory LatticePlanner::Reconstruct(uint32_t goal_node) const {
  std::vector<int> chain;
  uint32_t n = goal_node;
  while (nodes_[n].parent != kNoNode) {
    chain.push_back(nodes_[n].primitive);
    n = nodes_[n].parent;
  }
  std::reverse(chain.begin(), chain.end());
  const int num_speeds = primitives_.num_speeds();
  const uint32_t start = StateOf(n);
  const uint32_t cell_index = start / num_speeds / kNumHeadings;
  CellIndex cell(static_cast<int>(cell_index % lattice_limits_.width()),
                 static_cast<int>(cell_index / lattice_limits_.width()));
  Trajectory trajectory;
  trajectory.push_back({0.0,
                        Pose2(lattice_limits_.CellCenter(cell),
                              HeadingAngle(static_cast<int>(start / num_speeds % kNumHeadings))),
                        primitives_.speed(static_cast<int>(start % num_speeds)), 0.0});
  double t = 0.0;
  for (const int id : chain) {
    const MotionPrimitive& p = primitives_.primitive(id);
    const Eigen::Vector2d base = lattice_limits_.CellCenter(cell);
    for (const PrimitiveSample& s : p.samples) {
      trajectory.push_back({t + s.t, Pose2(base + Eigen::Vector2d(s.x, s.y), s.theta), s.v, s.w});
    }
    t += p.duration;
    cell += CellIndex(p.dx, p.dy);
  }
  return trajectory;
}

}  // namespace cartomatic::planning
