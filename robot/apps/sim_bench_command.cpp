// `cartomatic sim-bench --map MAP.yaml [--seconds S] [--seed N] [--json]`:
// ray-cast throughput of the simulated Hokuyo UTM-30LX (full 1081-beam scans
// per second on one core), accelerated caster against the plain exact
// traversal, on the same random free poses, and whether they agree.
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <vector>

#include "robot/apps/commands.h"
#include "robot/apps/map_loading.h"
#include "robot/sim/sensors.h"
#include "robot/sim/world.h"

namespace cartomatic::apps {
namespace {

struct BenchResult {
  int64_t scans = 0;
  double seconds = 0.0;
  double ScansPerSecond() const { return seconds > 0 ? scans / seconds : 0.0; }
};

// Casts scans from the poses, round robin, for at least `budget` seconds.
template <typename CastFn>
BenchResult TimeScans(const std::vector<Pose2>& poses, const sim::LidarOptions& lidar,
                      double budget, CastFn&& cast) {
  using Clock = std::chrono::steady_clock;
  BenchResult r;
  const auto start = Clock::now();
  std::vector<float> ranges(lidar.num_beams);
  float sink = 0.0f;
  do {
    for (int k = 0; k < 64; ++k, ++r.scans) {
      const Pose2& p = poses[r.scans % poses.size()];
      for (int b = 0; b < lidar.num_beams; ++b) {
        ranges[b] = static_cast<float>(cast(p.translation(),
                                            p.theta() + lidar.angle_min + b * lidar.angle_increment,
                                            lidar.range_max));
      }
      sink += ranges[r.scans % lidar.num_beams];
    }
    r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  } while (r.seconds < budget);
  if (sink < 0) std::printf("%f", sink);  // Keeps the work observable.
  return r;
}

}  // namespace

void AddSimBenchCommand(CLI::App& app, CommandRunner& runner) {
  struct Flags {
    std::string map;
    double seconds = 2.0;
    uint64_t seed = 1;
    int poses = 2000;
    bool json = false;
  };
  auto flags = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("sim-bench", "Ray-cast scans per second of the LIDAR model");
  cmd->add_option("--map", flags->map, "ROS map YAML file")->required();
  cmd->add_option("--seconds", flags->seconds, "Time budget per method (s)")->capture_default_str();
  cmd->add_option("--seed", flags->seed, "Seed of the random poses")->capture_default_str();
  cmd->add_option("--poses", flags->poses, "Number of random free poses")->capture_default_str();
  cmd->add_flag("--json", flags->json, "Print JSON");
  cmd->callback([flags, &runner] {
    runner.Set([flags]() -> int {
      Result<Grid2D<uint8_t>> grid = LoadOccupancy(flags->map);
      if (!grid.ok()) return ReportError(grid.status());
      const sim::World world(std::move(grid).value());
      const RayCaster& caster = world.ray_caster();
      const sim::LidarOptions lidar;

      // Random poses with the robot's footprint clear of walls.
      std::mt19937_64 rng(flags->seed);
      const MapLimits& l = world.limits();
      std::uniform_real_distribution<double> ux(l.origin().x(), l.max().x());
      std::uniform_real_distribution<double> uy(l.origin().y(), l.max().y());
      std::uniform_real_distribution<double> ua(-M_PI, M_PI);
      std::vector<Pose2> poses;
      for (int tries = 0; poses.size() < static_cast<size_t>(flags->poses) && tries < 10'000'000;
           ++tries) {
        const Eigen::Vector2d p(ux(rng), uy(rng));
        if (world.Clearance(p) >= 0.2) poses.emplace_back(p, ua(rng));
      }
      if (poses.empty()) {
        return ReportError(FailedPreconditionError(flags->map + ": no free pose found"));
      }

      // Agreement first: every beam of every pose, both methods.
      int64_t mismatches = 0, beams = 0;
      for (const Pose2& p : poses) {
        for (int b = 0; b < lidar.num_beams; ++b, ++beams) {
          const double a = p.theta() + lidar.angle_min + b * lidar.angle_increment;
          const RayHit fast = caster.Cast(p.translation(), a, lidar.range_max);
          const RayHit exact = caster.CastExact(p.translation(), a, lidar.range_max);
          if (std::abs(fast.range - exact.range) > 1e-9 || fast.hit != exact.hit) ++mismatches;
        }
      }
      const BenchResult fast = TimeScans(
          poses, lidar, flags->seconds,
          [&](const Eigen::Vector2d& o, double a, double m) { return caster.Cast(o, a, m).range; });
      const BenchResult plain = TimeScans(poses, lidar, flags->seconds,
                                          [&](const Eigen::Vector2d& o, double a, double m) {
                                            return caster.CastExact(o, a, m).range;
                                          });
      if (flags->json) {
        nlohmann::json j = {
            {"map", flags->map},
            {"beams_per_scan", lidar.num_beams},
            {"range_max_m", lidar.range_max},
            {"poses", poses.size()},
            {"accelerated_scans_per_s", fast.ScansPerSecond()},
            {"exact_scans_per_s", plain.ScansPerSecond()},
            {"speedup", fast.ScansPerSecond() / plain.ScansPerSecond()},
            {"beams_compared", beams},
            {"mismatched_beams", mismatches},
        };
        std::printf("%s\n", j.dump(2).c_str());
      } else {
        std::printf("map                 %s\n", flags->map.c_str());
        std::printf("scan                %d beams, %.0f m max range\n", lidar.num_beams,
                    lidar.range_max);
        std::printf("accelerated         %.0f scans/s\n", fast.ScansPerSecond());
        std::printf("plain exact         %.0f scans/s\n", plain.ScansPerSecond());
        std::printf("agreement           %lld of %lld beams differ\n",
                    static_cast<long long>(mismatches), static_cast<long long>(beams));
      }
      return mismatches == 0 ? 0 : 1;
    });
  });
}

}  // namespace cartomatic::apps
