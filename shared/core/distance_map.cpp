#include "shared/core/distance_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cartomatic {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// 1D squared distance transform of sampled function f (Felzenszwalb &
// Huttenlocher, Algorithm "DT(f)"): d[q] = min_p (q - p)² + f[p].
// v, z: scratch of size n and n + 1.
// The parabola intersections are computed in double: in float, q² + f loses
// integer exactness past 4096 cells, which could misorder the lower envelope.
void Dt1d(const float* f, int n, float* d, int* v, double* z) {
  // Only finite samples are parabolas; +inf ones never win.
  int first = 0;
  while (first < n && f[first] == kInf) ++first;
  if (first == n) {
    std::fill(d, d + n, kInf);
    return;
  }
  auto intersect = [f](int q, int p) {
    return ((double(f[q]) + double(q) * q) - (double(f[p]) + double(p) * p)) / (2.0 * (q - p));
  };
  int k = 0;
  v[0] = first;
  constexpr double kInfD = std::numeric_limits<double>::infinity();
  z[0] = -kInfD;
  z[1] = kInfD;
  for (int q = first + 1; q < n; ++q) {
    if (f[q] == kInf) continue;
    double s = intersect(q, v[k]);
    while (s <= z[k]) {  // z[0] = -inf ends the loop at k = 0.
      --k;
      s = intersect(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInfD;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < double(q)) ++k;
    const double dq = double(q - v[k]);
    d[q] = static_cast<float>(dq * dq + f[v[k]]);
  }
}

}  // namespace

Grid2D<float> SquaredDistanceTransform(const Grid2D<uint8_t>& obstacles) {
  const int w = obstacles.width();
  const int h = obstacles.height();
  Grid2D<float> out(obstacles.limits(), kInf);
  const int n = std::max(w, h);
  std::vector<float> f(n), d(n);
  std::vector<double> z(n + 1);
  std::vector<int> v(n);
  // Columns (along j) first, then rows (along i).
  for (int i = 0; i < w; ++i) {
    for (int j = 0; j < h; ++j) f[j] = obstacles.at(i, j) ? 0.0f : kInf;
    Dt1d(f.data(), h, d.data(), v.data(), z.data());
    for (int j = 0; j < h; ++j) out.at(i, j) = d[j];
  }
  for (int j = 0; j < h; ++j) {
    float* row = &out.at(0, j);
    std::copy_n(row, w, f.begin());
    Dt1d(f.data(), w, row, v.data(), z.data());
  }
  return out;
}

DistanceLut::DistanceLut(int radius_cells) : radius_cells_(radius_cells) {
  CARTO_CHECK(radius_cells >= 0);
  const int r2 = radius_cells * radius_cells;
  for (int dy = -radius_cells; dy <= radius_cells; ++dy) {
    for (int dx = -radius_cells; dx <= radius_cells; ++dx) {
      const int d2 = dx * dx + dy * dy;
      if (d2 > r2) continue;
      entries_.push_back({dx, dy, std::sqrt(static_cast<float>(d2))});
    }
  }
  std::sort(entries_.begin(), entries_.end(),
            [](const Entry& a, const Entry& b) { return a.distance_cells < b.distance_cells; });
}

DistanceMap::DistanceMap(const MapLimits& limits, double max_distance)
    : max_distance_(max_distance),
      max_distance_f_(static_cast<float>(max_distance)),
      distance_(limits, static_cast<float>(max_distance)),
      obstacles_(limits, 0) {
  CARTO_CHECK(max_distance >= limits.resolution());
}

DistanceMap DistanceMap::ComputeExact(const Grid2D<uint8_t>& obstacles, double max_distance) {
  DistanceMap map(obstacles.limits(), max_distance);
  const Grid2D<float> sq = SquaredDistanceTransform(obstacles);
  const double res = obstacles.limits().resolution();
  for (size_t k = 0; k < sq.data().size(); ++k) {
    const double d = std::sqrt(static_cast<double>(sq.data()[k])) * res;
    map.distance_.data()[k] = static_cast<float>(std::min(d, max_distance));
    map.obstacles_.data()[k] = obstacles.data()[k] != 0;
  }
  return map;
}

const DistanceLut& DistanceMap::Lut() {
  // The epsilon keeps 0.3 / 0.05 = 5.999... from losing the last ring.
  if (!lut_)
    lut_.emplace(static_cast<int>(std::floor(max_distance_ / limits().resolution() + 1e-9)));
  return *lut_;
}

void DistanceMap::Stamp(const CellIndex& c, int i_min, int i_max, int j_min, int j_max) {
  const int r = Lut().radius_cells();
  const int side = 2 * r + 1;
  if (disc_.empty()) {
    // The look-up table as a dense square (cells beyond the radius hold the
    // maximum, a no-op under min), so that a stamp is a few contiguous rows.
    const float res = static_cast<float>(limits().resolution());
    disc_.assign(static_cast<size_t>(side) * side, max_distance_f_);
    for (const DistanceLut::Entry& e : Lut().entries()) {
      disc_[static_cast<size_t>(e.dy + r) * side + (e.dx + r)] =
          std::min(e.distance_cells * res, max_distance_f_);
    }
  }
  const int x0 = std::max(i_min, c.x() - r), x1 = std::min(i_max, c.x() + r);
  const int y0 = std::max(j_min, c.y() - r), y1 = std::min(j_max, c.y() + r);
  for (int j = y0; j <= y1; ++j) {
    float* row = &distance_.at(0, j);
    const float* lut = &disc_[static_cast<size_t>(j - c.y() + r) * side + r - c.x()];
    for (int i = x0; i <= x1; ++i) row[i] = std::min(row[i], lut[i]);
  }
  if (sub_cell_points()) StampPoint(c, i_min, i_max, j_min, j_max);
}

Eigen::Vector2d CellHits::Normal(int min_hits, double max_ratio) const {
  if (n < std::max(min_hits, 2)) return Eigen::Vector2d::Zero();
  const Eigen::Vector2d m = Mean();
  const double a = sxx / n - m.x() * m.x(), b = sxy / n - m.x() * m.y(),
               c = syy / n - m.y() * m.y();
  // Eigenvalues of [[a, b], [b, c]].
  const double half_trace = 0.5 * (a + c);
  const double root = std::sqrt(std::max(0.0, 0.25 * (a - c) * (a - c) + b * b));
  const double major = half_trace + root, minor = std::max(0.0, half_trace - root);
  if (!(major > 1e-12) || minor > max_ratio * major) return Eigen::Vector2d::Zero();
  // The minor axis: perpendicular to the major eigenvector (b, major - a) or (major - c, b).
  Eigen::Vector2d v = std::abs(a - major) > std::abs(c - major) ? Eigen::Vector2d(b, major - a)
                                                                : Eigen::Vector2d(major - c, b);
  if (!(v.norm() > 1e-15)) v = a >= c ? Eigen::Vector2d(1, 0) : Eigen::Vector2d(0, 1);
  v.normalize();
  return Eigen::Vector2d(-v.y(), v.x());
}

void DistanceMap::EnableSubCellPoints() {
  if (sub_cell_points()) return;
  const size_t n = static_cast<size_t>(limits().num_cells());
  points_.assign(kPointStride * n, kNoNearestPoint);
  nearest_.assign(kPointStride * n, kNoNearestPoint);
  nearest_d2_.assign(n, std::numeric_limits<float>::infinity());
  // Obstacles already stamped get their cell centres.
  for (int j = 0; j < limits().height(); ++j) {
    for (int i = 0; i < limits().width(); ++i) {
      if (!obstacles_.at(i, j)) continue;
      SetPoint(CellIndex(i, j), limits().CellCenter(CellIndex(i, j)), Eigen::Vector2d::Zero());
      StampPoint(CellIndex(i, j), 0, limits().width() - 1, 0, limits().height() - 1);
    }
  }
}

void DistanceMap::SetPoint(const CellIndex& c, const Eigen::Vector2d& point,
                           const Eigen::Vector2d& normal) {
  const Eigen::Vector2d g = limits().WorldToGrid(point);
  // Within half a cell of the cell (a surface fitted over its neighbours may
  // pass just outside it).
  float* q = &points_[kPointStride * Index(c.x(), c.y())];
  q[0] = static_cast<float>(std::clamp(g.x(), c.x() - 0.5, c.x() + 1.5));
  q[1] = static_cast<float>(std::clamp(g.y(), c.y() - 0.5, c.y() + 1.5));
  const double norm = normal.norm();
  const bool unit = norm > 1e-6;
  q[2] = unit ? static_cast<float>(normal.x() / norm) : 0.0f;
  q[3] = unit ? static_cast<float>(normal.y() / norm) : 0.0f;
}

void DistanceMap::AddObstacle(const CellIndex& c) { AddObstacle(c, limits().CellCenter(c)); }

void DistanceMap::AddObstacle(const CellIndex& c, const Eigen::Vector2d& point,
                              const Eigen::Vector2d& normal) {
  if (!distance_.Contains(c)) return;
  obstacles_.at(c) = 1;
  if (sub_cell_points()) SetPoint(c, point, normal);
  Stamp(c, 0, limits().width() - 1, 0, limits().height() - 1);
}

void DistanceMap::MoveObstaclePoint(const CellIndex& c, const Eigen::Vector2d& point,
                                    const Eigen::Vector2d& normal) {
  if (!sub_cell_points() || !distance_.Contains(c) || !obstacles_.at(c)) return;
  SetPoint(c, point, normal);
  RestampPoints(c);
}

Eigen::Vector2d DistanceMap::ObstaclePoint(const CellIndex& c) const {
  if (!sub_cell_points() || !distance_.Contains(c) || !obstacles_.at(c)) {
    return limits().CellCenter(c);
  }
  const float* q = &points_[kPointStride * Index(c.x(), c.y())];
  return limits().origin() + Eigen::Vector2d(q[0], q[1]) * limits().resolution();
}

Eigen::Vector2d DistanceMap::ObstacleNormal(const CellIndex& c) const {
  if (!sub_cell_points() || !distance_.Contains(c) || !obstacles_.at(c)) {
    return Eigen::Vector2d::Zero();
  }
  const float* q = &points_[kPointStride * Index(c.x(), c.y())];
  return Eigen::Vector2d(q[2], q[3]);
}

void DistanceMap::StampPoint(const CellIndex& c, int i_min, int i_max, int j_min, int j_max) {
  const int r = Lut().radius_cells();
  const float* q = &points_[kPointStride * Index(c.x(), c.y())];
  const float px = q[0], py = q[1];
  const float r2 = static_cast<float>(r * r);
  const int x0 = std::max(i_min, c.x() - r), x1 = std::min(i_max, c.x() + r);
  const int y0 = std::max(j_min, c.y() - r), y1 = std::min(j_max, c.y() + r);
  for (int j = y0; j <= y1; ++j) {
    const float dy = (j + 0.5f) - py;
    for (int i = x0; i <= x1; ++i) {
      const float dx = (i + 0.5f) - px;
      const float d2 = dx * dx + dy * dy;
      const size_t k = Index(i, j);
      if (d2 <= r2 && d2 < nearest_d2_[k]) {
        nearest_d2_[k] = d2;
        std::copy_n(q, kPointStride, &nearest_[kPointStride * k]);
      }
    }
  }
}

void DistanceMap::RestampPoints(const CellIndex& c) {
  const int r = Lut().radius_cells();
  const int i_min = std::max(0, c.x() - r), i_max = std::min(limits().width() - 1, c.x() + r);
  const int j_min = std::max(0, c.y() - r), j_max = std::min(limits().height() - 1, c.y() + r);
  for (int j = j_min; j <= j_max; ++j) {
    for (int i = i_min; i <= i_max; ++i) {
      const size_t k = Index(i, j);
      nearest_d2_[k] = std::numeric_limits<float>::infinity();
      std::fill_n(&nearest_[kPointStride * k], kPointStride, kNoNearestPoint);
    }
  }
  for (int j = std::max(0, j_min - r); j <= std::min(limits().height() - 1, j_max + r); ++j) {
    for (int i = std::max(0, i_min - r); i <= std::min(limits().width() - 1, i_max + r); ++i) {
      if (obstacles_.at(i, j)) StampPoint(CellIndex(i, j), i_min, i_max, j_min, j_max);
    }
  }
}

void DistanceMap::RemoveObstacle(const CellIndex& c) {
  if (!distance_.Contains(c) || !obstacles_.at(c)) return;
  obstacles_.at(c) = 0;
  const int r = Lut().radius_cells();
  const int i_min = std::max(0, c.x() - r), i_max = std::min(limits().width() - 1, c.x() + r);
  const int j_min = std::max(0, c.y() - r), j_max = std::min(limits().height() - 1, c.y() + r);
  for (int j = j_min; j <= j_max; ++j) {
    for (int i = i_min; i <= i_max; ++i) distance_.at(i, j) = max_distance_f_;
  }
  // Any obstacle that can reach the cleared window lies within r of it.
  for (int j = std::max(0, j_min - r); j <= std::min(limits().height() - 1, j_max + r); ++j) {
    for (int i = std::max(0, i_min - r); i <= std::min(limits().width() - 1, i_max + r); ++i) {
      if (obstacles_.at(i, j)) Stamp(CellIndex(i, j), i_min, i_max, j_min, j_max);
    }
  }
  if (sub_cell_points()) RestampPoints(c);
}

double DistanceMap::Interpolate(const Eigen::Vector2d& world) const {
  // Cell centres sit at half-integer grid coordinates.
  const Eigen::Vector2d g = limits().WorldToGrid(world).array() - 0.5;
  const int i = static_cast<int>(std::floor(g.x()));
  const int j = static_cast<int>(std::floor(g.y()));
  const double fx = g.x() - i;
  const double fy = g.y() - j;
  const double d00 = At(CellIndex(i, j)), d10 = At(CellIndex(i + 1, j));
  const double d01 = At(CellIndex(i, j + 1)), d11 = At(CellIndex(i + 1, j + 1));
  return (1 - fy) * ((1 - fx) * d00 + fx * d10) + fy * ((1 - fx) * d01 + fx * d11);
}

void DistanceMap::Regrid(const MapLimits& limits) {
  CARTO_CHECK(limits.resolution() == this->limits().resolution());
  const Eigen::Vector2d shift_m = (this->limits().origin() - limits.origin()) / limits.resolution();
  const CellIndex shift(static_cast<int>(std::lround(shift_m.x())),
                        static_cast<int>(std::lround(shift_m.y())));
  Grid2D<float> distance(limits, max_distance_f_);
  Grid2D<uint8_t> obstacles(limits, 0);
  // A copy: distance_ (which owns this->limits()) is replaced below.
  const MapLimits old = this->limits();
  // Row by row, the old columns that land inside the new limits.
  const int i_begin = std::max(0, -shift.x());
  const int i_end = std::min(old.width(), limits.width() - shift.x());
  for (int j = std::max(0, -shift.y()); j < std::min(old.height(), limits.height() - shift.y());
       ++j) {
    if (i_begin >= i_end) break;
    const CellIndex n(i_begin + shift.x(), j + shift.y());
    std::copy_n(&distance_.at(i_begin, j), i_end - i_begin, &distance.at(n));
    std::copy_n(&obstacles_.at(i_begin, j), i_end - i_begin, &obstacles.at(n));
  }
  if (sub_cell_points()) {
    // The points move with their cells: shift their grid coordinates too.
    const size_t n = static_cast<size_t>(limits.num_cells());
    std::vector<float> points(kPointStride * n, kNoNearestPoint);
    std::vector<float> nearest(kPointStride * n, kNoNearestPoint);
    std::vector<float> nearest_d2(n, std::numeric_limits<float>::infinity());
    const float sx = static_cast<float>(shift.x()), sy = static_cast<float>(shift.y());
    for (int j = std::max(0, -shift.y()); j < std::min(old.height(), limits.height() - shift.y());
         ++j) {
      for (int i = i_begin; i < i_end; ++i) {
        const size_t from = kPointStride * (static_cast<size_t>(j) * old.width() + i);
        const size_t to =
            kPointStride * (static_cast<size_t>(j + shift.y()) * limits.width() + (i + shift.x()));
        for (auto [src, dst] : {std::pair{&points_, &points}, std::pair{&nearest_, &nearest}}) {
          if ((*src)[from] == kNoNearestPoint) continue;
          (*dst)[to] = (*src)[from] + sx;
          (*dst)[to + 1] = (*src)[from + 1] + sy;
          (*dst)[to + 2] = (*src)[from + 2];
          (*dst)[to + 3] = (*src)[from + 3];
        }
        nearest_d2[to / kPointStride] = nearest_d2_[from / kPointStride];
      }
    }
    points_ = std::move(points);
    nearest_ = std::move(nearest);
    nearest_d2_ = std::move(nearest_d2);
  }
  distance_ = std::move(distance);
  obstacles_ = std::move(obstacles);
  // Obstacles near the old border could not stamp cells beyond it; now they can.
  const int r = Lut().radius_cells();
  for (int j = 0; j < old.height(); ++j) {
    const bool near_row = j < r || j >= old.height() - r;
    for (int i = 0; i < old.width(); ++i) {
      if (!near_row && i >= r && i < old.width() - r) {
        i = old.width() - r - 1;  // Skip the interior of the row.
        continue;
      }
      const CellIndex n(i + shift.x(), j + shift.y());
      if (limits.Contains(n) && obstacles_.at(n)) {
        Stamp(n, 0, limits.width() - 1, 0, limits.height() - 1);
      }
    }
  }
}

}  // namespace cartomatic
