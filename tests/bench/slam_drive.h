// A simulated drive for Slam-O-matic (paper §II) on a floor plan: one MiniRex
// with the simulated UTM-30LX (noise on) drives a route through the whole
// reachable floor while SLAM runs on its scans alone (odometry-free), and the
// drive reports the trajectory error against the simulator's true pose and the
// map's walls against the floor plan (evaluation::CompareWithFloorPlan).
//
// The route is scripted from the floor plan, not from the SLAM estimate, so
// that every configuration is measured on the same drive: goals are the most
// open cell of each block of a grid laid over the reachable floor; the robot
// goes to the nearest goal it has not passed yet (wavefront path distance over
// cells with enough clearance), and a pure-pursuit follower (robot/control)
// steers it there with the true pose. The seed draws the simulator's noise,
// the offset of the goal grid and, now and then, a goal other than the
// nearest, so that seeds drive different routes.
//
// Shared by tests/slam_sim_drive_test.cpp (short, CI) and slam_drive_bench.
#ifndef CARTOMATIC_TESTS_BENCH_SLAM_DRIVE_H_
#define CARTOMATIC_TESTS_BENCH_SLAM_DRIVE_H_

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <variant>
#include <vector>

#include "robot/control/trajectory_follower.h"
#include "robot/evaluation/map_accuracy.h"
#include "robot/sim/simulator.h"
#include "robot/sim/wander.h"
#include "robot/slam/slam_o_matic.h"
#include "shared/core/wavefront.h"

namespace cartomatic::testing {

struct SlamDriveOptions {
  double seconds = 300.0;        // Simulated drive time.
  uint64_t seed = 1;             // Simulator noise and route.
  bool wander = false;           // Use sim::WanderController instead of the route.
  double clearance = 0.35;       // Route cells keep this far from every wall (m).
  double goal_spacing = 2.0;     // Side of the goal grid's blocks (m).
  double goal_reached = 1.0;     // A goal counts as passed when the route comes this close (m).
  double speed = 0.35;           // Route speed (m/s), the wander's cruise speed.
  double sample_spacing = 0.05;  // Between route samples handed to the follower (m).
  slam::SlamOptions slam;        // The configuration under test.
};

struct SlamDriveResult {
  double ate_rmse = 0.0;      // m, over every scan.
  double max_error = 0.0;     // m.
  double distance = 0.0;      // m driven.
  double route_length = 0.0;  // m planned (the drive stops at `seconds`, wherever it is).
  int goals = 0;              // Goals on the route.
  int scans = 0;
  int low_confidence = 0;              // Matches the matcher flagged.
  int keyframes = 0;                   // Scans inserted into the map.
  evaluation::MapAccuracy walls;       // MapAccuracyOptions defaults.
  evaluation::MapAccuracy wall_faces;  // ...with faces_only.
  Grid2D<uint8_t> map;                 // The SLAM map, wire-encoded (OccupancyGrid::Encode).
  Grid2D<uint8_t> obstacles;           // OccupancyGrid::ObstacleMask / FreeMask of the SLAM map.
  Grid2D<uint8_t> free;
  std::vector<std::array<double, 5>> errors;  // Per second: time (s), x, y error, true x, y (m).
  double wall_seconds = 0.0;                  // Spent in SlamOMatic::AddScan.
};

namespace drive_internal {

// Cells the robot's centre may use: clearance from every wall.
inline Grid2D<uint8_t> Passable(const sim::World& world, double clearance) {
  Grid2D<uint8_t> passable(world.limits(), 0);
  const MapLimits& l = world.limits();
  for (int j = 0; j < l.height(); ++j)
    for (int i = 0; i < l.width(); ++i)
      passable.at(i, j) = world.Clearance(l.CellCenter(CellIndex(i, j))) >= clearance;
  return passable;
}

// Steepest descent on `field` from `from` to its source: the shortest path.
inline std::vector<CellIndex> DescendPath(const Wavefront& field, CellIndex from) {
  std::vector<CellIndex> path{from};
  while (field.Distance(from) > 0.0f) {
    CellIndex best = from;
    float best_d = field.Distance(from);
    for (int dj = -1; dj <= 1; ++dj)
      for (int di = -1; di <= 1; ++di) {
        const CellIndex n = from + CellIndex(di, dj);
        if (field.Distance(n) < best_d) {
          best_d = field.Distance(n);
          best = n;
        }
      }
    if ((best == from).all()) break;
    from = best;
    path.push_back(from);
  }
  return path;
}

// The route as legs, each a list of world points from one goal to the next.
inline std::vector<std::vector<Eigen::Vector2d>> PlanRoute(const sim::World& world,
                                                           const Eigen::Vector2d& start,
                                                           const SlamDriveOptions& options,
                                                           double max_length, int* goals) {
  const MapLimits& l = world.limits();
  const Grid2D<uint8_t> passable = Passable(world, options.clearance);
  CellIndex here = l.WorldToCell(start);
  const Wavefront reach = Wavefront::Propagate(passable, std::span<const CellIndex>(&here, 1));
  // One goal per block: its most open reachable cell.
  std::mt19937_64 rng(options.seed);
  const int block =
      std::max(1, static_cast<int>(std::lround(options.goal_spacing / l.resolution())));
  const int offset_x = std::uniform_int_distribution<int>(0, block - 1)(rng);
  const int offset_y = std::uniform_int_distribution<int>(0, block - 1)(rng);
  std::vector<CellIndex> goal_cells;
  for (int bj = -offset_y; bj < l.height(); bj += block)
    for (int bi = -offset_x; bi < l.width(); bi += block) {
      double best = -1.0;
      CellIndex best_cell(0, 0);
      for (int j = std::max(0, bj); j < std::min(l.height(), bj + block); ++j)
        for (int i = std::max(0, bi); i < std::min(l.width(), bi + block); ++i) {
          const CellIndex c(i, j);
          if (reach.Distance(c) == Wavefront::kUnreached) continue;
          const double clear = world.Clearance(l.CellCenter(c));
          if (clear > best) {
            best = clear;
            best_cell = c;
          }
        }
      if (best >= 0.0) goal_cells.push_back(best_cell);
    }
  *goals = static_cast<int>(goal_cells.size());
  std::vector<bool> passed(goal_cells.size(), false);
  const double reached2 = options.goal_reached * options.goal_reached;
  auto mark_passed = [&](const std::vector<CellIndex>& path) {
    for (size_t g = 0; g < goal_cells.size(); ++g) {
      if (passed[g]) continue;
      const Eigen::Vector2d p = l.CellCenter(goal_cells[g]);
      for (const CellIndex& c : path) {
        if ((l.CellCenter(c) - p).squaredNorm() <= reached2) {
          passed[g] = true;
          break;
        }
      }
    }
  };
  mark_passed({here});
  std::vector<std::vector<Eigen::Vector2d>> legs;
  double length = 0.0;
  std::bernoulli_distribution detour(0.2);
  while (length < max_length) {
    const Wavefront field = Wavefront::Propagate(passable, std::span<const CellIndex>(&here, 1));
    // Nearest goal not passed yet; sometimes the second nearest.
    size_t first = goal_cells.size(), second = goal_cells.size();
    for (size_t g = 0; g < goal_cells.size(); ++g) {
      if (passed[g] || field.Distance(goal_cells[g]) == Wavefront::kUnreached) continue;
      const float d = field.Distance(goal_cells[g]);
      if (first == goal_cells.size() || d < field.Distance(goal_cells[first])) {
        second = first;
        first = g;
      } else if (second == goal_cells.size() || d < field.Distance(goal_cells[second])) {
        second = g;
      }
    }
    if (first == goal_cells.size()) break;
    const size_t next = second != goal_cells.size() && detour(rng) ? second : first;
    std::vector<CellIndex> path = DescendPath(field, goal_cells[next]);
    std::reverse(path.begin(), path.end());
    mark_passed(path);
    passed[next] = true;
    std::vector<Eigen::Vector2d> leg;
    for (const CellIndex& c : path) leg.push_back(l.CellCenter(c));
    length += field.Distance(goal_cells[next]);
    legs.push_back(std::move(leg));
    here = goal_cells[next];
  }
  return legs;
}

// A leg as the follower's trajectory: samples about `spacing` apart at `speed`.
inline planning::Trajectory ToTrajectory(const std::vector<Eigen::Vector2d>& leg, double spacing,
                                         double speed) {
  planning::Trajectory out;
  double t = 0.0;
  Eigen::Vector2d last = leg.front();
  for (size_t k = 0; k < leg.size(); ++k) {
    const double step = (leg[k] - last).norm();
    if (k > 0 && k + 1 < leg.size() && step < spacing) continue;
    const Eigen::Vector2d dir =
        k + 1 < leg.size() ? Eigen::Vector2d(leg[k + 1] - leg[k]) : Eigen::Vector2d(leg[k] - last);
    t += step / speed;
    out.push_back({t, Pose2(leg[k], std::atan2(dir.y(), dir.x())), speed, 0.0});
    last = leg[k];
  }
  return out;
}

}  // namespace drive_internal

// Runs one drive in `occupancy` (a floor plan) from the most open point.
inline SlamDriveResult RunSlamDrive(Grid2D<uint8_t> occupancy, const SlamDriveOptions& options) {
  sim::World world(std::move(occupancy));
  const Grid2D<uint8_t> walls = sim::WallMask(world.occupancy());
  const Pose2 start = world.StartArea(1, world.MostClearPoint()).value().front();
  SlamDriveResult r;
  std::vector<std::vector<Eigen::Vector2d>> legs;
  if (!options.wander) {
    legs = drive_internal::PlanRoute(world, start.translation(), options,
                                     1.5 * options.speed * options.seconds, &r.goals);
    for (const auto& leg : legs)
      for (size_t k = 1; k < leg.size(); ++k) r.route_length += (leg[k] - leg[k - 1]).norm();
  }
  sim::SimulatorOptions sim_options;
  sim_options.seed = options.seed;
  sim::Simulator sim(std::move(world), sim_options);
  const int robot = sim.AddRobot(start).value();
  sim::WanderOptions wander_options;
  wander_options.seed = options.seed;
  sim::WanderController wander(wander_options);
  control::TrajectoryFollower follower;
  size_t leg = 0;
  if (!legs.empty()) {
    follower.SetTrajectory(
        drive_internal::ToTrajectory(legs[0], options.sample_spacing, options.speed));
  }
  slam::SlamOMatic slam(options.slam, start);

  double sum_sq = 0.0;
  double slam_seconds = 0.0;
  while (ToSeconds(sim.now()) < options.seconds) {
    sim.Step(std::chrono::milliseconds(25));
    for (const sim::SensorEvent& e : sim.TakeEvents(robot)) {
      const auto* scan = std::get_if<LaserScan>(&e.reading);
      if (!scan) continue;
      // The scan is stamped at the end of its step; the pose now is its pose
      // to within one 5 ms physics step.
      const auto t0 = std::chrono::steady_clock::now();
      const slam::SlamUpdate u = slam.AddScan(*scan);
      slam_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const Pose2 truth = sim.TruePose(robot);
      const double err = (u.pose.translation() - truth.translation()).norm();
      sum_sq += err * err;
      r.max_error = std::max(r.max_error, err);
      if (r.scans % 40 == 0) {
        const Eigen::Vector2d d = u.pose.translation() - truth.translation();
        r.errors.push_back(
            {ToSeconds(sim.now()), d.x(), d.y(), truth.translation().x(), truth.translation().y()});
      }
      r.low_confidence += u.match.low_confidence;
      ++r.scans;
      if (options.wander) {
        const sim::TrackSpeeds cmd = wander.Update(*scan, sim.BumperPressed(robot));
        sim.SetTrackCommand(robot, cmd.left, cmd.right, sim.now());
        continue;
      }
      control::TrackCommand cmd = follower.Update(truth, 0.025, nullptr, std::nullopt);
      if (cmd.state == control::FollowerState::kArrived && leg + 1 < legs.size()) {
        ++leg;
        follower.SetTrajectory(
            drive_internal::ToTrajectory(legs[leg], options.sample_spacing, options.speed));
        cmd = follower.Update(truth, 0.025, nullptr, std::nullopt);
      }
      sim.SetTrackCommand(robot, cmd.left, cmd.right, sim.now());
    }
  }
  r.ate_rmse = std::sqrt(sum_sq / std::max(1, r.scans));
  r.distance = sim.DistanceTravelled(robot);
  r.wall_seconds = slam_seconds;
  r.keyframes = slam.keyframes();
  r.map = slam.grid().Encode();
  r.obstacles = slam.grid().ObstacleMask();
  r.free = slam.grid().FreeMask();
  r.walls = evaluation::CompareWithFloorPlan(r.obstacles, r.free, walls);
  r.wall_faces = evaluation::CompareWithFloorPlan(r.obstacles, r.free, walls, {.faces_only = true});
  return r;
}

}  // namespace cartomatic::testing

#endif  // CARTOMATIC_TESTS_BENCH_SLAM_DRIVE_H_
