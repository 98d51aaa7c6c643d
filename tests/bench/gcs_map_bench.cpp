// `gcs_map_bench`: rebuilds a stored mission's global map from its keyframes
// as the station does (shared/mapping/fleet_graph_map.h: every robot's
// keyframes into one pose graph, the map from the optimised poses; with
// --graph off, each keyframe at the robot's own pose) and scores it against
// the floor plan (robot/evaluation map accuracy: wall precision and recall
// within one cell). With --trajectories (a `cartomatic mission` output's
// trajectories/ directory, robot_<id>_truth.txt) it also reports each robot's
// keyframe trajectory RMSE against the simulator's truth, front end and
// optimised. The station's map and graph options are measured here, on the
// keyframes of a real run, instead of guessed; the keyframes go in in the
// order of their mission time, the order the station received them.
//
//   gcs_map_bench --db out/demo/gcs/missions.db --mission 1 --floor-plan hospital_section.yaml
//                 [--trajectories out/demo/trajectories] [--graph on|off]
//                 [--resolution 0.05] [--hit-gap 0.1] [--grazing-cells 1] [--png map.png]
//                 [--json] [--min-precision P --min-recall R --max-rmse M] [--submap-mb MB]
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "gcs_server/station/store_rows.h"
#include "gcs_server/storage/mission_store.h"
#include "robot/evaluation/map_accuracy.h"
#include "robot/sim/world.h"
#include "shared/io/ros_map.h"
#include "shared/io/trajectory_file.h"
#include "shared/mapping/fleet_graph_map.h"
#include "shared/mapping/global_map.h"

namespace cartomatic::gcs {
namespace {

// This process's peak resident memory (MiB).
double PeakRssMb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: KiB.
}

double Seconds(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The truth at `t`, linearly interpolated; nullopt outside the samples or
// across a gap of more than 0.25 s.
std::optional<Eigen::Vector2d> TruthAt(const std::vector<io::TrajectoryPose>& truth, double t) {
  const auto it =
      std::lower_bound(truth.begin(), truth.end(), t,
                       [](const io::TrajectoryPose& p, double v) { return p.timestamp < v; });
  if (it == truth.end() || it == truth.begin()) {
    if (it != truth.end() && std::abs(it->timestamp - t) < 1e-6) return it->pose.translation();
    return std::nullopt;
  }
  const io::TrajectoryPose& b = *it;
  const io::TrajectoryPose& a = *std::prev(it);
  if (b.timestamp - a.timestamp > 0.25) return std::nullopt;
  const double u = (t - a.timestamp) / (b.timestamp - a.timestamp);
  return (1 - u) * a.pose.translation() + u * b.pose.translation();
}

int Main(int argc, char** argv) {
  CLI::App app{"gcs_map_bench: the station's global map of a stored mission vs the floor plan"};
  std::string db, floor_plan, png;
  int64_t mission = 1;
  mapping::GlobalMapOptions options;
  bool as_json = false;
  app.add_option("--db", db, "missions.db of a ground station")->required();
  app.add_option("--mission", mission, "Mission id");
  app.add_option("--floor-plan", floor_plan, "ROS map YAML of the floor plan")->required();
  app.add_option("--resolution", options.resolution, "Global map cell size (m)");
  app.add_option("--hit-gap", options.insertion.hit_free_gap,
                 "Free space stops this short of a return (m)");
  app.add_option("--grazing-cells", options.insertion.grazing_free_cells,
                 "...and grazing beams this many cells off the surface (0 = off)");
  app.add_option("--png", png, "Write the rebuilt map here");
  app.add_flag("--json", as_json, "JSON output");
  std::string graph = "on", trajectories;
  app.add_option("--graph", graph, "The station's pose graph (on) or each robot's poses (off)")
      ->check(CLI::IsMember({"on", "off"}));
  bool stored = false;
  app.add_flag(
      "--stored", stored,
      "Score the map the station stored (its latest global tiles) instead of the replay's");
  app.add_option("--trajectories", trajectories,
                 "Directory with robot_<id>_truth.txt (a mission's trajectories/)");
  double min_precision = 0.0, min_recall = 0.0, max_rmse = 1e9;
  app.add_option("--min-precision", min_precision, "Fail (exit 1) below this wall precision");
  app.add_option("--min-recall", min_recall, "Fail (exit 1) below this wall recall");
  app.add_option("--max-rmse", max_rmse, "Fail (exit 1) if a robot's RMSE is above (m)");
  mapping::FleetGraphMapOptions graph_options;
  mapping::LoopClosureOptions& lc = graph_options.closure;
  app.add_option("--optimize-every", lc.optimize_every, "Closures between solves");
  app.add_option("--searches", lc.max_searches_per_keyframe, "Submaps searched per keyframe");
  app.add_option("--odometry-sigma", lc.odometry_sigma_xy, "Odometry edge sigma (m)");
  app.add_option("--odometry-sigma-theta", lc.odometry_sigma_theta, "Odometry edge sigma (rad)");
  app.add_option("--closure-sigma", lc.closure_sigma_xy, "Closure edge sigma (m)");
  app.add_option("--closure-sigma-theta", lc.closure_sigma_theta, "Closure edge sigma (rad)");
  app.add_option("--submap-keyframes", lc.submap_keyframes, "Keyframes per submap");
  app.add_option("--max-refined", lc.max_refined_distance, "Closure refined distance (m)");
  app.add_option("--min-score", lc.search.min_score, "Closure search score");
  app.add_option("--max-chi2", lc.max_closure_chi2, "Closures above are removed after a solve");
  double submap_mb = static_cast<double>(lc.max_built_submap_bytes) / (1 << 20);
  app.add_option("--submap-mb", submap_mb, "Built closure submaps held at once (MiB; 0: no bound)")
      ->check(CLI::NonNegativeNumber);
  CLI11_PARSE(app, argc, argv);
  lc.max_built_submap_bytes = static_cast<int64_t>(submap_mb * (1 << 20));

  Result<std::unique_ptr<MissionStore>> store = OpenSqliteMissionStore(db);
  if (!store.ok()) return std::fprintf(stderr, "%s\n", store.status().ToString().c_str()), 1;
  Result<std::vector<KeyframeRow>> keyframes = (*store)->Keyframes(mission);
  if (!keyframes.ok())
    return std::fprintf(stderr, "%s\n", keyframes.status().ToString().c_str()), 1;
  Result<io::LoadedMap> plan = io::LoadRosMap(floor_plan);
  if (!plan.ok()) return std::fprintf(stderr, "%s\n", plan.status().ToString().c_str()), 1;

  std::vector<KeyframeRow> ordered = std::move(keyframes).value();
  std::sort(ordered.begin(), ordered.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  mapping::GlobalMap map(options);
  graph_options.map = options;
  mapping::FleetGraphMap fleet(graph_options);
  const auto t0 = std::chrono::steady_clock::now();
  int solves = 0;
  double graph_s = 0.0, rebuild_s = 0.0, max_step_s = 0.0;
  for (const KeyframeRow& k : ordered) {
    const Keyframe keyframe = KeyframeOfRow(k);
    if (graph == "off") {
      (void)map.Insert(keyframe, k.t);
      continue;
    }
    const auto t1 = std::chrono::steady_clock::now();
    Result<bool> solved = fleet.Add(k.robot, keyframe);
    const double step = Seconds(t1);
    graph_s += step;
    max_step_s = std::max(max_step_s, step);
    if (!solved.ok()) {
      std::fprintf(stderr, "keyframe %u of robot %d: %s\n", k.seq, k.robot,
                   solved.status().ToString().c_str());
      continue;
    }
    solves += *solved ? 1 : 0;
  }
  mapping::PoseGraphSummary final_solve;
  if (graph == "on") {
    final_solve = fleet.Optimize();
    const auto t1 = std::chrono::steady_clock::now();
    map.Replace(fleet.BuildMap());
    rebuild_s = Seconds(t1);
  }
  const auto t2 = std::chrono::steady_clock::now();
  const size_t changed_tiles = map.TakeChanged().size();
  const double take_changed_s = Seconds(t2);
  const double insert_s = Seconds(t0);
  Grid2D<uint8_t> encoded = map.Encoded();
  if (stored) {
    Result<std::vector<TileRow>> tiles = (*store)->LatestTiles(mission, kGlobalLayer);
    if (!tiles.ok()) return std::fprintf(stderr, "%s\n", tiles.status().ToString().c_str()), 1;
    if (tiles->empty())
      return std::fprintf(stderr, "mission %lld has no stored map\n",
                          static_cast<long long>(mission)),
             1;
    encoded = MosaicOfTileRows(*tiles);
    std::printf("scoring the station's stored map (%zu tiles)\n", tiles->size());
  }
  const io::WriteOptions classes;
  Grid2D<uint8_t> obstacles(encoded.limits(), 0), free(encoded.limits(), 0);
  for (size_t i = 0; i < encoded.data().size(); ++i) {
    const uint8_t v = encoded.data()[i];
    if (v == kUnknownCell) continue;
    obstacles.data()[i] = v >= classes.occupied_min_percent ? 1 : 0;
    free.data()[i] = v <= classes.free_max_percent ? 1 : 0;
  }
  evaluation::MapAccuracyOptions accuracy_options;
  const double plan_res = plan->occupancy.limits().resolution();
  accuracy_options.tolerance_cells =
      std::max(1, static_cast<int>(std::ceil(options.resolution / plan_res - 1e-9)));
  const evaluation::MapAccuracy acc = evaluation::CompareWithFloorPlan(
      obstacles, free, sim::WallMask(plan->occupancy), accuracy_options);
  if (!png.empty()) {
    if (Status s = io::WritePng(png, encoded); !s.ok())
      std::fprintf(stderr, "%s\n", s.ToString().c_str());
  }
  // Each robot's keyframe trajectory against the truth.
  nlohmann::json robots = nlohmann::json::array();
  double worst_rmse = 0.0;
  if (!trajectories.empty()) {
    std::map<int, std::vector<mapping::OptimizedPose>> by_robot;
    if (graph == "on") {
      for (const mapping::OptimizedPose& p : fleet.Trajectories()) by_robot[p.robot].push_back(p);
    } else {
      for (const KeyframeRow& k : ordered) {
        const Keyframe keyframe = KeyframeOfRow(k);
        by_robot[k.robot].push_back({k.robot, k.seq, keyframe.stamp, k.pose, k.pose});
      }
    }
    for (const auto& [robot, poses] : by_robot) {
      const std::string path = trajectories + "/robot_" + std::to_string(robot) + "_truth.txt";
      Result<std::vector<io::TrajectoryPose>> truth = io::ReadTrajectory(path);
      if (!truth.ok()) return std::fprintf(stderr, "%s\n", truth.status().ToString().c_str()), 1;
      double front_sq = 0.0, opt_sq = 0.0;
      Eigen::Vector2d bias = Eigen::Vector2d::Zero();
      int pairs = 0;
      for (const mapping::OptimizedPose& p : poses) {
        const std::optional<Eigen::Vector2d> at = TruthAt(*truth, ToSeconds(p.stamp));
        if (!at) continue;
        front_sq += (p.front_end.translation() - *at).squaredNorm();
        opt_sq += (p.optimized.translation() - *at).squaredNorm();
        bias += p.optimized.translation() - *at;
        ++pairs;
      }
      if (pairs == 0) {
        return std::fprintf(stderr, "robot %d: no keyframe within the truth samples of %s\n", robot,
                            path.c_str()),
               1;
      }
      const double front = std::sqrt(front_sq / pairs), opt = std::sqrt(opt_sq / pairs);
      worst_rmse = std::max(worst_rmse, opt);
      robots.push_back({{"robot", robot},
                        {"keyframes", poses.size()},
                        {"pairs", pairs},
                        {"front_end_rmse_m", front},
                        {"optimized_rmse_m", opt},
                        {"optimized_mean_error_m", {bias.x() / pairs, bias.y() / pairs}}});
    }
  }
  // The closures' error against the truth: each measured relative pose
  // applied at its anchor's true pose vs the keyframe's true position (world
  // frame), mean and RMS.
  nlohmann::json closure_error = nullptr;
  if (!trajectories.empty() && graph == "on") {
    std::map<int, std::vector<io::TrajectoryPose>> truths;
    for (int r : {0, 1, 2, 3, 4, 5, 6, 7}) {
      Result<std::vector<io::TrajectoryPose>> t =
          io::ReadTrajectory(trajectories + "/robot_" + std::to_string(r) + "_truth.txt");
      if (t.ok()) truths[r] = std::move(t).value();
    }
    const mapping::LoopClosure& lc = fleet.closure();
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double sq = 0.0;
    int n = 0;
    for (const mapping::PoseGraphEdge& e : lc.graph().edges()) {
      if (e.kind == mapping::EdgeKind::kOdometry) continue;
      const mapping::LoopClosureKeyframe& a = lc.keyframe(e.from);
      const mapping::LoopClosureKeyframe& b = lc.keyframe(e.to);
      if (!truths.count(a.trajectory) || !truths.count(b.trajectory)) continue;
      const auto ta = TruthAt(truths[a.trajectory], ToSeconds(a.stamp));
      const auto tb = TruthAt(truths[b.trajectory], ToSeconds(b.stamp));
      if (!ta || !tb) continue;
      // Heading: the truth's at the nearest sample.
      const auto near = std::lower_bound(
          truths[a.trajectory].begin(), truths[a.trajectory].end(), ToSeconds(a.stamp),
          [](const io::TrajectoryPose& p, double v) { return p.timestamp < v; });
      const Pose2 anchor(ta->x(), ta->y(), near->pose.theta());
      const Eigen::Vector2d err = (anchor * e.measurement).translation() - *tb;
      sum += err;
      sq += err.squaredNorm();
      ++n;
    }
    if (n > 0) {
      closure_error = {
          {"closures", n}, {"mean_m", {sum.x() / n, sum.y() / n}}, {"rms_m", std::sqrt(sq / n)}};
    }
  }
  const mapping::FleetGraphStats stats = fleet.stats();
  nlohmann::json graph_json = nullptr;
  if (graph == "on") {
    graph_json = {
        {"nodes", stats.nodes},
        {"edges", stats.edges},
        {"closures", stats.closures},
        {"inter_robot_closures", stats.inter_robot_closures},
        {"rejected", stats.rejected},
        {"optimizations", stats.optimizations},
        {"solves_during_replay", solves},
        {"max_solve_ms", stats.max_solve_ms},
        {"mean_solve_ms", stats.optimizations ? stats.total_solve_ms / stats.optimizations : 0.0},
        {"final_solve_ms", stats.last_solve_ms},
        {"final_iterations", final_solve.iterations},
        {"search_s", stats.search_s},
        {"peak_submap_mb", static_cast<double>(stats.peak_built_submap_bytes) / (1 << 20)},
        {"submap_releases", stats.submap_releases},
        {"graph_s", graph_s},
        {"max_keyframe_s", max_step_s},
        {"rebuild_s", rebuild_s},
        {"take_changed_s", take_changed_s},
        {"changed_tiles", changed_tiles}};
  }
  const nlohmann::json out{{"keyframes", ordered.size()},
                           {"graph", graph_json},
                           {"robots", robots},
                           {"resolution_m", options.resolution},
                           {"hit_free_gap_m", options.insertion.hit_free_gap},
                           {"grazing_free_cells", options.insertion.grazing_free_cells},
                           {"insert_s", insert_s},
                           {"peak_rss_mb", PeakRssMb()},
                           {"explored_m2", map.ExploredArea()},
                           {"precision", acc.precision()},
                           {"recall", acc.recall()},
                           {"tolerance_m", accuracy_options.tolerance_cells * plan_res}};
  if (as_json) {
    std::printf("%s\n", out.dump(2).c_str());
  } else {
    std::printf(
        "%zu keyframes in %.2f s (graph %s); resolution %.3f m, hit gap %.2f m, grazing %.1f "
        "cells: wall precision %.3f, recall %.3f (tolerance %.2f m), explored %.1f m2\n",
        ordered.size(), insert_s, graph.c_str(), options.resolution, options.insertion.hit_free_gap,
        options.insertion.grazing_free_cells, acc.precision(), acc.recall(),
        accuracy_options.tolerance_cells * plan_res, map.ExploredArea());
    if (graph == "on") {
      std::printf(
          "graph: %d nodes, %d edges, %d closures (%d between robots, %d rejected), %d solves, "
          "solve max %.1f ms / final %.1f ms, search %.2f s, slowest keyframe %.3f s, rebuild "
          "%.2f s, %zu tiles changed (%.3f s); built submaps peak %.1f MiB (%lld freed for "
          "the bound); peak RSS %.1f MiB\n",
          stats.nodes, stats.edges, stats.closures, stats.inter_robot_closures, stats.rejected,
          stats.optimizations, stats.max_solve_ms, stats.last_solve_ms, stats.search_s, max_step_s,
          rebuild_s, changed_tiles, take_changed_s,
          static_cast<double>(stats.peak_built_submap_bytes) / (1 << 20),
          static_cast<long long>(stats.submap_releases), PeakRssMb());
    }
    if (!closure_error.is_null()) {
      std::printf("closures against the truth: %d, mean error %+.4f, %+.4f m, RMS %.4f m\n",
                  closure_error["closures"].get<int>(), closure_error["mean_m"][0].get<double>(),
                  closure_error["mean_m"][1].get<double>(), closure_error["rms_m"].get<double>());
    }
    for (const nlohmann::json& r : robots) {
      std::printf(
          "robot %d: %d keyframes with truth, RMSE front end %.3f m, optimised %.3f m (mean error "
          "%+.3f, %+.3f m)\n",
          r["robot"].get<int>(), r["pairs"].get<int>(), r["front_end_rmse_m"].get<double>(),
          r["optimized_rmse_m"].get<double>(), r["optimized_mean_error_m"][0].get<double>(),
          r["optimized_mean_error_m"][1].get<double>());
    }
  }
  const bool ok =
      acc.precision() >= min_precision && acc.recall() >= min_recall && worst_rmse <= max_rmse;
  if (!ok) {
    std::fprintf(
        stderr,
        "FAIL: precision %.3f (min %.3f), recall %.3f (min %.3f), worst RMSE %.3f m (max %.3f)\n",
        acc.precision(), min_precision, acc.recall(), min_recall, worst_rmse, max_rmse);
  }
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic::gcs

int main(int argc, char** argv) { return cartomatic::gcs::Main(argc, argv); }
