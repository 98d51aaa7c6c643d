#include "tests/scoring/objects_scoring.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>
#include <utility>

#include "shared/core/pose2.h"
#include "shared/core/rgbd.h"

namespace cartomatic::scoring {

namespace {
constexpr double kRange = 4.3;  // The Kinect's usable range (m).
constexpr double kHalfFov = 0.5 * 57.0 * std::numbers::pi / 180.0;  // Horizontal.
constexpr double kMatchMargin = 0.15;  // Beyond the footprint radius (m).
constexpr double kMinBaseline = 0.5;   // Two places this far apart (m).
}  // namespace

Result<std::vector<std::vector<Eigen::Vector2d>>> ObjectViewpoints(
    const sim::World3D& world, const std::string& trajectories_dir, int robots) {
  const std::vector<sim::WorldObject>& truth = world.objects();
  std::vector<std::vector<Eigen::Vector2d>> seen_from(truth.size());
  const Eigen::Isometry3d camera = NominalCameraInRobot();
  for (int r = 0; r < robots; ++r) {
    const std::string path = trajectories_dir + "/robot_" + std::to_string(r) + "_truth.txt";
    std::ifstream in(path);
    if (!in) return NotFoundError("robot " + std::to_string(r) + "'s true trajectory " + path);
    std::string line;
    double next = 0.0;
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#') continue;
      std::istringstream fields(line);
      double t, x, y, theta;
      if (!(fields >> t >> x >> y >> theta) || t < next) continue;
      next = t + 1.0;
      const Eigen::Isometry3d cam = LiftPose2(Pose2(x, y, theta)) * camera;
      for (size_t i = 0; i < truth.size(); ++i) {
        const Eigen::Vector3d to(truth[i].position.x(), truth[i].position.y(),
                                 0.5 * truth[i].height());
        const Eigen::Vector3d ray = to - cam.translation();
        const double bearing =
            std::remainder(std::atan2(ray.y(), ray.x()) - theta, 2.0 * std::numbers::pi);
        if (ray.norm() > kRange || std::abs(bearing) > kHalfFov) continue;
        const sim::SurfaceHit hit = world.CastExact(cam.translation(), ray.normalized(), kRange);
        if (hit.kind == sim::SurfaceKind::kObject && hit.index == static_cast<int>(i)) {
          seen_from[i].emplace_back(x, y);
        }
      }
    }
  }
  return seen_from;
}

namespace {

// The nearest true object to `p`, for the line of a wrong entry.
std::string NearestTruth(const std::vector<sim::WorldObject>& truth, const Eigen::Vector2d& p) {
  const sim::WorldObject* best = nullptr;
  for (const sim::WorldObject& o : truth) {
    if (best == nullptr || (o.position - p).norm() < (best->position - p).norm()) best = &o;
  }
  if (best == nullptr) return "no true object";
  char line[200];
  std::snprintf(line, sizeof(line),
                "nearest true %s at (%.2f, %.2f), %.2f m away, %.2f x %.2f x %.2f m",
                best->class_name.c_str(), best->position.x(), best->position.y(),
                (best->position - p).norm(), best->size.x(), best->size.y(), best->size.z());
  return line;
}

}  // namespace

ObjectScore ScoreObjects(const nlohmann::json& doc, const std::vector<sim::WorldObject>& truth,
                         const std::vector<std::vector<Eigen::Vector2d>>& viewpoints,
                         bool verbose) {
  ObjectScore s;
  // Each confirmed entry's nearest true object within the match radius (-1: none).
  const auto match = [&truth](const nlohmann::json& o) {
    const Eigen::Vector2d p(o["position"][0].get<double>(), o["position"][1].get<double>());
    int best = -1;
    double best_d = 1e9;
    for (size_t i = 0; i < truth.size(); ++i) {
      const double d = (truth[i].position - p).norm();
      if (d < truth[i].footprint_radius() + kMatchMargin && d < best_d) {
        best = static_cast<int>(i);
        best_d = d;
      }
    }
    return std::make_pair(best, best_d);
  };
  // The entry that counts as the object is its nearest one, whatever the list's
  // order; the others on it are the doubles (first in the list on a tie).
  std::vector<int> nearest_entry(truth.size(), -1);
  std::vector<double> nearest_d(truth.size(), 1e9);
  for (size_t k = 0; k < doc["objects"].size(); ++k) {
    const nlohmann::json& o = doc["objects"][k];
    if (!o.value("confirmed", true)) continue;
    const auto [best, best_d] = match(o);
    if (best >= 0 && best_d < nearest_d[static_cast<size_t>(best)]) {
      nearest_entry[static_cast<size_t>(best)] = static_cast<int>(k);
      nearest_d[static_cast<size_t>(best)] = best_d;
    }
  }
  for (size_t k = 0; k < doc["objects"].size(); ++k) {
    const nlohmann::json& o = doc["objects"][k];
    const Eigen::Vector2d p(o["position"][0].get<double>(), o["position"][1].get<double>());
    const auto [best, best_d] = match(o);
    if (!o.value("confirmed", true)) {
      ++s.tentative;
      if (best >= 0) ++s.tentative_real;
      continue;
    }
    if (best < 0) {
      ++s.spurious;
      std::printf("  spurious (%s): %s\n", NearestTruth(truth, p).c_str(), o.dump().c_str());
    } else if (nearest_entry[static_cast<size_t>(best)] != static_cast<int>(k)) {
      ++s.twice;
      std::printf("  counted twice (%s): %s\n", NearestTruth(truth, p).c_str(), o.dump().c_str());
    } else {
      ++s.real;
      s.error_sum += best_d;
      s.error_max = std::max(s.error_max, best_d);
      const sim::WorldObject& t = truth[static_cast<size_t>(best)];
      if (o["class"] == t.class_name) ++s.class_right;
      if (verbose) {
        const Eigen::Vector2d e = p - t.position;
        std::printf(
            "  real: %s (true %s at (%.2f, %.2f), %.2f x %.2f x %.2f m): error %.3f m (%+.3f, "
            "%+.3f); footprint %.2f x %.2f, height %.2f; %d views, %zu robots\n",
            o["class"].get<std::string>().c_str(), t.class_name.c_str(), t.position.x(),
            t.position.y(), t.size.x(), t.size.y(), t.size.z(), best_d, e.x(), e.y(),
            2.0 * o["footprint"]["half"][0].get<double>(),
            2.0 * o["footprint"]["half"][1].get<double>(), o.value("height_m", 0.0),
            o.value("views", 0), o["robots"].size());
      }
    }
  }
  for (size_t i = 0; i < truth.size() && i < viewpoints.size(); ++i) {
    double baseline = 0.0;
    for (const Eigen::Vector2d& a : viewpoints[i]) {
      for (const Eigen::Vector2d& b : viewpoints[i]) baseline = std::max(baseline, (a - b).norm());
    }
    if (baseline < kMinBaseline) continue;
    ++s.in_view;
    if (nearest_entry[i] >= 0) {
      ++s.found;
    } else if (verbose) {
      std::printf("  missed: %s at (%.2f, %.2f), %.2f x %.2f x %.2f m, in view from %zu places\n",
                  truth[i].class_name.c_str(), truth[i].position.x(), truth[i].position.y(),
                  truth[i].size.x(), truth[i].size.y(), truth[i].size.z(), viewpoints[i].size());
    }
  }
  return s;
}

}  // namespace cartomatic::scoring
