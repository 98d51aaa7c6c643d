#include "shared/core/ray_casting.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <limits>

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
  b.dir = Eigen::Vector2d(std::cos(angle), std::sin(angle));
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

void RayCaster::CastScan(const Eigen::Vector2d& origin, double start_angle, double increment,
                         double max_range, std::span<float> ranges) const {
  CARTO_CHECK(max_range >= 0.0);
  const RayStart start = Start(origin);
  if (!start.inside) {
    std::fill(ranges.begin(), ranges.end(), 0.0f);
    return;
  }
  // Beam set-ups first, a batch at a time: sines, cosines and divisions
  // pipeline there, out of the latency chain of each traversal.
  constexpr size_t kBatch = 64;
  Beam beams[kBatch];
  for (size_t first = 0; first < ranges.size(); first += kBatch) {
    const size_t n = std::min(kBatch, ranges.size() - first);
    for (size_t k = 0; k < n; ++k) {
      beams[k] = MakeBeam(start, start_angle + (first + k) * increment, max_range);
    }
    for (size_t k = 0; k < n; ++k) {
      ranges[first + k] = static_cast<float>(Trace<true>(start, beams[k], max_range).range);
    }
  }
}

}  // namespace cartomatic
