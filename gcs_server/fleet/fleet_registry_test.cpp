#include "gcs_server/fleet/fleet_registry.h"

#include <gtest/gtest.h>

namespace cartomatic::gcs {
namespace {

Time Wall(double s) { return TimeFromSeconds(s); }

RobotStatus State(int id, const std::string& mode, double battery = 0.9, double t = 1.0) {
  RobotStatus s;
  s.robot = id;
  s.mode = RobotModeFromName(mode).value();
  s.state_of_charge = battery;
  s.stamp = TimeFromSeconds(t);
  return s;
}

int CountAlerts(const std::vector<FleetEvent>& events) {
  int n = 0;
  for (const FleetEvent& e : events) n += e.kind == "alert" ? 1 : 0;
  return n;
}

TEST(FleetRegistryTest, JoinModeChangesAndStuckAlertOnce) {
  FleetRegistry fleet;
  std::vector<FleetEvent> e = fleet.OnState(State(2, "idle"), Wall(0));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, "robot");
  EXPECT_EQ(CountAlerts(fleet.OnState(State(2, "exploring"), Wall(0.2))), 0);
  RobotStatus stuck = State(2, "stuck");
  stuck.detail = "no path home";
  e = fleet.OnState(stuck, Wall(0.4));
  ASSERT_EQ(CountAlerts(e), 1);
  EXPECT_EQ(e[0].severity, "error");
  EXPECT_NE(e[0].message.find("no path home"), std::string::npos);
  EXPECT_TRUE(fleet.OnState(stuck, Wall(0.6)).empty());  // Once, not per sample.
}

TEST(FleetRegistryTest, LocalisationLostRaisedOncePerLossAndRelocalisedEvent) {
  FleetRegistry fleet;
  RobotStatus s = State(1, "exploring");
  EXPECT_EQ(CountAlerts(fleet.OnState(s, Wall(0))), 0);
  s.localisation = LocalisationState::kDegraded;
  s.localisation_quality = 0.7;
  EXPECT_EQ(CountAlerts(fleet.OnState(s, Wall(0.2))), 0) << "degraded is no alert";
  s.localisation = LocalisationState::kLost;
  s.localisation_quality = 0.2;
  s.detail = "lost: jumped 1.86 m from the wheels within 3 s";
  std::vector<FleetEvent> e = fleet.OnState(s, Wall(0.4));
  ASSERT_EQ(CountAlerts(e), 1);
  EXPECT_EQ(e[0].severity, "error");
  EXPECT_NE(e[0].message.find("robot 1 does not know where it is"), std::string::npos);
  EXPECT_NE(e[0].message.find("20 %"), std::string::npos);
  EXPECT_NE(e[0].message.find("jumped 1.86 m"), std::string::npos);
  EXPECT_TRUE(fleet.OnState(s, Wall(0.6)).empty());  // Once per loss, not per sample.
  s.localisation = LocalisationState::kDegraded;
  s.detail = "relocalised";
  e = fleet.OnState(s, Wall(0.8));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].kind, "robot");
  EXPECT_NE(e[0].message.find("robot 1 relocalised (degraded"), std::string::npos);
  EXPECT_EQ(fleet.robots().at(1).localisation_losses, 1);
  s.localisation = LocalisationState::kLost;  // A second loss: a second alert.
  EXPECT_EQ(CountAlerts(fleet.OnState(s, Wall(1.0))), 1);
  EXPECT_EQ(fleet.robots().at(1).localisation_losses, 2);
  // A robot that joins lost is raised at once.
  s.robot = 4;
  EXPECT_EQ(CountAlerts(fleet.OnState(s, Wall(1.2))), 1);
}

TEST(FleetRegistryTest, BatteryLowRaisedOnceWithHysteresis) {
  FleetRegistry fleet;
  fleet.OnState(State(0, "exploring", 0.5), Wall(0));
  EXPECT_EQ(CountAlerts(fleet.OnState(State(0, "exploring", 0.19), Wall(1))), 1);
  EXPECT_EQ(CountAlerts(fleet.OnState(State(0, "exploring", 0.21), Wall(2))), 0);
  EXPECT_EQ(CountAlerts(fleet.OnState(State(0, "exploring", 0.18), Wall(3))), 0);
  fleet.OnState(State(0, "exploring", 0.5), Wall(4));
  EXPECT_EQ(CountAlerts(fleet.OnState(State(0, "exploring", 0.1), Wall(5))), 1);
}

TEST(FleetRegistryTest, SilentThenBackAndLost) {
  FleetRegistry fleet;
  fleet.OnState(State(1, "exploring"), Wall(10));
  fleet.OnState(State(3, "exploring"), Wall(10));
  EXPECT_TRUE(fleet.Tick(Wall(12.9)).empty());
  fleet.OnState(State(3, "exploring"), Wall(13.05));
  std::vector<FleetEvent> e = fleet.Tick(Wall(13.1));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].robot, 1);
  EXPECT_EQ(fleet.AliveRobots(), std::vector<int>{3});
  // Nobody talks: one fleet alert, not one per robot.
  e = fleet.Tick(Wall(20));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].robot, kWholeFleet);
  EXPECT_TRUE(fleet.Tick(Wall(21)).empty());
  EXPECT_EQ(fleet.OnState(State(1, "exploring"), Wall(21))[0].message, "robot 1 is talking again");
  // Robot 1 talks, robot 3 does not: the fleet is back; robot 3 is silent
  // once it has said nothing for silent_after since then (issue 18: after a
  // pause the robots come back one after the other).
  e = fleet.Tick(Wall(21.1));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].message, "the station hears the fleet again");
  fleet.OnState(State(1, "exploring"), Wall(24));
  EXPECT_TRUE(fleet.Tick(Wall(24)).empty());
  fleet.OnState(State(1, "exploring"), Wall(24.2));
  e = fleet.Tick(Wall(24.2));
  ASSERT_EQ(e.size(), 1u);
  EXPECT_EQ(e[0].robot, 3);

  e = fleet.OnLost(1, "liveliness lost");
  ASSERT_EQ(CountAlerts(e), 1);
  EXPECT_TRUE(fleet.OnLost(1, "again").empty());
  EXPECT_FALSE(fleet.robots().at(1).alive);
  EXPECT_TRUE(fleet.OnLost(9, "never seen").empty());
  EXPECT_NEAR(fleet.SecondsSinceSeen(3, Wall(22)), 22 - 13.05, 1e-9);
}

// Issue 18 §2: the README's screenshot showed every robot "silent for 3.1 s"
// then "talking again" at once: a pause of the whole fleet, or of the station,
// reported as five faults. It is one event now.
TEST(FleetRegistryTest, APauseOfTheFleetOrOfTheStationIsOneEvent) {
  for (bool station_paused : {false, true}) {
    SCOPED_TRACE(station_paused ? "station paused" : "fleet paused");
    FleetRegistry fleet;
    double t = 10.0;
    for (; t < 12.0; t += 0.1) {
      for (int r = 0; r < 5; ++r) fleet.OnState(State(r, "exploring"), Wall(t));
      ASSERT_TRUE(fleet.Tick(Wall(t)).empty());
    }
    std::vector<FleetEvent> all;
    auto take = [&](std::vector<FleetEvent> e) { all.insert(all.end(), e.begin(), e.end()); };
    if (!station_paused) {
      // The fleet pauses: the station ticks on and hears nobody.
      for (double w = t; w < t + 3.1; w += 0.1) take(fleet.Tick(Wall(w)));
    }
    t += 3.1;
    // Back: the queued samples arrive one robot after the other, ticks between.
    for (int r = 0; r < 5; ++r) {
      fleet.OnState(State(r, "exploring"), Wall(t));
      take(fleet.Tick(Wall(t)));
      t += 0.05;
    }
    for (int k = 0; k < 50; ++k, t += 0.1) {
      for (int r = 0; r < 5; ++r) take(fleet.OnState(State(r, "exploring"), Wall(t)));
      take(fleet.Tick(Wall(t)));
    }
    ASSERT_GE(all.size(), 1u);
    EXPECT_EQ(CountAlerts(all), 1);
    EXPECT_EQ(all[0].robot, kWholeFleet);
    EXPECT_NE(all[0].message.find("station did not hear the fleet for 3."), std::string::npos)
        << all[0].message;
    for (const FleetEvent& e : all) {
      EXPECT_EQ(e.robot, kWholeFleet) << e.message << " (no per-robot fault)";
    }
  }
}

TEST(FleetRegistryTest, AbsentRobotOfAResumedMissionIsLost) {
  FleetRegistry fleet;
  const std::vector<FleetEvent> e = fleet.MarkAbsent(2, "not heard since the station restarted");
  ASSERT_EQ(CountAlerts(e), 1);
  EXPECT_EQ(e[0].message, "robot 2 lost: not heard since the station restarted");
  EXPECT_FALSE(fleet.robots().at(2).alive);
  EXPECT_TRUE(fleet.MarkAbsent(2, "again").empty());
  EXPECT_EQ(fleet.OnState(State(2, "exploring"), Wall(5))[0].message, "robot 2 is back");
}

}  // namespace
}  // namespace cartomatic::gcs
