// The coloured 3D map of the building (issue 14 §4, paper §IV and Fig. 13):
// the robots' registered depth + colour frames placed with their 2D poses and
// the camera's extrinsic, fused into a voxel map with a colour and a point
// mean per voxel.
//
// Placement: a pixel (u, v) at depth z back-projects to the camera-frame point
// z * ((u - cx)/fx, (v - cy)/fy, 1) and goes to the mission frame through
// world_from_camera = LiftPose2(robot pose) * camera_in_robot (rgbd.h). The
// robots localise in 2D on a planar floor, so the planar-floor rule applies:
// a point within floor_tolerance of z = 0 is floor and is snapped onto it; a
// point further below is noise (a depth error or a reflection) and is
// dropped; points above max_height are dropped when a cap is set.
//
// Structure: a hash of integer voxel keys (the voxel hashing of Nießner et
// al., "Real-time 3D Reconstruction at Scale using Voxel Hashing", SIGGRAPH
// Asia 2013, without the signed distance): each voxel keeps a hit count and
// the running sums of its points' positions and colours, so an export gives
// the mean point (or the voxel centre) and the mean colour of every voxel hit
// at least min_hits times and not dwarfed by a neighbour (the noise shell
// beside a surface). OctoMap's ColorOcTree (Hornung et al., Autonomous
// Robots 2013) also keeps a colour per leaf but ray-casts free space and holds
// only one colour average per leaf; the comparison of the two on our frames
// is in docs/map3d.md. Re-placing frames after a pose-graph optimisation is a
// rebuild: Clear(), then Insert() every frame at its new pose.
//
// No I/O: PLY export lives in shared/io/ply_writer.h.
#ifndef CARTOMATIC_SHARED_MAPPING_COLOR_MAP3D_H_
#define CARTOMATIC_SHARED_MAPPING_COLOR_MAP3D_H_

#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "shared/core/rgbd.h"
#include "shared/core/status.h"

namespace cartomatic::mapping {

struct ColorMap3dOptions {
  double voxel_size = 0.04;       // Edge of a voxel (m).
  int pixel_stride = 1;           // Every pixel_stride-th column and row is used.
  double min_depth = 0.5;         // Depth (along the optical axis) range used (m); the
  double max_depth = 4.0;         // frame's own usable range narrows it further.
  double floor_tolerance = 0.03;  // |z| <= this is floor, snapped to z = 0 (m).
  double max_height = 2.5;        // Points above are dropped; <= 0: no cap (m).
  int min_hits = 2;               // Voxels with fewer points are not exported.
  // Nor are voxels with fewer hits than this fraction of their densest
  // neighbour's (26-neighbourhood): depth noise spreads a surface's points
  // into the voxels in front of and behind it, thinly; this keeps the
  // surface's own voxels. 0 = off.
  double min_neighbour_fraction = 0.2;

  // Positive voxel size and stride, 0 < min_depth < max_depth, tolerance >= 0,
  // min_hits >= 1; the message names the field.
  Status Validate() const;
};

// One exported voxel: a point (mean of its points, or the voxel centre) and
// the mean colour.
struct ColorVoxelPoint {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();
  uint8_t r = 0;
  uint8_t g = 0;
  uint8_t b = 0;
  uint32_t hits = 0;
};

struct ColorMap3dStats {
  uint64_t frames = 0;           // Frames inserted since the last Clear().
  uint64_t pixels_used = 0;      // Pixels visited with a measurement.
  uint64_t points = 0;           // Points fused into voxels.
  uint64_t floor_points = 0;     // ...of which snapped onto the floor.
  uint64_t out_of_range = 0;     // Dropped: depth outside the range.
  uint64_t below_floor = 0;      // Dropped: below the floor tolerance.
  uint64_t above_height = 0;     // Dropped: above max_height.
  size_t voxels = 0;             // Voxels with at least one point.
  size_t exportable_voxels = 0;  // ...that an export keeps.
  size_t memory_bytes = 0;       // Estimate: hash nodes + buckets.
};

class ColorMap3d {
 public:
  // CHECK-fails on options that do not Validate() (validate them first).
  explicit ColorMap3d(const ColorMap3dOptions& options = {});

  // Fuses the frame's points. kInvalidArgument if the frame does not
  // Validate() or the pose is not finite; the map is then unchanged.
  Status Insert(const RgbdFrame& frame, const Eigen::Isometry3d& world_from_camera);

  // Forgets every voxel (the rebuild after a pose change starts here).
  void Clear();

  enum class PointKind { kMean, kVoxelCentre };
  // The voxels hit at least min_hits times, ordered by key (deterministic).
  // At most max_points (0 = all): beyond it, evenly spaced voxels of that
  // order are kept.
  std::vector<ColorVoxelPoint> Points(size_t max_points = 0,
                                      PointKind kind = PointKind::kMean) const;

  // Bounding box of the exportable voxels (empty box when there are none).
  Eigen::AlignedBox3d Bounds() const;
  ColorMap3dStats Stats() const;
  const ColorMap3dOptions& options() const { return options_; }

 private:
  struct Voxel {
    // Sums relative to the voxel's corner, in float: within one voxel the
    // offsets are small, so float keeps sub-millimetre means.
    float sx = 0.0f, sy = 0.0f, sz = 0.0f;
    uint32_t r = 0, g = 0, b = 0;  // Colour sums (a voxel saturates at 2^24 hits).
    uint32_t hits = 0;
  };
  static uint64_t Key(int64_t ix, int64_t iy, int64_t iz);
  static Eigen::Vector3i Unkey(uint64_t key);
  bool Exportable(uint64_t key, const Voxel& voxel) const;
  size_t ExportableCount() const;

  ColorMap3dOptions options_;
  std::unordered_map<uint64_t, Voxel> voxels_;
  ColorMap3dStats counts_;  // Frame and point counters; voxel fields unused.
};

}  // namespace cartomatic::mapping

#endif  // CARTOMATIC_SHARED_MAPPING_COLOR_MAP3D_H_
