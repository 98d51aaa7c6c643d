#include "shared/core/ray_casting.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define CARTOMATIC_RAY_AVX2 1
#endif

#include "shared/core/distance_map.h"

namespace cartomatic {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Clearance codes (one byte per cell keeps the map in L2: measured ~10%
// faster than float): 0 = wall, q >= 1 = a clearance of (q - 1) / 4 cells,
// rounded down, at most 63.25 cells.
constexpr uint8_t kWallCode = 0;
constexpr double kCellsPerCode = 0.25;
constexpr int kMaxCode = 254;
// Taken off every clearance. Covers the rounding of the square root and the
// ~1e-12 cell by which the rounded traversal may stray from the true ray at a
// near-exact corner crossing.
constexpr double kClearanceMargin = 1e-3;
// Below 2 cells an exact step is cheaper than a jump (measured with
// tests/bench/raycast_bench on hospital_section; 1.5 to 4 are all alike).
constexpr uint8_t kMinJumpCode = 1 + 8;
// Direction components smaller than this are treated as zero so that 1/d and
// every crossing parameter stay finite (cos and sin never return such values
// for angles that are not themselves tiny).
constexpr double kTinyDirection = 1e-300;

// A beam's direction: the one expression every path uses, so that CastScan's
// beams are bit for bit CastExact's.
Eigen::Vector2d Direction(double angle) { return {std::cos(angle), std::sin(angle)}; }

}  // namespace

RayCaster::RayCaster(Grid2D<uint8_t> walls) : walls_(std::move(walls)) {
  const int w = walls_.width();
  const int h = walls_.height();
  // A ray longer than width + height cells has left the grid (a wall) anyway;
  // the clamp keeps the end cell's index far from int overflow.
  max_length_ = (w + h + 2) * walls_.limits().resolution();
  stride_ = w + 2;
  const size_t padded_cells = size_t(w + 2) * size_t(h + 2);
  padded_walls_.assign(padded_cells, 1);
  clearance_.assign(padded_cells, kWallCode);
  if (w == 0 || h == 0) return;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      padded_walls_[size_t(j + 1) * stride_ + i + 1] = walls_.at(i, j) != 0;
    }
  }
  // Cells that touch (8-neighbourhood) a wall or the outside ring. Per axis,
  // min over a in {-1, 0, 1} of |d - a| is max(|d| - 1, 0), so the distance
  // between cell centres from a cell to this set is exactly the gap between
  // the cell's square and the nearest wall square: the exact DT of the dilated
  // mask is the best per-cell clearance, better than sqrt(DT) - sqrt(2).
  Grid2D<uint8_t> touching(walls_.limits(), 0);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      bool any = false;
      for (int dj = 0; dj <= 2 && !any; ++dj) {
        for (int di = 0; di <= 2 && !any; ++di) {
          any = padded_walls_[size_t(j + dj) * stride_ + i + di] != 0;
        }
      }
      touching.at(i, j) = any;
    }
  }
  const Grid2D<float> sq = SquaredDistanceTransform(touching);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const size_t k = size_t(j + 1) * stride_ + i + 1;
      if (padded_walls_[k]) continue;
      const double gap = std::sqrt(static_cast<double>(sq.at(i, j))) - kClearanceMargin;
      clearance_[k] = static_cast<uint8_t>(
          1 + std::min<double>(kMaxCode - 1, std::floor(std::max(0.0, gap) / kCellsPerCode)));
    }
  }
}

float RayCaster::Clearance(const CellIndex& c) const {
  const uint8_t code =
      walls_.Contains(c) ? clearance_[size_t(c.y() + 1) * stride_ + c.x() + 1] : kWallCode;
  return code == kWallCode ? -1.0f : static_cast<float>((code - 1) * kCellsPerCode);
}

RayCaster::RayStart RayCaster::Start(const Eigen::Vector2d& origin) const {
  RayStart s;
  s.origin = origin;
  s.grid = walls_.limits().WorldToGrid(origin);
  s.cell =
      CellIndex(static_cast<int>(std::floor(s.grid.x())), static_cast<int>(std::floor(s.grid.y())));
  s.inside = walls_.Contains(s.cell);
  return s;
}

RayCaster::Beam RayCaster::MakeBeam(const RayStart& start, double angle, double max_range) const {
  Beam b;
  b.dir = Direction(angle);
  for (int k = 0; k < 2; ++k) {
    if (std::abs(b.dir[k]) < kTinyDirection) b.dir[k] = 0.0;
    b.inv[k] = b.dir[k] != 0.0 ? 1.0 / b.dir[k] : 0.0;
  }
  const Eigen::Vector2d g1 =
      walls_.limits().WorldToGrid(start.origin + std::min(max_range, max_length_) * b.dir);
  b.last = CellIndex(static_cast<int>(std::floor(g1.x())), static_cast<int>(std::floor(g1.y())));
  return b;
}

// The Amanatides & Woo (1987) traversal, with two deliberate choices:
//  - the parameter of the next x (y) edge is (edge - start) / dir recomputed
//    from the integer edge coordinate instead of accumulated by t += delta, so
//    the chain is a merge of two sorted sequences of crossing parameters and
//    the state at any cell is a pure function of that cell;
//  - as in grid_traversal.h, the number of steps per axis is counted, so the
//    chain ends exactly at the end point's cell.
// With kJump, in a cell of clearance c the ray skips to parameter
// t_exit + c: every point of the ray between the cell's exit point and there
// is closer than c to the cell, so every cell the chain passes meanwhile is
// free (the margin in c absorbs rounding). The state at the landing cell is
// "all crossings with parameter < t consumed", a prefix of the merge, i.e.
// exactly the state CastExact reaches there: the results are identical.
template <bool kJump>
RayHit RayCaster::Trace(const RayStart& start, const Beam& beam, double max_range) const {
  const Eigen::Vector2d& dir = beam.dir;
  const Eigen::Vector2d& g0 = start.grid;
  int cx = start.cell.x();
  int cy = start.cell.y();
  const int last_x = beam.last.x();
  const int last_y = beam.last.y();
  const int step_x = dir.x() > 0 ? 1 : -1;
  const int step_y = dir.y() > 0 ? 1 : -1;
  int remaining_x = std::abs(last_x - cx);
  int remaining_y = std::abs(last_y - cy);
  const double inv_x = beam.inv.x();
  const double inv_y = beam.inv.y();
  // Parameter (cells along the ray) at which it leaves column `col` / row
  // `row`: the right edge col + 1 going right, the left edge col going left.
  const int exit_x = step_x > 0 ? 1 : 0;
  const int exit_y = step_y > 0 ? 1 : 0;
  auto t_exit_x = [&](int col) { return (double(col + exit_x) - g0.x()) * inv_x; };
  auto t_exit_y = [&](int row) { return (double(row + exit_y) - g0.y()) * inv_y; };
  // An axis with no step left never wins the comparison.
  double t_x = remaining_x > 0 ? t_exit_x(cx) : kInf;
  double t_y = remaining_y > 0 ? t_exit_y(cy) : kInf;
  const ptrdiff_t stride = stride_;
  ptrdiff_t index = (cy + 1) * stride + cx + 1;
  for (;;) {
    if constexpr (kJump) {
      const uint8_t code = clearance_[index];
      if (code == kWallCode) break;
      if (remaining_x + remaining_y == 0) return RayHit{max_range, false, CellIndex(0, 0)};
      if (code >= kMinJumpCode) {
        const double t = std::min(t_x, t_y) + (code - 1) * kCellsPerCode;
        // Per axis, the first column (row) whose exit parameter is >= t, or
        // the last one. The loops start from a geometric guess and correct
        // it, so the guess may be rounded anyhow (truncation, not floor: the
        // point at t is in the grid).
        if (remaining_x > 0) {
          int col = static_cast<int>(g0.x() + t * dir.x());
          col = step_x > 0 ? std::clamp(col, cx, last_x) : std::clamp(col, last_x, cx);
          while (col != last_x && t_exit_x(col) < t) col += step_x;
          while (col != cx && t_exit_x(col - step_x) >= t) col -= step_x;
          cx = col;
          remaining_x = std::abs(last_x - cx);
          t_x = remaining_x > 0 ? t_exit_x(cx) : kInf;
        }
        if (remaining_y > 0) {
          int row = static_cast<int>(g0.y() + t * dir.y());
          row = step_y > 0 ? std::clamp(row, cy, last_y) : std::clamp(row, last_y, cy);
          while (row != last_y && t_exit_y(row) < t) row += step_y;
          while (row != cy && t_exit_y(row - step_y) >= t) row -= step_y;
          cy = row;
          remaining_y = std::abs(last_y - cy);
          t_y = remaining_y > 0 ? t_exit_y(cy) : kInf;
        }
        index = (cy + 1) * stride + cx + 1;
        continue;
      }
    } else {
      if (padded_walls_[index]) break;
      if (remaining_x + remaining_y == 0) return RayHit{max_range, false, CellIndex(0, 0)};
    }
    // Ties go to y, as in grid_traversal.h.
    if (t_x < t_y) {
      cx += step_x;
      index += step_x;
      t_x = --remaining_x > 0 ? t_exit_x(cx) : kInf;
    } else {
      cy += step_y;
      index += step_y * stride;
      t_y = --remaining_y > 0 ? t_exit_y(cy) : kInf;
    }
  }
  // Entry distance: the larger of the two slab entry parameters (0 in the
  // start cell, whose entry edges lie behind the origin).
  double t = 0.0;
  if (dir.x() != 0.0) t = std::max(t, t_exit_x(cx - step_x));
  if (dir.y() != 0.0) t = std::max(t, t_exit_y(cy - step_y));
  return RayHit{std::min(max_range, t * walls_.limits().resolution()), true, CellIndex(cx, cy)};
}

RayHit RayCaster::CastExact(const Eigen::Vector2d& origin, double angle, double max_range) const {
  CARTO_CHECK(max_range >= 0.0);
  const RayStart start = Start(origin);
  if (!start.inside) return RayHit{0.0, true, start.cell};
  return Trace<false>(start, MakeBeam(start, angle, max_range), max_range);
}

RayHit RayCaster::Cast(const Eigen::Vector2d& origin, double angle, double max_range) const {
  CARTO_CHECK(max_range >= 0.0);
  const RayStart start = Start(origin);
  if (!start.inside) return RayHit{0.0, true, start.cell};
  return Trace<true>(start, MakeBeam(start, angle, max_range), max_range);
}

#ifdef CARTOMATIC_RAY_AVX2
namespace {

// The four lanes' inputs and outputs, in plain arrays.
struct FourLanes {
  double grid[2];  // Origin, grid coordinates.
  int cell[2];     // Origin cell.
  double dir[2][4];
  double inv[2][4];
  int last[2][4];
};
}  // namespace

// clang (the fuzz build, deploy/fuzz.sh) has no GCC target pragma: the same
// through its attribute pragma.
#if defined(__clang__)
#pragma clang attribute push(__attribute__((target("avx2"))), apply_to = function)
#else
#pragma GCC push_options
#pragma GCC target("avx2")
#endif
namespace {

// Lambdas do not inherit the target pragma in GCC 12, hence these helpers.
inline __m128i To32(__m256d m) {
  const __m256i perm = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
  return _mm256_castsi256_si128(_mm256_permutevar8x32_epi32(_mm256_castpd_si256(m), perm));
}
inline __m256d To64(__m128i m) { return _mm256_castsi256_pd(_mm256_cvtepi32_epi64(m)); }

// One axis of the traversal in four lanes.
struct AxisLanes {
  __m256d g0;    // Grid coordinate of the origin.
  __m256d dir;   // Direction component.
  __m256d inv;   // 1 / dir, 0 where dir is 0.
  __m128i last;  // The end cell's coordinate.
  __m128i step;  // +-1.
  __m128i exit;  // 1 going up, 0 going down.

  // Trace's t_exit: (edge - g0) * inv, the same two operations.
  __m256d Exit(__m128i cell) const {
    return _mm256_mul_pd(_mm256_sub_pd(_mm256_cvtepi32_pd(_mm_add_epi32(cell, exit)), g0), inv);
  }
  // remaining > 0 ? Exit(cell) : inf.
  __m256d Next(__m128i cell, __m128i remaining) const {
    return _mm256_blendv_pd(_mm256_set1_pd(kInf), Exit(cell),
                            To64(_mm_cmpgt_epi32(remaining, _mm_setzero_si128())));
  }
  // Trace's jump on this axis for the `moving` lanes: the first cell whose
  // exit parameter is >= t, or the last one, from a truncated guess clamped to
  // [cell, last] and corrected forwards then backwards.
  __m128i Land(__m128i cell, __m256d t, __m128i moving) const {
    __m128i col = _mm256_cvttpd_epi32(_mm256_add_pd(g0, _mm256_mul_pd(t, dir)));
    const __m128i lo = _mm_min_epi32(cell, last);
    const __m128i hi = _mm_max_epi32(cell, last);
    col = _mm_blendv_epi8(cell, _mm_min_epi32(_mm_max_epi32(col, lo), hi), moving);
    for (;;) {
      const __m128i more =
          _mm_andnot_si128(_mm_cmpeq_epi32(col, last),
                           _mm_and_si128(moving, To32(_mm256_cmp_pd(Exit(col), t, _CMP_LT_OQ))));
      if (_mm_testz_si128(more, more)) break;
      col = _mm_add_epi32(col, _mm_and_si128(more, step));
    }
    for (;;) {
      const __m128i back = _mm_sub_epi32(col, step);
      const __m128i less =
          _mm_andnot_si128(_mm_cmpeq_epi32(col, cell),
                           _mm_and_si128(moving, To32(_mm256_cmp_pd(Exit(back), t, _CMP_GE_OQ))));
      if (_mm_testz_si128(less, less)) break;
      col = _mm_blendv_epi8(col, back, less);
    }
    return col;
  }
};

AxisLanes MakeAxis(double g0, const double dir[4], const double inv[4], const int last[4]) {
  AxisLanes a;
  a.g0 = _mm256_set1_pd(g0);
  a.dir = _mm256_loadu_pd(dir);
  a.inv = _mm256_loadu_pd(inv);
  a.last = _mm_loadu_si128(reinterpret_cast<const __m128i*>(last));
  const __m128i one = _mm_set1_epi32(1);
  a.exit = _mm_and_si128(To32(_mm256_cmp_pd(a.dir, _mm256_setzero_pd(), _CMP_GT_OQ)), one);
  a.step = _mm_sub_epi32(_mm_add_epi32(a.exit, a.exit), one);  // dir > 0 ? 1 : -1.
  return a;
}

// Four beams of Trace<true> in lock step (issue 17 §2). Every lane evaluates
// the same expressions as the scalar code, in the same IEEE double operations
// (int -> double conversions are exact, (edge - g0) * inv is one subtraction
// and one multiplication, no FMA: the target is "avx2" only), and takes the
// branch the scalar code would take, as a mask: so each lane visits the same
// cells and ends in the same cell (RayCaster::TraceFour turns that into the
// range with the scalar formula). Lanes that are done keep their state until
// all four are. No Eigen or other inline templates in here: compiled for AVX2,
// they could be picked by the linker for the whole program.
struct LaneState {
  AxisLanes ax, ay;
  __m128i cx, cy, remaining_x, remaining_y;
  __m128i index;     // Of (cx, cy) in the padded grid, kept up to date.
  __m128i row_step;  // ay.step * stride: the index change of a y step.
  __m256d t_x, t_y;
  __m128i active, hit;
};

// (cy + 1) * stride + cx + 1.
inline __m128i PaddedIndex(__m128i cx, __m128i cy, __m128i stride) {
  const __m128i one = _mm_set1_epi32(1);
  return _mm_add_epi32(_mm_mullo_epi32(_mm_add_epi32(cy, one), stride), _mm_add_epi32(cx, one));
}

LaneState StartLanes(const FourLanes& in, __m128i stride) {
  LaneState s;
  s.ax = MakeAxis(in.grid[0], in.dir[0], in.inv[0], in.last[0]);
  s.ay = MakeAxis(in.grid[1], in.dir[1], in.inv[1], in.last[1]);
  s.cx = _mm_set1_epi32(in.cell[0]);
  s.cy = _mm_set1_epi32(in.cell[1]);
  s.remaining_x = _mm_abs_epi32(_mm_sub_epi32(s.ax.last, s.cx));
  s.remaining_y = _mm_abs_epi32(_mm_sub_epi32(s.ay.last, s.cy));
  s.t_x = s.ax.Next(s.cx, s.remaining_x);
  s.t_y = s.ay.Next(s.cy, s.remaining_y);
  s.index = PaddedIndex(s.cx, s.cy, stride);
  s.row_step = _mm_mullo_epi32(s.ay.step, stride);
  s.active = _mm_set1_epi32(-1);
  s.hit = _mm_setzero_si128();
  return s;
}

// One iteration of Trace's loop in every lane; false once all lanes are done.
__attribute__((always_inline)) inline bool Advance(LaneState& s, const uint8_t* clearance,
                                                   __m128i stride) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i one = _mm_set1_epi32(1);
  const __m128i index = s.index;
  // Four scalar loads: faster than vpgatherdd on this machine's AMD cores.
  const __m128i code = _mm_setr_epi32(
      clearance[_mm_cvtsi128_si32(index)], clearance[_mm_extract_epi32(index, 1)],
      clearance[_mm_extract_epi32(index, 2)], clearance[_mm_extract_epi32(index, 3)]);
  const __m128i wall = _mm_and_si128(s.active, _mm_cmpeq_epi32(code, zero));
  s.hit = _mm_or_si128(s.hit, wall);
  s.active = _mm_andnot_si128(wall, s.active);
  // No step left: a miss.
  s.active = _mm_andnot_si128(_mm_cmpeq_epi32(_mm_add_epi32(s.remaining_x, s.remaining_y), zero),
                              s.active);
  if (_mm_testz_si128(s.active, s.active)) return false;
  const __m128i jump =
      _mm_and_si128(s.active, _mm_cmpgt_epi32(code, _mm_set1_epi32(kMinJumpCode - 1)));
  const __m128i step = _mm_andnot_si128(jump, s.active);
  if (!_mm_testz_si128(jump, jump)) {
    const __m256d t = _mm256_add_pd(
        _mm256_min_pd(s.t_x, s.t_y),
        _mm256_mul_pd(_mm256_cvtepi32_pd(_mm_sub_epi32(code, one)), _mm256_set1_pd(kCellsPerCode)));
    const __m128i move_x = _mm_and_si128(jump, _mm_cmpgt_epi32(s.remaining_x, zero));
    const __m128i move_y = _mm_and_si128(jump, _mm_cmpgt_epi32(s.remaining_y, zero));
    s.cx = _mm_blendv_epi8(s.cx, s.ax.Land(s.cx, t, move_x), move_x);
    s.cy = _mm_blendv_epi8(s.cy, s.ay.Land(s.cy, t, move_y), move_y);
    const __m128i rem_x = _mm_abs_epi32(_mm_sub_epi32(s.ax.last, s.cx));
    const __m128i rem_y = _mm_abs_epi32(_mm_sub_epi32(s.ay.last, s.cy));
    s.t_x = _mm256_blendv_pd(s.t_x, s.ax.Next(s.cx, rem_x), To64(move_x));
    s.t_y = _mm256_blendv_pd(s.t_y, s.ay.Next(s.cy, rem_y), To64(move_y));
    s.remaining_x = _mm_blendv_epi8(s.remaining_x, rem_x, move_x);
    s.remaining_y = _mm_blendv_epi8(s.remaining_y, rem_y, move_y);
    s.index = _mm_blendv_epi8(s.index, PaddedIndex(s.cx, s.cy, stride), jump);
  }
  if (!_mm_testz_si128(step, step)) {
    // Ties go to y.
    const __m128i x_first = To32(_mm256_cmp_pd(s.t_x, s.t_y, _CMP_LT_OQ));
    const __m128i sx = _mm_and_si128(step, x_first);
    const __m128i sy = _mm_andnot_si128(x_first, step);
    s.cx = _mm_add_epi32(s.cx, _mm_and_si128(sx, s.ax.step));
    s.cy = _mm_add_epi32(s.cy, _mm_and_si128(sy, s.ay.step));
    s.remaining_x = _mm_add_epi32(s.remaining_x, sx);  // sx is -1 where stepping.
    s.remaining_y = _mm_add_epi32(s.remaining_y, sy);
    // One step on one axis: no multiplication in the loop's latency chain.
    s.index = _mm_add_epi32(
        s.index, _mm_or_si128(_mm_and_si128(sx, s.ax.step), _mm_and_si128(sy, s.row_step)));
    s.t_x = _mm256_blendv_pd(s.t_x, s.ax.Next(s.cx, s.remaining_x), To64(sx));
    s.t_y = _mm256_blendv_pd(s.t_y, s.ay.Next(s.cy, s.remaining_y), To64(sy));
  }
  return true;
}

// Trace's range for the four lanes: max_range for a miss, else the entry
// distance, the larger of the slab entry parameters (0 in the start cell),
// in the scalar code's operations and with its tie rules (std::max(t, c)
// keeps t on equality, as _mm256_max_pd(c, t) does; std::min(max_range, r)
// keeps max_range, as _mm256_min_pd(r, max_range) does).
void Finish(const LaneState& s, double max_range, double resolution, float* ranges) {
  const __m128i one = _mm_set1_epi32(1);
  __m256d t = _mm256_setzero_pd();
  const AxisLanes* axes[2] = {&s.ax, &s.ay};
  const __m128i cells[2] = {s.cx, s.cy};
  for (int a = 0; a < 2; ++a) {
    const AxisLanes& ax = *axes[a];
    // The entry edge: cell - step + exit = cell + 1 - exit.
    const __m128i edge = _mm_sub_epi32(_mm_add_epi32(cells[a], one), ax.exit);
    const __m256d entry = _mm256_mul_pd(_mm256_sub_pd(_mm256_cvtepi32_pd(edge), ax.g0), ax.inv);
    const __m256d moving = _mm256_cmp_pd(ax.dir, _mm256_setzero_pd(), _CMP_NEQ_OQ);
    t = _mm256_blendv_pd(t, _mm256_max_pd(entry, t), moving);
  }
  const __m256d limit = _mm256_set1_pd(max_range);
  const __m256d range = _mm256_blendv_pd(
      limit, _mm256_min_pd(_mm256_mul_pd(t, _mm256_set1_pd(resolution)), limit), To64(s.hit));
  _mm_storeu_ps(ranges, _mm256_cvtpd_ps(range));
}

// What MakeBeam computes from a direction, for four beams in AVX2 lanes, in
// the same IEEE double operations (a division stays a division, no FMA):
// components below kTinyDirection zeroed, inv = 1 / dir (0 where dir is 0),
// the end cell floor((origin + length * dir - map_origin) / resolution).
struct BeamSetUp {
  double origin[2];      // World.
  double map_origin[2];  // MapLimits::origin().
  double resolution;
  double length;  // min(max_range, max_length_).
};
void SetUpFourBeams(const BeamSetUp& set_up, const double* dir_x, const double* dir_y,
                    FourLanes* lanes) {
  const __m256d sign = _mm256_set1_pd(-0.0);
  const __m256d tiny = _mm256_set1_pd(kTinyDirection);
  const __m256d zero = _mm256_setzero_pd();
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d length = _mm256_set1_pd(set_up.length);
  const __m256d resolution = _mm256_set1_pd(set_up.resolution);
  const double* dirs[2] = {dir_x, dir_y};
  for (int a = 0; a < 2; ++a) {
    __m256d d = _mm256_loadu_pd(dirs[a]);
    d = _mm256_andnot_pd(_mm256_cmp_pd(_mm256_andnot_pd(sign, d), tiny, _CMP_LT_OQ), d);
    const __m256d nonzero = _mm256_cmp_pd(d, zero, _CMP_NEQ_OQ);
    _mm256_storeu_pd(lanes->dir[a], d);
    _mm256_storeu_pd(lanes->inv[a], _mm256_and_pd(nonzero, _mm256_div_pd(one, d)));
    const __m256d end = _mm256_add_pd(_mm256_set1_pd(set_up.origin[a]), _mm256_mul_pd(length, d));
    const __m256d grid =
        _mm256_div_pd(_mm256_sub_pd(end, _mm256_set1_pd(set_up.map_origin[a])), resolution);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(lanes->last[a]),
                     _mm256_cvttpd_epi32(_mm256_floor_pd(grid)));
  }
}

// Two groups of four, interleaved so that one group's loads and compares
// overlap the other's.
void TraceEightLanes(const FourLanes in[2], const uint8_t* clearance, int stride_cells,
                     double max_range, double resolution, float* ranges) {
  const __m128i stride = _mm_set1_epi32(stride_cells);
  LaneState a = StartLanes(in[0], stride);
  LaneState b = StartLanes(in[1], stride);
  bool more_a = true, more_b = true;
  while (more_a && more_b) {
    more_a = Advance(a, clearance, stride);
    more_b = Advance(b, clearance, stride);
  }
  while (more_a) more_a = Advance(a, clearance, stride);
  while (more_b) more_b = Advance(b, clearance, stride);
  Finish(a, max_range, resolution, ranges);
  Finish(b, max_range, resolution, ranges + 4);
}

}  // namespace
#if defined(__clang__)
#pragma clang attribute pop
#else
#pragma GCC pop_options
#endif

void RayCaster::TraceEight(const RayStart& start, const double* dir_x, const double* dir_y,
                           double max_range, float* ranges) const {
  BeamSetUp set_up;
  for (int a = 0; a < 2; ++a) {
    set_up.origin[a] = start.origin[a];
    set_up.map_origin[a] = walls_.limits().origin()[a];
  }
  set_up.resolution = walls_.limits().resolution();
  set_up.length = std::min(max_range, max_length_);
  FourLanes in[2];
  for (int g = 0; g < 2; ++g) {
    for (int a = 0; a < 2; ++a) {
      in[g].grid[a] = start.grid[a];
      in[g].cell[a] = start.cell[a];
    }
    SetUpFourBeams(set_up, dir_x + 4 * g, dir_y + 4 * g, &in[g]);
  }
  TraceEightLanes(in, clearance_.data(), stride_, max_range, set_up.resolution, ranges);
}
#endif

void RayCaster::CastScan(const Eigen::Vector2d& origin, double start_angle, double increment,
                         double max_range, std::span<float> ranges) const {
  CARTO_CHECK(max_range >= 0.0);
  const RayStart start = Start(origin);
  if (!start.inside) {
    std::fill(ranges.begin(), ranges.end(), 0.0f);
    return;
  }
  // Directions first, a batch at a time: sines and cosines pipeline there,
  // out of the latency chain of each traversal; the rest of the set-up is
  // done 4 beams at a time in TraceEight.
  constexpr size_t kBatch = 64;
  double dir_x[kBatch];
  double dir_y[kBatch];
  for (size_t first = 0; first < ranges.size(); first += kBatch) {
    const size_t n = std::min(kBatch, ranges.size() - first);
    size_t k = 0;
#ifdef CARTOMATIC_RAY_AVX2
    static const bool avx2 = __builtin_cpu_supports("avx2");
    if (avx2) {
      const size_t eights = n / 8 * 8;
      for (size_t b = 0; b < eights; ++b) {
        const Eigen::Vector2d d = Direction(start_angle + (first + b) * increment);
        dir_x[b] = d.x();
        dir_y[b] = d.y();
      }
      for (; k < eights; k += 8) {
        TraceEight(start, &dir_x[k], &dir_y[k], max_range, &ranges[first + k]);
      }
    }
#endif
    for (; k < n; ++k) {
      const Beam beam = MakeBeam(start, start_angle + (first + k) * increment, max_range);
      ranges[first + k] = static_cast<float>(Trace<true>(start, beam, max_range).range);
    }
  }
}

}  // namespace cartomatic
