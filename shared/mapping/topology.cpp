#include "shared/mapping/topology.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <unordered_map>
#include <utility>

#include "shared/core/map_tiles.h"

namespace cartomatic::mapping {
namespace {

constexpr uint8_t kUnknownClass = 0;
constexpr uint8_t kFreeClass = 1;
constexpr uint8_t kOccupiedClass = 2;

Grid2D<uint8_t> Classify(const Grid2D<uint8_t>& occupancy, int occupied_percent) {
  Grid2D<uint8_t> classes(occupancy.limits(), kUnknownClass);
  const std::vector<uint8_t>& in = occupancy.data();
  std::vector<uint8_t>& out = classes.data();
  for (size_t k = 0; k < in.size(); ++k) {
    if (in[k] == kUnknownCell) continue;
    out[k] = in[k] >= occupied_percent ? kOccupiedClass : kFreeClass;
  }
  return classes;
}

// Euclidean distance (cells) of every cell to the nearest occupied cell.
cv::Mat DistanceToWalls(const Grid2D<uint8_t>& classes) {
  cv::Mat open(classes.height(), classes.width(), CV_8U);
  const std::vector<uint8_t>& c = classes.data();
  for (size_t k = 0; k < c.size(); ++k) open.data[k] = c[k] == kOccupiedClass ? 0 : 255;
  cv::Mat dist;
  cv::distanceTransform(open, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  return dist;
}

// Free cells farther than `radius_cells` from every wall and not yet taken.
cv::Mat Core(const Grid2D<uint8_t>& classes, const cv::Mat& dist, float radius_cells,
             const std::vector<int32_t>* taken) {
  cv::Mat core(dist.rows, dist.cols, CV_8U, cv::Scalar(0));
  const float* d = dist.ptr<float>();
  const std::vector<uint8_t>& c = classes.data();
  for (size_t k = 0; k < c.size(); ++k) {
    core.data[k] = c[k] == kFreeClass && d[k] > radius_cells && (!taken || (*taken)[k] < 0);
  }
  return core;
}

// Components of `core` with at least `min_cells` cells, written as seed
// labels first_label, first_label + 1, ... into `seeds`; returns how many.
int TakeComponents(const cv::Mat& core, int min_cells, int max_cells, int first_label,
                   std::vector<int32_t>& seeds) {
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(core, cc, stats, centroids, 8, CV_32S);
  std::vector<int32_t> label_of(static_cast<size_t>(n), -1);
  int next = first_label;
  for (int k = 1; k < n; ++k) {
    const int area = stats.at<int>(k, cv::CC_STAT_AREA);
    if (area >= min_cells && area <= max_cells) label_of[k] = next++;
  }
  const int32_t* l = cc.ptr<int32_t>();
  for (size_t k = 0; k < seeds.size(); ++k) {
    if (l[k] > 0 && label_of[l[k]] >= 0) seeds[k] = label_of[l[k]];
  }
  return next - first_label;
}

int CountComponents(const cv::Mat& core, int min_cells) {
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(core, cc, stats, centroids, 8, CV_32S);
  int count = 0;
  for (int k = 1; k < n; ++k) count += stats.at<int>(k, cv::CC_STAT_AREA) >= min_cells;
  return count;
}

// Multi-source breadth-first growth of the seeds over the free cells
// (4-connected); free cells no seed reaches stay -1.
void Grow(const Grid2D<uint8_t>& classes, std::vector<int32_t>& labels) {
  const int w = classes.width();
  const int h = classes.height();
  const std::vector<uint8_t>& c = classes.data();
  std::deque<int> queue;
  for (int k = 0; k < w * h; ++k) {
    if (labels[k] >= 0) queue.push_back(k);
  }
  while (!queue.empty()) {
    const int k = queue.front();
    queue.pop_front();
    const int i = k % w;
    const int j = k / w;
    const int next[4] = {i > 0 ? k - 1 : -1, i + 1 < w ? k + 1 : -1, j > 0 ? k - w : -1,
                         j + 1 < h ? k + w : -1};
    for (int n : next) {
      if (n < 0 || labels[n] >= 0 || c[n] != kFreeClass) continue;
      labels[n] = labels[k];
      queue.push_back(n);
    }
  }
}

// Free components that no seed reached become spaces of their own.
int LabelLeftovers(const Grid2D<uint8_t>& classes, int first_label, std::vector<int32_t>& labels) {
  cv::Mat rest(classes.height(), classes.width(), CV_8U);
  const std::vector<uint8_t>& c = classes.data();
  for (size_t k = 0; k < c.size(); ++k) rest.data[k] = c[k] == kFreeClass && labels[k] < 0;
  return TakeComponents(rest, 1, std::numeric_limits<int>::max(), first_label, labels);
}

// One connected piece of the boundary between spaces a < b: the cells on
// either side of it.
struct BoundaryPiece {
  int a = 0;
  int b = 0;
  std::vector<int> cells_a;
  std::vector<int> cells_b;
  double extent_m = 0.0;    // Along its main axis, + one cell.
  double max_dist_m = 0.0;  // Largest distance to a wall on it.
};

std::vector<BoundaryPiece> FindBoundaries(const std::vector<int32_t>& labels, int w, int h,
                                          const cv::Mat& dist, double resolution) {
  // Boundary cells of each pair, each cell once per pair.
  std::map<std::pair<int, int>, std::vector<int>> cells_of;
  auto note = [&](int k, int n) {
    const int la = labels[k];
    const int lb = labels[n];
    if (la < 0 || lb < 0 || la == lb) return;
    cells_of[{std::min(la, lb), std::max(la, lb)}].push_back(k);
    cells_of[{std::min(la, lb), std::max(la, lb)}].push_back(n);
  };
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const int k = j * w + i;
      if (i + 1 < w) note(k, k + 1);
      if (j + 1 < h) note(k, k + w);
    }
  }
  std::vector<BoundaryPiece> pieces;
  const float* d = dist.ptr<float>();
  for (auto& [pair, cells] : cells_of) {
    std::sort(cells.begin(), cells.end());
    cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
    // 8-connected pieces among the pair's boundary cells.
    std::unordered_map<int, int> piece_of;
    for (int k : cells) piece_of[k] = -1;
    int pieces_here = 0;
    std::vector<std::vector<int>> members;
    for (int start : cells) {
      if (piece_of[start] >= 0) continue;
      members.emplace_back();
      std::vector<int> stack{start};
      piece_of[start] = pieces_here;
      while (!stack.empty()) {
        const int k = stack.back();
        stack.pop_back();
        members.back().push_back(k);
        const int i = k % w;
        const int j = k / w;
        for (int dj = -1; dj <= 1; ++dj) {
          for (int di = -1; di <= 1; ++di) {
            const int ni = i + di;
            const int nj = j + dj;
            if (ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
            auto it = piece_of.find(nj * w + ni);
            if (it == piece_of.end() || it->second >= 0) continue;
            it->second = pieces_here;
            stack.push_back(nj * w + ni);
          }
        }
      }
      ++pieces_here;
    }
    for (std::vector<int>& m : members) {
      BoundaryPiece p;
      p.a = pair.first;
      p.b = pair.second;
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      for (int k : m) {
        (labels[k] == p.a ? p.cells_a : p.cells_b).push_back(k);
        mean += Eigen::Vector2d(k % w, k / w);
        p.max_dist_m = std::max(p.max_dist_m, d[k] * resolution);
      }
      mean /= static_cast<double>(m.size());
      Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
      for (int k : m) {
        const Eigen::Vector2d q = Eigen::Vector2d(k % w, k / w) - mean;
        cov += q * q.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
      const Eigen::Vector2d axis = eig.eigenvectors().col(1);
      double lo = 0.0, hi = 0.0;
      for (int k : m) {
        const double s = (Eigen::Vector2d(k % w, k / w) - mean).dot(axis);
        lo = std::min(lo, s);
        hi = std::max(hi, s);
      }
      p.extent_m = (hi - lo + 1.0) * resolution;
      pieces.push_back(std::move(p));
    }
  }
  return pieces;
}

int Find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

// Relabels so labels are 0..n-1 in scan order of their first cell; returns n.
int Compact(std::vector<int32_t>& labels) {
  int32_t max_label = -1;
  for (int32_t l : labels) max_label = std::max(max_label, l);
  std::vector<int32_t> to(static_cast<size_t>(max_label + 1), -1);
  int32_t next = 0;
  for (int32_t& l : labels) {
    if (l < 0) continue;
    if (to[l] < 0) to[l] = next++;
    l = to[l];
  }
  return next;
}

// Applies the merges of `parent` to the labels and compacts them.
int ApplyMerges(std::vector<int>& parent, std::vector<int32_t>& labels) {
  for (int32_t& l : labels) {
    if (l >= 0) l = Find(parent, l);
  }
  return Compact(labels);
}

// Area, centroid, inscribed radius and outline of every space, in one pass
// over the grid and one contour trace per space's bounding box.
std::vector<Space> DescribeSpaces(const std::vector<int32_t>& labels, int n,
                                  const MapLimits& limits, const cv::Mat& dist, double tolerance) {
  const int w = limits.width();
  const int h = limits.height();
  const double r = limits.resolution();
  struct Acc {
    int i0 = std::numeric_limits<int>::max(), j0 = std::numeric_limits<int>::max();
    int i1 = -1, j1 = -1;
    long count = 0;
    double si = 0.0, sj = 0.0;
    float max_d = 0.0f;
  };
  std::vector<Acc> acc(static_cast<size_t>(n));
  const float* d = dist.ptr<float>();
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const int k = j * w + i;
      const int32_t l = labels[k];
      if (l < 0) continue;
      Acc& a = acc[l];
      a.i0 = std::min(a.i0, i);
      a.i1 = std::max(a.i1, i);
      a.j0 = std::min(a.j0, j);
      a.j1 = std::max(a.j1, j);
      ++a.count;
      a.si += i;
      a.sj += j;
      a.max_d = std::max(a.max_d, d[k]);
    }
  }
  std::vector<Space> spaces(static_cast<size_t>(n));
  for (int id = 0; id < n; ++id) {
    const Acc& a = acc[id];
    Space& s = spaces[id];
    s.id = id;
    s.area_m2 = a.count * r * r;
    const double c = static_cast<double>(std::max(1L, a.count));
    s.centroid = limits.CellCenter(CellIndex(0, 0)) + Eigen::Vector2d(a.si / c, a.sj / c) * r;
    s.inscribed_radius = a.max_d * r;
    if (a.count == 0) continue;
    // Outline of the largest piece, one cell of padding for findContours.
    cv::Mat mask(a.j1 - a.j0 + 3, a.i1 - a.i0 + 3, CV_8U, cv::Scalar(0));
    for (int j = a.j0; j <= a.j1; ++j) {
      for (int i = a.i0; i <= a.i1; ++i) {
        if (labels[j * w + i] == id) mask.at<uint8_t>(j - a.j0 + 1, i - a.i0 + 1) = 255;
      }
    }
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    if (contours.empty()) continue;
    const auto largest = std::max_element(
        contours.begin(), contours.end(),
        [](const auto& x, const auto& y) { return cv::contourArea(x) < cv::contourArea(y); });
    std::vector<cv::Point> simple;
    cv::approxPolyDP(*largest, simple, std::max(0.5, tolerance / r), true);
    for (const cv::Point& p : simple) {
      s.polygon.push_back(limits.CellCenter(CellIndex(p.x - 1 + a.i0, p.y - 1 + a.j0)));
    }
    double twice_area = 0.0;
    for (size_t k = 0; k < s.polygon.size(); ++k) {
      const Eigen::Vector2d& p = s.polygon[k];
      const Eigen::Vector2d& q = s.polygon[(k + 1) % s.polygon.size()];
      twice_area += p.x() * q.y() - q.x() * p.y();
    }
    if (twice_area < 0.0) std::reverse(s.polygon.begin(), s.polygon.end());
  }
  return spaces;
}

// The opening a door's boundary piece passes through, from the jambs: the
// shortest chord through one of the piece's cells whose two ends are
// occupied cells (unknown cells on the way are allowed: an opening seen only
// in part). Its middle is the door's position and its free length the width,
// whatever part of the opening the free cells show. A piece that is not in
// an opening (both ends of every short chord not walls) gives nullopt.
struct Opening {
  Eigen::Vector2d middle;  // Cells (continuous, cell centres at integers).
  double width = 0.0;      // Cells.
};

std::optional<Opening> ShortestChord(const Grid2D<uint8_t>& classes, const std::vector<int>& cells,
                                     double min_cells, double max_cells) {
  const int w = classes.width();
  const int h = classes.height();
  const std::vector<uint8_t>& c = classes.data();
  constexpr int kDirections = 36;  // 5 degrees apart.
  constexpr double kStep = 0.25;   // Cells.
  // March from p along u until an occupied cell: the distance, or -1 when
  // none within `limit` (or the map's edge).
  auto march = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& u, double limit) {
    for (double t = kStep; t <= limit; t += kStep) {
      const Eigen::Vector2d q = p + t * u;
      const int i = static_cast<int>(std::lround(q.x()));
      const int j = static_cast<int>(std::lround(q.y()));
      if (i < 0 || j < 0 || i >= w || j >= h) return -1.0;
      if (c[j * w + i] == kOccupiedClass) return t;
    }
    return -1.0;
  };
  // At most 24 of the piece's cells, spread over it.
  const size_t stride = std::max<size_t>(1, cells.size() / 24);
  std::optional<Opening> best;
  for (size_t n = 0; n < cells.size(); n += stride) {
    const Eigen::Vector2d p(cells[n] % w, cells[n] / w);
    for (int k = 0; k < kDirections; ++k) {
      const double a = std::numbers::pi * k / kDirections;
      const Eigen::Vector2d u(std::cos(a), std::sin(a));
      const double limit = best ? best->width : max_cells;
      const double t1 = march(p, u, limit);
      if (t1 < 0.0) continue;
      const double t2 = march(p, -u, limit - t1);
      if (t2 < 0.0) continue;
      // Each end lies up to one step into its wall cell: the free length is
      // the chord less half a step at each end.
      const double width = t1 + t2 - kStep;
      // Narrower is a gap in a wall's line of hits, not an opening.
      if (width < min_cells) continue;
      if (!best || width < best->width) best = Opening{p + 0.5 * (t1 - t2) * u, width};
    }
  }
  return best;
}

// When no chord crosses the boundary piece itself: the opening near it. On a
// partial map the two spaces' fronts can meet off the opening — a room seen
// only as a narrow wedge through one end of its door: the corridor's front
// comes through the opening before the wedge's reaches it, and the boundary
// lies inside the room, where no chord ends on both jambs (walls7: doors
// found 0.42 m from the true one). The opening is then the closest pair of
// wall cells near the piece (ends within the widest door of it, the middle
// within half of it) that an opening would have between its jambs:
//  - as far apart as a door (min_cells..max_cells of free length),
//  - nothing but free or unknown cells between them, at least one of them a
//    free cell of one of the two spaces (it is the passage between them),
//  - the middle at least kMinMiddleClearance x the width from every wall: an
//    opening's middle is half its width from both jambs, while a pair on one
//    wall face or across a corner has its middle close to a wall.
constexpr double kMinMiddleClearance = 0.4;

std::optional<Opening> JambsNearPiece(const Grid2D<uint8_t>& classes, const cv::Mat& dist,
                                      const std::vector<int32_t>& labels, int a, int b,
                                      const std::vector<int>& piece, double min_cells,
                                      double max_cells) {
  const int w = classes.width();
  const int h = classes.height();
  const std::vector<uint8_t>& c = classes.data();
  const float* d = dist.ptr<float>();
  int i0 = w, i1 = -1, j0 = h, j1 = -1;
  for (int k : piece) {
    i0 = std::min(i0, k % w), i1 = std::max(i1, k % w);
    j0 = std::min(j0, k / w), j1 = std::max(j1, k / w);
  }
  const int reach = static_cast<int>(std::ceil(max_cells));
  // Wall cells with a free or unknown 4-neighbour: where a jamb can be.
  std::vector<Eigen::Vector2i> edge;
  for (int j = std::max(1, j0 - reach); j <= std::min(h - 2, j1 + reach); ++j) {
    for (int i = std::max(1, i0 - reach); i <= std::min(w - 2, i1 + reach); ++i) {
      const int k = j * w + i;
      if (c[k] != kOccupiedClass) continue;
      if (c[k - 1] != kOccupiedClass || c[k + 1] != kOccupiedClass || c[k - w] != kOccupiedClass ||
          c[k + w] != kOccupiedClass) {
        edge.emplace_back(i, j);
      }
    }
  }
  const double half_reach = 0.5 * max_cells;
  auto near_piece = [&](const Eigen::Vector2d& m) {
    const double dx = std::max({i0 - m.x(), 0.0, m.x() - i1});
    const double dy = std::max({j0 - m.y(), 0.0, m.y() - j1});
    return dx * dx + dy * dy <= half_reach * half_reach;
  };
  std::optional<Opening> best;
  for (size_t p = 0; p < edge.size(); ++p) {
    for (size_t q = p + 1; q < edge.size(); ++q) {
      const Eigen::Vector2d e1 = edge[p].cast<double>(), e2 = edge[q].cast<double>();
      const double length = (e2 - e1).norm();
      const double width = length - 1.0;  // Between the two cells' inner sides.
      if (width < min_cells || width > max_cells || (best && width >= best->width)) continue;
      const Eigen::Vector2d middle = 0.5 * (e1 + e2);
      if (!near_piece(middle)) continue;
      const int mi = static_cast<int>(std::lround(middle.x()));
      const int mj = static_cast<int>(std::lround(middle.y()));
      if (d[mj * w + mi] < kMinMiddleClearance * width) continue;
      // Between the two: no wall, and a free cell of one of the spaces.
      bool clear = true, passage = false;
      const int steps = static_cast<int>(std::ceil(2.0 * length));
      for (int n = 1; n < steps && clear; ++n) {
        const Eigen::Vector2d x = e1 + (e2 - e1) * (static_cast<double>(n) / steps);
        const int k =
            static_cast<int>(std::lround(x.y())) * w + static_cast<int>(std::lround(x.x()));
        if (k == edge[p].y() * w + edge[p].x() || k == edge[q].y() * w + edge[q].x()) continue;
        clear = c[k] != kOccupiedClass;
        passage = passage || (c[k] == kFreeClass && (labels[k] == a || labels[k] == b));
      }
      if (clear && passage) best = Opening{middle, width};
    }
  }
  return best;
}

// Seeds of the chosen method into `seeds` (-1 elsewhere); returns their count.
int Seed(const Grid2D<uint8_t>& classes, const cv::Mat& dist, const TopologyOptions& o,
         const double* radius_hint, int cores_hint, std::vector<int32_t>& seeds, double& radius) {
  const double res = classes.limits().resolution();
  const int min_cells = std::max(1, static_cast<int>(std::ceil(o.min_core_area / (res * res))));
  if (o.method == SegmentationMethod::kDistance) {
    int best = -1;
    double best_r = o.min_radius;
    if (radius_hint) {
      // One core and one labelling at the previous radius: its components
      // are the seeds unless they are fewer than before.
      const int n = TakeComponents(Core(classes, dist, *radius_hint / res, nullptr), min_cells,
                                   std::numeric_limits<int>::max(), 0, seeds);
      if (n >= cores_hint) {
        radius = *radius_hint;
        return n;
      }
      std::fill(seeds.begin(), seeds.end(), -1);
    }
    if (best < 0) {
      for (double r = o.min_radius; r <= o.max_radius + 1e-9; r += o.radius_step) {
        const int n = CountComponents(Core(classes, dist, r / res, nullptr), min_cells);
        if (n > best) best = n, best_r = r;
      }
    }
    radius = best_r;
    return TakeComponents(Core(classes, dist, best_r / res, nullptr), min_cells,
                          std::numeric_limits<int>::max(), 0, seeds);
  }
  // Morphological: erode one cell at a time, taking components that are
  // small enough as they come off.
  const int max_cells = static_cast<int>(std::floor(o.max_core_area / (res * res)));
  double max_dist = 0.0;
  cv::minMaxLoc(dist, nullptr, &max_dist);
  int count = 0;
  radius = 0.0;
  for (double r = 1.0; r <= max_dist; r += 1.0) {
    const cv::Mat core = Core(classes, dist, static_cast<float>(r), &seeds);
    if (cv::countNonZero(core) == 0) break;
    count += TakeComponents(core, min_cells, max_cells, count, seeds);
  }
  return count;
}

Result<Topology> Segment(const Grid2D<uint8_t>& classes, const TopologyOptions& o,
                         const double* radius_hint, int cores_hint) {
  Topology t;
  t.cell_classes = classes;
  const MapLimits& limits = classes.limits();
  const int w = limits.width();
  const int h = limits.height();
  const double res = limits.resolution();
  const cv::Mat dist = DistanceToWalls(classes);

  std::vector<int32_t> labels(static_cast<size_t>(w) * h, -1);
  t.cores = Seed(classes, dist, o, radius_hint, cores_hint, labels, t.radius);
  Grow(classes, labels);
  int n = t.cores + LabelLeftovers(classes, t.cores, labels);

  // Merge across boundaries too wide for a door, and spaces too small to be
  // one, until nothing changes.
  const int min_space_cells = static_cast<int>(std::ceil(o.min_space_area / (res * res)));
  std::vector<BoundaryPiece> pieces;
  for (int round = 0; round < 64; ++round) {
    n = Compact(labels);
    pieces = FindBoundaries(labels, w, h, dist, res);
    std::vector<int> parent(static_cast<size_t>(n));
    std::iota(parent.begin(), parent.end(), 0);
    bool merged = false;
    for (const BoundaryPiece& p : pieces) {
      if (p.extent_m > o.max_door_width && Find(parent, p.a) != Find(parent, p.b)) {
        parent[Find(parent, p.a)] = Find(parent, p.b);
        merged = true;
      }
    }
    if (!merged) {
      std::vector<long> cells(static_cast<size_t>(n), 0);
      for (int32_t l : labels) {
        if (l >= 0) ++cells[l];
      }
      // Undersized spaces join the neighbour they share the most boundary
      // with (the merges chain through the union-find); alone, they go.
      std::vector<std::map<int, size_t>> shared(static_cast<size_t>(n));
      for (const BoundaryPiece& p : pieces) {
        const size_t len = p.cells_a.size() + p.cells_b.size();
        shared[p.a][p.b] += len;
        shared[p.b][p.a] += len;
      }
      std::vector<bool> drop(static_cast<size_t>(n), false);
      bool any = false;
      for (int s = 0; s < n; ++s) {
        if (cells[s] >= min_space_cells) continue;
        any = true;
        if (shared[s].empty()) {
          drop[s] = true;
          continue;
        }
        const auto best = std::max_element(shared[s].begin(), shared[s].end(),
                                           [](auto& x, auto& y) { return x.second < y.second; });
        if (Find(parent, s) != Find(parent, best->first)) {
          parent[Find(parent, s)] = Find(parent, best->first);
        }
      }
      if (!any) break;
      for (int32_t& l : labels) {
        if (l >= 0 && drop[l]) l = -1;
      }
    }
    n = ApplyMerges(parent, labels);
  }
  n = Compact(labels);
  pieces = FindBoundaries(labels, w, h, dist, res);

  // Spaces.
  t.spaces = DescribeSpaces(labels, n, limits, dist, o.polygon_tolerance);
  // Doors: the door-sized pieces; a pair with only noise-sized pieces keeps
  // its largest one so the graph stays connected.
  std::map<std::pair<int, int>, std::vector<const BoundaryPiece*>> by_pair;
  for (const BoundaryPiece& p : pieces) by_pair[{p.a, p.b}].push_back(&p);
  for (auto& [pair, list] : by_pair) {
    std::vector<const BoundaryPiece*> doors;
    for (const BoundaryPiece* p : list) {
      if (p->extent_m >= o.min_door_width) doors.push_back(p);
    }
    if (doors.empty()) {
      doors.push_back(*std::max_element(
          list.begin(), list.end(), [](auto* x, auto* y) { return x->extent_m < y->extent_m; }));
    }
    for (const BoundaryPiece* p : doors) {
      Eigen::Vector2d ma = Eigen::Vector2d::Zero(), mb = Eigen::Vector2d::Zero();
      for (int k : p->cells_a) ma += limits.CellCenter(CellIndex(k % w, k / w));
      for (int k : p->cells_b) mb += limits.CellCenter(CellIndex(k % w, k / w));
      ma /= static_cast<double>(std::max<size_t>(1, p->cells_a.size()));
      mb /= static_cast<double>(std::max<size_t>(1, p->cells_b.size()));
      Door d;
      d.id = static_cast<int>(t.doors.size());
      d.spaces = {p->a, p->b};
      d.position = 0.5 * (ma + mb);
      d.yaw = std::atan2(mb.y() - ma.y(), mb.x() - ma.x());
      // The opening is as wide as twice the clearance at its middle, unless
      // the boundary itself is shorter (a door half in the unknown) ...
      d.width_m = std::min(p->extent_m, 2.0 * p->max_dist_m);
      // ... or, where both jambs are mapped, the chord between them: on a
      // partial map the free cells may show only part of the opening.
      std::vector<int> piece = p->cells_a;
      piece.insert(piece.end(), p->cells_b.begin(), p->cells_b.end());
      std::optional<Opening> opening;
      if (o.door_from_jambs) {
        const double min_cells = o.min_door_width / res, max_cells = o.max_door_width / res;
        opening = ShortestChord(classes, piece, min_cells, max_cells);
        if (!opening && o.door_chord_near_boundary) {
          opening = JambsNearPiece(classes, dist, labels, p->a, p->b, piece, min_cells, max_cells);
        }
      }
      if (opening) {
        d.position = limits.CellCenter(CellIndex(0, 0)) + opening->middle * res;
        d.width_m = opening->width * res;
      }
      t.doors.push_back(d);
      t.edges.push_back({p->a, p->b, d.id});
      t.spaces[p->a].doors.push_back(d.id);
      t.spaces[p->b].doors.push_back(d.id);
    }
  }
  int rooms = 0, corridors = 0;
  for (Space& s : t.spaces) {
    const double span = 2.0 * std::max(s.inscribed_radius, res);
    s.kind = s.area_m2 / (span * span) >= o.corridor_elongation ? SpaceKind::kCorridor
                                                                : SpaceKind::kRoom;
    s.label = s.kind == SpaceKind::kCorridor ? "corridor " + std::to_string(++corridors)
                                             : "room " + std::to_string(++rooms);
  }
  t.labels = Grid2D<int32_t>(limits, -1);
  t.labels.data() = std::move(labels);
  return t;
}

}  // namespace

const char* SegmentationMethodName(SegmentationMethod method) {
  return method == SegmentationMethod::kDistance ? "distance" : "morphological";
}

const char* SpaceKindName(SpaceKind kind) { return kind == SpaceKind::kRoom ? "room" : "corridor"; }

Status ValidateTopologyOptions(const TopologyOptions& o) {
  auto bad = [](const std::string& what) {
    return InvalidArgumentError("topology options: " + what);
  };
  if (o.occupied_percent < 1 || o.occupied_percent > 100) {
    return bad("occupied_percent must be in 1..100");
  }
  if (!(o.min_radius > 0.0) || !(o.max_radius >= o.min_radius)) {
    return bad("need 0 < min_radius <= max_radius");
  }
  if (!(o.radius_step > 0.0)) return bad("radius_step must be > 0");
  if (!(o.min_core_area > 0.0)) return bad("min_core_area must be > 0");
  if (!(o.max_core_area >= o.min_core_area)) return bad("max_core_area must be >= min_core_area");
  if (!(o.max_door_width > 0.0)) return bad("max_door_width must be > 0");
  if (!(o.min_door_width >= 0.0) || o.min_door_width > o.max_door_width) {
    return bad("need 0 <= min_door_width <= max_door_width");
  }
  if (!(o.min_space_area >= 0.0)) return bad("min_space_area must be >= 0");
  if (!(o.corridor_elongation > 0.0)) return bad("corridor_elongation must be > 0");
  if (!(o.polygon_tolerance >= 0.0)) return bad("polygon_tolerance must be >= 0");
  return Status::Ok();
}

Result<Topology> ComputeTopology(const Grid2D<uint8_t>& occupancy, const TopologyOptions& o) {
  CARTO_RETURN_IF_ERROR(ValidateTopologyOptions(o));
  if (occupancy.width() <= 0 || occupancy.height() <= 0) {
    return InvalidArgumentError("topology: the occupancy map is empty");
  }
  return Segment(Classify(occupancy, o.occupied_percent), o, nullptr, 0);
}

Result<Topology> UpdateTopology(const Topology& previous, const Grid2D<uint8_t>& occupancy,
                                const TopologyOptions& o) {
  CARTO_RETURN_IF_ERROR(ValidateTopologyOptions(o));
  if (occupancy.width() <= 0 || occupancy.height() <= 0) {
    return InvalidArgumentError("topology: the occupancy map is empty");
  }
  Grid2D<uint8_t> classes = Classify(occupancy, o.occupied_percent);
  const MapLimits& a = classes.limits();
  const MapLimits& b = previous.cell_classes.limits();
  const bool same_grid = a.width() == b.width() && a.height() == b.height() &&
                         a.resolution() == b.resolution() && a.origin() == b.origin();
  if (same_grid && classes.data() == previous.cell_classes.data()) return previous;
  const bool hint = previous.cores > 0 && o.method == SegmentationMethod::kDistance;
  return Segment(classes, o, hint ? &previous.radius : nullptr, previous.cores);
}

bool TopologyIsConsistent(const Topology& t, std::string* why) {
  auto fail = [&](const std::string& m) {
    if (why) *why = m;
    return false;
  };
  const int n = static_cast<int>(t.spaces.size());
  for (const Space& s : t.spaces) {
    if (!(s.area_m2 > 0.0)) return fail("space " + std::to_string(s.id) + " has no area");
  }
  std::vector<int> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  for (const Door& d : t.doors) {
    const auto [a, b] = d.spaces;
    if (a < 0 || b < 0 || a >= n || b >= n || a == b) {
      return fail("door " + std::to_string(d.id) + " does not join two spaces");
    }
    parent[Find(parent, a)] = Find(parent, b);
  }
  for (int s = 1; s < n; ++s) {
    if (Find(parent, s) != Find(parent, 0)) {
      return fail("space " + std::to_string(s) + " is not connected to space 0");
    }
  }
  return true;
}

}  // namespace cartomatic::mapping
