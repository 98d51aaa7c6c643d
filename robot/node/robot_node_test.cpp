#include "robot/node/robot_node.h"

#include <gmock/gmock.h>

#include <cstdio>
#include <cstdlib>
#include <variant>

#include "robot/sim/building_generator.h"
#include "robot/sim/simulator.h"
#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using ::cartomatic::testing::IsOk;

// Fraction of the building's free cells that the map knows (unknown cells of the
// floor plan and walls are not counted).
double KnownFraction(const Grid2D<uint8_t>& truth, const Grid2D<uint8_t>& map) {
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

// Robots, simulator and the exchange of states and tiles, in one process: what
// DDS does between minirex-node processes, done by hand.
class InProcessFleet {
 public:
  InProcessFleet(sim::Building building, int n, const RobotNodeOptions& options)
      : truth_(building.occupancy), sim_(sim::World(std::move(building.occupancy)), SimOptions()) {
    const sim::World& world = sim_.world();
    const std::vector<Pose2> starts = world.StartArea(n, building.start).value();
    for (int k = 0; k < n; ++k) {
      CARTO_CHECK(sim_.AddRobot(starts[k]).value() == k);
      nodes_.push_back(std::make_unique<RobotNode>(k, starts[k], options));
    }
  }

  static sim::SimulatorOptions SimOptions() {
    sim::SimulatorOptions o;
    o.seed = 3;
    return o;
  }

  void Command(const MissionCommand& c) {
    for (auto& node : nodes_) ASSERT_THAT(node->OnCommand(c, sim_.now()), IsOk());
  }

  // Advances by one 50 ms control period.
  void Step() {
    sim_.Step(std::chrono::milliseconds(50));
    const Time now = sim_.now();
    for (int k = 0; k < static_cast<int>(nodes_.size()); ++k) {
      RobotNode& node = *nodes_[k];
      for (const sim::SensorEvent& e : sim_.TakeEvents(k)) {
        if (const auto* scan = std::get_if<LaserScan>(&e.reading)) node.OnScan(*scan);
        if (const auto* b = std::get_if<BatteryState>(&e.reading)) node.OnBattery(*b);
      }
      const control::TrackCommand cmd = node.Tick(now);
      sim_.SetTrackCommand(k, cmd.left, cmd.right, now);
    }
    // 5 Hz states, 1 Hz tiles (the nodes pace the tiles themselves).
    if (++steps_ % 4 == 0) {
      for (auto& from : nodes_) {
        const RobotStatus s = from->status();
        for (auto& to : nodes_) to->OnPeerState(PeerState{s.robot, s.stamp, s.pose, s.state});
      }
    }
    for (int k = 0; k < static_cast<int>(nodes_.size()); ++k) {
      for (const MapTile& t : nodes_[k]->TakeTiles(now)) {
        for (auto& to : nodes_) ASSERT_THAT(to->OnPeerTile(k, t), IsOk());
      }
    }
  }

  bool AllFinal() const {
    for (const auto& node : nodes_) {
      if (!IsFinal(node->state())) return false;
    }
    return true;
  }

  double Coverage() const {
    double best = 0.0;
    for (const auto& node : nodes_) best = std::max(best, KnownFraction(truth_, node->MergedMap()));
    return best;
  }

  sim::Simulator& sim() { return sim_; }
  RobotNode& node(int k) { return *nodes_[k]; }
  int size() const { return static_cast<int>(nodes_.size()); }

 private:
  Grid2D<uint8_t> truth_;
  sim::Simulator sim_;
  std::vector<std::unique_ptr<RobotNode>> nodes_;
  int steps_ = 0;
};

sim::Building SmallBuilding() {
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

TEST(RobotNodeOptionsTest, RejectsBadValues) {
  RobotNodeOptions o;
  EXPECT_THAT(ValidateRobotNodeOptions(o), IsOk());
  o.strategy = "random";
  EXPECT_FALSE(ValidateRobotNodeOptions(o).ok());
  o = RobotNodeOptions();
  o.replan_period = 0.0;
  EXPECT_FALSE(ValidateRobotNodeOptions(o).ok());
}

TEST(RobotNodeTest, IdleUntilStartedAndStopsOnAbort) {
  InProcessFleet fleet(SmallBuilding(), 1, RobotNodeOptions());
  for (int k = 0; k < 20; ++k) fleet.Step();
  EXPECT_EQ(fleet.node(0).state(), MissionState::kIdle);
  EXPECT_LT(fleet.sim().DistanceTravelled(0), 1e-6);
  fleet.Command(MissionCommand::Of(MissionCommand::Kind::kStart));
  for (int k = 0; k < 200 && fleet.sim().DistanceTravelled(0) < 1.0; ++k) fleet.Step();
  EXPECT_EQ(fleet.node(0).state(), MissionState::kExploring);
  ASSERT_GT(fleet.sim().DistanceTravelled(0), 1.0) << fleet.node(0).status().detail;
  fleet.Command(MissionCommand::Of(MissionCommand::Kind::kAbort));
  EXPECT_EQ(fleet.node(0).state(), MissionState::kAborted);
  for (int k = 0; k < 20; ++k) fleet.Step();  // 1 s of simulated time.
  const sim::TrackSpeeds speeds = fleet.sim().ActualTrackSpeeds(0);
  EXPECT_NEAR(speeds.left, 0.0, 1e-3);
  EXPECT_NEAR(speeds.right, 0.0, 1e-3);
  // A second start is refused only while running.
  EXPECT_THAT(
      fleet.node(0).OnCommand(MissionCommand::Of(MissionCommand::Kind::kStart), fleet.sim().now()),
      IsOk());
}

TEST(RobotNodeTest, ReturnsHomeBeforeTheTimeLimit) {
  InProcessFleet fleet(SmallBuilding(), 1, RobotNodeOptions());
  MissionCommand start = MissionCommand::Of(MissionCommand::Kind::kStart);
  start.time_limit = std::chrono::seconds(50);  // With a 30 s margin: ~20 s of exploring.
  fleet.Command(start);
  for (int k = 0; k < 20 * 60 && !fleet.AllFinal(); ++k) fleet.Step();
  EXPECT_EQ(fleet.node(0).state(), MissionState::kDone) << fleet.node(0).status().detail;
  EXPECT_LT(
      (fleet.sim().TruePose(0).translation() - fleet.node(0).status().pose.translation()).norm(),
      0.1);
}

TEST(RobotNodeTest, ThreeRobotsExploreASmallBuilding) {
  InProcessFleet fleet(SmallBuilding(), 3, RobotNodeOptions());
  fleet.Command(MissionCommand::Of(MissionCommand::Kind::kStart));
  const int max_steps = 20 * 400;  // 400 simulated seconds.
  int k = 0;
  const bool trace = std::getenv("CARTOMATIC_TRACE") != nullptr;  // Every 2 s, for debugging.
  for (; k < max_steps && !fleet.AllFinal(); ++k) {
    fleet.Step();
    if (trace && k % 40 == 0) {
      for (int r = 0; r < fleet.size(); ++r) {
        const RobotStatus s = fleet.node(r).status();
        const Eigen::Vector2d truth = fleet.sim().TruePose(r).translation();
        const Eigen::Vector2d target = s.target.value_or(Eigen::Vector2d::Zero());
        std::printf("t=%.1f r%d %s at (%.2f %.2f) true (%.2f %.2f) goal (%.2f %.2f) %s: %s\n",
                    k * 0.05, r, std::string(MissionStateName(s.state)).c_str(),
                    s.pose.translation().x(), s.pose.translation().y(), truth.x(), truth.y(),
                    target.x(), target.y(),
                    std::string(control::FollowerStateName(s.follower)).c_str(), s.detail.c_str());
      }
    }
  }
  const double coverage = fleet.Coverage();
  std::printf("3 robots: %.1f s simulated, coverage %.3f\n", k * 0.05, coverage);
  for (int r = 0; r < fleet.size(); ++r) {
    const RobotStatus s = fleet.node(r).status();
    std::printf("  robot %d: %s (%s), %.1f m, goals %d reached %d failed\n", r,
                std::string(MissionStateName(s.state)).c_str(), s.detail.c_str(), s.distance,
                s.goals_reached, s.goals_failed);
    EXPECT_EQ(s.state, MissionState::kDone) << s.detail;
  }
  EXPECT_GT(coverage, 0.95);
}

}  // namespace
}  // namespace cartomatic::node
