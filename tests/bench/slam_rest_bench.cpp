// Slam-O-matic's front end (paper §II) at rest and through the Kinect
// calibration spin, in isolation (issue 14, branch rgbd11): one robot at each
// of a building's mission start poses, the simulated UTM-30LX (noise on, the
// simulator's own ray caster), the front end started at the exact start pose
// as the node starts it. Reports the pose error (estimate - truth) after
// `--scans` scans at rest, and after a spin in place like the node's
// calibration phase (docs/node.md: 12 steps of 30° at 0.6 rad/s, a pause
// after each; 13 steps here, 390°, as the missions turn ≈ 400°) and a rest.
//
//   slam_rest_bench [--map maps/X.yaml] [--starts x,y,th;x,y,th;...]
//                   [--scans N] [--seeds 1,2] [--prediction truth|none]
//                   [--config FILE] [--max-heading DEG]
//
// Prediction "truth": the wheel prediction is the simulator's true pose (its
// increments only: the match decides the pose); "none": constant velocity.
// --max-heading: exit 1 when any |heading error| after the spin exceeds it.
// SLAM_REST_TRACE=1 in the environment prints the error after each turn;
// SLAM_REST_CW=1 spins clockwise.
// Sub-cell surfaces on by default (the robots' front end keeps them off:
// docs/slam.md); --config with {"sub_cell_points": false} measures the
// cell-centre cost.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "robot/sim/simulator.h"
#include "robot/slam/slam_o_matic.h"
#include "robot/slam/slam_options_json.h"
#include "shared/io/ros_map.h"
#include "tests/bench/bench_data.h"

namespace cartomatic {
namespace {

struct Error {
  double x = 0, y = 0, theta_deg = 0;
};

Error Diff(const Pose2& est, const Pose2& truth) {
  return {est.x() - truth.x(), est.y() - truth.y(),
          NormalizeAngle(est.theta() - truth.theta()) * 180.0 / std::numbers::pi};
}

struct Run {
  Error rest;  // After the scans at rest.
  Error spin;  // After the spin and its rest.
  double turned_deg = 0;
  int keyframes = 0;
};

Run RunOne(const Grid2D<uint8_t>& occupancy, const Pose2& start, uint64_t seed, int rest_scans,
           bool truth_prediction, const slam::SlamOptions& slam_options) {
  sim::SimulatorOptions so;
  so.seed = seed;
  sim::Simulator sim(sim::World(Grid2D<uint8_t>(occupancy)), so);
  const int robot = sim.AddRobot(start).value();
  slam::SlamOMatic slam(slam_options, start);
  const double half_sep = so.body.track_separation / 2;
  auto feed = [&] {
    for (const sim::SensorEvent& e : sim.TakeEvents(robot)) {
      const auto* scan = std::get_if<LaserScan>(&e.reading);
      if (!scan) continue;
      std::optional<Pose2> wheels;
      if (truth_prediction) wheels = sim.TruePose(robot);
      slam.AddScan(*scan, wheels);
    }
  };
  auto step = [&](double left, double right) {
    sim.SetTrackCommand(robot, left, right, sim.now());
    sim.Step(std::chrono::milliseconds(25));
    feed();
  };
  Run run;
  while (slam.scans() < rest_scans) step(0, 0);
  run.rest = Diff(slam.pose(), sim.TruePose(robot));
  // The spin: 13 steps of 30° at 0.6 rad/s, 0.5 s pause after each.
  const double rate = std::getenv("SLAM_REST_CW") ? -0.6 : 0.6;
  double turned = 0.0;
  double last = sim.TruePose(robot).theta();
  for (int k = 1; k <= 13; ++k) {
    const double target = k * std::numbers::pi / 6;
    while (turned < target - 0.02) {
      step(-rate * half_sep, rate * half_sep);
      const double th = sim.TruePose(robot).theta();
      turned += std::abs(NormalizeAngle(th - last));
      last = th;
    }
    for (int s = 0; s < 20; ++s) {
      step(0, 0);
      const double th = sim.TruePose(robot).theta();
      turned += std::abs(NormalizeAngle(th - last));
      last = th;
    }
    if (std::getenv("SLAM_REST_TRACE")) {
      const Error e = Diff(slam.pose(), sim.TruePose(robot));
      std::printf("    step %2d: %+7.2f %+7.2f mm %+7.3f°  kf %d\n", k, 1e3 * e.x, 1e3 * e.y,
                  e.theta_deg, slam.keyframes());
    }
  }
  for (int s = 0; s < 40; ++s) step(0, 0);
  run.spin = Diff(slam.pose(), sim.TruePose(robot));
  run.turned_deg = turned * 180.0 / std::numbers::pi;
  run.keyframes = slam.keyframes();
  return run;
}

std::vector<double> Numbers(const std::string& s, char sep) {
  std::vector<double> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) out.push_back(std::atof(item.c_str()));
  return out;
}

int Main(int argc, char** argv) {
  std::string map_file = "maps/hospital_section.yaml";
  std::string starts_arg;
  std::vector<double> seeds = {1};
  int rest_scans = 40;
  bool truth_prediction = true;
  double max_heading = -1;
  // Sub-cell surfaces on (docs/slam.md "Sub-cell hit points"); --config
  // starts from it ({"sub_cell_points": false}: the cell-centre cost).
  slam::SlamOptions slam_options;
  slam_options.sub_cell_points = true;
  for (int k = 1; k < argc; ++k) {
    const std::string arg = argv[k];
    const bool has_value = k + 1 < argc;
    if (arg == "--map" && has_value) {
      map_file = argv[++k];
    } else if (arg == "--starts" && has_value) {
      starts_arg = argv[++k];
    } else if (arg == "--scans" && has_value) {
      rest_scans = std::atoi(argv[++k]);
    } else if (arg == "--seeds" && has_value) {
      seeds = Numbers(argv[++k], ',');
    } else if (arg == "--prediction" && has_value) {
      truth_prediction = std::string(argv[++k]) == "truth";
    } else if (arg == "--max-heading" && has_value) {
      max_heading = std::atof(argv[++k]);
    } else if (arg == "--config" && has_value) {
      std::ifstream in(argv[++k]);
      std::stringstream text;
      text << in.rdbuf();
      const nlohmann::json j = nlohmann::json::parse(text.str(), nullptr, false);
      if (j.is_discarded()) {
        std::fprintf(stderr, "%s: not JSON\n", argv[k]);
        return 1;
      }
      const Result<slam::SlamOptions> parsed = slam::ParseSlamOptions(j, slam_options);
      if (!parsed.ok()) {
        std::fprintf(stderr, "%s: %s\n", argv[k], parsed.status().ToString().c_str());
        return 1;
      }
      slam_options = *parsed;
    } else {
      std::fprintf(stderr,
                   "usage: %s [--map maps/X.yaml] [--starts x,y,th;...] [--scans N] "
                   "[--seeds 1,2] [--prediction truth|none] [--config FILE] "
                   "[--max-heading DEG]\n",
                   argv[0]);
      return 2;
    }
  }
  if (rest_scans < 2) {
    std::fprintf(stderr, "--scans must be at least 2 (got %d)\n", rest_scans);
    return 2;
  }
  const std::optional<std::string> yaml = bench::DataFile(map_file);
  if (!yaml) {
    std::fprintf(stderr, "%s not found under CARTOMATIC_DATA (default ../shared/data)\n",
                 map_file.c_str());
    return 77;
  }
  const Result<io::LoadedMap> map = io::LoadRosMap(*yaml);
  if (!map.ok()) {
    std::fprintf(stderr, "%s\n", map.status().ToString().c_str());
    return 1;
  }
  std::vector<Pose2> starts;
  if (starts_arg.empty()) {
    // The missions' five start poses (scenario.json "starts" of docs/benchmarks.md "rgbd8").
    const bool autolab = map_file.find("autolab") != std::string::npos;
    for (int r = 0; r < 5; ++r) {
      starts.push_back(autolab ? Pose2(10.9875, 7.8125 - 0.6 * r, 0.0)
                               : Pose2(2.86, 7.06 - 0.6 * r, 0.0));
    }
  } else {
    std::stringstream in(starts_arg);
    std::string item;
    while (std::getline(in, item, ';')) {
      const std::vector<double> v = Numbers(item, ',');
      if (v.size() != 3) {
        std::fprintf(stderr, "--starts: '%s' is not x,y,theta\n", item.c_str());
        return 2;
      }
      starts.emplace_back(v[0], v[1], v[2]);
    }
  }
  std::printf("%s, %d scans at rest, prediction %s, then a 390° spin\n", map_file.c_str(),
              rest_scans, truth_prediction ? "truth" : "none");
  std::printf("%6s %4s %9s %9s %10s | %9s %9s %10s %7s %5s\n", "start", "seed", "rest dx",
              "rest dy", "rest dth", "spin dx", "spin dy", "spin dth", "turned", "kf");
  double sum_rest = 0, sum_spin = 0, worst_spin = 0, sum_rest_xy = 0;
  int n = 0;
  for (size_t s = 0; s < starts.size(); ++s) {
    for (double seed : seeds) {
      const Run r = RunOne(map->occupancy, starts[s], static_cast<uint64_t>(seed), rest_scans,
                           truth_prediction, slam_options);
      std::printf("%6zu %4.0f %8.2fmm %8.2fmm %9.3f° | %8.2fmm %8.2fmm %9.3f° %6.0f° %5d\n", s,
                  seed, 1e3 * r.rest.x, 1e3 * r.rest.y, r.rest.theta_deg, 1e3 * r.spin.x,
                  1e3 * r.spin.y, r.spin.theta_deg, r.turned_deg, r.keyframes);
      std::fflush(stdout);
      sum_rest += std::abs(r.rest.theta_deg);
      sum_rest_xy += std::hypot(r.rest.x, r.rest.y);
      sum_spin += std::abs(r.spin.theta_deg);
      worst_spin = std::max(worst_spin, std::abs(r.spin.theta_deg));
      ++n;
    }
  }
  std::printf(
      "mean |heading error| at rest %.3f°, position %.2f mm; after the spin %.3f° (max %.3f°)\n",
      sum_rest / n, 1e3 * sum_rest_xy / n, sum_spin / n, worst_spin);
  if (max_heading >= 0 && worst_spin > max_heading) {
    std::fprintf(stderr, "slam_rest_bench: FAILED: heading error after the spin %.3f° > %.3f°\n",
                 worst_spin, max_heading);
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace cartomatic

int main(int argc, char** argv) { return cartomatic::Main(argc, argv); }
