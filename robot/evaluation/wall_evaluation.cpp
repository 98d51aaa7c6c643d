#include "robot/evaluation/wall_evaluation.h"

#include <algorithm>
#include <cmath>

#include "shared/core/map_tiles.h"

namespace cartomatic::evaluation {
namespace {

// Distance from p to segment [a, b] and to its line.
struct Reach {
  double segment = 0.0;
  double line = 0.0;
};

Reach DistanceTo(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  Reach r;
  r.segment = (p - (a + t * d)).norm();
  r.line =
      len2 > 0 ? std::abs((p - a).x() * d.y() - (p - a).y() * d.x()) / std::sqrt(len2) : r.segment;
  return r;
}

bool Observed(const Grid2D<uint8_t>& map, const Eigen::Vector2d& p, int free_percent) {
  const CellIndex c = map.limits().WorldToCell(p);
  const uint8_t v = map.ValueOr(c, kUnknownCell);
  return v != kUnknownCell && v <= free_percent;
}

}  // namespace

WallScore ScoreWalls(std::span<const mapping::Wall> walls, std::span<const TrueWall> truth,
                     const Grid2D<uint8_t>& map, const WallScoreOptions& o) {
  WallScore score;
  const double cos_max = std::cos(o.max_angle);
  const double probe = 1.5 * map.limits().resolution();
  // Recall over the observed true faces.
  for (const TrueWall& f : truth) {
    const double len = (f.b - f.a).norm();
    if (len < o.min_face_length) continue;
    const int n = std::max(1, static_cast<int>(len / o.step));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = f.a + (k + 0.5) / n * (f.b - f.a);
      if (!Observed(map, p + probe * f.normal, o.free_percent)) continue;
      const double piece = len / n;
      score.true_length += piece;
      score.true_length_by_type[f.type] += piece;
      for (const mapping::Wall& w : walls) {
        if (w.normal.dot(f.normal) < cos_max) continue;
        if (DistanceTo(p, w.a, w.b).segment <= o.max_offset) {
          score.found_length += piece;
          break;
        }
      }
    }
  }
  // Precision, offset and type over the extracted walls.
  double offset_sum = 0.0;
  int offset_n = 0;
  for (const mapping::Wall& w : walls) {
    const double len = w.length();
    score.extracted_length += len;
    const int n = std::max(1, static_cast<int>(len / o.step));
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector2d p = w.a + (k + 0.5) / n * (w.b - w.a);
      const TrueWall* best = nullptr;
      Reach best_reach{1e300, 1e300};
      for (const TrueWall& f : truth) {
        if (w.normal.dot(f.normal) < cos_max) continue;
        const Reach r = DistanceTo(p, f.a, f.b);
        if (r.segment <= o.max_offset && r.segment < best_reach.segment) {
          best = &f;
          best_reach = r;
        }
      }
      if (best == nullptr) continue;
      const double piece = len / n;
      score.on_true_length += piece;
      score.on_true_length_by_type[best->type] += piece;
      offset_sum += best_reach.line;
      ++offset_n;
      if (w.type == best->type) {
        score.typed_correct_length += piece;
        score.correct_length_by_type[best->type] += piece;
      }
    }
  }
  score.mean_offset = offset_n > 0 ? offset_sum / offset_n : 0.0;
  return score;
}

}  // namespace cartomatic::evaluation
