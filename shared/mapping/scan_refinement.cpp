#include "shared/mapping/scan_refinement.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace cartomatic::mapping {
namespace {

Status Bad(const std::string& what, const char* field, const char* why) {
  return InvalidArgumentError(what + "." + field + ": " + why);
}

bool Positive(double v) { return std::isfinite(v) && v > 0.0; }

// Eigen-decomposition of the symmetric [a b; b c]: the eigenvalues
// (larger first) and the angle of the larger one's eigenvector.
struct Sym2Eigen {
  double large, small, angle;
};
Sym2Eigen Decompose(double a, double b, double c) {
  const double mean = 0.5 * (a + c);
  const double radius = std::hypot(0.5 * (a - c), b);
  return {mean + radius, mean - radius, 0.5 * std::atan2(2.0 * b, a - c)};
}

uint64_t Mix(uint64_t k) {  // splitmix64's finaliser.
  k ^= k >> 30;
  k *= 0xbf58476d1ce4e5b9ULL;
  k ^= k >> 27;
  k *= 0x94d049bb133111ebULL;
  k ^= k >> 31;
  return k;
}

int64_t CellKey(int64_t i, int64_t j) {
  return static_cast<int64_t>((static_cast<uint64_t>(i) << 32) ^ static_cast<uint32_t>(j));
}

}  // namespace

Status ValidateLineMapOptions(const LineMapOptions& o) {
  const std::string w = "line_map";
  if (!Positive(o.resolution)) return Bad(w, "resolution", "must be > 0");
  if (o.normal_neighbors < 1) return Bad(w, "normal_neighbors", "must be at least 1");
  if (!Positive(o.normal_radius)) return Bad(w, "normal_radius", "must be > 0");
  if (!(o.max_normal_flatness >= 0.0 && o.max_normal_flatness <= 1.0)) {
    return Bad(w, "max_normal_flatness", "must be in [0, 1]");
  }
  if (!(o.min_coherence >= 0.0 && o.min_coherence <= 1.0)) {
    return Bad(w, "min_coherence", "must be in [0, 1]");
  }
  return Status::Ok();
}

Status ValidateRefineOptions(const RefineOptions& o) {
  const std::string w = "refine";
  if (o.max_iterations < 1) return Bad(w, "max_iterations", "must be at least 1");
  for (auto [name, v] : {std::pair{"max_correspondence", o.max_correspondence},
                         {"cauchy_scale", o.cauchy_scale},
                         {"max_translation", o.max_translation},
                         {"max_rotation", o.max_rotation},
                         {"step_tolerance", o.step_tolerance}}) {
    if (!Positive(v)) return Bad(w, name, "must be > 0");
  }
  if (o.max_points < 0) return Bad(w, "max_points", "must be >= 0");
  if (o.min_correspondences < 3) return Bad(w, "min_correspondences", "must be at least 3");
  if (!(o.damping >= 0.0) || !std::isfinite(o.damping)) return Bad(w, "damping", "must be >= 0");
  return Status::Ok();
}

std::vector<Eigen::Vector2f> ScanNormals(std::span<const Eigen::Vector2f> points,
                                         const LineMapOptions& options) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<Eigen::Vector2f> normals(points.size(), Eigen::Vector2f(nan, nan));
  const int n = static_cast<int>(points.size());
  const double r2 = options.normal_radius * options.normal_radius;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector2d pi = points[i].cast<double>();
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double sxx = 0, sxy = 0, syy = 0;
    int count = 0;
    for (int j = std::max(0, i - options.normal_neighbors);
         j <= std::min(n - 1, i + options.normal_neighbors); ++j) {
      const Eigen::Vector2d d = points[j].cast<double>() - pi;
      if (d.squaredNorm() > r2) continue;
      sum += d;
      sxx += d.x() * d.x();
      sxy += d.x() * d.y();
      syy += d.y() * d.y();
      ++count;
    }
    if (count < 3) continue;
    const Eigen::Vector2d m = sum / count;
    const Sym2Eigen e = Decompose(sxx / count - m.x() * m.x(), sxy / count - m.x() * m.y(),
                                  syy / count - m.y() * m.y());
    if (!(e.large > 0.0) || e.small > options.max_normal_flatness * e.large) continue;
    // The normal is across the line's direction.
    normals[i] = Eigen::Vector2f(static_cast<float>(-std::sin(e.angle)),
                                 static_cast<float>(std::cos(e.angle)));
  }
  return normals;
}

LineMap LineMap::Build(std::span<const Scan> scans, const LineMapOptions& options) {
  struct Entry {
    int64_t key;
    int64_t order;
    double x, y, nxx, nxy, nyy;
  };
  std::vector<Entry> entries;
  size_t total = 0;
  for (const Scan& s : scans) total += s.points.size();
  entries.reserve(total);
  const double inv = 1.0 / options.resolution;
  for (const Scan& s : scans) {
    const std::vector<Eigen::Vector2f> normals = ScanNormals(s.points, options);
    const double c = s.pose.cos_theta(), sn = s.pose.sin_theta();
    for (size_t k = 0; k < s.points.size(); ++k) {
      if (std::isnan(normals[k].x())) continue;
      const Eigen::Vector2d w = s.pose * s.points[k].cast<double>();
      const double nx = c * normals[k].x() - sn * normals[k].y();
      const double ny = sn * normals[k].x() + c * normals[k].y();
      const int64_t key = CellKey(static_cast<int64_t>(std::floor(w.x() * inv)),
                                  static_cast<int64_t>(std::floor(w.y() * inv)));
      entries.push_back(
          {key, static_cast<int64_t>(entries.size()), w.x(), w.y(), nx * nx, nx * ny, ny * ny});
    }
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.key != b.key ? a.key < b.key : a.order < b.order;
  });

  LineMap map;
  map.resolution_ = options.resolution;
  std::vector<int64_t> keys;
  for (size_t a = 0; a < entries.size();) {
    size_t b = a;
    double x = 0, y = 0, nxx = 0, nxy = 0, nyy = 0;
    while (b < entries.size() && entries[b].key == entries[a].key) {
      x += entries[b].x;
      y += entries[b].y;
      nxx += entries[b].nxx;
      nxy += entries[b].nxy;
      nyy += entries[b].nyy;
      ++b;
    }
    const int count = static_cast<int>(b - a);
    const Sym2Eigen e = Decompose(nxx, nxy, nyy);
    if (e.large > 0.0 && (e.large - e.small) >= options.min_coherence * (e.large + e.small)) {
      map.elements_.push_back({Eigen::Vector2d(x / count, y / count),
                               Eigen::Vector2d(std::cos(e.angle), std::sin(e.angle)), count});
      keys.push_back(entries[a].key);
    }
    a = b;
  }

  uint64_t capacity = 16;
  while (capacity < 2 * keys.size()) capacity <<= 1;
  map.mask_ = capacity - 1;
  map.keys_.assign(capacity, 0);
  map.slots_.assign(capacity, 0);
  for (size_t e = 0; e < keys.size(); ++e) {
    uint64_t slot = Mix(static_cast<uint64_t>(keys[e])) & map.mask_;
    while (map.slots_[slot] != 0) slot = (slot + 1) & map.mask_;
    map.keys_[slot] = keys[e];
    map.slots_[slot] = static_cast<int32_t>(e + 1);
  }
  return map;
}

int64_t LineMap::Find(int64_t key) const {
  if (elements_.empty()) return -1;
  uint64_t slot = Mix(static_cast<uint64_t>(key)) & mask_;
  while (slots_[slot] != 0) {
    if (keys_[slot] == key) return slots_[slot] - 1;
    slot = (slot + 1) & mask_;
  }
  return -1;
}

const LineMap::Element* LineMap::Nearest(const Eigen::Vector2d& p, double max_distance) const {
  const double inv = 1.0 / resolution_;
  // The 2 x 2 cells nearest to p: they hold every element within half a
  // cell of it.
  const double fx = p.x() * inv - 0.5, fy = p.y() * inv - 0.5;
  const int64_t ci = static_cast<int64_t>(std::floor(fx));
  const int64_t cj = static_cast<int64_t>(std::floor(fy));
  const Element* best = nullptr;
  double best_d2 = max_distance * max_distance;
  for (int64_t i = ci; i <= ci + 1; ++i) {
    for (int64_t j = cj; j <= cj + 1; ++j) {
      const int64_t e = Find(CellKey(i, j));
      if (e < 0) continue;
      const double d2 = (elements_[e].point - p).squaredNorm();
      if (d2 <= best_d2) {
        best_d2 = d2;
        best = &elements_[e];
      }
    }
  }
  return best;
}

RefineResult RefinePose(const LineMap& map, std::span<const Eigen::Vector2f> points,
                        const Pose2& initial, const RefineOptions& options) {
  RefineResult result;
  result.pose = initial;
  const size_t n = points.size();
  const size_t stride = options.max_points > 0 && n > static_cast<size_t>(options.max_points)
                            ? (n + options.max_points - 1) / options.max_points
                            : 1;
  const double c2 = options.cauchy_scale * options.cauchy_scale;
  double x = initial.x(), y = initial.y(), theta = initial.theta();
  Eigen::Matrix3d h_last = Eigen::Matrix3d::Zero();
  for (int it = 0; it < options.max_iterations; ++it) {
    const double c = std::cos(theta), s = std::sin(theta);
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    double sum_w = 0.0, sum_wr2 = 0.0;
    int matched = 0;
    for (size_t k = 0; k < n; k += stride) {
      const double px = points[k].x(), py = points[k].y();
      const Eigen::Vector2d q(c * px - s * py + x, s * px + c * py + y);
      const LineMap::Element* e = map.Nearest(q, options.max_correspondence);
      if (e == nullptr) continue;
      const double r = e->normal.dot(q - e->point);
      const Eigen::Vector3d j(
          e->normal.x(), e->normal.y(),
          e->normal.x() * (-s * px - c * py) + e->normal.y() * (c * px - s * py));
      const double w = 1.0 / (1.0 + r * r / c2);
      h.noalias() += w * j * j.transpose();
      g += w * r * j;
      sum_w += w;
      sum_wr2 += w * r * r;
      ++matched;
    }
    result.iterations = it + 1;
    result.correspondences = matched;
    if (matched < options.min_correspondences) return result;
    result.rms = std::sqrt(sum_wr2 / sum_w);
    h_last = h / matched;
    const double lambda = options.damping * h.trace() / 3.0;
    const Eigen::Vector3d delta = -(h + lambda * Eigen::Matrix3d::Identity()).ldlt().solve(g);
    if (!delta.allFinite()) return result;
    x += delta.x();
    y += delta.y();
    theta += delta.z();
    if (delta.cwiseAbs().maxCoeff() < options.step_tolerance) break;
  }
  const Pose2 refined(x, y, theta);
  const Pose2 off = Between(initial, refined);
  result.min_eigen = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(h_last).eigenvalues()(0);
  if (off.translation().norm() > options.max_translation ||
      std::abs(off.theta()) > options.max_rotation) {
    return result;
  }
  result.pose = refined;
  result.accepted = true;
  return result;
}

}  // namespace cartomatic::mapping
