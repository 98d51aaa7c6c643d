#include "shared/mapping/nelder_mead_scan_matcher.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "shared/core/status.h"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define CARTOMATIC_HAVE_X86_KERNELS 1
#endif

namespace cartomatic::mapping {
namespace {

// Lanes of the cost sum. Both kernels accumulate point k into partial sum
// k % kLanes and reduce the partial sums in the same fixed order, so the AVX2
// kernel and the portable one return the same float, bit for bit.
constexpr size_t kLanes = 8;

// Scan end points as structure-of-arrays floats (what the vector kernel loads).
struct PackedPoints {
  std::vector<float> x;
  std::vector<float> y;
  size_t size() const { return x.size(); }
};

// Every stride-th point of `points` (stride 1: all of them).
PackedPoints Pack(std::span<const Eigen::Vector2f> points, size_t stride) {
  PackedPoints packed;
  const size_t n = (points.size() + stride - 1) / stride;
  packed.x.reserve(n);
  packed.y.reserve(n);
  for (size_t k = 0; k < points.size(); k += stride) {
    packed.x.push_back(points[k].x());
    packed.y.push_back(points[k].y());
  }
  return packed;
}

// The pose as an affine map from the robot frame to continuous grid
// coordinates of cell centres, g = R p / res + (t - origin) / res - 0.5, and
// what the kernels need of the map.
struct CostFrame {
  float c, s, bx, by;    // Rotation (scaled by 1 / res) and offset.
  float max_gx, max_gy;  // Exclusive bounds of g for which the 2 x 2 block is inside.
  float trunc;           // Per-point cap (m).
  int width;             // Row stride of `d` (cells).
  const float* d;        // Distances (m), row-major.
};

CostFrame MakeFrame(const DistanceMap& map, const Pose2& pose, double truncation) {
  const MapLimits& l = map.limits();
  // The vector kernel forms cell offsets j * width + i in 32 bits.
  CARTO_CHECK(l.num_cells() < (int64_t{1} << 31));
  const float inv_res = static_cast<float>(1.0 / l.resolution());
  CostFrame f;
  f.c = static_cast<float>(pose.cos_theta()) * inv_res;
  f.s = static_cast<float>(pose.sin_theta()) * inv_res;
  f.bx = static_cast<float>((pose.x() - l.origin().x()) / l.resolution() - 0.5);
  f.by = static_cast<float>((pose.y() - l.origin().y()) / l.resolution() - 0.5);
  f.max_gx = static_cast<float>(l.width() - 1);
  f.max_gy = static_cast<float>(l.height() - 1);
  f.trunc = static_cast<float>(std::min(truncation, map.max_distance()));
  f.width = l.width();
  f.d = map.distances().data().data();
  return f;
}

// The fixed reduction order of the kLanes partial sums.
float ReduceLanes(const float (&lane)[kLanes]) {
  const float s0 = lane[0] + lane[4], s1 = lane[1] + lane[5];
  const float s2 = lane[2] + lane[6], s3 = lane[3] + lane[7];
  return (s0 + s2) + (s1 + s3);
}

// Portable kernel: the hot loop of the whole SLAM. No libm floor (truncation
// is floor for the non-negative coordinates that can be inside the grid), one
// bounds test, float arithmetic written without fused multiply-adds so that
// it rounds exactly as the AVX2 kernel does.
float SumScalar(const CostFrame& f, const float* px, const float* py, size_t n) {
  float lane[kLanes] = {};
  for (size_t k = 0; k < n; ++k) {
    const float gx = (f.c * px[k] - f.s * py[k]) + f.bx;
    const float gy = (f.s * px[k] + f.c * py[k]) + f.by;
    float v = f.trunc;
    if (gx >= 0.0f && gy >= 0.0f && gx < f.max_gx && gy < f.max_gy) {
      const int i = static_cast<int>(gx), j = static_cast<int>(gy);
      const float ax = gx - static_cast<float>(i), ay = gy - static_cast<float>(j);
      const float* r0 = f.d + (j * f.width + i);
      const float* r1 = r0 + f.width;
      const float top = r0[0] + ax * (r0[1] - r0[0]);
      const float bottom = r1[0] + ax * (r1[1] - r1[0]);
      const float b = top + ay * (bottom - top);
      v = b < f.trunc ? b : f.trunc;
    }
    lane[k % kLanes] += v;
  }
  return ReduceLanes(lane);
}

#ifdef CARTOMATIC_HAVE_X86_KERNELS
// Points k..k+7 (fewer at the end: the dead lanes' `live` is 0, they add +0)
// in grid coordinates, and which of them fall on the grid: the first steps of
// both AVX2 kernels, the operations of SumScalar in its order.
struct GridLanes {
  __m256 gx, gy, live, inside;
};
__attribute__((target("avx2"), always_inline)) inline GridLanes LoadGridLanes(const CostFrame& f,
                                                                              const float* px,
                                                                              const float* py,
                                                                              size_t k, size_t n) {
  const __m256 c = _mm256_set1_ps(f.c), s = _mm256_set1_ps(f.s);
  const __m256 bx = _mm256_set1_ps(f.bx), by = _mm256_set1_ps(f.by);
  const __m256 max_gx = _mm256_set1_ps(f.max_gx), max_gy = _mm256_set1_ps(f.max_gy);
  const __m256 zero = _mm256_setzero_ps();
  __m256 x, y;
  GridLanes g;
  if (k + kLanes <= n) {
    x = _mm256_loadu_ps(px + k);
    y = _mm256_loadu_ps(py + k);
    g.live = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  } else {
    const __m256i lane_index = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __m256i remaining = _mm256_set1_epi32(static_cast<int>(n - k));
    const __m256i mask = _mm256_cmpgt_epi32(remaining, lane_index);
    x = _mm256_maskload_ps(px + k, mask);
    y = _mm256_maskload_ps(py + k, mask);
    g.live = _mm256_castsi256_ps(mask);
  }
  g.gx = _mm256_add_ps(_mm256_sub_ps(_mm256_mul_ps(c, x), _mm256_mul_ps(s, y)), bx);
  g.gy = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(s, x), _mm256_mul_ps(c, y)), by);
  g.inside = _mm256_and_ps(
      _mm256_and_ps(_mm256_cmp_ps(g.gx, zero, _CMP_GE_OQ), _mm256_cmp_ps(g.gy, zero, _CMP_GE_OQ)),
      _mm256_and_ps(_mm256_cmp_ps(g.gx, max_gx, _CMP_LT_OQ),
                    _mm256_cmp_ps(g.gy, max_gy, _CMP_LT_OQ)));
  return g;
}

// AVX2 kernel: eight points at a time, the four corners of each bilinear
// block fetched with gathers. Compiled for AVX2 only (no FMA), so every
// operation is the IEEE single-precision one of SumScalar.
__attribute__((target("avx2"))) float SumAvx2(const CostFrame& f, const float* px, const float* py,
                                              size_t n) {
  const __m256 trunc = _mm256_set1_ps(f.trunc);
  const __m256i width = _mm256_set1_epi32(f.width);
  const __m256i pair_order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
  const long long* row0 = reinterpret_cast<const long long*>(f.d);
  const long long* row1 = reinterpret_cast<const long long*>(f.d + f.width);
  __m256 sum = _mm256_setzero_ps();
  for (size_t k = 0; k < n; k += kLanes) {
    const GridLanes g = LoadGridLanes(f, px, py, k, n);
    const __m256 gx = g.gx, gy = g.gy, inside = g.inside, live = g.live;
    const __m256i i = _mm256_cvttps_epi32(gx), j = _mm256_cvttps_epi32(gy);
    const __m256 ax = _mm256_sub_ps(gx, _mm256_cvtepi32_ps(i));
    const __m256 ay = _mm256_sub_ps(gy, _mm256_cvtepi32_ps(j));
    // Outside lanes read cell 0 (always valid) and are replaced below.
    const __m256i offset = _mm256_and_si256(_mm256_add_epi32(_mm256_mullo_epi32(j, width), i),
                                            _mm256_castps_si256(inside));
    // The two cells of a row are adjacent: fetch them as one 64-bit element
    // (half the loads of four 32-bit gathers). Points 0, 1, 4, 5 go to the low
    // gather and 2, 3, 6, 7 to the high one, so that de-interleaving the pairs
    // with shuffle_ps yields the points in order.
    const __m256i paired = _mm256_permutevar8x32_epi32(offset, pair_order);
    const __m128i lo = _mm256_castsi256_si128(paired), hi = _mm256_extracti128_si256(paired, 1);
    const __m256 r0_lo = _mm256_castsi256_ps(_mm256_i32gather_epi64(row0, lo, 4));
    const __m256 r0_hi = _mm256_castsi256_ps(_mm256_i32gather_epi64(row0, hi, 4));
    const __m256 r1_lo = _mm256_castsi256_ps(_mm256_i32gather_epi64(row1, lo, 4));
    const __m256 r1_hi = _mm256_castsi256_ps(_mm256_i32gather_epi64(row1, hi, 4));
    const __m256 v00 = _mm256_shuffle_ps(r0_lo, r0_hi, _MM_SHUFFLE(2, 0, 2, 0));
    const __m256 v01 = _mm256_shuffle_ps(r0_lo, r0_hi, _MM_SHUFFLE(3, 1, 3, 1));
    const __m256 v10 = _mm256_shuffle_ps(r1_lo, r1_hi, _MM_SHUFFLE(2, 0, 2, 0));
    const __m256 v11 = _mm256_shuffle_ps(r1_lo, r1_hi, _MM_SHUFFLE(3, 1, 3, 1));
    const __m256 top = _mm256_add_ps(v00, _mm256_mul_ps(ax, _mm256_sub_ps(v01, v00)));
    const __m256 bottom = _mm256_add_ps(v10, _mm256_mul_ps(ax, _mm256_sub_ps(v11, v10)));
    const __m256 b = _mm256_add_ps(top, _mm256_mul_ps(ay, _mm256_sub_ps(bottom, top)));
    // min_ps(b, trunc) = b < trunc ? b : trunc, as in SumScalar.
    const __m256 v = _mm256_blendv_ps(trunc, _mm256_min_ps(b, trunc), inside);
    sum = _mm256_add_ps(sum, _mm256_and_ps(v, live));
  }
  alignas(32) float lane[kLanes];
  _mm256_store_ps(lane, sum);
  return ReduceLanes(lane);
}
#endif

// Sub-cell kernel (DistanceMap::EnableSubCellPoints; docs/slam.md "Sub-cell
// hit points"): a point's distance to the nearest of the obstacle points held
// by the 2 x 2 cells whose centres surround it, capped at the truncation. An
// obstacle point with a normal stands for the surface through it across its
// cell: the distance along the normal, plus what lies beyond half a cell
// along the surface; one without is a point. Portable only: it reads
// `nearest` instead of the distances.
float SumSubCell(const CostFrame& f, const float* nearest, float res, const float* px,
                 const float* py, size_t n) {
  constexpr size_t kStride = DistanceMap::kPointStride;
  float lane[kLanes] = {};
  const float trunc_cells = f.trunc / res;
  for (size_t k = 0; k < n; ++k) {
    const float gx = (f.c * px[k] - f.s * py[k]) + f.bx;
    const float gy = (f.s * px[k] + f.c * py[k]) + f.by;
    float v = f.trunc;
    if (gx >= 0.0f && gy >= 0.0f && gx < f.max_gx && gy < f.max_gy) {
      const int i = static_cast<int>(gx), j = static_cast<int>(gy);
      // The point in the coordinates of the stored points (cell (i, j) spans [i, i + 1)).
      const float x = gx + 0.5f, y = gy + 0.5f;
      const float* r0 = nearest + kStride * (static_cast<size_t>(j) * f.width + i);
      const float* r1 = r0 + kStride * f.width;
      float best = trunc_cells * trunc_cells;
      for (const float* q : {r0, r0 + kStride, r1, r1 + kStride}) {
        const float dx = x - q[0], dy = y - q[1];
        const float across = q[2] * dx + q[3] * dy;
        const float along2 = std::max(0.0f, (dx * dx + dy * dy) - across * across);
        const float half = 0.5f * (q[2] * q[2] + q[3] * q[3]);  // 0.5 with a normal, else 0.
        // Within half a cell along the surface (most points): no square root.
        const float beyond = along2 > half * half ? std::sqrt(along2) - half : 0.0f;
        const float d2 = across * across + beyond * beyond;
        best = d2 < best ? d2 : best;
      }
      const float d = std::sqrt(best) * res;
      v = d < f.trunc ? d : f.trunc;
    }
    lane[k % kLanes] += v;
  }
  return ReduceLanes(lane);
}

#ifdef CARTOMATIC_HAVE_X86_KERNELS
// SumSubCell eight points at a time: each of the 2 x 2 cells' (gx, gy, nx, ny)
// fetched with four gathers, every operation the IEEE single-precision one of
// SumSubCell in the same order (AVX2 only, no FMA; the square roots are
// correctly rounded in both), so the two return the same float, bit for bit.
__attribute__((target("avx2"))) float SumSubCellAvx2(const CostFrame& f, const float* nearest,
                                                     float res, const float* px, const float* py,
                                                     size_t n) {
  constexpr int kStride = static_cast<int>(DistanceMap::kPointStride);
  // Float offsets (cell * kStride + 3) must fit in 32 bits.
  CARTO_CHECK((static_cast<int64_t>(f.max_gy) + 1) * f.width * kStride < (int64_t{1} << 31));
  const __m256 trunc = _mm256_set1_ps(f.trunc), zero = _mm256_setzero_ps();
  const __m256 half_cell = _mm256_set1_ps(0.5f), res_v = _mm256_set1_ps(res);
  const float trunc_cells = f.trunc / res;
  const __m256 best0 = _mm256_set1_ps(trunc_cells * trunc_cells);
  const __m256i width = _mm256_set1_epi32(f.width);
  const __m256i stride = _mm256_set1_epi32(kStride);
  // Float offsets of the four cells of the block from cell (i, j).
  const int corner[4] = {0, kStride, kStride * f.width, kStride * (f.width + 1)};
  __m256 sum = _mm256_setzero_ps();
  for (size_t k = 0; k < n; k += kLanes) {
    const GridLanes g = LoadGridLanes(f, px, py, k, n);
    const __m256 gx = g.gx, gy = g.gy, inside = g.inside, live = g.live;
    const __m256i i = _mm256_cvttps_epi32(gx), j = _mm256_cvttps_epi32(gy);
    // Outside lanes read cell 0 (always valid) and are replaced below.
    const __m256i cell = _mm256_and_si256(_mm256_add_epi32(_mm256_mullo_epi32(j, width), i),
                                          _mm256_castps_si256(inside));
    const __m256i base = _mm256_mullo_epi32(cell, stride);
    const __m256 qx0 = _mm256_add_ps(gx, half_cell), qy0 = _mm256_add_ps(gy, half_cell);
    __m256 best = best0;
    for (int q = 0; q < 4; ++q) {
      const __m256i at = _mm256_add_epi32(base, _mm256_set1_epi32(corner[q]));
      const __m256 ox = _mm256_i32gather_ps(nearest, at, 4);
      const __m256 oy = _mm256_i32gather_ps(nearest + 1, at, 4);
      const __m256 nx = _mm256_i32gather_ps(nearest + 2, at, 4);
      const __m256 ny = _mm256_i32gather_ps(nearest + 3, at, 4);
      const __m256 dx = _mm256_sub_ps(qx0, ox), dy = _mm256_sub_ps(qy0, oy);
      const __m256 across = _mm256_add_ps(_mm256_mul_ps(nx, dx), _mm256_mul_ps(ny, dy));
      const __m256 across2 = _mm256_mul_ps(across, across);
      const __m256 along2 = _mm256_max_ps(
          _mm256_sub_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)), across2),
          zero);
      const __m256 half =
          _mm256_mul_ps(half_cell, _mm256_add_ps(_mm256_mul_ps(nx, nx), _mm256_mul_ps(ny, ny)));
      const __m256 far = _mm256_cmp_ps(along2, _mm256_mul_ps(half, half), _CMP_GT_OQ);
      const __m256 beyond = _mm256_and_ps(_mm256_sub_ps(_mm256_sqrt_ps(along2), half), far);
      const __m256 d2 = _mm256_add_ps(across2, _mm256_mul_ps(beyond, beyond));
      best = _mm256_min_ps(d2, best);
    }
    const __m256 d = _mm256_mul_ps(_mm256_sqrt_ps(best), res_v);
    const __m256 v = _mm256_blendv_ps(trunc, _mm256_min_ps(d, trunc), inside);
    sum = _mm256_add_ps(sum, _mm256_and_ps(v, live));
  }
  alignas(32) float lane[kLanes];
  _mm256_store_ps(lane, sum);
  return ReduceLanes(lane);
}
#endif

using SumKernel = float (*)(const CostFrame&, const float*, const float*, size_t);
using SubCellKernel = float (*)(const CostFrame&, const float*, float, const float*, const float*,
                                size_t);

// The kernels for one call: cell-centre distances and sub-cell surfaces.
struct Kernels {
  SumKernel plain;
  SubCellKernel sub_cell;
};

SumKernel SelectKernel(CostKernel kernel) {
  switch (kernel) {
    case CostKernel::kScalar:
      return &SumScalar;
    case CostKernel::kAvx2:
      CARTO_CHECK(IsCostKernelAvailable(CostKernel::kAvx2));  // A caller's bug.
#ifdef CARTOMATIC_HAVE_X86_KERNELS
      return &SumAvx2;
#else
      break;
#endif
    case CostKernel::kAuto:
      break;
  }
  // Resolved once: the CPU does not change under the process.
  static const SumKernel best =
      IsCostKernelAvailable(CostKernel::kAvx2) ? SelectKernel(CostKernel::kAvx2) : &SumScalar;
  return best;
}

Kernels SelectKernels(CostKernel kernel) {
  const SumKernel plain = SelectKernel(kernel);
#ifdef CARTOMATIC_HAVE_X86_KERNELS
  if (plain == &SumAvx2) return {plain, &SumSubCellAvx2};
#endif
  return {plain, &SumSubCell};
}

// sub_cell: read the map's sub-cell surfaces (when it keeps them) rather
// than its cell-centre distances.
double MeanDistance(const DistanceMap& map, const PackedPoints& points, const Pose2& pose,
                    double truncation, const Kernels& kernels, bool sub_cell = true) {
  if (points.size() == 0) return 0.0;
  const CostFrame frame = MakeFrame(map, pose, truncation);
  const double sum = sub_cell && map.sub_cell_points()
                         ? kernels.sub_cell(frame, map.nearest_points().data(),
                                            static_cast<float>(map.limits().resolution()),
                                            points.x.data(), points.y.data(), points.size())
                         : kernels.plain(frame, points.x.data(), points.y.data(), points.size());
  return sum / static_cast<double>(points.size());
}

}  // namespace

bool IsCostKernelAvailable(CostKernel kernel) {
  switch (kernel) {
    case CostKernel::kAuto:
    case CostKernel::kScalar:
      return true;
    case CostKernel::kAvx2:
#ifdef CARTOMATIC_HAVE_X86_KERNELS
      return __builtin_cpu_supports("avx2");
#else
      return false;
#endif
  }
  return false;
}

double MeanPointDistance(const DistanceMap& map, std::span<const Eigen::Vector2f> points,
                         const Pose2& pose, double truncation, CostKernel kernel) {
  return MeanDistance(map, Pack(points, 1), pose, truncation, SelectKernels(kernel));
}

ScanMatchResult MatchScan(const DistanceMap& map, std::span<const Eigen::Vector2f> points,
                          const Pose2& initial, const ScanMatcherOptions& options) {
  ScanMatchResult result;
  result.pose = initial;
  if (points.empty()) {
    result.low_confidence = true;
    return result;
  }
  const Kernels kernel = SelectKernels(CostKernel::kAuto);
  // Coarse to fine in the points, not in the map (a coarser map misleads, see
  // docs/slam.md): the search from the prediction and the heading seeds runs
  // on an evenly spaced subset, the restarts on every point.
  const PackedPoints all = Pack(points, 1);
  const size_t stride = options.coarse_max_points > 0
                            ? (points.size() + options.coarse_max_points - 1) /
                                  static_cast<size_t>(options.coarse_max_points)
                            : 1;
  const PackedPoints coarse = stride > 1 ? Pack(points, stride) : PackedPoints();
  const PackedPoints* active = stride > 1 ? &coarse : &all;
  // With sub-cell surfaces, the runs on the subset (which only find the
  // basin) read the cell-centre distances with the vector kernel; the
  // restarts on every point, the score and the probes read the surfaces.
  auto cost = [&](const Eigen::Vector3d& v) {
    return MeanDistance(map, *active, Pose2(v.x(), v.y(), v.z()), options.truncation, kernel,
                        /*sub_cell=*/active == &all);
  };
  const Eigen::Vector3d step(options.initial_step_xy, options.initial_step_xy,
                             options.initial_step_theta);
  Eigen::Vector3d best(initial.x(), initial.y(), initial.theta());
  double best_value = cost(best);
  result.evaluations = 1;
  // The predicted pose first; the other heading seeds only when that match is
  // poor (most scans match well from the prediction, so this saves two thirds
  // of the work). The best end point then gets the restarts. The seeds are
  // this project's reading of the patent's "global search of local minima".
  const Eigen::Vector3d predicted = best;
  auto run_from = [&](const Eigen::Vector3d& seed) {
    const NelderMeadResult<3> nm = MinimizeNelderMead<3>(cost, seed, step, options.nelder_mead);
    result.iterations += nm.iterations;
    result.evaluations += nm.evaluations;
    if (nm.value < best_value) best_value = nm.value, best = nm.x;
  };
  run_from(predicted);
  if (best_value > options.seed_score_threshold) {
    for (int k = -options.heading_seeds; k <= options.heading_seeds; ++k) {
      if (k != 0) run_from(predicted + Eigen::Vector3d(0, 0, k * options.heading_seed_step));
    }
  }
  // Restarts from the best pose (at least one after a coarse search) use
  // every point: the coarse optimum is only their starting point.
  int restarts = options.restarts;
  if (active != &all) {
    active = &all;
    best_value = cost(best);
    ++result.evaluations;
    restarts = std::max(restarts, 1);
  }
  for (int run = 0; run < restarts; ++run) {
    const NelderMeadResult<3> nm = MinimizeNelderMead<3>(cost, best, step, options.nelder_mead);
    result.iterations += nm.iterations;
    result.evaluations += nm.evaluations;
    if (!(nm.value < best_value)) break;  // A restart that finds nothing better ends the search.
    best_value = nm.value;
    best = nm.x;
  }
  result.pose = Pose2(best.x(), best.y(), best.z());
  result.score = best_value;

  // Confidence: symmetric slopes of the cost around the optimum in 4 translation
  // directions (0°, 45°, 90°, 135°) and in rotation. A featureless corridor is flat
  // along its axis, so its weakest slope is near zero.
  const double h = options.probe_step;
  double weakest = INFINITY;
  for (int k = 0; k < 4; ++k) {
    const double a = k * M_PI / 4;
    const Eigen::Vector3d u(h * std::cos(a), h * std::sin(a), 0.0);
    const double slope = (cost(best + u) + cost(best - u) - 2 * best_value) / (2 * h);
    weakest = std::min(weakest, slope);
  }
  const Eigen::Vector3d r(0, 0, options.probe_step_theta);
  result.rotation_slope =
      (cost(best + r) + cost(best - r) - 2 * best_value) / (2 * options.probe_step_theta);
  result.evaluations += 10;
  result.translation_slope = weakest;
  result.low_confidence = weakest < options.min_translation_slope;
  return result;
}

}  // namespace cartomatic::mapping
