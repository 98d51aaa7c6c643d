#include "shared/mapping/walls.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <random>
#include <set>
#include <tuple>

#include "shared/core/map_tiles.h"
#include "shared/mapping/walls_refine.h"

namespace cartomatic::mapping {
namespace {

struct BoundaryPoint {
  Eigen::Vector2d p = Eigen::Vector2d::Zero();
  Eigen::Vector2d edge_normal = Eigen::Vector2d::Zero();   // Axis-aligned, into free space.
  Eigen::Vector2d local_normal = Eigen::Vector2d::Zero();  // PCA, oriented into free space.
  CellIndex cell;                                          // The obstacle cell.
};

// Points bucketed by their obstacle cell (compressed rows).
class PointIndex {
 public:
  PointIndex(const MapLimits& limits, const std::vector<BoundaryPoint>& points)
      : limits_(limits), start_(static_cast<size_t>(limits.width()) * limits.height() + 1, 0) {
    for (const BoundaryPoint& b : points) ++start_[limits_.Index(b.cell) + 1];
    std::partial_sum(start_.begin(), start_.end(), start_.begin());
    order_.resize(points.size());
    std::vector<int> fill(start_.begin(), start_.end() - 1);
    for (size_t k = 0; k < points.size(); ++k) {
      order_[static_cast<size_t>(fill[limits_.Index(points[k].cell)]++)] = static_cast<int>(k);
    }
  }
  // Every point whose cell is within `r` cells (Chebyshev) of c.
  template <typename F>
  void ForNear(const CellIndex& c, int r, F&& f) const {
    for (int j = std::max(0, c.y() - r); j <= std::min(limits_.height() - 1, c.y() + r); ++j) {
      for (int i = std::max(0, c.x() - r); i <= std::min(limits_.width() - 1, c.x() + r); ++i) {
        const size_t idx = limits_.Index(CellIndex(i, j));
        for (int k = start_[idx]; k < start_[idx + 1]; ++k) f(order_[static_cast<size_t>(k)]);
      }
    }
  }

 private:
  const MapLimits& limits_;
  std::vector<int> start_;
  std::vector<int> order_;
};

// Total least squares over weighted points relative to `ref`.
struct LineSums {
  double w = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0;
  size_t n = 0;
  void Add(const Eigen::Vector2d& d, double weight) {
    w += weight;
    x += weight * d.x();
    y += weight * d.y();
    xx += weight * d.x() * d.x();
    xy += weight * d.x() * d.y();
    yy += weight * d.y() * d.y();
    ++n;
  }
};

struct LineFit {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // Sign arbitrary.
  double var_normal = 0.0;                           // Weighted residual variance.
  double var_along = 0.0;
};

LineFit FitLine(const LineSums& s, const Eigen::Vector2d& ref) {
  LineFit f;
  const Eigen::Vector2d mean(s.x / s.w, s.y / s.w);
  Eigen::Matrix2d c;
  c << s.xx / s.w - mean.x() * mean.x(), s.xy / s.w - mean.x() * mean.y(),
      s.xy / s.w - mean.x() * mean.y(), s.yy / s.w - mean.y() * mean.y();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(c);
  f.centre = ref + mean;
  f.normal = eig.eigenvectors().col(0);
  f.var_normal = std::max(0.0, eig.eigenvalues()(0));
  f.var_along = std::max(0.0, eig.eigenvalues()(1));
  return f;
}

struct Segment {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // Into free space.
  Eigen::Vector2d dir = Eigen::Vector2d::Zero();     // normal on its left.
  double t0 = 0.0, t1 = 0.0;                         // Extent along dir from centre.
  int map_points = 0;
  double map_var = 0.0;
};

Eigen::Vector2d Left(const Eigen::Vector2d& n) { return Eigen::Vector2d(n.y(), -n.x()); }

// Cells the beams end in at least `min_surface_hits` times: surfaces the map
// may hold as free (a glass pane: the beams that pass clear its cell).
// Also marks (kNoiseCell) the cells in front of a face that range noise
// reaches: not free in the map (a mix of the beams that ended there and the
// ones that passed), with a small share of the beam ends of the face cell
// behind them and a free cell in front — not an obstacle, so that the face's
// boundary runs along the face cell and not in steps over the noise.
constexpr uint8_t kSurfaceCell = 1, kNoiseCell = 2;

std::vector<uint8_t> SurfaceCells(const Grid2D<uint8_t>& map, std::span<const WallScan> scans,
                                  const WallOptions& o) {
  const MapLimits& lim = map.limits();
  std::vector<uint8_t> surface(static_cast<size_t>(lim.width()) * lim.height(), 0);
  if (o.min_surface_hits <= 0) return surface;
  std::vector<uint16_t> hits(surface.size(), 0);
  for (const WallScan& ws : scans) {
    const LaserScan& scan = *ws.scan;
    const Eigen::Vector2d o_w = ws.sensor_pose.translation();
    for (size_t k = 0; k < scan.ranges.size(); ++k) {
      if (!scan.IsReturn(k)) continue;
      const double a = ws.sensor_pose.theta() + scan.BeamAngle(k);
      const CellIndex c =
          lim.WorldToCell(o_w + scan.ranges[k] * Eigen::Vector2d(std::cos(a), std::sin(a)));
      if (!lim.Contains(c)) continue;
      uint16_t& h = hits[lim.Index(c)];
      if (h < 65535) ++h;
    }
  }
  // A surface holds a good share of the beam ends around it: the cells that
  // range noise reaches in front of a face (a few ends against the face's
  // hundreds) do not count.
  const int w = lim.width(), h = lim.height();
  const auto hit = [&](int i, int j) -> int {
    return i >= 0 && j >= 0 && i < w && j < h ? hits[static_cast<size_t>(j) * w + i] : 0;
  };
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const int n = hit(i, j);
      const int most = std::max({hit(i - 1, j), hit(i + 1, j), hit(i, j - 1), hit(i, j + 1)});
      surface[static_cast<size_t>(j) * w + i] =
          n >= o.min_surface_hits && n >= o.surface_share * most ? 1 : 0;
    }
  }
  // Close gaps of up to two cells across a surface (inside a pane the beams
  // from either side end on its two faces): a closing along rows and columns.
  std::vector<uint8_t> closed = surface;
  const auto at = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < w && j < h && surface[static_cast<size_t>(j) * w + i] != 0;
  };
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (at(i, j)) continue;
      const bool row =
          (at(i - 1, j) && (at(i + 1, j) || at(i + 2, j))) || (at(i + 1, j) && at(i - 2, j));
      const bool col =
          (at(i, j - 1) && (at(i, j + 1) || at(i, j + 2))) || (at(i, j + 1) && at(i, j - 2));
      if (row || col) closed[static_cast<size_t>(j) * w + i] = kSurfaceCell;
    }
  }
  const auto map_free = [&](int i, int j) {
    if (i < 0 || j < 0 || i >= w || j >= h) return false;
    const uint8_t v = map.at(i, j);
    return v != kUnknownCell && v <= o.free_percent && closed[static_cast<size_t>(j) * w + i] == 0;
  };
  const int steps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const size_t idx = static_cast<size_t>(j) * w + i;
      const uint8_t v = map.at(i, j);
      if (closed[idx] != 0 || v == kUnknownCell || v <= o.free_percent) continue;
      for (const auto& st : steps) {
        const int face = hit(i - st[0], j - st[1]);
        if (face >= o.min_surface_hits && hit(i, j) < o.surface_share * face &&
            map_free(i + st[0], j + st[1])) {
          closed[idx] = kNoiseCell;
          break;
        }
      }
    }
  }
  return closed;
}

std::vector<BoundaryPoint> FindBoundary(const Grid2D<uint8_t>& map,
                                        const std::vector<uint8_t>& surface, const WallOptions& o) {
  const MapLimits& lim = map.limits();
  const auto known = [&](int i, int j, bool obstacle) {
    if (i < 0 || j < 0 || i >= lim.width() || j >= lim.height()) return false;
    const uint8_t v = map.at(i, j);
    if (v == kUnknownCell) return false;
    const uint8_t kind = surface[lim.Index(CellIndex(i, j))];
    if (kind == kNoiseCell) return !obstacle;
    const bool hit = kind == kSurfaceCell;
    return obstacle ? v >= o.occupied_percent || hit : v <= o.free_percent && !hit;
  };
  std::vector<BoundaryPoint> points;
  const int steps[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  for (int j = 0; j < lim.height(); ++j) {
    for (int i = 0; i < lim.width(); ++i) {
      if (!known(i, j, true)) continue;
      for (const auto& s : steps) {
        if (!known(i + s[0], j + s[1], false)) continue;
        BoundaryPoint b;
        b.cell = CellIndex(i, j);
        b.edge_normal = Eigen::Vector2d(s[0], s[1]);
        b.p = lim.CellCenter(b.cell) + 0.5 * lim.resolution() * b.edge_normal;
        points.push_back(b);
      }
    }
  }
  return points;
}

void LocalNormals(std::vector<BoundaryPoint>& points, const PointIndex& index, double res,
                  const WallOptions& o) {
  const double r = o.normal_radius_cells * res;
  const int rc = static_cast<int>(std::ceil(o.normal_radius_cells));
  for (BoundaryPoint& b : points) {
    LineSums sums;
    Eigen::Vector2d orient = Eigen::Vector2d::Zero();
    index.ForNear(b.cell, rc, [&](int k) {
      const BoundaryPoint& q = points[static_cast<size_t>(k)];
      if (q.edge_normal.dot(b.edge_normal) < -0.5 || (q.p - b.p).norm() > r) return;
      sums.Add(q.p - b.p, 1.0);
      orient += q.edge_normal;
    });
    Eigen::Vector2d n = b.edge_normal;
    if (sums.n >= 3) n = FitLine(sums, b.p).normal;
    if (n.dot(orient.squaredNorm() > 0 ? orient : b.edge_normal) < 0) n = -n;
    b.local_normal = n.normalized();
  }
}

// Connected sets of points on one side of the walls (8-neighbour cells,
// normals not opposite).
std::vector<std::vector<int>> Components(const std::vector<BoundaryPoint>& points,
                                         const PointIndex& index, double res) {
  std::vector<int> label(points.size(), -1);
  std::vector<std::vector<int>> out;
  for (size_t s = 0; s < points.size(); ++s) {
    if (label[s] >= 0) continue;
    const int id = static_cast<int>(out.size());
    out.emplace_back();
    std::vector<int> stack = {static_cast<int>(s)};
    label[s] = id;
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      out.back().push_back(k);
      const BoundaryPoint& b = points[static_cast<size_t>(k)];
      index.ForNear(b.cell, 1, [&](int q) {
        if (label[static_cast<size_t>(q)] >= 0) return;
        const BoundaryPoint& c = points[static_cast<size_t>(q)];
        if (c.local_normal.dot(b.local_normal) < -0.3 || (c.p - b.p).norm() > 1.5 * res) return;
        label[static_cast<size_t>(q)] = id;
        stack.push_back(q);
      });
    }
  }
  return out;
}

// The inliers of the line (p0, n) among `pool`, and of them the run (sorted
// along the line, split at gaps) that holds the most points.
std::vector<int> BestRun(const std::vector<BoundaryPoint>& points, const std::vector<int>& pool,
                         const Eigen::Vector2d& p0, const Eigen::Vector2d& n, double tol,
                         double cos_max, double gap) {
  std::vector<std::pair<double, int>> along;
  const Eigen::Vector2d d = Left(n);
  for (int k : pool) {
    const BoundaryPoint& b = points[static_cast<size_t>(k)];
    if (std::abs(n.dot(b.p - p0)) > tol || b.local_normal.dot(n) < cos_max) continue;
    along.emplace_back(d.dot(b.p - p0), k);
  }
  std::sort(along.begin(), along.end());
  std::vector<int> best, run;
  for (size_t k = 0; k < along.size(); ++k) {
    if (k > 0 && along[k].first - along[k - 1].first > gap) {
      if (run.size() > best.size()) best.swap(run);
      run.clear();
    }
    run.push_back(along[k].second);
  }
  if (run.size() > best.size()) best.swap(run);
  return best;
}

std::optional<Segment> SegmentOf(const std::vector<BoundaryPoint>& points,
                                 const std::vector<int>& run, double res) {
  LineSums sums;
  const Eigen::Vector2d ref = points[static_cast<size_t>(run.front())].p;
  Eigen::Vector2d orient = Eigen::Vector2d::Zero();
  for (int k : run) {
    sums.Add(points[static_cast<size_t>(k)].p - ref, 1.0);
    orient += points[static_cast<size_t>(k)].local_normal;
  }
  if (sums.n < 2) return std::nullopt;
  const LineFit f = FitLine(sums, ref);
  Segment s;
  s.normal = f.normal.dot(orient) < 0 ? -f.normal : f.normal;
  s.dir = Left(s.normal);
  s.centre = f.centre;
  s.t0 = 1e300;
  s.t1 = -1e300;
  for (int k : run) {
    const double t = s.dir.dot(points[static_cast<size_t>(k)].p - s.centre);
    s.t0 = std::min(s.t0, t);
    s.t1 = std::max(s.t1, t);
  }
  // The extreme points are edge midpoints, half a cell from the face's ends.
  s.t0 -= 0.5 * res;
  s.t1 += 0.5 * res;
  s.map_points = static_cast<int>(run.size());
  s.map_var = f.var_normal;
  return s;
}

std::vector<Segment> ExtractSegments(const std::vector<BoundaryPoint>& points,
                                     const std::vector<std::vector<int>>& components, double res,
                                     const WallOptions& o) {
  std::mt19937_64 rng(o.seed);
  const double tol = o.inlier_cells * res, gap = o.max_gap_cells * res;
  const double cos_max = std::cos(o.max_normal_angle);
  std::vector<Segment> out;
  for (const std::vector<int>& component : components) {
    std::vector<int> remaining = component;
    while (static_cast<int>(remaining.size()) >= o.min_points) {
      std::uniform_int_distribution<size_t> pick(0, remaining.size() - 1);
      std::vector<int> best;
      std::set<int> unseedable;  // Candidates whose own run is too short.
      for (int c = 0; c < o.candidates; ++c) {
        const int seed = remaining[pick(rng)];
        const BoundaryPoint& b = points[static_cast<size_t>(seed)];
        std::vector<int> run = BestRun(points, remaining, b.p, b.local_normal, tol, cos_max, gap);
        if (static_cast<int>(run.size()) < o.min_points) unseedable.insert(seed);
        if (run.size() > best.size()) best.swap(run);
      }
      if (static_cast<int>(best.size()) < o.min_points) {
        // No line through the sampled points: they seed none (a point on a
        // line of min_points would have found it), the others are tried.
        std::erase_if(remaining, [&](int k) { return unseedable.count(k) > 0; });
        continue;
      }
      // Refit and take the inliers of the refined line once more.
      if (auto s = SegmentOf(points, best, res)) {
        std::vector<int> refined =
            BestRun(points, remaining, s->centre, s->normal, tol, cos_max, gap);
        if (refined.size() >= best.size()) best.swap(refined);
      }
      const std::set<int> taken(best.begin(), best.end());
      std::erase_if(remaining, [&](int k) { return taken.count(k) > 0; });
      if (auto s = SegmentOf(points, best, res); s && s->t1 - s->t0 >= o.min_length) {
        out.push_back(*s);
      }
    }
  }
  return out;
}

// Segments bucketed on a coarse grid for the beams' look-ups.
class SegmentBuckets {
 public:
  SegmentBuckets(const MapLimits& lim, const std::vector<Segment>& segments, double size,
                 double margin)
      : origin_(lim.origin()), size_(size) {
    w_ = std::max(1, static_cast<int>(std::ceil(lim.width() * lim.resolution() / size)));
    h_ = std::max(1, static_cast<int>(std::ceil(lim.height() * lim.resolution() / size)));
    buckets_.resize(static_cast<size_t>(w_) * h_);
    for (size_t s = 0; s < segments.size(); ++s) {
      const Segment& g = segments[s];
      const Eigen::Vector2d a = g.centre + g.t0 * g.dir, b = g.centre + g.t1 * g.dir;
      const Eigen::Vector2d lo = a.cwiseMin(b).array() - margin;
      const Eigen::Vector2d hi = a.cwiseMax(b).array() + margin;
      const auto [i0, j0] = Cell(lo);
      const auto [i1, j1] = Cell(hi);
      for (int j = std::max(0, j0); j <= std::min(h_ - 1, j1); ++j) {
        for (int i = std::max(0, i0); i <= std::min(w_ - 1, i1); ++i) {
          buckets_[static_cast<size_t>(j) * w_ + i].push_back(static_cast<int>(s));
        }
      }
    }
  }
  std::pair<int, int> Cell(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor((p.x() - origin_.x()) / size_)),
            static_cast<int>(std::floor((p.y() - origin_.y()) / size_))};
  }
  const std::vector<int>* At(int i, int j) const {
    if (i < 0 || j < 0 || i >= w_ || j >= h_) return nullptr;
    return &buckets_[static_cast<size_t>(j) * w_ + i];
  }
  double size() const { return size_; }
  const Eigen::Vector2d& origin() const { return origin_; }

 private:
  Eigen::Vector2d origin_;
  double size_;
  int w_ = 0, h_ = 0;
  std::vector<std::vector<int>> buckets_;
};

struct Evidence {
  LineSums sums;
  Eigen::Vector2d ref = Eigen::Vector2d::Zero();
  std::set<int> robots;
  std::set<const LaserScan*> scans;
  walls_internal::TypeEvidence type;
};

Status CheckOptions(const WallOptions& o) {
  const auto bad = [](const std::string& what) { return InvalidArgumentError("walls: " + what); };
  if (!(o.occupied_percent > o.free_percent && o.free_percent >= 0 && o.occupied_percent <= 100)) {
    return bad("need 0 <= free_percent < occupied_percent <= 100");
  }
  if (!(o.inlier_cells > 0 && o.max_gap_cells > 0 && o.normal_radius_cells >= 1)) {
    return bad("inlier_cells and max_gap_cells must be > 0, normal_radius_cells >= 1");
  }
  if (o.candidates < 1 || o.min_points < 2 || o.beam_stride < 1) {
    return bad("candidates >= 1, min_points >= 2 and beam_stride >= 1 required");
  }
  if (!(o.beam_tolerance > 0 && o.range_sigma > 0 && o.min_length >= 0)) {
    return bad("beam_tolerance and range_sigma must be > 0, min_length >= 0");
  }
  if (!(o.glass_max_remission < o.plaster_min_remission)) {
    return bad("glass_max_remission must be below plaster_min_remission");
  }
  if (!(o.type_bin > 0 && o.min_type_run >= 0 && o.join_offset >= 0 && o.join_angle >= 0)) {
    return bad("type_bin must be > 0, min_type_run, join_offset and join_angle >= 0");
  }
  return Status::Ok();
}

}  // namespace

Result<WallsResult> ExtractWalls(const Grid2D<uint8_t>& map, std::span<const WallScan> scans,
                                 const WallOptions& o) {
  CARTO_RETURN_IF_ERROR(CheckOptions(o));
  for (size_t k = 0; k < scans.size(); ++k) {
    if (scans[k].scan == nullptr) {
      return InvalidArgumentError("walls: scan " + std::to_string(k) + " is null");
    }
  }
  WallsResult result;
  const MapLimits& lim = map.limits();
  const double res = lim.resolution();
  const std::vector<uint8_t> surface = SurfaceCells(map, scans, o);
  std::vector<BoundaryPoint> points = FindBoundary(map, surface, o);
  result.boundary_points = points.size();
  if (points.empty()) return result;
  const PointIndex index(lim, points);
  LocalNormals(points, index, res, o);
  const std::vector<Segment> segments =
      ExtractSegments(points, Components(points, index, res), res, o);

  // Beams: two passes, the second around the line the first one fitted.
  const SegmentBuckets buckets(lim, segments, 0.5, o.beam_tolerance + res);
  std::vector<Segment> lines = segments;
  std::vector<Evidence> evidence(segments.size());
  for (int pass = 0; pass < 2; ++pass) {
    for (size_t s = 0; s < segments.size(); ++s) {
      evidence[s] = Evidence{};
      evidence[s].ref = lines[s].centre;
    }
    for (const WallScan& ws : scans) {
      const LaserScan& scan = *ws.scan;
      const bool has_i = scan.intensities.size() == scan.ranges.size();
      const Eigen::Vector2d o_w = ws.sensor_pose.translation();
      for (size_t k = 0; k < scan.ranges.size(); k += static_cast<size_t>(o.beam_stride)) {
        if (!scan.IsReturn(k)) continue;
        const double r = scan.ranges[k];
        const double a = ws.sensor_pose.theta() + scan.BeamAngle(k);
        const Eigen::Vector2d u(std::cos(a), std::sin(a));
        const Eigen::Vector2d p = o_w + r * u;
        const auto [bi, bj] = buckets.Cell(p);
        const std::vector<int>* cands = buckets.At(bi, bj);
        if (cands == nullptr) continue;
        int best = -1;
        double best_d = pass == 0 ? o.beam_tolerance : 0.0;
        for (int s : *cands) {
          const Segment& g = lines[static_cast<size_t>(s)];
          const double tol = pass == 0
                                 ? o.beam_tolerance
                                 : std::clamp(3.0 * std::sqrt(g.map_var), 0.025, o.beam_tolerance);
          const double d = std::abs(g.normal.dot(p - g.centre));
          if (d > tol || (best >= 0 && d >= best_d)) continue;
          const double t = g.dir.dot(p - g.centre);
          if (t < g.t0 - res || t > g.t1 + res || g.normal.dot(o_w - p) <= 0.0) continue;
          best = s;
          best_d = d;
        }
        if (best < 0) continue;
        const Segment& g = lines[static_cast<size_t>(best)];
        Evidence& e = evidence[static_cast<size_t>(best)];
        const double sigma_a = 0.002 * r;  // Heading uncertainty of the pose, across range.
        e.sums.Add(p - e.ref, 1.0 / (o.range_sigma * o.range_sigma + sigma_a * sigma_a));
        e.robots.insert(ws.robot);
        e.scans.insert(ws.scan);
        if (pass == 0) continue;
        const double cos_i = std::abs(g.normal.dot(u));
        const float t = static_cast<float>(g.dir.dot(p - g.centre));
        if (cos_i >= o.min_cos_incidence) e.type.hits.push_back(t);
        if (has_i && cos_i >= o.min_cos_incidence && r >= o.min_range && scan.intensities[k] > 0 &&
            !o.remission.Saturated(scan.intensities[k])) {
          e.type.remissions.emplace_back(
              t, static_cast<float>(o.remission.Remission(scan.intensities[k], r, cos_i)));
        }
      }
    }
    // Refit each line to its beams (the map's line where too few).
    for (size_t s = 0; s < segments.size(); ++s) {
      const Evidence& e = evidence[s];
      if (static_cast<int>(e.sums.n) < o.min_fit_beams) continue;
      const LineFit f = FitLine(e.sums, e.ref);
      Segment& g = lines[s];
      const Eigen::Vector2d a = g.centre + g.t0 * g.dir, b = g.centre + g.t1 * g.dir;
      const Eigen::Vector2d old_centre = g.centre;
      g.normal = f.normal.dot(segments[s].normal) < 0 ? -f.normal : f.normal;
      g.dir = Left(g.normal);
      g.centre = f.centre;
      g.t0 = g.dir.dot(a - g.centre);
      g.t1 = g.dir.dot(b - g.centre);
      g.map_var = f.var_normal;
      // The typed beams' positions, from the refitted line's centre.
      const float shift = static_cast<float>(g.dir.dot(old_centre - g.centre));
      walls_internal::TypeEvidence& te = evidence[s].type;
      for (float& t : te.hits) t += shift;
      for (Eigen::Vector2f& r : te.remissions) r.x() += shift;
    }
  }

  // Glass signature: beams that cross a segment's inner part from its free
  // side and end beyond it (a coarse DDA over the buckets along each beam).
  const size_t pass_stride = static_cast<size_t>(std::max(2, o.beam_stride));
  for (const WallScan& ws : scans) {
    const LaserScan& scan = *ws.scan;
    const Eigen::Vector2d o_w = ws.sensor_pose.translation();
    std::vector<int> seen;
    for (size_t k = 0; k < scan.ranges.size(); k += pass_stride) {
      const double r = scan.ranges[k];
      if (!(r >= scan.range_min)) continue;
      const double a = ws.sensor_pose.theta() + scan.BeamAngle(k);
      const Eigen::Vector2d u(std::cos(a), std::sin(a));
      const double len = std::min(r, scan.range_max);
      seen.clear();
      const double step = 0.5 * buckets.size();
      for (double t = 0.0; t <= len + step; t += step) {
        const auto [bi, bj] = buckets.Cell(o_w + std::min(t, len) * u);
        const std::vector<int>* cands = buckets.At(bi, bj);
        if (cands == nullptr) continue;
        for (int s : *cands) {
          if (std::find(seen.begin(), seen.end(), s) != seen.end()) continue;
          seen.push_back(s);
          const Segment& g = lines[static_cast<size_t>(s)];
          const double nu = g.normal.dot(u);
          if (-nu < o.min_cos_incidence) continue;  // Towards the face from its free side.
          const double tau = g.normal.dot(g.centre - o_w) / nu;
          if (tau <= 0.0 || tau > len - o.pass_margin) continue;
          const double along = g.dir.dot(o_w + tau * u - g.centre);
          if (along < g.t0 || along > g.t1) continue;
          evidence[static_cast<size_t>(s)].type.passes.push_back(static_cast<float>(along));
        }
      }
    }
  }

  for (size_t s = 0; s < segments.size(); ++s) {
    const Segment& g = lines[s];
    const Evidence& e = evidence[s];
    Wall w;
    w.normal = g.normal;
    w.a = g.centre + g.t0 * g.dir;
    w.b = g.centre + g.t1 * g.dir;
    w.map_points = g.map_points;
    w.observations = static_cast<int>(e.sums.n);
    w.robots.assign(e.robots.begin(), e.robots.end());
    result.beams_used += e.sums.n;
    // Covariance: residual variance over the effective count (beams of one
    // keyframe share its pose error: at most 20 independent ones a keyframe).
    const double n_eff = std::max(
        1.0, std::min(static_cast<double>(e.sums.n), 20.0 * static_cast<double>(e.scans.size())));
    const double var_n = std::max(g.map_var, 1e-6);
    const double half = 0.5 * (g.t1 - g.t0);
    w.offset_sigma = std::sqrt(var_n / n_eff);
    w.angle_sigma = std::sqrt(var_n / (n_eff * std::max(half * half / 3.0, 1e-4)));
    // Type, and the pieces where it changes along the wall.
    std::vector<double> margins;
    std::vector<Wall> pieces =
        walls_internal::SplitByType(w, g.centre, g.dir, g.t0, g.t1, e.type, o, &margins);
    const double fit = 1.0 / (1.0 + var_n / (0.02 * 0.02));
    for (size_t k = 0; k < pieces.size(); ++k) {
      Wall& piece = pieces[k];
      const double support = 1.0 - std::exp(-static_cast<double>(piece.observations) / 50.0);
      piece.confidence = std::clamp(support * fit * (0.5 + 0.5 * margins[k]), 0.0, 1.0);
      result.walls.push_back(std::move(piece));
    }
  }
  walls_internal::DropDuplicates(result.walls, o);
  walls_internal::DropFurniture(result.walls, o);
  walls_internal::JoinCollinear(result.walls, map, surface, o);
  std::sort(result.walls.begin(), result.walls.end(), [](const Wall& x, const Wall& y) {
    return std::make_tuple(x.a.x(), x.a.y(), x.b.x()) < std::make_tuple(y.a.x(), y.a.y(), y.b.x());
  });
  for (size_t k = 0; k < result.walls.size(); ++k) result.walls[k].id = static_cast<int>(k + 1);
  return result;
}

}  // namespace cartomatic::mapping
