// How well each robot's Slam-O-matic holds during a fleet mission (issue 3's
// open bug: in about half of the 3-robot runs one robot lost track). Runs the
// robots in one process against the simulator (robot/node/testing), several
// simulator seeds, and prints every robot's trajectory error against the
// simulator's truth. With --min-coverage / --max-rmse it also fails (exit 1)
// when a run's coverage or a robot's RMSE is past the threshold (the CTest
// smoke run; the run is in lockstep, so the figures repeat exactly).
//
//   fleet_slam_bench [--runs N] [--seconds S] [--robots R] [--first-seed K]
//                    [--prediction wheels|none] [--hold-weak-axis on|off]
//                    [--min-coverage C] [--max-rmse M] [--config FILE]
//
// --config reads robot options (minirex-node --config's JSON) over the
// defaults; CARTOMATIC_TRACE=1 prints each robot's mode, localisation and
// distance every simulated second.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "robot/node/robot_node_options_json.h"
#include "robot/node/testing/in_process_fleet.h"

namespace cartomatic::node {
namespace {

// The building of tests/mission_test.cpp's scenario: 6 rooms along an 18 m corridor.
sim::Building MissionTestBuilding() {
  sim::BuildingOptions b;
  b.seed = 3;
  b.rooms = 6;
  b.length = 18.0;
  b.resolution = 0.05;
  b.wall_cells = 3;
  return sim::GenerateBuilding(b);
}

int Main(int argc, char** argv) {
  int runs = 6, robots = 3, first_seed = 1;
  RobotNodeOptions options;
  double seconds = 240.0;
  double min_coverage = 0.0;  // Of every run; 0 = not checked.
  double max_rmse = 0.0;      // Of every robot in every run (m); 0 = not checked.
  for (int i = 1; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (i + 1 == argc) {
      std::fprintf(stderr, "fleet_slam_bench: %s needs a value\n", argv[i]);
      return 2;
    }
    if (flag == "--runs") {
      runs = std::atoi(argv[i + 1]);
    } else if (flag == "--seconds") {
      seconds = std::atof(argv[i + 1]);
    } else if (flag == "--robots") {
      robots = std::atoi(argv[i + 1]);
    } else if (flag == "--prediction") {
      options.prediction = argv[i + 1];
    } else if (flag == "--hold-weak-axis") {
      options.slam.hold_weak_axis = std::string(argv[i + 1]) == "on";
    } else if (flag == "--first-seed") {
      first_seed = std::atoi(argv[i + 1]);
    } else if (flag == "--min-coverage") {
      min_coverage = std::atof(argv[i + 1]);
    } else if (flag == "--max-rmse") {
      max_rmse = std::atof(argv[i + 1]);
    } else if (flag == "--config") {
      std::ifstream in(argv[i + 1]);
      const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
      if (!in || j.is_discarded()) {
        std::fprintf(stderr, "fleet_slam_bench: cannot read JSON from %s\n", argv[i + 1]);
        return 2;
      }
      const Result<RobotNodeOptions> parsed = ParseRobotNodeOptions(j, options);
      if (!parsed.ok()) {
        std::fprintf(stderr, "fleet_slam_bench: %s: %s\n", argv[i + 1],
                     parsed.status().message().c_str());
        return 2;
      }
      options = *parsed;
    } else {
      std::fprintf(stderr, "fleet_slam_bench: unknown flag %s\n", argv[i]);
      return 2;
    }
  }
  if (const Status valid = ValidateRobotNodeOptions(options); !valid.ok()) {
    std::fprintf(stderr, "fleet_slam_bench: %s\n", valid.message().c_str());
    return 2;
  }
  int lost_runs = 0;
  double worst = 0.0;
  std::vector<std::string> failures;  // Figures past the --min-coverage / --max-rmse thresholds.
  char line[160];
  for (int run = 0; run < runs; ++run) {
    const uint64_t seed = static_cast<uint64_t>(first_seed + run);
    testing::InProcessFleet fleet(MissionTestBuilding(), robots, options, seed);
    fleet.Command(MissionCommand::Of(MissionCommandKind::kStart));
    const int max_steps = static_cast<int>(seconds * 20);
    const bool trace = std::getenv("CARTOMATIC_TRACE") != nullptr;
    std::vector<double> reported(fleet.size(), 0.1);
    while (fleet.steps() < max_steps && !fleet.AllFinal()) {
      fleet.Step();
      if (trace && fleet.steps() % 20 == 0) {
        std::printf("  t=%.0f coverage %.3f:", fleet.steps() * 0.05, fleet.Coverage());
        for (int r = 0; r < fleet.size(); ++r) {
          const RobotStatus s = fleet.node(r).status();
          const NodeDiagnostics d = fleet.node(r).diagnostics();
          std::printf(" r%d (%.2f %.2f) %s/%s %.1f m, %d losses, %s, goals %d/%d, plans %d, %s;", r,
                      fleet.sim().TruePose(r).x(), fleet.sim().TruePose(r).y(),
                      std::string(RobotModeName(fleet.node(r).mode())).c_str(),
                      std::string(LocalisationStateName(s.localisation)).c_str(),
                      fleet.sim().DistanceTravelled(r), d.losses,
                      std::string(control::FollowerStateName(d.follower)).c_str(), d.goals_reached,
                      d.goals_failed, d.plans, s.detail.c_str());
        }
        std::printf("\n");
      }
      for (int r = 0; trace && r < fleet.size(); ++r) {
        const Pose2 truth = fleet.sim().TruePose(r);
        const RobotStatus s = fleet.node(r).status();
        const double err = (s.pose.translation() - truth.translation()).norm();
        if (err < reported[r]) continue;
        reported[r] *= 1.5;
        const slam::SlamUpdate& u = fleet.node(r).last_slam_update();
        std::printf("    pred (%.2f %.2f %.1f°) score %.4f slope %.3f%s%s; peers", u.predicted.x(),
                    u.predicted.y(), RadToDeg(u.predicted.theta()), u.match.score,
                    u.match.translation_slope, u.match.low_confidence ? " LOW" : "",
                    u.inserted ? " inserted" : "");
        for (int q = 0; q < fleet.size(); ++q) {
          if (q != r)
            std::printf(" (%.2f %.2f)", fleet.sim().TruePose(q).x(), fleet.sim().TruePose(q).y());
        }
        std::printf("\n");
        std::printf(
            "  t=%.2f r%d err %.3f est (%.2f %.2f %.1f°) true (%.2f %.2f %.1f°) v %.2f w %.2f %s\n",
            fleet.steps() * 0.05, r, err, s.pose.x(), s.pose.y(), RadToDeg(s.pose.theta()),
            truth.x(), truth.y(), RadToDeg(truth.theta()), s.linear_velocity, s.angular_velocity,
            std::string(control::FollowerStateName(fleet.node(r).diagnostics().follower)).c_str());
      }
    }
    std::printf("seed %2llu: %6.1f s simulated, coverage %.3f |",
                static_cast<unsigned long long>(seed), fleet.steps() * 0.05, fleet.Coverage());
    if (min_coverage > 0.0 && fleet.Coverage() < min_coverage) {
      std::snprintf(line, sizeof(line), "seed %llu: coverage %.3f < --min-coverage %.3f",
                    static_cast<unsigned long long>(seed), fleet.Coverage(), min_coverage);
      failures.push_back(line);
    }
    bool lost = false;
    for (int r = 0; r < fleet.size(); ++r) {
      const testing::TrackingError& e = fleet.error(r);
      std::printf(" r%d rmse %.3f max %.3f |", r, e.Rmse(), e.max);
      lost |= e.Rmse() > 0.3;
      worst = std::max(worst, e.Rmse());
      if (max_rmse > 0.0 && !(e.Rmse() <= max_rmse)) {
        std::snprintf(line, sizeof(line), "seed %llu: robot %d RMSE %.3f m > --max-rmse %.3f m",
                      static_cast<unsigned long long>(seed), r, e.Rmse(), max_rmse);
        failures.push_back(line);
      }
    }
    std::printf("%s\n", lost ? " LOST" : "");
    std::fflush(stdout);
    lost_runs += lost;
  }
  std::printf("runs %d, runs with a robot above 0.3 m RMSE: %d, worst RMSE %.3f m\n", runs,
              lost_runs, worst);
  for (const std::string& f : failures)
    std::fprintf(stderr, "fleet_slam_bench: FAILED: %s\n", f.c_str());
  return failures.empty() ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic::node

int main(int argc, char** argv) { return cartomatic::node::Main(argc, argv); }
