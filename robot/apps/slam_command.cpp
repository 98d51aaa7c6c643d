// `cartomatic slam --log FILE --out DIR [--odometry none|log] [--config FILE]
// [--loop-closure on|off]`: Slam-O-matic (paper §II) on a recorded log,
// offline, with loop closure on a pose graph (robot/slam/graph_slam.h) unless
// --loop-closure off (the paper's plain method). Writes the map (ROS
// map_server PGM + YAML, PNG), the trajectory (one pose per scan, optimised),
// the pose graph (g2o) and stats.
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "robot/apps/commands.h"
#include "robot/slam/graph_slam.h"
#include "robot/slam/graph_slam_options_json.h"
#include "robot/slam/slam_o_matic.h"
#include "robot/slam/slam_options_json.h"
#include "shared/io/carmen_log.h"
#include "shared/io/file_util.h"
#include "shared/io/mines_log.h"
#include "shared/io/pose_graph_io.h"
#include "shared/io/ros_map.h"
#include "shared/io/trajectory_file.h"

namespace cartomatic::apps {
namespace {

struct LoadedLog {
  std::vector<io::LogScan> scans;
  Pose2 laser_in_robot;  // Mounting offset of the laser, if the format knows it.
  std::string format;
};

Result<LoadedLog> LoadLog(const std::string& path) {
  LoadedLog log;
  if (std::filesystem::path(path).extension() == ".dat") {
    Result<io::MinesLog> mines = io::ReadMinesLog(path);
    if (!mines.ok()) return mines.status();
    log.scans = std::move(mines->scans);
    log.laser_in_robot = mines->laser_offset;
    log.format = "mines";
  } else {
    Result<io::CarmenLog> carmen = io::ReadCarmenLog(path);
    if (!carmen.ok()) return carmen.status();
    log.scans = std::move(carmen->scans);
    log.format = "carmen";
  }
  if (log.scans.empty()) return DataLossError(path + ": no laser scans in the log");
  return log;
}

void DrawProgress(size_t done, size_t total) {
  constexpr int kWidth = 40;
  const int filled = static_cast<int>(kWidth * done / std::max<size_t>(total, 1));
  std::fprintf(stderr, "\r[%.*s%*s] %zu/%zu scans", filled,
               "########################################", kWidth - filled, "", done, total);
  if (done == total) std::fprintf(stderr, "\n");
}

int RunSlam(const std::string& log_path, const std::string& out, const std::string& odometry,
            const std::string& config_path, const std::string& loop_closure) {
  // Each growth of the map re-allocates the grid and the distance map; with
  // glibc's defaults those blocks are mmap'ed and unmapped every time, and
  // the page faults of touching fresh pages were a fifth of a CSAIL run
  // (0.46 s of system time). Keep freed memory in the heap for reuse instead.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  slam::SlamOptions options;
  slam::GraphSlamOptions graph;
  if (!config_path.empty()) {
    Result<std::string> text = io::ReadFileToString(config_path);
    if (!text.ok()) return ReportError(text.status());
    nlohmann::json j = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
    if (j.is_discarded()) return ReportError(DataLossError(config_path + ": not valid JSON"));
    if (j.is_object() && j.contains("loop_closure")) {
      Result<slam::GraphSlamOptions> g = slam::ParseGraphSlamOptions(j["loop_closure"], graph);
      if (!g.ok()) return ReportError(g.status().WithContext(config_path));
      graph = *g;
      j.erase("loop_closure");
    }
    Result<slam::SlamOptions> parsed = ParseSlamOptions(j, options);
    if (!parsed.ok()) return ReportError(parsed.status().WithContext(config_path));
    options = *parsed;
  }
  if (loop_closure == "off") graph.loop_closure = false;
  if (loop_closure == "on") graph.loop_closure = true;
  const auto t0 = std::chrono::steady_clock::now();
  Result<LoadedLog> log = LoadLog(log_path);
  if (!log.ok()) return ReportError(log.status());
  const auto t_parsed = std::chrono::steady_clock::now();
  options.sensor_in_robot = log->laser_in_robot;
  const bool use_odometry = odometry == "log";

  slam::GraphSlam graph_slam(options, graph);
  const slam::SlamOMatic& slam = graph_slam.front_end();
  int64_t iterations = 0, matched = 0, low_confidence = 0;
  int64_t searched = 0, search_found = 0, search_used = 0, unreliable = 0;
  const bool tty = isatty(STDERR_FILENO);
  const size_t n = log->scans.size();
  for (size_t k = 0; k < n; ++k) {
    const io::LogScan& s = log->scans[k];
    std::optional<Pose2> odom;
    if (use_odometry && s.has_odometry) odom = s.odometry;
    const slam::SlamUpdate u = graph_slam.AddScan(s.laser, odom).front;
    if (k > 0) {
      iterations += u.match.iterations;
      ++matched;
      low_confidence += u.match.low_confidence;
      unreliable += u.recovery.unreliable_prediction;
      searched += u.recovery.searched;
      search_found += u.recovery.found;
      search_used += u.recovery.used;
    }
    if (tty && (k % 50 == 0 || k + 1 == n)) DrawProgress(k + 1, n);
  }
  const auto t_front = std::chrono::steady_clock::now();
  const mapping::PoseGraphSummary final_solve = graph_slam.Finish();
  const std::vector<Pose2> poses = graph_slam.Trajectory();
  std::vector<io::TrajectoryPose> trajectory;
  trajectory.reserve(n);
  for (size_t k = 0; k < n; ++k) trajectory.push_back({log->scans[k].timestamp, poses[k]});
  const auto t_slam = std::chrono::steady_clock::now();

  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) return ReportError(UnavailableError("cannot create " + out + ": " + ec.message()));
  // The map of the refined poses when there is one, else the front end's.
  const OccupancyGrid& grid = graph_slam.final_map() ? *graph_slam.final_map() : slam.grid();
  const Grid2D<uint8_t> map = grid.Encode();
  if (Status s = io::WriteRosMap(out, "map", map); !s.ok()) return ReportError(s);
  if (Status s = io::WritePng(out + "/map.png", map); !s.ok()) return ReportError(s);
  if (Status s = io::WriteTrajectory(out + "/trajectory.txt", trajectory); !s.ok()) {
    return ReportError(s);
  }
  const mapping::LoopClosure& back = graph_slam.loop_closure();
  if (graph.loop_closure) {
    if (Status s = io::WriteG2o(out + "/pose_graph.g2o", back.graph()); !s.ok()) {
      return ReportError(s);
    }
  }
  const auto t_end = std::chrono::steady_clock::now();

  auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double wall = seconds(t0, t_end);
  nlohmann::json stats = {
      {"log", log_path},
      {"format", log->format},
      {"odometry", use_odometry ? "log" : "none"},
      {"scans", n},
      {"keyframes", slam.keyframes()},
      {"wall_s", wall},
      {"parse_s", seconds(t0, t_parsed)},
      {"slam_s", seconds(t_parsed, t_slam)},
      {"front_end_s", seconds(t_parsed, t_front)},
      {"final_optimization_s", seconds(t_front, t_slam)},
      {"write_s", seconds(t_slam, t_end)},
      {"scans_per_s", n / wall},
      {"mean_matcher_iterations", matched ? double(iterations) / matched : 0.0},
      {"low_confidence_scans", low_confidence},
      {"recovery",
       {{"unreliable_predictions", unreliable},
        {"searched", searched},
        {"found", search_found},
        {"used", search_used}}},
      {"peak_memory_mb", usage.ru_maxrss / 1024.0},
      {"map_cells", {map.width(), map.height()}},
      {"options", slam::SlamOptionsToJson(options)},
  };
  const mapping::LoopClosureStats& ls = back.stats();
  stats["loop_closure"] = {
      {"enabled", graph.loop_closure},
      {"nodes", back.graph().num_nodes()},
      {"edges", back.graph().edges().size()},
      {"submaps", ls.submaps},
      {"searches", ls.searches},
      {"closures_found", ls.closures_found},
      {"rejected_score", ls.rejected_score},
      {"rejected_residual", ls.rejected_residual},
      {"closures_in_graph", ls.closures},
      {"optimizations", ls.optimizations},
      {"search_s", ls.search_seconds},
      {"submap_s", ls.submap_seconds},
      {"submap_cells", ls.submap_cells},
      {"submap_builds", ls.submap_builds},
      {"submap_releases", ls.submap_releases},
      {"peak_submap_mb", static_cast<double>(ls.peak_built_submap_bytes) / (1 << 20)},
      {"solve_s_total", ls.solve_seconds},
      {"solve_s_max", ls.max_solve_seconds},
      {"final_solve_iterations", final_solve.iterations},
      {"map_rebuilds", graph_slam.map_rebuilds()},
      {"map_rebuild_s", graph_slam.rebuild_seconds()},
      {"refinement",
       {{"scans", graph_slam.refinement_stats().scans},
        {"accepted", graph_slam.refinement_stats().accepted},
        {"keyframe_passes", graph_slam.refinement_stats().keyframe_passes},
        {"icp_edges", graph_slam.refinement_stats().icp_edges},
        {"line_elements", graph_slam.refinement_stats().line_elements},
        {"seconds", graph_slam.refinement_stats().seconds},
        {"final_map", graph_slam.final_map().has_value()},
        {"map_seconds", graph_slam.refinement_stats().map_seconds}}},
      {"options", slam::GraphSlamOptionsToJson(graph)},
  };
  if (Status s = io::WriteFileAtomically(out + "/stats.json", stats.dump(2) + "\n"); !s.ok()) {
    return ReportError(s);
  }
  if (graph.loop_closure) {
    std::printf(
        "loop closure: %d closures in the graph (%d found, %d rejected by score, %d by "
        "residual), %d solves, %.3f s searching, %.3f s solving\n",
        ls.closures, ls.closures_found, ls.rejected_score, ls.rejected_residual, ls.optimizations,
        ls.search_seconds, ls.solve_seconds);
  }
  std::printf(
      "%zu scans (%d keyframes) in %.2f s wall (%.0f scans/s), %.1f matcher iterations "
      "per scan, %lld low-confidence, %lld searched (%lld used), peak %.0f MB\nwrote "
      "%s/{map.pgm,map.yaml,map.png,trajectory.txt,stats.json%s}\n",
      n, slam.keyframes(), wall, n / wall, matched ? double(iterations) / matched : 0.0,
      static_cast<long long>(low_confidence), static_cast<long long>(searched),
      static_cast<long long>(search_used), usage.ru_maxrss / 1024.0, out.c_str(),
      graph.loop_closure ? ",pose_graph.g2o" : "");
  return 0;
}

}  // namespace

void AddSlamCommand(CLI::App& app, CommandRunner& runner) {
  struct Flags {
    std::string log, out, odometry = "none", config, loop_closure = "default";
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd =
      app.add_subcommand("slam", "Slam-O-matic on a log (CARMEN .clf/.log[.gz], Mines .dat)");
  cmd->add_option("--log", flags->log, "Log file")->required();
  cmd->add_option("--out", flags->out, "Output folder (created)")->required();
  cmd->add_option("--odometry", flags->odometry,
                  "Initial guess: none (constant velocity) or log (wheel odometry)")
      ->check(CLI::IsMember({"none", "log"}))
      ->capture_default_str();
  cmd->add_option("--config", flags->config,
                  "JSON file of SlamOptions overrides (loop-closure options in \"loop_closure\")");
  cmd->add_option("--loop-closure", flags->loop_closure,
                  "on (default) or off (the paper's plain method); overrides the config file")
      ->check(CLI::IsMember({"on", "off", "default"}));
  cmd->callback([flags, &runner] {
    runner.Set([flags] {
      return RunSlam(flags->log, flags->out, flags->odometry, flags->config, flags->loop_closure);
    });
  });
}

}  // namespace cartomatic::apps
