// Multi-resolution correlative search with branch and bound (Hess et al. 2016,
// §V, Algorithm 3; Olson 2009 for the multi-resolution lattice).
//
// The search works in integer sums of 8-bit field values, so bounds and
// scores compare exactly and the branch-and-bound result is the exhaustive
// one bit for bit.
#include "shared/mapping/correlative_search.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>

namespace cartomatic::mapping {
namespace {

constexpr int kMaxLevels = 16;

void CheckOk(const Status& status, const char* what) {
  if (status.ok()) return;
  std::fprintf(stderr, "%s: %s\n", what, status.ToString().c_str());
  std::abort();
}

uint8_t FieldValue(double d, double sigma, double radius) {
  if (!(d <= radius)) return 0;
  return static_cast<uint8_t>(std::lround(255.0 * std::exp(-d * d / (2.0 * sigma * sigma))));
}

// One heading of the lattice: the points' cells at the window's centre
// translation (unpadded field coordinates).
struct Heading {
  double theta = 0.0;
  std::vector<CellIndex> cells;
};

// A block of 2^h x 2^h translations [x0, x0 + 2^h) x [y0, y0 + 2^h) (cells,
// relative to the centre) at one heading, and its bound (sum over points).
struct Node {
  int k = 0;  // Heading index in [0, headings).
  int x0 = 0;
  int y0 = 0;
  int h = 0;
  int64_t bound = 0;
};

class Searcher {
 public:
  Searcher(const SearchField& field, const std::vector<Heading>& headings, int wx, int wy,
           int64_t min_sum)
      : field_(field),
        headings_(headings),
        wx_(wx),
        wy_(wy),
        nx_(2 * wx + 1),
        ny_(2 * wy + 1),
        min_sum_(min_sum) {}

  // Sum of the level-h values of the points of heading k shifted by (x0, y0).
  int64_t Sum(int k, int x0, int y0, int h) const {
    const Grid2D<uint8_t>& g = field_.level(h);
    const int pad = field_.pad(), w = g.width(), ht = g.height();
    const uint8_t* data = g.data().data();
    int64_t sum = 0;
    for (const CellIndex& c : headings_[static_cast<size_t>(k)].cells) {
      const int i = c.x() + x0 + pad, j = c.y() + y0 + pad;
      if (i < 0 || j < 0 || i >= w || j >= ht) continue;
      sum += data[static_cast<size_t>(j) * w + i];
    }
    return sum;
  }

  // Lattice order of the lowest pose of a block: heading, then y, then x.
  int64_t Index(int k, int x0, int y0) const {
    return (int64_t{k} * ny_ + (y0 + wy_)) * nx_ + (x0 + wx_);
  }

  // Whether a pose or block with this sum (bound) and lowest index can beat
  // the best so far.
  bool CanImprove(int64_t sum, int64_t index) const {
    if (!found_) return sum >= min_sum_;
    return sum > best_sum_ || (sum == best_sum_ && index < best_index_);
  }

  void Offer(int k, int x, int y, int64_t sum) {
    const int64_t index = Index(k, x, y);
    if (!CanImprove(sum, index)) return;
    found_ = true;
    best_sum_ = sum;
    best_index_ = index;
    best_k_ = k;
    best_x_ = x;
    best_y_ = y;
  }

  void Exhaustive() {
    for (int k = 0; k < static_cast<int>(headings_.size()); ++k) {
      for (int y = -wy_; y <= wy_; ++y) {
        for (int x = -wx_; x <= wx_; ++x) Offer(k, x, y, Sum(k, x, y, 0));
      }
    }
    scored_ = int64_t{nx_} * ny_ * static_cast<int64_t>(headings_.size());
  }

  void BranchAndBound() {
    const int top = field_.levels() - 1;
    const int size = 1 << top;
    std::vector<Node> nodes;
    for (int k = 0; k < static_cast<int>(headings_.size()); ++k) {
      for (int y0 = -wy_; y0 <= wy_; y0 += size) {
        for (int x0 = -wx_; x0 <= wx_; x0 += size) nodes.push_back(Evaluate(k, x0, y0, top));
      }
    }
    SortBestFirst(nodes);
    for (const Node& n : nodes) Explore(n);
  }

  bool found() const { return found_; }
  int64_t best_sum() const { return best_sum_; }
  int best_k() const { return best_k_; }
  int best_x() const { return best_x_; }
  int best_y() const { return best_y_; }
  int64_t scored() const { return scored_; }
  int64_t bounded() const { return bounded_; }

 private:
  Node Evaluate(int k, int x0, int y0, int h) {
    (h == 0 ? scored_ : bounded_) += 1;
    return Node{k, x0, y0, h, Sum(k, x0, y0, h)};
  }

  void SortBestFirst(std::vector<Node>& nodes) const {
    std::sort(nodes.begin(), nodes.end(), [this](const Node& a, const Node& b) {
      if (a.bound != b.bound) return a.bound > b.bound;
      return Index(a.k, a.x0, a.y0) < Index(b.k, b.x0, b.y0);
    });
  }

  // Depth first, children best first; a block is pruned when its bound
  // cannot beat the best leaf so far (Hess 2016, Algorithm 3).
  void Explore(const Node& n) {
    if (!CanImprove(n.bound, Index(n.k, n.x0, n.y0))) return;
    if (n.h == 0) {
      Offer(n.k, n.x0, n.y0, n.bound);  // Level 0 is the exact score.
      return;
    }
    const int s = 1 << (n.h - 1);
    std::vector<Node> children;
    children.reserve(4);
    for (const int dy : {0, s}) {
      if (n.y0 + dy > wy_) continue;
      for (const int dx : {0, s}) {
        if (n.x0 + dx > wx_) continue;
        children.push_back(Evaluate(n.k, n.x0 + dx, n.y0 + dy, n.h - 1));
      }
    }
    SortBestFirst(children);
    for (const Node& c : children) Explore(c);
  }

  const SearchField& field_;
  const std::vector<Heading>& headings_;
  const int wx_, wy_, nx_, ny_;
  const int64_t min_sum_;
  bool found_ = false;
  int64_t best_sum_ = 0;
  int64_t best_index_ = std::numeric_limits<int64_t>::max();
  int best_k_ = 0, best_x_ = 0, best_y_ = 0;
  int64_t scored_ = 0;
  int64_t bounded_ = 0;
};

// The points used: within max_point_range, evenly thinned to max_points.
std::vector<Eigen::Vector2f> UsedPoints(std::span<const Eigen::Vector2f> points,
                                        const CorrelativeSearchOptions& options) {
  std::vector<Eigen::Vector2f> near;
  near.reserve(points.size());
  const float r2 = static_cast<float>(options.max_point_range * options.max_point_range);
  for (const Eigen::Vector2f& p : points) {
    if (p.allFinite() && p.squaredNorm() <= r2) near.push_back(p);
  }
  const size_t max = static_cast<size_t>(options.max_points);
  if (max == 0 || near.size() <= max) return near;
  std::vector<Eigen::Vector2f> thin;
  thin.reserve(max);
  for (size_t i = 0; i < max; ++i) thin.push_back(near[i * near.size() / max]);
  return thin;
}

}  // namespace

Status ValidateSearchFieldOptions(const SearchFieldOptions& options) {
  if (!(options.sigma > 0.0) || !std::isfinite(options.sigma)) {
    return InvalidArgumentError("search field: sigma must be > 0 (m), got " +
                                std::to_string(options.sigma));
  }
  if (!(options.radius > 0.0) || !std::isfinite(options.radius)) {
    return InvalidArgumentError("search field: radius must be > 0 (m), got " +
                                std::to_string(options.radius));
  }
  if (options.levels < 1 || options.levels > kMaxLevels) {
    return InvalidArgumentError("search field: levels must be in [1, " +
                                std::to_string(kMaxLevels) + "], got " +
                                std::to_string(options.levels));
  }
  if (!(options.unknown_value >= 0.0 && options.unknown_value <= 1.0)) {
    return InvalidArgumentError("search field: unknown_value must be in [0, 1], got " +
                                std::to_string(options.unknown_value));
  }
  return Status::Ok();
}

Status ValidateSearchOptions(const CorrelativeSearchOptions& options) {
  if (!(options.linear_window >= 0.0) || !std::isfinite(options.linear_window)) {
    return InvalidArgumentError("correlative search: linear_window must be >= 0 (m), got " +
                                std::to_string(options.linear_window));
  }
  if (!(options.angular_window >= 0.0) || !(options.angular_window <= std::numbers::pi)) {
    return InvalidArgumentError(
        "correlative search: angular_window must be in [0, pi] (rad), got " +
        std::to_string(options.angular_window));
  }
  if (!(options.angular_step >= 0.0) || !std::isfinite(options.angular_step)) {
    return InvalidArgumentError("correlative search: angular_step must be >= 0 (rad), got " +
                                std::to_string(options.angular_step));
  }
  if (!(options.max_point_range > 0.0)) {
    return InvalidArgumentError("correlative search: max_point_range must be > 0 (m), got " +
                                std::to_string(options.max_point_range));
  }
  if (options.max_points < 0) {
    return InvalidArgumentError("correlative search: max_points must be >= 0, got " +
                                std::to_string(options.max_points));
  }
  if (!(options.min_score >= 0.0 && options.min_score <= 1.0)) {
    return InvalidArgumentError("correlative search: min_score must be in [0, 1], got " +
                                std::to_string(options.min_score));
  }
  return Status::Ok();
}

template <typename CellValue>
SearchField SearchField::Build(const MapLimits& l, const SearchFieldOptions& options,
                               CellValue value) {
  SearchField field;
  field.limits_ = l;
  field.pad_ = (1 << (options.levels - 1)) - 1;
  const int pad = field.pad_;
  const MapLimits padded(l.resolution(),
                         l.origin() - Eigen::Vector2d::Constant(pad * l.resolution()),
                         l.width() + pad, l.height() + pad);
  Grid2D<uint8_t> level0(padded, 0);
  for (int j = 0; j < l.height(); ++j) {
    for (int i = 0; i < l.width(); ++i) level0.at(i + pad, j + pad) = value(i, j);
  }
  field.levels_.push_back(std::move(level0));
  // Level h at cell c: the max of level h - 1 at c, c + s x, c + s y, c + s (x + y),
  // s = 2^(h-1), i.e. the max of level 0 over c + [0, 2^h)².
  for (int h = 1; h < options.levels; ++h) {
    const Grid2D<uint8_t>& below = field.levels_.back();
    const int s = 1 << (h - 1), w = padded.width(), ht = padded.height();
    Grid2D<uint8_t> next(padded, 0);
    for (int j = 0; j < ht; ++j) {
      const uint8_t* row = &below.at(0, j);
      const uint8_t* up = j + s < ht ? &below.at(0, j + s) : nullptr;
      uint8_t* out = &next.at(0, j);
      for (int i = 0; i < w; ++i) {
        uint8_t m = row[i];
        if (i + s < w) m = std::max(m, row[i + s]);
        if (up) {
          m = std::max(m, up[i]);
          if (i + s < w) m = std::max(m, up[i + s]);
        }
        out[i] = m;
      }
    }
    field.levels_.push_back(std::move(next));
  }
  return field;
}

SearchField SearchField::FromDistanceMap(const DistanceMap& map,
                                         const SearchFieldOptions& options) {
  return FromDistanceMap(map, options, map.limits().origin(), map.limits().max());
}

SearchField SearchField::FromDistanceMap(const DistanceMap& map, const SearchFieldOptions& options,
                                         const Eigen::Vector2d& region_min,
                                         const Eigen::Vector2d& region_max,
                                         const OccupancyGrid* grid) {
  CheckOk(ValidateSearchFieldOptions(options), "SearchField::FromDistanceMap");
  if (options.radius > map.max_distance() + 1e-9) {
    CheckOk(InvalidArgumentError("search field radius " + std::to_string(options.radius) +
                                 " m exceeds the distance map's radius " +
                                 std::to_string(map.max_distance()) + " m"),
            "SearchField::FromDistanceMap");
  }
  if (grid && !(grid->limits() == map.limits())) {
    CheckOk(InvalidArgumentError("the occupancy grid's limits differ from the distance map's"),
            "SearchField::FromDistanceMap");
  }
  const MapLimits& m = map.limits();
  const CellIndex lo = m.WorldToCell(region_min);
  const CellIndex hi = m.WorldToCell(region_max - Eigen::Vector2d::Constant(1e-9));
  const MapLimits region(m.resolution(),
                         m.CellCenter(lo) - Eigen::Vector2d::Constant(0.5 * m.resolution()),
                         std::max(0, hi.x() - lo.x() + 1), std::max(0, hi.y() - lo.y() + 1));
  const double max_distance = map.max_distance();
  const uint8_t unknown =
      grid ? static_cast<uint8_t>(std::lround(255.0 * options.unknown_value)) : 0;
  return Build(region, options, [&](int i, int j) -> uint8_t {
    const CellIndex c = lo + CellIndex(i, j);
    if (!m.Contains(c)) return unknown;
    const double d = map.At(c);
    // The map clamps at its radius: a cell at max_distance has no obstacle near.
    const uint8_t v = d >= max_distance ? 0 : FieldValue(d, options.sigma, options.radius);
    return grid && !grid->IsKnown(c) ? std::max(v, unknown) : v;
  });
}

SearchField SearchField::FromOccupancyGrid(const OccupancyGrid& grid,
                                           const SearchFieldOptions& options) {
  CheckOk(ValidateSearchFieldOptions(options), "SearchField::FromOccupancyGrid");
  const Grid2D<float> squared = SquaredDistanceTransform(grid.ObstacleMask());
  const double res = grid.limits().resolution();
  const uint8_t unknown = static_cast<uint8_t>(std::lround(255.0 * options.unknown_value));
  return Build(grid.limits(), options, [&](int i, int j) -> uint8_t {
    const float d2 = squared.at(i, j);
    const uint8_t v =
        std::isfinite(d2) ? FieldValue(std::sqrt(d2) * res, options.sigma, options.radius) : 0;
    return grid.IsKnown(CellIndex(i, j)) ? v : std::max(v, unknown);
  });
}

const MapLimits& SearchField::limits() const { return limits_; }

int SearchField::levels() const { return static_cast<int>(levels_.size()); }

CorrelativeMatch SearchPose(const SearchField& field, std::span<const Eigen::Vector2f> points,
                            const Pose2& center, const CorrelativeSearchOptions& options) {
  CheckOk(ValidateSearchOptions(options), "SearchPose");
  CorrelativeMatch match;
  match.pose = center;
  const std::vector<Eigen::Vector2f> used = UsedPoints(points, options);
  if (used.empty()) return match;

  const MapLimits& limits = field.limits();
  const double res = limits.resolution();
  double step = options.angular_step;
  if (step == 0.0) {
    // Hess 2016, Eq. 7: the farthest point moves by at most one cell.
    double d_max = res;
    for (const Eigen::Vector2f& p : used) d_max = std::max(d_max, double(p.norm()));
    step = std::acos(1.0 - res * res / (2.0 * d_max * d_max));
  }
  const int wx = static_cast<int>(std::ceil(options.linear_window / res - 1e-9));
  const int wy = wx;
  const int wt = static_cast<int>(std::ceil(options.angular_window / step - 1e-9));

  std::vector<Heading> headings(static_cast<size_t>(2 * wt + 1));
  for (int k = -wt; k <= wt; ++k) {
    Heading& h = headings[static_cast<size_t>(k + wt)];
    h.theta = center.theta() + k * step;
    const Pose2 pose(center.translation(), h.theta);
    h.cells.reserve(used.size());
    for (const Eigen::Vector2f& p : used) {
      h.cells.push_back(limits.WorldToCell(pose * p.cast<double>()));
    }
  }

  const int64_t n = static_cast<int64_t>(used.size());
  const int64_t min_sum = static_cast<int64_t>(std::ceil(options.min_score * 255.0 * n - 1e-6));
  Searcher searcher(field, headings, wx, wy, min_sum);
  if (options.branch_and_bound) {
    searcher.BranchAndBound();
  } else {
    searcher.Exhaustive();
  }
  match.scored = searcher.scored();
  match.bounded = searcher.bounded();
  match.lattice = int64_t{2 * wx + 1} * (2 * wy + 1) * (2 * wt + 1);
  if (!searcher.found()) return match;
  match.found = true;
  match.pose = Pose2(center.x() + searcher.best_x() * res, center.y() + searcher.best_y() * res,
                     headings[static_cast<size_t>(searcher.best_k())].theta);
  match.score = static_cast<double>(searcher.best_sum()) / (255.0 * static_cast<double>(n));
  return match;
}

double ScorePose(const SearchField& field, std::span<const Eigen::Vector2f> points,
                 const Pose2& pose) {
  if (points.empty()) return 0.0;
  int64_t sum = 0;
  for (const Eigen::Vector2f& p : points) {
    sum += field.At(0, field.limits().WorldToCell(pose * p.cast<double>()));
  }
  return static_cast<double>(sum) / (255.0 * static_cast<double>(points.size()));
}

}  // namespace cartomatic::mapping
