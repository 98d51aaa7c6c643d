// The coloured 3D map (shared/mapping/color_map3d.h, issue 14 §4) against the
// world's true surfaces, in process: one MiniRex drives the scripted route of
// slam_drive.h through the default generated building (14 rooms, seeded
// paints, 2-5 objects per room) with the simulated UTM-30LX and Kinect (noise
// on, nominal mount); Slam-O-matic runs on its scans; the robot node's RGB-D
// keyframe rule (robot/node/rgbd_keyframer.h) picks and decimates frames, and
// two maps are built from the same keyframes: at the simulator's true poses
// and at the SLAM poses (what the station has without a graph correction).
//
// Figures per map: mean and 95th percentile of the exported points' distance
// to the true surfaces (World3D::DistanceToSurface); coverage: of the true
// wall area below 2 m that a keyframe saw (wall samples on a 5 cm grid inside
// a keyframe's view and range and not occluded in its depth image), the share
// with a map point within 5 cm; integration rate (keyframes/s, one core); PLY
// export time and size; the keyframes' wire bytes per second (average and the
// peak over any 1 s).
//
//   map3d_bench [--seconds 120] [--seed 1] [--json] [--octomap]
// --octomap (only where liboctomap-dev was found at configure time): the same
// keyframes into OctoMap's ColorOcTree, for the comparison in docs/map3d.md.
//   map3d_bench --check   (CTest smoke: 60 s drive; true poses: mean <= 2 cm,
//                          p95 <= 5 cm, coverage >= 90 %)
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <deque>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "robot/node/rgbd_keyframer.h"
#include "robot/sim/building_generator.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/dds/rgbd_keyframe_conversions.h"
#include "shared/dds/topic_traits.h"
#include "shared/io/ply_writer.h"
#include "shared/mapping/color_map3d.h"
#include "tests/bench/map3d_keyframes.h"
#include "tests/bench/map3d_mission.h"
#include "tests/bench/slam_drive.h"

#ifdef CARTOMATIC_HAVE_OCTOMAP
#include <octomap/ColorOcTree.h>
#endif

namespace cartomatic::bench {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point a) {
  return std::chrono::duration<double>(Clock::now() - a).count();
}

struct Placed {
  RgbdKeyframe keyframe;  // Decimated; pose = SLAM's.
  Pose2 truth;
  RgbdFrame full;  // Full resolution (coverage's visibility).
};

struct MapFigures {
  double mean = 0.0, p95 = 0.0, coverage = 0.0;
  size_t points = 0;
  double frames_per_second = 0.0, export_ms = 0.0;
  size_t ply_bytes = 0;
  size_t memory_bytes = 0;
};

// Wall samples (5 cm grid on every face, below `height`).
std::vector<Eigen::Vector3d> WallSamples(const sim::World3D& world, double height) {
  std::vector<Eigen::Vector3d> s;
  for (const sim::WallFace& f : world.faces()) {
    if (world.materials()[f.material].glass) continue;  // The Kinect sees through glass.
    const double len = f.length();
    const Eigen::Vector2d dir = (f.b - f.a) / len;
    for (double a = 0.025; a < len; a += 0.05) {
      for (double z = 0.025; z < std::min(height, f.height); z += 0.05) {
        const Eigen::Vector2d p = f.a + a * dir;
        s.emplace_back(p.x(), p.y(), z);
      }
    }
  }
  return s;
}

MapFigures Evaluate(const sim::World3D& world, const std::vector<Placed>& placed, bool truth,
                    const std::vector<Eigen::Vector3d>& samples, const std::vector<uint8_t>& seen) {
  mapping::ColorMap3d map;
  const auto t0 = Clock::now();
  for (const Placed& p : placed) {
    const Pose2 pose = truth ? p.truth : p.keyframe.pose;
    CARTO_CHECK(map.Insert(p.keyframe.frame, LiftPose2(pose) * p.keyframe.camera_in_robot).ok());
  }
  MapFigures f;
  const double insert_s = Seconds(t0);
  f.frames_per_second = placed.empty() ? 0.0 : placed.size() / std::max(insert_s, 1e-9);
  const auto t1 = Clock::now();
  const std::vector<mapping::ColorVoxelPoint> points = map.Points(300000);
  std::vector<io::ColoredPoint> cloud;
  for (const auto& v : points) {
    cloud.push_back({v.position.x(), v.position.y(), v.position.z(), v.r, v.g, v.b});
  }
  Result<std::string> ply = io::EncodePly(cloud, io::PlyFormat::kBinaryLittleEndian);
  CARTO_CHECK(ply.ok());
  f.export_ms = 1e3 * Seconds(t1);
  f.ply_bytes = ply->size();
  f.points = points.size();
  f.memory_bytes = map.Stats().memory_bytes;
  std::vector<double> d;
  d.reserve(points.size());
  for (const auto& v : points) d.push_back(world.DistanceToSurface(v.position.cast<double>(), 1.0));
  std::sort(d.begin(), d.end());
  double sum = 0.0;
  for (double x : d) sum += x;
  f.mean = d.empty() ? 0.0 : sum / d.size();
  f.p95 = d.empty() ? 0.0 : d[d.size() * 95 / 100];
  // Coverage: a seen sample with a map point within 5 cm (a 5 cm voxel
  // neighbourhood lookup on the exported points).
  mapping::ColorMap3dOptions grid_options;
  grid_options.voxel_size = 0.05;
  grid_options.min_hits = 1;
  grid_options.min_neighbour_fraction = 0.0;
  std::unordered_map<uint64_t, std::vector<Eigen::Vector3f>> grid;
  auto key = [](int64_t x, int64_t y, int64_t z) {
    return (static_cast<uint64_t>(x + (1 << 20)) & 0x1fffff) |
           ((static_cast<uint64_t>(y + (1 << 20)) & 0x1fffff) << 21) |
           ((static_cast<uint64_t>(z + (1 << 20)) & 0x1fffff) << 42);
  };
  for (const auto& v : points) {
    grid[key(static_cast<int64_t>(std::floor(v.position.x() / 0.05)),
             static_cast<int64_t>(std::floor(v.position.y() / 0.05)),
             static_cast<int64_t>(std::floor(v.position.z() / 0.05)))]
        .push_back(v.position);
  }
  size_t n_seen = 0, n_covered = 0;
  for (size_t i = 0; i < samples.size(); ++i) {
    if (!seen[i]) continue;
    ++n_seen;
    const Eigen::Vector3f s = samples[i].cast<float>();
    const int64_t cx = static_cast<int64_t>(std::floor(s.x() / 0.05));
    const int64_t cy = static_cast<int64_t>(std::floor(s.y() / 0.05));
    const int64_t cz = static_cast<int64_t>(std::floor(s.z() / 0.05));
    bool hit = false;
    for (int64_t dz = -1; dz <= 1 && !hit; ++dz)
      for (int64_t dy = -1; dy <= 1 && !hit; ++dy)
        for (int64_t dx = -1; dx <= 1 && !hit; ++dx) {
          const auto it = grid.find(key(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (const Eigen::Vector3f& q : it->second) {
            if ((q - s).norm() <= 0.05f) {
              hit = true;
              break;
            }
          }
        }
    n_covered += hit;
  }
  f.coverage = n_seen == 0 ? 0.0 : static_cast<double>(n_covered) / n_seen;
  return f;
}

// Marks the samples some keyframe saw: inside its image, within its range,
// and the depth image there agrees (not occluded).
std::vector<uint8_t> Seen(const std::vector<Placed>& placed,
                          const std::vector<Eigen::Vector3d>& samples, double max_depth) {
  std::vector<uint8_t> seen(samples.size(), 0);
  for (const Placed& p : placed) {
    const Eigen::Isometry3d cam_from_world =
        (LiftPose2(p.truth) * p.keyframe.camera_in_robot).inverse();
    const CameraIntrinsics& k = p.full.intrinsics;
    const Eigen::Vector2d c = p.truth.translation();
    for (size_t i = 0; i < samples.size(); ++i) {
      if (seen[i]) continue;
      if ((samples[i].head<2>() - c).squaredNorm() > max_depth * max_depth) continue;
      const Eigen::Vector3d q = cam_from_world * samples[i];
      if (q.z() < 0.5 || q.z() > max_depth) continue;
      const double u = k.fx * q.x() / q.z() + k.cx, v = k.fy * q.y() / q.z() + k.cy;
      const int iu = static_cast<int>(std::lround(u)), iv = static_cast<int>(std::lround(v));
      if (iu < 0 || iv < 0 || iu >= k.width || iv >= k.height) continue;
      const uint16_t mm = p.full.DepthMm(iu, iv);
      if (mm == 0 || std::abs(mm * 1e-3 - q.z()) > 0.10) continue;
      seen[i] = 1;
    }
  }
  return seen;
}

#ifdef CARTOMATIC_HAVE_OCTOMAP
// The same keyframes (true poses) into OctoMap's ColorOcTree at the same
// voxel size: with its free-space ray casting (insertPointCloud, the usual
// use) or points only (updateNode per point). Distance of the occupied
// leaves' centres to the true surfaces; time and OctoMap's own memory figure.
nlohmann::json OctomapFigures(const sim::World3D& world, const std::vector<Placed>& placed,
                              bool ray_cast) {
  const mapping::ColorMap3dOptions o;
  octomap::ColorOcTree tree(o.voxel_size);
  const auto t0 = Clock::now();
  for (const Placed& p : placed) {
    const Eigen::Isometry3d cam = LiftPose2(p.truth) * p.keyframe.camera_in_robot;
    const RgbdFrame& f = p.keyframe.frame;
    octomap::Pointcloud cloud;
    std::vector<std::array<uint8_t, 3>> colours;
    for (int v = 0; v < f.intrinsics.height; ++v) {
      for (int u = 0; u < f.intrinsics.width; ++u) {
        const uint16_t mm = f.DepthMm(u, v);
        if (mm == 0 || mm * 1e-3 < o.min_depth || mm * 1e-3 > o.max_depth) continue;
        Eigen::Vector3d q = cam * BackProject(f.intrinsics, u, v, mm * 1e-3);
        if (q.z() < -o.floor_tolerance || q.z() > o.max_height) continue;
        if (q.z() <= o.floor_tolerance) q.z() = 0.0;
        cloud.push_back(static_cast<float>(q.x()), static_cast<float>(q.y()),
                        static_cast<float>(q.z()));
        const size_t i = 3 * (static_cast<size_t>(v) * f.intrinsics.width + u);
        colours.push_back({f.rgb[i], f.rgb[i + 1], f.rgb[i + 2]});
      }
    }
    const octomap::point3d origin(static_cast<float>(cam.translation().x()),
                                  static_cast<float>(cam.translation().y()),
                                  static_cast<float>(cam.translation().z()));
    if (ray_cast) {
      tree.insertPointCloud(cloud, origin, o.max_depth + 0.5, /*lazy_eval=*/true);
    } else {
      for (size_t k = 0; k < cloud.size(); ++k) tree.updateNode(cloud[k], true, true);
    }
    for (size_t k = 0; k < cloud.size(); ++k) {
      tree.integrateNodeColor(cloud[k].x(), cloud[k].y(), cloud[k].z(), colours[k][0],
                              colours[k][1], colours[k][2]);
    }
  }
  tree.updateInnerOccupancy();
  const double seconds = Seconds(t0);
  std::vector<double> d;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (!tree.isNodeOccupied(*it)) continue;
    const octomap::point3d c = it.getCoordinate();
    d.push_back(world.DistanceToSurface(Eigen::Vector3d(c.x(), c.y(), c.z()), 1.0));
  }
  std::sort(d.begin(), d.end());
  double sum = 0.0;
  for (double x : d) sum += x;
  return {{"ray_cast", ray_cast},
          {"frames_per_s", placed.size() / std::max(seconds, 1e-9)},
          {"memory_bytes", tree.memoryUsage()},
          {"occupied_leaves", d.size()},
          {"mean_m", d.empty() ? 0.0 : sum / d.size()},
          {"p95_m", d.empty() ? 0.0 : d[d.size() * 95 / 100]}};
}
#endif

struct Run {
  nlohmann::json octomap = nlohmann::json::array();
  MapFigures truth, slam;
  size_t keyframes = 0;
  double average_bytes_per_s = 0.0, peak_bytes_per_s = 0.0, seconds = 0.0, ate = 0.0;
};

Run Drive(double seconds, uint64_t seed, bool with_octomap) {
  (void)with_octomap;
  const sim::Building b = sim::GenerateBuilding(sim::BuildingOptions{});
  sim::World world(b.occupancy);
  Result<sim::World3D> w3 = sim::World3D::Create(
      world, sim::DescribeGeneratedBuilding(b, world, seed, sim::GeneratedWorld3DOptions{}));
  CARTO_CHECK(w3.ok());
  const sim::World3D& world3d = *w3;
  testing::SlamDriveOptions options;
  options.seconds = seconds;
  options.seed = seed;
  const Pose2 start = world.StartArea(1, world.MostClearPoint()).value().front();
  int goals = 0;
  const auto legs = testing::drive_internal::PlanRoute(world, start.translation(), options,
                                                       1.5 * options.speed * seconds, &goals);
  sim::SimulatorOptions sim_options;
  sim_options.seed = seed;
  sim::Simulator sim(sim::World(b.occupancy), sim_options);
  const int robot = sim.AddRobot(start).value();
  control::TrajectoryFollower follower;
  size_t leg = 0;
  if (!legs.empty()) {
    follower.SetTrajectory(
        testing::drive_internal::ToTrajectory(legs[0], options.sample_spacing, options.speed));
  }
  slam::SlamOMatic slam(options.slam, start);
  sim::KinectOptions kinect;
  kinect.width = 320;
  kinect.height = 240;
  node::RgbdKeyframer keyframer({});  // max_width 160: 160 x 120 on the wire.
  std::mt19937_64 rng(seed);
  const Eigen::Isometry3d mount = NominalCameraInRobot();
  std::vector<Placed> placed;
  std::deque<std::pair<double, Pose2>> truths;  // Stamp -> true pose, recent.
  int scans = 0;
  double sum_sq = 0.0;
  double bytes = 0.0, peak = 0.0;
  std::deque<std::pair<double, double>> window;
  while (ToSeconds(sim.now()) < seconds) {
    sim.Step(std::chrono::milliseconds(25));
    for (const sim::SensorEvent& e : sim.TakeEvents(robot)) {
      const auto* scan = std::get_if<LaserScan>(&e.reading);
      if (!scan) continue;
      const Pose2 truth = sim.TruePose(robot);
      // A frame every 4th scan (10 Hz: the keyframe rule takes at most 1 Hz).
      if (scans % 4 == 0) {
        CARTO_CHECK(keyframer
                        .OnFrame(sim::RenderRgbd(world3d, truth, mount, kinect, &rng,
                                                 scan->stamp - std::chrono::milliseconds(5)))
                        .ok());
        truths.emplace_back(ToSeconds(scan->stamp) - 0.005, truth);
        while (truths.size() > 8) truths.pop_front();
      }
      const slam::SlamUpdate u = slam.AddScan(*scan);
      const double err = (u.pose.translation() - truth.translation()).norm();
      sum_sq += err * err;
      ++scans;
      keyframer.OnPose(scan->stamp, u.pose, 0, mount);
      std::optional<RgbdKeyframe> full = keyframer.TakeFullResolution();
      for (RgbdKeyframe& k : keyframer.Take()) {
        const double t = ToSeconds(k.frame.stamp);
        Pose2 tp = truth;
        for (const auto& [s, p] : truths)
          if (std::abs(s - t) < 1e-6) tp = p;
        dds::Sample<cartomatic_msgs_RgbdKeyframe> sample = dds::ToMessage(0, k);
        const double size = static_cast<double>(
            dds::TopicTraits<cartomatic_msgs_RgbdKeyframe>::WireSize(sample.get()));
        bytes += size;
        window.emplace_back(t, size);
        while (!window.empty() && t - window.front().first >= 1.0) window.pop_front();
        double in_window = 0.0;
        for (const auto& [s, sz] : window) in_window += sz;
        peak = std::max(peak, in_window);
        placed.push_back(Placed{std::move(k), tp, full ? full->frame : RgbdFrame{}});
      }
      control::TrackCommand cmd = follower.Update(truth, 0.025, nullptr, std::nullopt);
      if (cmd.state == control::FollowerState::kArrived && leg + 1 < legs.size()) {
        ++leg;
        follower.SetTrajectory(testing::drive_internal::ToTrajectory(
            legs[leg], options.sample_spacing, options.speed));
        cmd = follower.Update(truth, 0.025, nullptr, std::nullopt);
      }
      sim.SetTrackCommand(robot, cmd.left, cmd.right, sim.now());
    }
  }
  Run r;
  r.seconds = ToSeconds(sim.now());
  r.keyframes = placed.size();
  r.ate = std::sqrt(sum_sq / std::max(1, scans));
  r.average_bytes_per_s = bytes / r.seconds;
  r.peak_bytes_per_s = peak;
  const std::vector<Eigen::Vector3d> samples = WallSamples(world3d, 2.0);
  const std::vector<uint8_t> seen = Seen(placed, samples, mapping::ColorMap3dOptions{}.max_depth);
  r.truth = Evaluate(world3d, placed, true, samples, seen);
  r.slam = Evaluate(world3d, placed, false, samples, seen);
#ifdef CARTOMATIC_HAVE_OCTOMAP
  if (with_octomap) {
    r.octomap.push_back(OctomapFigures(world3d, placed, false));
    r.octomap.push_back(OctomapFigures(world3d, placed, true));
  }
#endif
  return r;
}

nlohmann::json Json(const MapFigures& f) {
  return {{"mean_m", f.mean},
          {"p95_m", f.p95},
          {"coverage", f.coverage},
          {"points", f.points},
          {"frames_per_s", f.frames_per_second},
          {"export_ms", f.export_ms},
          {"ply_bytes", f.ply_bytes},
          {"memory_bytes", f.memory_bytes}};
}

}  // namespace
}  // namespace cartomatic::bench

int main(int argc, char** argv) {
  CLI::App app("The coloured 3D map against the world's true surfaces (docs/map3d.md)");
  double seconds = 120.0;
  uint64_t seed = 1;
  bool check = false, json = false, octomap = false;
  app.add_option("--seconds", seconds, "Simulated drive time")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "Building paints/objects, noise and route");
  app.add_flag("--check", check, "60 s drive; fail below the issue 14 targets (true poses)");
  app.add_flag("--json", json, "One JSON object instead of text");
  app.add_flag("--octomap", octomap,
               "Also OctoMap's ColorOcTree on the same keyframes (built with liboctomap-dev)");
  // Issue 14 §4 over DDS: a mission's map3d.ply (tests/bench/map3d_mission.h).
  std::string ply, scenario, trajectories;
  app.add_option("--ply", ply, "Evaluate this map3d.ply (a mission's) instead of driving");
  app.add_option("--scenario", scenario, "With --ply: the mission's scenario file");
  app.add_option("--trajectories", trajectories, "With --ply: the mission's trajectories.json");
  // The causes of a mission's gaps: its stored keyframes at the served and true poses.
  std::string db, truth_dir, out_prefix = "map3d_keyframes";
  int64_t mission = 1;
  app.add_option("--db", db, "Analyse this station's missions.db (map3d_keyframes.h)");
  app.add_option("--mission", mission, "With --db: the mission id");
  app.add_option("--truth-dir", truth_dir, "With --db: the mission's trajectories/ folder");
  app.add_option("--out-prefix", out_prefix, "With --db: prefix of the PLYs and JSON written");
  bool align_gauge = false;
  app.add_flag("--align-gauge", align_gauge,
               "With --db: the graph's gauge fitted to the front ends (pose_corrections.h)");
  int solve_every = 0;
  app.add_option("--replay-solve-every", solve_every,
                 "With --db: also solve the replayed graph every N keyframes (0: once)")
      ->check(CLI::Range(0, 1000000));
  std::string keyframer_replay;
  app.add_option("--keyframer-replay", keyframer_replay,
                 "The RGB-D keyframe rule on this trajectories/ folder (with --scenario)");
  CLI11_PARSE(app, argc, argv);
  if (!keyframer_replay.empty()) {
    if (scenario.empty()) {
      std::fprintf(stderr, "map3d_bench: --keyframer-replay needs --scenario\n");
      return 2;
    }
    return cartomatic::bench::ReplayKeyframer(keyframer_replay, scenario, out_prefix);
  }
  if (!db.empty()) {
    if (scenario.empty() || truth_dir.empty()) {
      std::fprintf(stderr, "map3d_bench: --db needs --scenario and --truth-dir\n");
      return 2;
    }
    return cartomatic::bench::AnalyzeStoredKeyframes(db, mission, scenario, truth_dir, out_prefix,
                                                     align_gauge, solve_every);
  }
  if (!ply.empty()) {
    if (scenario.empty() || trajectories.empty()) {
      std::fprintf(stderr, "map3d_bench: --ply needs --scenario and --trajectories\n");
      return 2;
    }
    return cartomatic::bench::EvaluateMissionPly(ply, scenario, trajectories, check);
  }
  if (check) seconds = 60.0;
  const cartomatic::bench::Run r = cartomatic::bench::Drive(seconds, seed, octomap);
  const nlohmann::json out = {{"seconds", r.seconds},
                              {"keyframes", r.keyframes},
                              {"slam_ate_rmse_m", r.ate},
                              {"bandwidth_average_bytes_per_s", r.average_bytes_per_s},
                              {"bandwidth_peak_bytes_per_s", r.peak_bytes_per_s},
                              {"true_poses", cartomatic::bench::Json(r.truth)},
                              {"slam_poses", cartomatic::bench::Json(r.slam)},
                              {"octomap_true_poses", r.octomap}};
  std::printf("%s\n", out.dump(json ? -1 : 2).c_str());
  if (!check) return 0;
  const bool ok =
      r.keyframes >= 20 && r.truth.mean <= 0.02 && r.truth.p95 <= 0.05 && r.truth.coverage >= 0.90;
  std::printf(
      "check: %zu keyframes, true poses mean %.4f m (<= 0.02), p95 %.4f m (<= 0.05), "
      "coverage %.3f (>= 0.90): %s\n",
      r.keyframes, r.truth.mean, r.truth.p95, r.truth.coverage, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
