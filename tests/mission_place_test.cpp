// Issue 17 §6, the start area set from the dashboard's start dialog: the
// operator's placement goes to the station (POST /api/v1/placement), which
// publishes a MissionCommand kPlace; `cartomatic mission --operator` puts the
// start area there, restarts the simulator and the nodes at the new starts
// and reports "placed"; the mission started afterwards begins there. One
// executable with tests/mission_test.cpp (mission_fixture.h).
#include <gmock/gmock.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "robot/sim/world.h"
#include "shared/http/http_client.h"
#include "shared/io/file_util.h"
#include "shared/io/ros_map.h"
#include "shared/io/trajectory_file.h"
#include "tests/mission_fixture.h"

namespace cartomatic {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace mission_test;  // NOLINT(build/namespaces): the cases' shared vocabulary.
using SteadyClock = std::chrono::steady_clock;

struct Station {
  uint16_t port = 0;
  std::string token;
  http::HttpClientReply Call(const std::string& method, const std::string& target,
                             const std::string& body = "") const {
    http::HttpClientRequest r;
    r.method = method;
    r.target = target;
    r.body = body;
    r.headers = {{"Authorization", "Bearer " + token}};
    Result<http::HttpClientReply> reply = http::HttpFetch("127.0.0.1", port, r);
    return reply.ok() ? *reply : http::HttpClientReply{};
  }
};

// Waits (wall) until `done` holds; false at the deadline.
bool WaitFor(std::chrono::seconds limit, const std::function<bool()>& done) {
  const auto deadline = SteadyClock::now() + limit;
  while (SteadyClock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  return false;
}

// The free point of the floor plan farthest (beyond `away` m) from `from`
// with the most room around it: where the start area goes.
Eigen::Vector2d FarOpenPoint(const sim::World& world, const Eigen::Vector2d& from, double away) {
  Eigen::Vector2d best = from;
  double best_clearance = 0.0;
  const MapLimits& l = world.limits();
  for (int j = 0; j < l.height(); j += 4) {
    for (int i = 0; i < l.width(); i += 4) {
      const Eigen::Vector2d p = l.CellCenter(CellIndex(i, j));
      if ((p - from).norm() < away) continue;
      const double c = world.Clearance(p);
      if (c > best_clearance) best_clearance = c, best = p;
    }
  }
  return best;
}

// A generated building of 6 rooms, 3 robots, lockstep, --operator: the
// placement (a heading given) is refused in a wall (400), accepted far from
// the default start, answered "placed" with three starts around the point at
// that heading, and the mission started then (aborted after 15 s) begins there:
// each robot's true trajectory (the simulator's) starts at its placed start.
// Budget: 20 s of simulated time, 2 fleet starts.
TEST(MissionTest, PlaceCommandMovesTheRobotsStarts) {
  const std::string out = OutDir("place");
  const std::string scenario = WriteScenario(out, 20.0);
  Result<uint16_t> free_port = http::FreeLoopbackPort();
  ASSERT_TRUE(free_port.ok()) << free_port.status().message();
  const uint16_t port = *free_port;
  constexpr double kHeading = 1.5;
  json placed;
  json scenario_after;
  std::vector<Pose2> before;
  const MissionRun run = RunMission(
      {"--scenario", scenario, "--operator", "--gcs-port", std::to_string(port), "--abort-after",
       "15"},
      out, Domain(108), std::chrono::seconds(480),
      [&](process::ProcessGroup& group, const std::string& log) {
        Station station{port, ""};
        ASSERT_TRUE(WaitFor(std::chrono::seconds(120),
                            [&] {
                              Result<std::string> t = io::ReadFileToString(out + "/gcs/token");
                              if (!t.ok() || t->size() < 32) return false;
                              station.token = t->substr(0, t->find_first_of("\r\n"));
                              return station.Call("GET", "/api/v1/health").status == 200;
                            }))
            << "no station: " << FileBytes(log);
        // Every robot idle: the runner prompts the operator.
        ASSERT_TRUE(WaitFor(std::chrono::seconds(180), [&] {
          Result<std::string> text = io::ReadFileToString(log);
          return text.ok() && text->find("log in and start the mission") != std::string::npos;
        })) << FileBytes(log);
        const json state =
            json::parse(station.Call("GET", "/api/v1/placement").body, nullptr, false);
        ASSERT_TRUE(state.is_object() && state["floor_plan"].is_object()) << state.dump();
        Result<io::LoadedMap> plan = io::LoadRosMap(out + "/floor_plan.yaml");
        ASSERT_TRUE(plan.ok()) << plan.status().ToString();
        const sim::World world(plan->occupancy);
        const json first = json::parse(FileBytes(out + "/scenario.json"));
        Eigen::Vector2d centre(0.0, 0.0);
        for (const json& s : first["starts"]) {
          before.emplace_back(s[0].get<double>(), s[1].get<double>(), s[2].get<double>());
          centre += before.back().translation() / 3.0;
        }
        // A wall: refused by the station before anything moves.
        Eigen::Vector2d wall = centre;
        const int column = world.limits().WorldToCell(centre).x();
        for (int j = 0; j < world.limits().height(); ++j) {
          const uint8_t v = plan->occupancy.at(CellIndex(column, j));
          if (v >= sim::kWallOccupancy && v <= 100) {
            wall = world.limits().CellCenter(CellIndex(column, j));
            break;
          }
        }
        const http::HttpClientReply refused = station.Call(
            "POST", "/api/v1/placement", json{{"x", wall.x()}, {"y", wall.y()}}.dump());
        EXPECT_EQ(refused.status, 400) << refused.body;
        EXPECT_THAT(refused.body, ::testing::HasSubstr("in a wall"));

        const Eigen::Vector2d target = FarOpenPoint(world, centre, 6.0);
        const http::HttpClientReply accepted =
            station.Call("POST", "/api/v1/placement",
                         json{{"x", target.x()}, {"y", target.y()}, {"theta", kHeading}}.dump());
        ASSERT_EQ(accepted.status, 202) << accepted.body;
        // No start while the robots restart.
        EXPECT_EQ(station.Call("POST", "/api/v1/missions", "{}").status, 409);
        ASSERT_TRUE(WaitFor(std::chrono::seconds(180), [&] {
          const json s = json::parse(station.Call("GET", "/api/v1/placement").body, nullptr, false);
          if (!s.is_object() || !s["placement"].is_object()) return false;
          placed = s["placement"];
          return placed["state"] != "placing";
        })) << FileBytes(log);
        ASSERT_EQ(placed["state"], "placed") << placed.dump() << "\n" << FileBytes(log);
        ASSERT_EQ(placed["starts"].size(), 3u) << placed.dump();
        for (const json& s : placed["starts"]) {
          const Eigen::Vector2d p(s[0].get<double>(), s[1].get<double>());
          EXPECT_LT((p - target).norm(), 1.5) << placed.dump();  // A row of 3 at 0.6 m.
          EXPECT_NEAR(s[2].get<double>(), kHeading, 1e-3);
        }
        scenario_after = json::parse(FileBytes(out + "/scenario.json"), nullptr, false);
        const http::HttpClientReply start =
            station.Call("POST", "/api/v1/missions", R"({"time_limit_s": 20})");
        EXPECT_EQ(start.status, 201) << start.body;
        // --operator keeps the dashboard up after the mission: Ctrl-C then.
        EXPECT_TRUE(WaitFor(std::chrono::seconds(300), [&] {
          Result<std::string> text = io::ReadFileToString(log);
          return text.ok() && text->find("The dashboard stays up") != std::string::npos;
        })) << FileBytes(log);
        (void)group.Kill("mission", SIGINT);
      });
  ASSERT_TRUE(run.exit.has_value());
  EXPECT_TRUE(run.exit->clean()) << run.exit->ToString() << "\n" << run.log;
  // The robots' 20 s limit (they go home) or --abort-after 15, whichever comes first.
  EXPECT_THAT(run.summary["outcome"].get<std::string>(),
              ::testing::AnyOf("all_finished", "aborted"))
      << run.log;
  ASSERT_EQ(placed["starts"].size(), 3u);
  // The simulator ran the new starts: the scenario it read, and each robot's
  // true pose at the start of the mission (simulated t = 0).
  ASSERT_TRUE(scenario_after.is_object());
  for (int r = 0; r < 3; ++r) {
    SCOPED_TRACE("robot " + std::to_string(r));
    const json& s = placed["starts"][r];
    const Pose2 start(s[0].get<double>(), s[1].get<double>(), s[2].get<double>());
    EXPECT_NEAR(scenario_after["starts"][r][0].get<double>(), start.x(), 1e-3);
    EXPECT_NEAR(scenario_after["starts"][r][1].get<double>(), start.y(), 1e-3);
    Result<std::vector<io::TrajectoryPose>> truth =
        io::ReadTrajectory(out + "/trajectories/robot_" + std::to_string(r) + "_truth.txt");
    ASSERT_TRUE(truth.ok() && !truth->empty()) << truth.status().ToString();
    EXPECT_LT(truth->front().timestamp, 0.5);
    EXPECT_LT((truth->front().pose.translation() - start.translation()).norm(), 0.05);
    EXPECT_GT((start.translation() - before[r].translation()).norm(), 4.0);
  }
  // The station's events say so; the mission ran from there (it explored).
  EXPECT_THAT(run.log, ::testing::HasSubstr("restarting the simulator and the robots"));
  EXPECT_GT(run.summary["coverage"].get<double>(), 0.02) << run.summary.dump(2);
  ExpectNoOrphans(run.summary);
}

}  // namespace
}  // namespace cartomatic
