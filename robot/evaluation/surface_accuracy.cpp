#include "robot/evaluation/surface_accuracy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace cartomatic::evaluation {
namespace {

// 21 bits per axis: +-1048 km at 1 mm cells, far beyond any building.
uint64_t CellKey(int64_t x, int64_t y, int64_t z) {
  auto part = [](int64_t v) { return static_cast<uint64_t>(v + (int64_t{1} << 20)) & 0x1fffff; };
  return part(x) | (part(y) << 21) | (part(z) << 42);
}

int64_t CellOf(double v, double size) { return static_cast<int64_t>(std::floor(v / size)); }

}  // namespace

Status SurfaceAccuracyOptions::Validate() const {
  if (!(within > 0.0) || !(cap >= within) || !std::isfinite(cap)) {
    return InvalidArgumentError("surface accuracy: want 0 < within <= cap, got within " +
                                std::to_string(within) + " m, cap " + std::to_string(cap) + " m");
  }
  return Status::Ok();
}

Result<SurfaceAccuracy> EvaluateSurfaceAccuracy(std::span<const Eigen::Vector3f> points,
                                                const SurfaceDistance& distance,
                                                const SurfaceAccuracyOptions& options) {
  CARTO_RETURN_IF_ERROR(options.Validate());
  if (points.empty()) return InvalidArgumentError("surface accuracy: the map has no points");
  std::vector<double> d;
  d.reserve(points.size());
  size_t within = 0;
  double sum = 0.0;
  for (const Eigen::Vector3f& p : points) {
    const double raw = distance(p.cast<double>(), options.cap);
    const double v = std::isfinite(raw) ? std::min(std::abs(raw), options.cap) : options.cap;
    d.push_back(v);
    sum += v;
    within += v <= options.within;
  }
  std::sort(d.begin(), d.end());
  SurfaceAccuracy a;
  a.points = d.size();
  a.mean = sum / static_cast<double>(d.size());
  a.median = d[d.size() / 2];
  a.p95 = d[std::min(d.size() - 1, d.size() * 95 / 100)];
  a.max = d.back();
  a.fraction_within = static_cast<double>(within) / static_cast<double>(d.size());
  return a;
}

Result<double> CoveredFraction(std::span<const Eigen::Vector3d> samples,
                               std::span<const Eigen::Vector3f> points, double radius) {
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    return InvalidArgumentError("covered fraction: radius " + std::to_string(radius) +
                                " m, want > 0");
  }
  if (samples.empty()) return InvalidArgumentError("covered fraction: no surface samples");
  // Cells of the radius's size: a point within the radius is in the 27 around.
  std::unordered_map<uint64_t, std::vector<Eigen::Vector3d>> grid;
  for (const Eigen::Vector3f& p : points) {
    const Eigen::Vector3d q = p.cast<double>();
    grid[CellKey(CellOf(q.x(), radius), CellOf(q.y(), radius), CellOf(q.z(), radius))].push_back(q);
  }
  size_t covered = 0;
  for (const Eigen::Vector3d& s : samples) {
    const int64_t cx = CellOf(s.x(), radius), cy = CellOf(s.y(), radius),
                  cz = CellOf(s.z(), radius);
    bool hit = false;
    for (int64_t dz = -1; dz <= 1 && !hit; ++dz) {
      for (int64_t dy = -1; dy <= 1 && !hit; ++dy) {
        for (int64_t dx = -1; dx <= 1 && !hit; ++dx) {
          const auto it = grid.find(CellKey(cx + dx, cy + dy, cz + dz));
          if (it == grid.end()) continue;
          for (const Eigen::Vector3d& q : it->second) {
            if ((q - s).norm() <= radius) {
              hit = true;
              break;
            }
          }
        }
      }
    }
    covered += hit;
  }
  return static_cast<double>(covered) / static_cast<double>(samples.size());
}

}  // namespace cartomatic::evaluation
