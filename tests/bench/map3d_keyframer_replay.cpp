// map3d_bench --keyframer-replay (map3d_keyframes.h): which frames the node's
// RGB-D keyframe rule takes along a mission's estimated trajectories, with
// and without keyframes on fast turns (rgbd5, docs/benchmarks.md).
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "robot/node/rgbd_keyframer.h"
#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/rgbd.h"
#include "shared/io/file_util.h"
#include "tests/bench/map3d_keyframes.h"

namespace cartomatic::bench {
namespace {

constexpr double kScanHz = 40.0;  // The simulated LIDAR's rate (the node's OnPose).

RgbdFrame TinyFrame(double stamp) {
  RgbdFrame f;
  f.stamp = Time(FromSeconds(stamp));
  f.intrinsics = CameraIntrinsics::FromFieldOfView(16, 12, 57.0 * std::numbers::pi / 180,
                                                   43.0 * std::numbers::pi / 180);
  f.depth_mm.assign(f.intrinsics.PixelCount(), 2000);
  f.rgb.assign(3 * f.intrinsics.PixelCount(), 100);
  return f;
}

struct RuleResult {
  node::RgbdKeyframerStats stats;
  nlohmann::json views = nlohmann::json::object();  // trajectories.json "robots".
};

RuleResult Replay(const std::vector<std::pair<Track, Track>>& robots, double rate_hz,
                  const node::RgbdKeyframerOptions& options) {
  RuleResult out;
  const Eigen::Isometry3d mount = NominalCameraInRobot();
  for (size_t r = 0; r < robots.size(); ++r) {
    const auto& [estimated, truth] = robots[r];
    node::RgbdKeyframer k(options);
    const double t0 = estimated.front().first, t1 = estimated.back().first;
    int64_t frame = static_cast<int64_t>(std::ceil(t0 * rate_hz));
    nlohmann::json rows = nlohmann::json::array();
    for (int64_t scan = static_cast<int64_t>(std::ceil(t0 * kScanHz)); scan / kScanHz <= t1;
         ++scan) {
      const double t = scan / kScanHz;
      // Frames a few ms before the scan that brackets them.
      while ((frame + 0.5 / kScanHz * rate_hz) / rate_hz <= t) {
        (void)k.OnFrame(TinyFrame(frame / rate_hz));
        ++frame;
      }
      k.OnPose(Time(FromSeconds(t)), At(estimated, t), 0, mount);
      for (const RgbdKeyframe& kf : k.Take()) {
        const double s = ToSeconds(kf.frame.stamp);
        const Pose2 p = At(truth, s);
        rows.push_back({s, p.x(), p.y(), p.theta()});
      }
    }
    const node::RgbdKeyframerStats& s = k.stats();
    out.stats.frames += s.frames;
    out.stats.keyframes += s.keyframes;
    out.stats.too_fast += s.too_fast;
    out.stats.fast_turn += s.fast_turn;
    out.stats.unbracketed += s.unbracketed;
    out.views[std::to_string(r)] = rows;
  }
  return out;
}

}  // namespace

int ReplayKeyframer(const std::string& traj_dir, const std::string& scenario_path,
                    const std::string& out_prefix) {
  Result<sim::Scenario> scenario = sim_dds::LoadScenarioFile(scenario_path);
  if (!scenario.ok()) {
    std::fprintf(stderr, "map3d_bench: %s\n", scenario.status().ToString().c_str());
    return 2;
  }
  if (!scenario->rgbd.enabled || !(scenario->rgbd.rate_hz > 0.0)) {
    std::fprintf(stderr, "map3d_bench: %s: RGB-D is off in this scenario\n", scenario_path.c_str());
    return 2;
  }
  std::vector<std::pair<Track, Track>> robots;
  for (int r = 0;; ++r) {
    const std::string base = traj_dir + "/robot_" + std::to_string(r);
    if (!std::filesystem::exists(base + "_estimated.txt")) break;
    Result<Track> e = ReadTruth(base + "_estimated.txt");
    Result<Track> t = ReadTruth(base + "_truth.txt");
    if (!e.ok() || !t.ok()) {
      std::fprintf(stderr, "map3d_bench: %s\n",
                   (e.ok() ? t.status() : e.status()).ToString().c_str());
      return 2;
    }
    robots.emplace_back(std::move(*e), std::move(*t));
  }
  if (robots.empty()) {
    std::fprintf(stderr, "map3d_bench: %s: no robot_0_estimated.txt\n", traj_dir.c_str());
    return 2;
  }
  node::RgbdKeyframerOptions with;  // The node's defaults.
  node::RgbdKeyframerOptions without = with;
  without.fast_turn_rotation = 0.0;
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [name, options] :
       {std::pair{"without_fast_turns", without}, std::pair{"with_fast_turns", with}}) {
    const RuleResult r = Replay(robots, scenario->rgbd.rate_hz, options);
    const std::string views = out_prefix + "_" + name + "_views.json";
    if (Status s = io::WriteFileAtomically(views, nlohmann::json({{"robots", r.views}}).dump());
        !s.ok()) {
      std::fprintf(stderr, "map3d_bench: %s\n", s.ToString().c_str());
      return 2;
    }
    out[name] = {{"frames", r.stats.frames},           {"keyframes", r.stats.keyframes},
                 {"too_fast", r.stats.too_fast},       {"fast_turn", r.stats.fast_turn},
                 {"unbracketed", r.stats.unbracketed}, {"views", views}};
  }
  out["robots"] = robots.size();
  out["rate_hz"] = scenario->rgbd.rate_hz;
  std::printf("%s\n", out.dump(2).c_str());
  return 0;
}

}  // namespace cartomatic::bench
