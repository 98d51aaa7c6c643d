#include "shared/mapping/walls_colour.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace cartomatic::mapping {

Status WallColourOptions::Validate() const {
  const auto bad = [](const std::string& what) {
    return InvalidArgumentError("WallColourOptions: " + what);
  };
  if (!(face_band > 0.0)) return bad("face_band must be > 0");
  if (!(min_height < max_height)) return bad("min_height must be below max_height");
  if (!(bin > 0.0)) return bad("bin must be > 0");
  if (min_points < 1) return bad("min_points must be >= 1");
  if (!(min_coverage >= 0.0 && min_coverage <= 1.0)) return bad("min_coverage must be in [0, 1]");
  if (!(brick_min_chroma > 0.0)) return bad("brick_min_chroma must be > 0");
  if (!(ambiguous_remission >= 0.0)) return bad("ambiguous_remission must be >= 0");
  return Status::Ok();
}

WallColourSample SampleWallColour(const Wall& wall, std::span<const ColorVoxelPoint> points,
                                  const WallColourOptions& o) {
  WallColourSample out;
  const double len = wall.length();
  if (!(len > 0.0)) return out;
  const Eigen::Vector2d dir = (wall.b - wall.a) / len;
  const int bins = std::max(1, static_cast<int>(std::ceil(len / o.bin)));
  std::vector<char> hit(static_cast<size_t>(bins), 0);
  double luma = 0.0, warmth = 0.0;
  for (const ColorVoxelPoint& p : points) {
    const double z = p.position.z();
    if (z < o.min_height || z > o.max_height) continue;
    const Eigen::Vector2d q(p.position.x(), p.position.y());
    const double off = wall.normal.dot(q - wall.a);
    if (std::abs(off) > o.face_band) continue;
    const double along = dir.dot(q - wall.a);
    if (along < 0.0 || along > len) continue;
    ++out.points;
    hit[static_cast<size_t>(std::min(bins - 1, static_cast<int>(along / o.bin)))] = 1;
    luma += (0.299 * p.r + 0.587 * p.g + 0.114 * p.b) / 255.0;
    warmth += (static_cast<double>(p.r) - p.b) / 255.0;
  }
  if (out.points == 0) return out;
  out.coverage = static_cast<double>(std::count(hit.begin(), hit.end(), 1)) / bins;
  out.luma = luma / out.points;
  out.warmth = warmth / out.points;
  out.chroma = out.luma > 1e-3 ? out.warmth / out.luma : 0.0;
  if (out.points >= o.min_points && out.coverage >= o.min_coverage && out.luma > 0.02) {
    out.colour_type = out.chroma >= o.brick_min_chroma ? "brick" : "plaster";
  }
  return out;
}

Result<WallColourStats> ApplyWallColour(std::span<Wall> walls,
                                        std::span<const ColorVoxelPoint> points,
                                        const WallColourOptions& o) {
  CARTO_RETURN_IF_ERROR(o.Validate());
  WallColourStats stats;
  for (Wall& w : walls) {
    const WallColourSample s = SampleWallColour(w, points, o);
    if (s.colour_type == "unknown") continue;
    ++stats.sampled;
    if (s.colour_type == w.type) continue;
    bool weak = w.type == "unknown" || w.type == "glass";
    if (w.type == "plaster" || w.type == "brick") {
      weak = w.typed_beams == 0 ||
             std::abs(w.remission - o.plaster_min_remission) < o.ambiguous_remission;
    }
    if (!weak) continue;
    w.type = s.colour_type;
    const double margin =
        std::min(1.0, std::abs(s.chroma - o.brick_min_chroma) / (0.5 * o.brick_min_chroma));
    w.confidence = std::clamp(s.coverage * (0.5 + 0.5 * margin), 0.0, 1.0);
    ++stats.retyped;
  }
  return stats;
}

}  // namespace cartomatic::mapping
