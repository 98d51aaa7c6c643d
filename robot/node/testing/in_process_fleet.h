// Robots, simulator and the exchange of states and tiles in one process: what
// DDS does between minirex-node processes, done by hand, deterministically.
// For tests and benchmarks of robot/node (not part of the robot's software).
#ifndef CARTOMATIC_ROBOT_NODE_TESTING_IN_PROCESS_FLEET_H_
#define CARTOMATIC_ROBOT_NODE_TESTING_IN_PROCESS_FLEET_H_

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <variant>
#include <vector>

#include "robot/node/robot_node.h"
#include "robot/sim/building_generator.h"
#include "robot/sim/simulator.h"
#include "shared/core/status.h"

namespace cartomatic::node::testing {

// A 12 m building of four rooms (seed 5): small enough for a robot to explore
// in a minute of simulated time.
inline sim::Building SmallBuilding() {
  sim::BuildingOptions b;
  b.seed = 5;
  b.rooms = 4;
  b.length = 12.0;
  b.resolution = 0.05;
  b.min_room_depth = 3.5;
  b.max_room_depth = 4.5;
  b.min_room_width = 3.0;
  return sim::GenerateBuilding(b);
}

// Fraction of the building's free cells that the map knows (unknown cells of the
// floor plan and walls are not counted).
inline double KnownFraction(const Grid2D<uint8_t>& truth, const Grid2D<uint8_t>& map) {
  int64_t free = 0, known = 0;
  for (int j = 0; j < truth.height(); ++j) {
    for (int i = 0; i < truth.width(); ++i) {
      if (truth.at(i, j) != 0) continue;
      ++free;
      const Eigen::Vector2d p = truth.limits().CellCenter(CellIndex(i, j));
      const CellIndex c = map.limits().WorldToCell(p);
      if (map.limits().Contains(c) && map.at(c) != kUnknownCell) ++known;
    }
  }
  return free == 0 ? 0.0 : static_cast<double>(known) / static_cast<double>(free);
}

// SLAM error of one robot against the simulator's truth, sampled every control period.
struct TrackingError {
  double sum_sq = 0.0;
  double max = 0.0;
  int samples = 0;
  double Rmse() const { return samples == 0 ? 0.0 : std::sqrt(sum_sq / samples); }
};

class InProcessFleet {
 public:
  InProcessFleet(sim::Building building, int n, const RobotNodeOptions& options,
                 uint64_t sim_seed = 3)
      : truth_(building.occupancy),
        sim_(sim::World(std::move(building.occupancy)), SimOptions(sim_seed)) {
    const sim::World& world = sim_.world();
    const std::vector<Pose2> starts = world.StartArea(n, building.start).value();
    for (int k = 0; k < n; ++k) {
      CARTO_CHECK(sim_.AddRobot(starts[k]).value() == k);
      nodes_.push_back(std::make_unique<RobotNode>(k, starts[k], options));
    }
    errors_.resize(n);
  }

  // Robots at the given starts on a floor plan (0 free, 100 wall).
  InProcessFleet(Grid2D<uint8_t> occupancy, const std::vector<Pose2>& starts,
                 const RobotNodeOptions& options, uint64_t sim_seed = 3)
      : truth_(occupancy), sim_(sim::World(std::move(occupancy)), SimOptions(sim_seed)) {
    for (int k = 0; k < static_cast<int>(starts.size()); ++k) {
      CARTO_CHECK(sim_.AddRobot(starts[k]).value() == k);
      nodes_.push_back(std::make_unique<RobotNode>(k, starts[k], options));
    }
    errors_.resize(starts.size());
  }

  static sim::SimulatorOptions SimOptions(uint64_t seed) {
    sim::SimulatorOptions o;
    o.seed = seed;
    return o;
  }

  void Command(const MissionCommand& c) {
    for (auto& node : nodes_) CARTO_CHECK(node->OnCommand(c, sim_.now()).ok());
  }

  // Advances by one 50 ms control period.
  void Step() {
    sim_.Step(std::chrono::milliseconds(50));
    const Time now = sim_.now();
    for (int k = 0; k < size(); ++k) {
      RobotNode& node = *nodes_[k];
      for (const sim::SensorEvent& e : sim_.TakeEvents(k)) {
        if (const auto* scan = std::get_if<LaserScan>(&e.reading)) node.OnScan(*scan);
        if (const auto* odo = std::get_if<TrackOdometry>(&e.reading)) node.OnOdometry(*odo);
        if (const auto* b = std::get_if<BatteryState>(&e.reading)) node.OnBattery(*b);
      }
      const control::TrackCommand cmd = node.Tick(now);
      sim_.SetTrackCommand(k, cmd.left, cmd.right, now);
      const double err = (node.pose().translation() - sim_.TruePose(k).translation()).norm();
      errors_[k].sum_sq += err * err;
      errors_[k].max = std::max(errors_[k].max, err);
      ++errors_[k].samples;
    }
    // 5 Hz states, 1 Hz tiles (the nodes pace the tiles themselves).
    if (++steps_ % 4 == 0) {
      for (auto& from : nodes_) {
        const RobotStatus s = from->status();
        for (auto& to : nodes_)
          to->OnPeerState(
              PeerState{s.robot, s.stamp, s.pose, s.mode, s.linear_velocity, s.angular_velocity});
      }
    }
    for (int k = 0; k < size(); ++k) {
      for (const MapTile& t : nodes_[k]->TakeTiles(now)) {
        for (auto& to : nodes_) CARTO_CHECK(to->OnPeerTile(k, t).ok());
      }
    }
  }

  bool AllFinal() const {
    return std::all_of(nodes_.begin(), nodes_.end(),
                       [](const auto& node) { return IsFinal(node->mode()); });
  }

  double Coverage() const {
    double best = 0.0;
    for (const auto& node : nodes_) best = std::max(best, KnownFraction(truth_, node->MergedMap()));
    return best;
  }

  sim::Simulator& sim() { return sim_; }
  RobotNode& node(int k) { return *nodes_[k]; }
  const TrackingError& error(int k) const { return errors_[k]; }
  int size() const { return static_cast<int>(nodes_.size()); }
  int steps() const { return steps_; }

 private:
  Grid2D<uint8_t> truth_;
  sim::Simulator sim_;
  std::vector<std::unique_ptr<RobotNode>> nodes_;
  std::vector<TrackingError> errors_;
  int steps_ = 0;
};

}  // namespace cartomatic::node::testing

#endif  // CARTOMATIC_ROBOT_NODE_TESTING_IN_PROCESS_FLEET_H_
