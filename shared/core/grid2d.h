// A dense 2D array of values laid out by a MapLimits. The common container of
// floor plans, distance maps, wire-format occupancy and wavefronts.
#ifndef CARTOMATIC_SHARED_CORE_GRID2D_H_
#define CARTOMATIC_SHARED_CORE_GRID2D_H_

#include <algorithm>
#include <vector>

#include "shared/core/map_limits.h"

namespace cartomatic {

template <typename T>
class Grid2D {
 public:
  Grid2D() = default;
  Grid2D(const MapLimits& limits, T fill)
      : limits_(limits), cells_(static_cast<size_t>(limits.num_cells()), fill) {}

  const MapLimits& limits() const { return limits_; }
  int width() const { return limits_.width(); }
  int height() const { return limits_.height(); }
  bool Contains(const CellIndex& c) const { return limits_.Contains(c); }

  // REQUIRES: Contains(c).
  const T& at(const CellIndex& c) const { return cells_[limits_.Index(c)]; }
  T& at(const CellIndex& c) { return cells_[limits_.Index(c)]; }
  const T& at(int i, int j) const { return cells_[size_t(j) * limits_.width() + i]; }
  T& at(int i, int j) { return cells_[size_t(j) * limits_.width() + i]; }

  // Returns `outside` for cells out of the grid.
  T ValueOr(const CellIndex& c, T outside) const { return Contains(c) ? at(c) : outside; }

  const std::vector<T>& data() const { return cells_; }
  std::vector<T>& data() { return cells_; }
  void Fill(T value) { std::fill(cells_.begin(), cells_.end(), value); }

 private:
  MapLimits limits_;
  std::vector<T> cells_;
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_GRID2D_H_
