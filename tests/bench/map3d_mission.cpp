// The wall area "passed within sensor range" (issue 14 §4's coverage target)
// from a mission's trajectories: a 5 cm sample on a (non-glass) wall face
// below 2 m counts when, from some 1 Hz trajectory pose, it lies on the
// face's free side, within the depth range [0.5, 4.0] m of the nominal
// camera, inside its field of view (57° x 43°) and unoccluded (World3D::
// CastExact from the camera reaches it within 5 cm). Covered: a map point
// within 5 cm (evaluation::CoveredFraction).
#include "tests/bench/map3d_mission.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "robot/evaluation/surface_accuracy.h"
#include "robot/sim_dds/scenario_loading.h"
#include "shared/core/rgbd.h"
#include "shared/io/file_util.h"
#include "shared/io/ply_writer.h"

namespace cartomatic::bench {
namespace {

constexpr double kMinDepth = 0.5, kMaxDepth = 4.0, kBelow = 2.0, kStep = 0.05;

struct Sample {
  Eigen::Vector3d p;
  Eigen::Vector2d normal;
};

std::vector<Sample> WallSamples(const sim::World3D& world) {
  std::vector<Sample> s;
  for (const sim::WallFace& f : world.faces()) {
    if (world.materials()[f.material].glass) continue;  // The Kinect sees through glass.
    const double len = f.length();
    const Eigen::Vector2d dir = (f.b - f.a) / len;
    for (double a = kStep / 2; a < len; a += kStep) {
      for (double z = kStep / 2; z < std::min(kBelow, f.height); z += kStep) {
        const Eigen::Vector2d p = f.a + a * dir + 0.002 * f.normal;  // Just off the face.
        s.push_back({Eigen::Vector3d(p.x(), p.y(), z), f.normal});
      }
    }
  }
  return s;
}

}  // namespace

int EvaluateMissionPly(const std::string& ply, const std::string& scenario_path,
                       const std::string& trajectories_path, bool check) {
  Result<std::vector<io::ColoredPoint>> cloud = io::ReadPly(ply);
  if (!cloud.ok()) {
    std::fprintf(stderr, "map3d_bench: %s\n", cloud.status().ToString().c_str());
    return 2;
  }
  Result<sim::Scenario> scenario = sim_dds::LoadScenarioFile(scenario_path);
  if (!scenario.ok()) {
    std::fprintf(stderr, "map3d_bench: %s\n", scenario.status().ToString().c_str());
    return 2;
  }
  Result<sim_dds::LoadedScenario> loaded = sim_dds::LoadScenarioWorld(*scenario);
  if (!loaded.ok() || loaded->world3d == nullptr) {
    std::fprintf(stderr, "map3d_bench: %s: no 3D world (%s)\n", scenario_path.c_str(),
                 loaded.ok() ? "none" : loaded.status().ToString().c_str());
    return 2;
  }
  Result<std::string> text = io::ReadFileToString(trajectories_path);
  const nlohmann::json traj =
      text.ok() ? nlohmann::json::parse(*text, nullptr, false) : nlohmann::json();
  if (!traj.is_object() || !traj.contains("robots") || !traj["robots"].is_object()) {
    std::fprintf(stderr, "map3d_bench: %s: not a trajectories.json ({\"robots\": {...}})\n",
                 trajectories_path.c_str());
    return 2;
  }
  const sim::World3D& world = *loaded->world3d;
  std::vector<Eigen::Vector3f> points;
  for (const io::ColoredPoint& p : *cloud) points.emplace_back(p.x, p.y, p.z);
  Result<evaluation::SurfaceAccuracy> a = evaluation::EvaluateSurfaceAccuracy(
      points,
      [&world](const Eigen::Vector3d& p, double cap) { return world.DistanceToSurface(p, cap); });
  if (!a.ok()) {
    std::fprintf(stderr, "map3d_bench: %s\n", a.status().ToString().c_str());
    return 2;
  }
  // Camera poses along the trajectories, hashed on a 4 m grid.
  const Eigen::Isometry3d mount = NominalCameraInRobot();
  std::vector<Eigen::Isometry3d> cams;
  for (const auto& [robot, rows] : traj["robots"].items()) {
    for (const auto& r : rows) {
      cams.push_back(LiftPose2(Pose2(r[1].get<double>(), r[2].get<double>(), r[3].get<double>())) *
                     mount);
    }
  }
  auto cell = [](double v) { return static_cast<int64_t>(std::floor(v / kMaxDepth)); };
  auto key = [](int64_t x, int64_t y) { return (x + (1 << 20)) << 21 | (y + (1 << 20)); };
  std::unordered_map<int64_t, std::vector<size_t>> grid;
  for (size_t i = 0; i < cams.size(); ++i) {
    grid[key(cell(cams[i].translation().x()), cell(cams[i].translation().y()))].push_back(i);
  }
  const double half_h = 28.5 * std::numbers::pi / 180, half_v = 21.5 * std::numbers::pi / 180;
  const std::vector<Sample> samples = WallSamples(world);
  std::vector<Eigen::Vector3d> passed;
  for (const Sample& s : samples) {
    const int64_t cx = cell(s.p.x()), cy = cell(s.p.y());
    bool seen = false;
    for (int64_t dx = -1; dx <= 1 && !seen; ++dx) {
      for (int64_t dy = -1; dy <= 1 && !seen; ++dy) {
        const auto it = grid.find(key(cx + dx, cy + dy));
        if (it == grid.end()) continue;
        for (size_t i : it->second) {
          const Eigen::Vector3d o = cams[i].translation();
          const Eigen::Vector3d d = s.p - o;
          if (d.head<2>().dot(s.normal) >= 0.0) continue;  // Behind the face.
          const Eigen::Vector3d q = cams[i].inverse() * s.p;
          if (q.z() < kMinDepth || q.z() > kMaxDepth) continue;
          if (std::abs(std::atan2(q.x(), q.z())) > half_h ||
              std::abs(std::atan2(q.y(), q.z())) > half_v) {
            continue;
          }
          const double dist = d.norm();
          const sim::SurfaceHit hit = world.CastExact(o, d / dist, dist + 0.1);
          if (hit.kind == sim::SurfaceKind::kNone || hit.t < dist - 0.05) continue;
          seen = true;
          break;
        }
      }
    }
    if (seen) passed.push_back(s.p);
  }
  Result<double> covered =
      passed.empty() ? Result<double>(0.0) : evaluation::CoveredFraction(passed, points, 0.05);
  const double coverage = covered.ok() ? *covered : 0.0;
  // Coverage within wider radii: a sample covered within 10-20 cm but not 5 cm
  // is (mostly) pose error; one not even within 20 cm was in no keyframe.
  nlohmann::json wider = nlohmann::json::object();
  for (const double r : {0.10, 0.20}) {
    Result<double> c =
        passed.empty() ? Result<double>(0.0) : evaluation::CoveredFraction(passed, points, r);
    wider[r == 0.10 ? "10cm" : "20cm"] = c.ok() ? *c : 0.0;
  }
  const nlohmann::json out = {{"points", a->points},
                              {"mean_m", a->mean},
                              {"median_m", a->median},
                              {"p95_m", a->p95},
                              {"within_5cm", a->fraction_within},
                              {"wall_samples_below_2m", samples.size()},
                              {"wall_samples_passed", passed.size()},
                              {"passed_area_m2", passed.size() * kStep * kStep},
                              {"coverage_of_passed", coverage},
                              {"coverage_of_passed_within", wider},
                              {"trajectory_poses", cams.size()}};
  std::printf("%s\n", out.dump(2).c_str());
  if (!check) return 0;
  const bool ok = a->mean <= 0.02 && a->p95 <= 0.05 && coverage >= 0.90;
  std::printf("check: mean %.4f m (<= 0.02), p95 %.4f m (<= 0.05), coverage %.3f (>= 0.90): %s\n",
              a->mean, a->p95, coverage, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}

}  // namespace cartomatic::bench
