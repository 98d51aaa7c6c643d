// `cartomatic-ros2-bridge`: the fleet as ROS 2 topics (ros2_bridge.h,
// docs/operations.md "ROS 2"). Flags -> options -> bridge -> run -> clean stop
// on SIGINT/SIGTERM (or after --duration wall seconds).
//
//   cartomatic-ros2-bridge [--fleet-domain D] [--ros-domain R] [--max-robots N]
//                          [--map-period S] [--ros-network default|loopback]
//                          [--duration S] [--stats-json FILE] [--laser-mount X,Y,THETA]
//
// --stats-json writes, at exit, the samples and bytes per ROS topic and the
// process's CPU time (user + system), for docs/benchmarks.md.
// Exit codes: 0 clean stop, 2 bad flags, 1 a runtime failure (DDS).
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <vector>

#include "gcs_server/app/ros2_bridge.h"
#include "shared/core/exit_codes.h"
#include "shared/io/file_util.h"
#include "shared/process/shutdown_signal.h"

namespace cartomatic::gcs {
namespace {

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

std::string StatsJson(const Ros2BridgeStats& s, double cpu_s, double wall_s) {
  nlohmann::json j;
  j["cpu_seconds"] = cpu_s;
  j["wall_seconds"] = wall_s;
  j["robots"] = s.robots;
  j["goals_forwarded"] = s.goals_forwarded;
  j["goals_rejected"] = s.goals_rejected;
  j["last_goal_error"] = s.last_goal_error;
  j["fleet_drops"] = s.fleet_drops;
  nlohmann::json topics = nlohmann::json::object();
  for (const auto& [name, e] : s.topics) {
    topics[name] = {{"samples", e.samples}, {"bytes", e.bytes}};
  }
  j["topics"] = topics;
  return j.dump(2) + "\n";
}

int Main(int argc, char** argv) {
  CLI::App app{"Publishes the fleet as ROS 2 topics (rmw_cyclonedds wire format)"};
  Ros2BridgeOptions options;
  std::string network = "default";
  double map_period_s = 1.0;
  double duration_s = 0.0;
  std::string stats_path;
  app.add_option("--fleet-domain", options.fleet_domain, "The robots' DDS domain");
  app.add_option("--ros-domain", options.ros_domain, "ROS_DOMAIN_ID of the ROS 2 side");
  app.add_option("--max-robots", options.max_robots, "Robot ids accepted: [0, N); 0 = any")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--map-period", map_period_s, "At most one rt/map per this many seconds")
      ->check(CLI::Range(0.05, 3600.0));
  app.add_option("--ros-network", network,
                 "default: Cyclone's defaults or $CYCLONEDDS_URI; loopback: lo only")
      ->check(CLI::IsMember({"default", "loopback"}));
  app.add_option("--duration", duration_s, "Stop after this many wall seconds (0 = on a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--stats-json", stats_path, "Write the per-topic counters and CPU time here");
  std::vector<double> mount;  // Empty: the default mount, at the robot's centre.
  app.add_option("--laser-mount", mount, "The LIDAR in the robot frame: X,Y,THETA (m, rad)")
      ->delimiter(',')
      ->expected(3);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  options.map_period = std::chrono::milliseconds(static_cast<int64_t>(map_period_s * 1000.0));
  if (mount.empty()) mount = {0.0, 0.0, 0.0};
  for (double v : mount) {
    if (!std::isfinite(v) || std::abs(v) > 10.0) {
      std::fprintf(stderr, "cartomatic-ros2-bridge: --laser-mount %g is not a mount within 10 m\n",
                   v);
      return kExitBadInput;
    }
  }
  options.laser_in_robot = Pose2(mount[0], mount[1], mount[2]);
  options.ros_participant.loopback = network == "loopback";
  options.ros_participant.use_cyclonedds_uri = network == "default";

  process::ShutdownSignal shutdown;
  Result<std::unique_ptr<Ros2Bridge>> bridge = Ros2Bridge::Create(options);
  if (!bridge.ok()) {
    std::fprintf(stderr, "cartomatic-ros2-bridge: %s\n", bridge.status().ToString().c_str());
    return ExitCodeFor(bridge.status());
  }
  std::fprintf(stderr, "cartomatic-ros2-bridge: fleet domain %u -> ROS 2 domain %u\n",
               options.fleet_domain, options.ros_domain);
  const auto start = std::chrono::steady_clock::now();
  const double cpu0 = CpuSeconds();
  auto stop = [&] {
    if (shutdown.requested()) return true;
    return duration_s > 0.0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() >=
               duration_s;
  };
  const Status run = (*bridge)->Run(stop);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const Ros2BridgeStats stats = (*bridge)->stats();
  if (stats.goals_rejected > 0) {
    std::fprintf(stderr, "cartomatic-ros2-bridge: %llu goal(s) rejected, last: %s\n",
                 static_cast<unsigned long long>(stats.goals_rejected),
                 stats.last_goal_error.c_str());
  }
  if (!stats_path.empty()) {
    const Status w =
        io::WriteFileAtomically(stats_path, StatsJson(stats, CpuSeconds() - cpu0, wall));
    if (!w.ok()) {
      std::fprintf(stderr, "cartomatic-ros2-bridge: %s\n", w.ToString().c_str());
      return kExitFailure;
    }
  }
  if (!run.ok()) {
    std::fprintf(stderr, "cartomatic-ros2-bridge: %s\n", run.ToString().c_str());
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace
}  // namespace cartomatic::gcs

int main(int argc, char** argv) { return cartomatic::gcs::Main(argc, argv); }
