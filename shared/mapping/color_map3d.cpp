#include "shared/mapping/color_map3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace cartomatic::mapping {
namespace {

// 21 bits per axis, offset so that negative indices pack: +-2^20 voxels
// (+-41 km at 4 cm) per axis.
constexpr int64_t kAxisBits = 21;
constexpr int64_t kAxisOffset = int64_t{1} << (kAxisBits - 1);
constexpr uint64_t kAxisMask = (uint64_t{1} << kAxisBits) - 1;

bool IsFinite(const Eigen::Isometry3d& t) { return t.matrix().allFinite(); }

}  // namespace

Status ColorMap3dOptions::Validate() const {
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) {
    return InvalidArgumentError("color map 3d: voxel_size must be positive, got " +
                                std::to_string(voxel_size));
  }
  if (pixel_stride < 1) {
    return InvalidArgumentError("color map 3d: pixel_stride must be >= 1, got " +
                                std::to_string(pixel_stride));
  }
  if (!(min_depth > 0.0) || !(max_depth > min_depth) || !std::isfinite(max_depth)) {
    return InvalidArgumentError("color map 3d: depth range must satisfy 0 < min_depth < max_depth");
  }
  if (!(floor_tolerance >= 0.0) || !std::isfinite(floor_tolerance)) {
    return InvalidArgumentError("color map 3d: floor_tolerance must be >= 0");
  }
  if (!std::isfinite(max_height)) {
    return InvalidArgumentError("color map 3d: max_height must be finite (<= 0 for no cap)");
  }
  if (max_height > 0.0 && max_height <= floor_tolerance) {
    return InvalidArgumentError("color map 3d: max_height must be above floor_tolerance");
  }
  if (!(min_neighbour_fraction >= 0.0 && min_neighbour_fraction <= 1.0)) {
    return InvalidArgumentError("color map 3d: min_neighbour_fraction must be in [0, 1]");
  }
  if (min_hits < 1) {
    return InvalidArgumentError("color map 3d: min_hits must be >= 1, got " +
                                std::to_string(min_hits));
  }
  return Status::Ok();
}

ColorMap3d::ColorMap3d(const ColorMap3dOptions& options) : options_(options) {
  CARTO_CHECK(options_.Validate().ok());
}

uint64_t ColorMap3d::Key(int64_t ix, int64_t iy, int64_t iz) {
  return (static_cast<uint64_t>(ix + kAxisOffset) & kAxisMask) |
         ((static_cast<uint64_t>(iy + kAxisOffset) & kAxisMask) << kAxisBits) |
         ((static_cast<uint64_t>(iz + kAxisOffset) & kAxisMask) << (2 * kAxisBits));
}

Eigen::Vector3i ColorMap3d::Unkey(uint64_t key) {
  return {
      static_cast<int>(static_cast<int64_t>(key & kAxisMask) - kAxisOffset),
      static_cast<int>(static_cast<int64_t>((key >> kAxisBits) & kAxisMask) - kAxisOffset),
      static_cast<int>(static_cast<int64_t>((key >> (2 * kAxisBits)) & kAxisMask) - kAxisOffset)};
}

Status ColorMap3d::Insert(const RgbdFrame& frame, const Eigen::Isometry3d& world_from_camera) {
  CARTO_RETURN_IF_ERROR(frame.Validate());
  if (!IsFinite(world_from_camera)) {
    return InvalidArgumentError("color map 3d: world_from_camera is not finite");
  }
  const CameraIntrinsics& k = frame.intrinsics;
  const double z_lo = std::max(options_.min_depth, frame.depth_min);
  const double z_hi = std::min(options_.max_depth, frame.depth_max);
  const double inv_voxel = 1.0 / options_.voxel_size;
  const double tol = options_.floor_tolerance;
  const bool capped = options_.max_height > 0.0;
  const Eigen::Matrix3d rotation = world_from_camera.linear();
  const Eigen::Vector3d origin = world_from_camera.translation();
  const int stride = options_.pixel_stride;
  const bool colour = frame.HasColour();
  // Sized for this frame's points up front: rehashing mid-frame costs more
  // than an early reserve.
  voxels_.reserve(voxels_.size() + k.PixelCount() /
                                       (static_cast<size_t>(stride) * static_cast<size_t>(stride)) /
                                       16);
  for (int v = 0; v < k.height; v += stride) {
    // The row's ray direction in the world frame at unit depth, stepped along u.
    const double ry = (v - k.cy) / k.fy;
    const Eigen::Vector3d row_base = rotation * Eigen::Vector3d(-k.cx / k.fx, ry, 1.0);
    const Eigen::Vector3d du = rotation.col(0) / k.fx;
    const size_t row = static_cast<size_t>(v) * static_cast<size_t>(k.width);
    for (int u = 0; u < k.width; u += stride) {
      const uint16_t mm = frame.depth_mm[row + static_cast<size_t>(u)];
      if (mm == 0) continue;
      ++counts_.pixels_used;
      const double z = mm * 1e-3;
      if (z < z_lo || z > z_hi) {
        ++counts_.out_of_range;
        continue;
      }
      Eigen::Vector3d p = origin + (row_base + du * u) * z;
      if (p.z() < -tol) {
        ++counts_.below_floor;
        continue;
      }
      if (capped && p.z() > options_.max_height) {
        ++counts_.above_height;
        continue;
      }
      if (p.z() <= tol) {
        p.z() = 0.0;
        ++counts_.floor_points;
      }
      const int64_t ix = static_cast<int64_t>(std::floor(p.x() * inv_voxel));
      const int64_t iy = static_cast<int64_t>(std::floor(p.y() * inv_voxel));
      // A floor point lies on z = 0 exactly: it belongs to the voxel above.
      const int64_t iz = static_cast<int64_t>(std::floor(p.z() * inv_voxel));
      Voxel& voxel = voxels_[Key(ix, iy, iz)];
      if (voxel.hits >= (1u << 24)) continue;  // Saturated: the mean holds.
      voxel.sx += static_cast<float>(p.x() - ix * options_.voxel_size);
      voxel.sy += static_cast<float>(p.y() - iy * options_.voxel_size);
      voxel.sz += static_cast<float>(p.z() - iz * options_.voxel_size);
      if (colour) {
        const size_t c = 3 * (row + static_cast<size_t>(u));
        voxel.r += frame.rgb[c];
        voxel.g += frame.rgb[c + 1];
        voxel.b += frame.rgb[c + 2];
      } else {
        voxel.r += 128;
        voxel.g += 128;
        voxel.b += 128;
      }
      ++voxel.hits;
      ++counts_.points;
    }
  }
  ++counts_.frames;
  return Status::Ok();
}

void ColorMap3d::Clear() {
  voxels_.clear();
  counts_ = {};
}

bool ColorMap3d::Exportable(uint64_t key, const Voxel& voxel) const {
  if (voxel.hits < static_cast<uint32_t>(options_.min_hits)) return false;
  if (options_.min_neighbour_fraction <= 0.0) return true;
  const double bar = voxel.hits / options_.min_neighbour_fraction;
  const Eigen::Vector3i c = Unkey(key);
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const auto it = voxels_.find(Key(c.x() + dx, c.y() + dy, c.z() + dz));
        if (it != voxels_.end() && it->second.hits > bar) return false;
      }
    }
  }
  return true;
}

size_t ColorMap3d::ExportableCount() const {
  return static_cast<size_t>(std::count_if(voxels_.begin(), voxels_.end(), [&](const auto& kv) {
    return Exportable(kv.first, kv.second);
  }));
}

std::vector<ColorVoxelPoint> ColorMap3d::Points(size_t max_points, PointKind kind) const {
  std::vector<uint64_t> keys;
  keys.reserve(voxels_.size());
  for (const auto& [key, voxel] : voxels_) {
    if (Exportable(key, voxel)) keys.push_back(key);
  }
  std::sort(keys.begin(), keys.end());
  const size_t n = keys.size();
  const size_t keep = (max_points == 0 || n <= max_points) ? n : max_points;
  std::vector<ColorVoxelPoint> out;
  out.reserve(keep);
  const double s = options_.voxel_size;
  for (size_t i = 0; i < keep; ++i) {
    const uint64_t key = keys[keep == n ? i : i * n / keep];
    const Voxel& voxel = voxels_.at(key);
    const Eigen::Vector3i index = Unkey(key);
    const Eigen::Vector3d corner = index.cast<double>() * s;
    ColorVoxelPoint p;
    const double inv = 1.0 / voxel.hits;
    if (kind == PointKind::kMean) {
      p.position = (corner + Eigen::Vector3d(voxel.sx, voxel.sy, voxel.sz) * inv).cast<float>();
    } else {
      p.position = (corner + Eigen::Vector3d::Constant(0.5 * s)).cast<float>();
    }
    p.r = static_cast<uint8_t>(std::lround(voxel.r * inv));
    p.g = static_cast<uint8_t>(std::lround(voxel.g * inv));
    p.b = static_cast<uint8_t>(std::lround(voxel.b * inv));
    p.hits = voxel.hits;
    out.push_back(p);
  }
  return out;
}

Eigen::AlignedBox3d ColorMap3d::Bounds() const {
  Eigen::AlignedBox3d box;  // Empty.
  const double s = options_.voxel_size;
  for (const auto& [key, voxel] : voxels_) {
    if (!Exportable(key, voxel)) continue;
    const Eigen::Vector3d corner = Unkey(key).cast<double>() * s;
    box.extend(corner);
    box.extend(corner + Eigen::Vector3d::Constant(s));
  }
  return box;
}

ColorMap3dStats ColorMap3d::Stats() const {
  ColorMap3dStats stats = counts_;
  stats.voxels = voxels_.size();
  stats.exportable_voxels = ExportableCount();
  // libstdc++'s node: next pointer + key + value (+ cached hash for
  // non-fast hashes; std::hash<uint64_t> is fast, so none), plus a bucket
  // pointer per bucket.
  stats.memory_bytes = voxels_.size() * (sizeof(void*) + sizeof(uint64_t) + sizeof(Voxel)) +
                       voxels_.bucket_count() * sizeof(void*);
  return stats;
}

}  // namespace cartomatic::mapping
