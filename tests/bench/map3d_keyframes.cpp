// map3d_bench --db (issue 14 §4, finding the causes of the mission's p95 and
// coverage gaps; evaluation only): a mission's RGB-D keyframes as the
// station stored them (missions.db, `rgbd_keyframes`), placed at the poses
// the station serves them at (its LIDAR keyframes' graph replayed, as a
// restarted station does: gcs_server/station/pose_corrections.h) and at the
// simulator's true poses (trajectories/robot_N_truth.txt of `cartomatic
// mission --out`, interpolated to each keyframe's stamp). Prints, per
// keyframe, its pose error and the distance of its points to the true
// surfaces (mean, p95), binned by pose error and by depth, and writes the
// voxel maps at both sets of poses as PLYs for map3d_bench --ply (coverage).
#include "tests/bench/map3d_keyframes.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "gcs_server/station/ground_station.h"
#include "gcs_server/station/pose_corrections.h"
#include "gcs_server/station/store_rows.h"
#include "gcs_server/storage/mission_store.h"
#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/rgbd.h"
#include "shared/io/ply_writer.h"
#include "shared/mapping/color_map3d.h"

namespace cartomatic::bench {

Result<Track> ReadTruth(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open (the mission's trajectories/ folder?)");
  Track track;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    double t, x, y, th;
    if (!(s >> t >> x >> y >> th)) return InvalidArgumentError(path + ": bad line: " + line);
    track.emplace_back(t, Pose2(x, y, th));
  }
  if (track.empty()) return InvalidArgumentError(path + ": no pose");
  return track;
}

Pose2 At(const Track& track, double t) {
  auto it = std::lower_bound(track.begin(), track.end(), t,
                             [](const auto& e, double v) { return e.first < v; });
  if (it == track.begin()) return track.front().second;
  if (it == track.end()) return track.back().second;
  const auto& [t1, p1] = *it;
  const auto& [t0, p0] = *(it - 1);
  const double a = t1 > t0 ? (t - t0) / (t1 - t0) : 0.0;
  double dth = p1.theta() - p0.theta();
  dth = std::remainder(dth, 2.0 * std::numbers::pi);
  return Pose2(p0.x() + a * (p1.x() - p0.x()), p0.y() + a * (p1.y() - p0.y()),
               p0.theta() + a * dth);
}

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(i), v.end());
  return v[i];
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

std::vector<io::ColoredPoint> ToPly(const std::vector<mapping::ColorVoxelPoint>& points) {
  std::vector<io::ColoredPoint> out;
  out.reserve(points.size());
  for (const auto& p : points) {
    out.push_back({p.position.x(), p.position.y(), p.position.z(), p.r, p.g, p.b});
  }
  return out;
}

}  // namespace

int AnalyzeStoredKeyframes(const std::string& db, int64_t mission, const std::string& scenario_path,
                           const std::string& truth_dir, const std::string& out_prefix,
                           bool align_gauge, int solve_every) {
  const auto fail = [](const Status& s) {
    std::fprintf(stderr, "map3d_bench: %s\n", s.ToString().c_str());
    return 2;
  };
  Result<sim::Scenario> scenario = sim_dds::LoadScenarioFile(scenario_path);
  if (!scenario.ok()) return fail(scenario.status());
  Result<sim_dds::LoadedScenario> loaded = sim_dds::LoadScenarioWorld(*scenario);
  if (!loaded.ok()) return fail(loaded.status());
  if (loaded->world3d == nullptr) return fail(InvalidArgumentError("the scenario has no 3D world"));
  const sim::World3D& world = *loaded->world3d;
  // The store would create a missing file: a typo must not pass for an empty mission.
  if (std::error_code ec; !std::filesystem::is_regular_file(db, ec))
    return fail(NotFoundError("--db " + db + ": no such file"));
  Result<std::unique_ptr<gcs::MissionStore>> store = gcs::OpenSqliteMissionStore(db);
  if (!store.ok()) return fail(store.status());
  Result<std::vector<gcs::RgbdKeyframeRow>> rows = (*store)->RgbdKeyframes(mission);
  if (!rows.ok()) return fail(rows.status());
  if (rows->empty())
    return fail(
        NotFoundError("mission " + std::to_string(mission) + " has no RGB-D keyframe in " + db));
  Result<std::vector<gcs::KeyframeRow>> lidar = (*store)->Keyframes(mission);
  if (!lidar.ok()) return fail(lidar.status());
  std::vector<std::pair<int, Keyframe>> keyframes;
  for (const gcs::KeyframeRow& row : *lidar) {
    keyframes.emplace_back(row.robot, gcs::KeyframeOfRow(row));
  }
  const gcs::GroundStationOptions station;
  mapping::FleetGraphMapOptions graph = station.graph.graph;
  graph.map = station.map;
  gcs::GaugeAlignment gauge;
  gauge.enabled = align_gauge;
  gcs::ReplayedGraph replayed;
  if (solve_every <= 0) {
    replayed = gcs::ReplayStoredGraph(graph, std::move(keyframes), gauge);
  } else {
    std::stable_sort(keyframes.begin(), keyframes.end(),
                     [](const auto& a, const auto& b) { return a.second.stamp < b.second.stamp; });
    mapping::FleetGraphMap fleet(graph);
    int added = 0;
    for (const auto& [robot, keyframe] : keyframes) {
      if (!fleet.Add(robot, keyframe).ok()) {
        ++replayed.refused;
      } else if (++added % solve_every == 0) {
        fleet.Optimize();
      }
    }
    fleet.Optimize();
    replayed.corrections = gcs::PoseCorrections::FromTrajectories(fleet.Trajectories(), gauge);
    replayed.stats = fleet.stats();
  }
  std::map<int, Track> truth;
  mapping::ColorMap3d at_served(station.map3d.map), at_truth(station.map3d.map);
  struct Bin {
    std::vector<double> point_errors;
    int keyframes = 0;
  };
  // Pose error bins (translation at the camera, m) and depth bins (m, true poses).
  const std::vector<double> pose_edges = {0.02, 0.05, 0.10, 1e9};
  const std::vector<double> depth_edges = {1.0, 2.0, 3.0, 3.5, 4.0};
  std::vector<Bin> by_pose(pose_edges.size()), by_depth(depth_edges.size());
  std::vector<double> served_all, truth_all, pose_errors, heading_errors;
  nlohmann::json per_keyframe = nlohmann::json::array();
  // The keyframes' true poses as a trajectories.json ("robots": {r: [[t, x,
  // y, theta], ...]}): map3d_bench --ply's denominator from the keyframes.
  nlohmann::json views = nlohmann::json::object();
  const double cap = 1.0;
  for (const gcs::RgbdKeyframeRow& row : *rows) {
    Result<RgbdKeyframe> k = gcs::RgbdKeyframeOfRow(row);
    if (!k.ok()) return fail(k.status());
    if (!truth.contains(row.robot)) {
      Result<Track> t = ReadTruth(truth_dir + "/robot_" + std::to_string(row.robot) + "_truth.txt");
      if (!t.ok()) return fail(t.status());
      truth[row.robot] = std::move(t).value();
    }
    const double stamp = ToSeconds(k->frame.stamp);
    const Pose2 served = replayed.corrections.CorrectedAt(row.robot, k->frame.stamp, k->pose);
    const Pose2 real = At(truth[row.robot], stamp);
    views[std::to_string(row.robot)].push_back({stamp, real.x(), real.y(), real.theta()});
    const Eigen::Isometry3d cam_served = LiftPose2(served) * k->camera_in_robot;
    const Eigen::Isometry3d cam_truth = LiftPose2(real) * k->camera_in_robot;
    (void)at_served.Insert(k->frame, cam_served);
    (void)at_truth.Insert(k->frame, cam_truth);
    // Pose error at the camera's optical centre 2 m ahead (translation plus
    // lever arm of the heading error): what moves the wall points.
    const Eigen::Vector3d ahead(0, 0, 2.0);
    const double pose_error = (cam_served * ahead - cam_truth * ahead).norm();
    pose_errors.push_back(pose_error);
    heading_errors.push_back(
        std::abs(std::remainder(served.theta() - real.theta(), 2.0 * std::numbers::pi)));
    std::vector<double> errs;
    const CameraIntrinsics& in = k->frame.intrinsics;
    const int stride = std::max(1, in.width / 32);  // ~32 x 24 points a keyframe.
    for (int v = 0; v < in.height; v += stride) {
      for (int u = 0; u < in.width; u += stride) {
        const uint16_t mm = k->frame.depth_mm[static_cast<size_t>(v) * in.width + u];
        if (mm == 0) continue;
        const double z = mm / 1000.0;
        if (z < station.map3d.map.min_depth || z > station.map3d.map.max_depth) continue;
        const Eigen::Vector3d c = BackProject(in, u, v, z);
        const Eigen::Vector3d ps = cam_served * c, pt = cam_truth * c;
        if (pt.z() < 0.05 || pt.z() > station.map3d.map.max_height) continue;  // Walls/objects.
        const double es = world.DistanceToSurface(ps, cap);
        const double et = world.DistanceToSurface(pt, cap);
        errs.push_back(es);
        served_all.push_back(es);
        truth_all.push_back(et);
        const size_t d =
            std::lower_bound(depth_edges.begin(), depth_edges.end(), z) - depth_edges.begin();
        if (d < by_depth.size()) by_depth[d].point_errors.push_back(et);
      }
    }
    const size_t b =
        std::lower_bound(pose_edges.begin(), pose_edges.end(), pose_error) - pose_edges.begin();
    ++by_pose[b].keyframes;
    by_pose[b].point_errors.insert(by_pose[b].point_errors.end(), errs.begin(), errs.end());
    per_keyframe.push_back({row.robot, stamp, pose_error, Mean(errs), Percentile(errs, 0.95),
                            served.x(), served.y(), served.theta(), real.x(), real.y(),
                            real.theta(), k->pose.x(), k->pose.y(), k->pose.theta()});
  }
  nlohmann::json pose_bins = nlohmann::json::array(), depth_bins = nlohmann::json::array();
  double lo = 0.0;
  for (size_t i = 0; i < by_pose.size(); ++i) {
    pose_bins.push_back({{"pose_error_m", {lo, pose_edges[i]}},
                         {"keyframes", by_pose[i].keyframes},
                         {"points", by_pose[i].point_errors.size()},
                         {"mean_m", Mean(by_pose[i].point_errors)},
                         {"p95_m", Percentile(by_pose[i].point_errors, 0.95)}});
    lo = pose_edges[i];
  }
  lo = 0.5;
  for (size_t i = 0; i < by_depth.size(); ++i) {
    depth_bins.push_back({{"depth_m", {lo, depth_edges[i]}},
                          {"points", by_depth[i].point_errors.size()},
                          {"mean_m", Mean(by_depth[i].point_errors)},
                          {"p95_m", Percentile(by_depth[i].point_errors, 0.95)}});
    lo = depth_edges[i];
  }
  const auto served_points = at_served.Points(0);
  const auto truth_points = at_truth.Points(0);
  for (const auto& [name, points] :
       {std::pair{"served", &served_points}, std::pair{"truth", &truth_points}}) {
    const std::string path = out_prefix + "_" + name + ".ply";
    if (Status s = io::WritePly(path, ToPly(*points), io::PlyFormat::kBinaryLittleEndian);
        !s.ok()) {
      return fail(s);
    }
  }
  const nlohmann::json out = {
      {"rgbd_keyframes", rows->size()},
      {"lidar_keyframes", replayed.corrections.size()},
      {"closures", replayed.stats.closures},
      {"gauge",
       {replayed.corrections.gauge().x(), replayed.corrections.gauge().y(),
        replayed.corrections.gauge().theta()}},
      {"pose_error_2m_ahead_m",
       {{"mean", Mean(pose_errors)},
        {"p50", Percentile(pose_errors, 0.5)},
        {"p95", Percentile(pose_errors, 0.95)}}},
      {"heading_error_rad_p95", Percentile(heading_errors, 0.95)},
      {"raw_points_served_poses",
       {{"mean_m", Mean(served_all)}, {"p95_m", Percentile(served_all, 0.95)}}},
      {"raw_points_true_poses",
       {{"mean_m", Mean(truth_all)}, {"p95_m", Percentile(truth_all, 0.95)}}},
      {"by_pose_error", pose_bins},
      {"by_depth_true_poses", depth_bins},
      {"map_points_served", served_points.size()},
      {"map_points_truth", truth_points.size()},
      {"plys", {out_prefix + "_served.ply", out_prefix + "_truth.ply"}}};
  std::printf("%s\n", out.dump(2).c_str());
  std::ofstream(out_prefix + "_keyframes.json") << per_keyframe.dump();
  std::ofstream(out_prefix + "_views.json") << nlohmann::json({{"robots", views}}).dump();
  return 0;
}

}  // namespace cartomatic::bench
