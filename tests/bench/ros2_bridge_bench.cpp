// CPU and bandwidth of cartomatic-ros2-bridge per robot (issue 19 §3 target,
// docs/benchmarks.md "ROS 2 bridge"). Runs the bridge process and feeds it
// the traffic of N robots at the fleet's rates (docs/protocol.md): a 1081-beam
// LaserScan with intensities at 40 Hz, RobotState at 5 Hz and `--tiles`
// changed level-0 map tiles per robot per second; a ROS 2 side subscriber of
// the same IDL takes rt/robotN/scan, rt/robotN/pose and rt/map. Reports the
// bridge's CPU time (user + system, from its --stats-json) per robot, the
// bytes per second per robot on each ROS topic, and how many of the fleet's
// scans reached the ROS side.
//
//   ros2_bridge_bench --bridge PATH [--robots 5] [--seconds 20] [--domain 87]
//                     [--tiles 4] [--check] [--min-delivered 0.9]
//                     [--max-cpu-per-robot F]
//
// --check fails (exit 1) when the delivered share of scans is below
// --min-delivered, no rt/map arrived, or (when given, on demand only: the
// smoke run asserts no speed) the CPU per robot in cores is above F.
#include <dds/dds.h>
#include <signal.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "gcs_server/app/ros2_messages.h"
#include "shared/dds/conversions.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"
#include "shared/process/process_group.h"

namespace cartomatic::bench {
namespace {

using gcs::RosDescriptor;

dds_entity_t RosReader(const dds::Participant& p, const dds_topic_descriptor_t* desc,
                       const std::string& name, bool transient_local) {
  dds::Qos qos;
  dds_qset_reliability(qos.get(), DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_history(qos.get(), DDS_HISTORY_KEEP_LAST, transient_local ? 1 : 10);
  dds_qset_durability(qos.get(),
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  const dds_entity_t topic = dds_create_topic(p.handle(), desc, name.c_str(), qos.get(), nullptr);
  CARTO_CHECK(topic > 0);
  const dds_entity_t reader = dds_create_reader(p.handle(), topic, qos.get(), nullptr);
  CARTO_CHECK(reader > 0);
  return reader;
}

// Takes (and counts) every valid sample waiting on `reader`.
template <typename T>
int Drain(dds_entity_t reader) {
  constexpr int kMax = 32;
  int total = 0;
  for (;;) {
    void* samples[kMax] = {};
    dds_sample_info_t infos[kMax];
    const dds_return_t n = dds_take(reader, samples, infos, kMax, kMax);
    if (n <= 0) return total;
    for (int i = 0; i < n; ++i) total += infos[i].valid_data ? 1 : 0;
    dds_return_loan(reader, samples, n);
  }
}

LaserScan MakeScan(Time stamp, int k) {
  LaserScan s;
  s.stamp = stamp;
  s.angle_min = -2.356194490192345;
  s.angle_increment = 4.71238898038469 / 1080.0;
  s.range_min = 0.1;
  s.range_max = 30.0;
  s.ranges.resize(1081);
  s.intensities.resize(1081);
  for (size_t i = 0; i < s.ranges.size(); ++i) {
    s.ranges[i] = static_cast<float>(3.0 + std::sin(0.01 * static_cast<double>(i + k)));
    s.intensities[i] = static_cast<float>(1000 + (i * 7 + k) % 2000);
  }
  return s;
}

MapTile MakeTile(int tx, int ty, uint64_t version) {
  MapTile t;
  t.key = {tx, ty};
  t.version = version;
  t.resolution = 0.05;
  for (int i = 0; i < kTileCells; ++i) {
    const int v = (i * 13 + static_cast<int>(version)) % 7;
    t.cells[i] = v == 0 ? 100 : (v < 4 ? 0 : kUnknownCell);
  }
  return t;
}

int Main(int argc, char** argv) {
  CLI::App app{"CPU and bandwidth of cartomatic-ros2-bridge per robot"};
  std::string bridge;
  int robots = 5;
  double seconds = 20.0;
  int domain = 87;
  int tiles = 4;
  bool check = false;
  double max_cpu = 0.0;  // 0: not checked.
  double min_delivered = 0.9;
  app.add_option("--bridge", bridge, "Path of cartomatic-ros2-bridge")->required();
  app.add_option("--robots", robots)->check(CLI::Range(1, 32));
  app.add_option("--seconds", seconds)->check(CLI::Range(1.0, 3600.0));
  app.add_option("--domain", domain)->check(CLI::Range(0, static_cast<int>(dds::kMaxDomainId)));
  app.add_option("--tiles", tiles, "Changed tiles per robot per second")->check(CLI::Range(0, 64));
  app.add_flag("--check", check);
  app.add_option("--max-cpu-per-robot", max_cpu, "Fraction of one core (0: not checked)");
  app.add_option("--min-delivered", min_delivered, "Share of scans that must reach ROS 2");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // Bad input exits 2, as every executable's.
  }

  const std::string stats_path = "/tmp/ros2_bridge_bench_" + std::to_string(getpid()) + ".json";
  process::ProcessGroup group;
  Result<pid_t> pid =
      group.Spawn({.name = "bridge",
                   .argv = {bridge, "--fleet-domain", std::to_string(domain), "--ros-domain",
                            std::to_string(domain), "--ros-network", "loopback", "--map-period",
                            "1", "--stats-json", stats_path}});
  if (!pid.ok()) {
    std::fprintf(stderr, "ros2_bridge_bench: %s\n", pid.status().ToString().c_str());
    return 1;
  }
  Result<dds::Participant> p = dds::Participant::Create(static_cast<uint32_t>(domain));
  if (!p.ok()) {
    std::fprintf(stderr, "ros2_bridge_bench: %s\n", p.status().ToString().c_str());
    return 1;
  }
  auto state_topic = dds::Topic<cartomatic_msgs_RobotState>::Create(*p);
  auto tile_topic = dds::Topic<cartomatic_msgs_MapTile>::Create(*p);
  CARTO_CHECK(state_topic.ok() && tile_topic.ok());
  auto state_writer = dds::Writer<cartomatic_msgs_RobotState>::Create(*p, *state_topic);
  auto tile_writer = dds::Writer<cartomatic_msgs_MapTile>::Create(*p, *tile_topic);
  CARTO_CHECK(state_writer.ok() && tile_writer.ok());
  // Each robot's scans are a topic of their own (shared/dds/topic_names.h).
  std::vector<dds::Topic<cartomatic_msgs_LaserScan>> scan_topics;
  std::vector<dds::Writer<cartomatic_msgs_LaserScan>> scan_writers;
  scan_topics.reserve(static_cast<size_t>(robots));
  for (int r = 0; r < robots; ++r) {
    auto topic = dds::Topic<cartomatic_msgs_LaserScan>::Create(*p, {}, r);
    CARTO_CHECK(topic.ok());
    scan_topics.push_back(std::move(topic).value());
    auto writer = dds::Writer<cartomatic_msgs_LaserScan>::Create(*p, scan_topics.back());
    CARTO_CHECK(writer.ok());
    scan_writers.push_back(std::move(writer).value());
  }
  std::vector<dds_entity_t> scan_readers, pose_readers;
  for (int r = 0; r < robots; ++r) {
    scan_readers.push_back(
        RosReader(*p, RosDescriptor<gcs::RosLaserScan>(), gcs::RosRobotTopic(r, "scan"), false));
    pose_readers.push_back(
        RosReader(*p, RosDescriptor<gcs::RosPoseStamped>(), gcs::RosRobotTopic(r, "pose"), false));
  }
  const dds_entity_t map_reader =
      RosReader(*p, RosDescriptor<gcs::RosOccupancyGrid>(), "rt/map", true);

  // Warm-up until the ROS side hears every robot (discovery; generous cap),
  // then the measured run at the fleet's rates on a fixed 25 ms schedule.
  auto write_round = [&](int tick) {
    const Time stamp = Time(Duration(int64_t{tick} * 25000));
    for (int r = 0; r < robots; ++r) {
      CARTO_CHECK(scan_writers[static_cast<size_t>(r)]
                      .Write(dds::ToMessage(r, MakeScan(stamp, tick + r)))
                      .ok());
      if (tick % 8 == 0) {
        RobotStatus st;
        st.robot = r;
        st.stamp = stamp;
        st.pose = Pose2(0.01 * tick, r, 0.001 * tick);
        CARTO_CHECK(state_writer->Write(dds::ToMessage(st)).ok());
      }
      if (tiles > 0 && tick % 40 == 0) {
        for (int k = 0; k < tiles; ++k) {
          const int tx = (tick / 40 + k) % 16, ty = r * 4 + k % 4;
          CARTO_CHECK(tile_writer->Write(dds::ToMessage(r, MakeTile(tx, ty, 1 + tick))).ok());
        }
      }
    }
  };
  int tick = 0;
  std::vector<bool> heard(robots, false);
  const auto warm_end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int heard_count = 0;
  while (heard_count < robots && std::chrono::steady_clock::now() < warm_end) {
    write_round(tick++);
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
    for (int r = 0; r < robots; ++r) {
      if (!heard[r] && Drain<gcs::RosLaserScan>(scan_readers[r]) > 0) {
        heard[r] = true;
        ++heard_count;
      }
    }
  }
  if (heard_count < robots) {
    std::fprintf(stderr, "ros2_bridge_bench: only %d of %d robots reached ROS 2 in 60 s\n",
                 heard_count, robots);
    return 1;
  }
  for (int r = 0; r < robots; ++r) Drain<gcs::RosLaserScan>(scan_readers[r]);
  // The measured run. The bridge's counters and CPU time run from its start,
  // so they include the warm-up (a few seconds at most, at the same rates).
  const auto start = std::chrono::steady_clock::now();
  const int ticks = static_cast<int>(seconds * 40.0);
  int received_scans = 0, received_poses = 0, received_maps = 0;
  for (int i = 0; i < ticks; ++i) {
    write_round(tick++);
    std::this_thread::sleep_until(start + std::chrono::microseconds(int64_t{i + 1} * 25000));
    for (int r = 0; r < robots; ++r) {
      received_scans += Drain<gcs::RosLaserScan>(scan_readers[r]);
      received_poses += Drain<gcs::RosPoseStamped>(pose_readers[r]);
    }
    received_maps += Drain<gcs::RosOccupancyGrid>(map_reader);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // The last in flight.
  for (int r = 0; r < robots; ++r) received_scans += Drain<gcs::RosLaserScan>(scan_readers[r]);
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  CARTO_CHECK(group.Kill("bridge", SIGTERM).ok());
  std::optional<process::ChildExit> exit = group.WaitAny(std::chrono::seconds(30));
  if (!exit || !exit->clean()) {
    std::fprintf(stderr, "ros2_bridge_bench: the bridge did not stop cleanly: %s\n",
                 exit ? exit->ToString().c_str() : "still running after 30 s");
    return 1;
  }
  std::ifstream in(stats_path);
  if (!in.good()) {
    std::fprintf(stderr, "ros2_bridge_bench: no %s\n", stats_path.c_str());
    return 1;
  }
  const nlohmann::json stats = nlohmann::json::parse(in);
  std::remove(stats_path.c_str());
  // CPU over the bridge's whole run (warm-up included, a slight overestimate).
  const double bridge_wall = stats["wall_seconds"].get<double>();
  const double cpu_per_robot = stats["cpu_seconds"].get<double>() / bridge_wall / robots;
  uint64_t scan_bytes = 0, pose_bytes = 0, map_bytes = 0, tf_bytes = 0;
  for (const auto& [name, e] : stats["topics"].items()) {
    const uint64_t b = e["bytes"].get<uint64_t>();
    if (name == "rt/map") {
      map_bytes += b;
    } else if (name.starts_with("rt/tf")) {
      tf_bytes += b;
    } else if (name.ends_with("/scan")) {
      scan_bytes += b;
    } else {
      pose_bytes += b;
    }
  }
  const double per = 1.0 / (bridge_wall * robots);
  const double delivered =
      static_cast<double>(received_scans) / (static_cast<double>(ticks) * robots);
  std::printf(
      "robots %d, measured %.1f s (bridge up %.1f s)\n"
      "bridge CPU per robot: %.1f %% of one core\n"
      "per robot: scan %.1f kB/s, pose %.2f kB/s, tf %.2f kB/s; rt/map %.1f kB/s in all\n"
      "ROS side received: %d of %d scans (%.1f %%), %d poses, %d maps\n",
      robots, wall, bridge_wall, 100.0 * cpu_per_robot, scan_bytes * per / 1e3,
      pose_bytes * per / 1e3, tf_bytes * per / 1e3, map_bytes / bridge_wall / 1e3, received_scans,
      ticks * robots, 100.0 * delivered, received_poses, received_maps);
  if (check) {
    bool ok = true;
    if (delivered < min_delivered) {
      std::fprintf(stderr, "FAIL: %.1f %% of the scans reached ROS 2, below %.1f %%\n",
                   100.0 * delivered, 100.0 * min_delivered);
      ok = false;
    }
    if (max_cpu > 0.0 && cpu_per_robot > max_cpu) {
      std::fprintf(stderr, "FAIL: CPU per robot %.1f %% above %.1f %%\n", 100.0 * cpu_per_robot,
                   100.0 * max_cpu);
      ok = false;
    }
    if (received_maps == 0 && tiles > 0) {
      std::fprintf(stderr, "FAIL: no rt/map received\n");
      ok = false;
    }
    if (!ok) return 1;
  }
  return 0;
}

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) { return cartomatic::bench::Main(argc, argv); }
