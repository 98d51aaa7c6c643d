#include "robot/perception/line_fit.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "robot/perception/inlier_split.h"

namespace cartomatic::perception {
namespace {

std::vector<int> InliersOf(const Line2& line, std::span<const Eigen::Vector2d> points,
                           double distance) {
  std::vector<int> out;
  for (size_t i = 0; i < points.size(); ++i) {
    if (std::abs(line.SignedDistance(points[i])) <= distance) out.push_back(static_cast<int>(i));
  }
  return out;
}

LineFit RefitOn(const std::vector<int>& indices, std::span<const Eigen::Vector2d> points) {
  std::vector<Eigen::Vector2d> p;
  p.reserve(indices.size());
  for (const int i : indices) p.push_back(points[static_cast<size_t>(i)]);
  LineFit fit = FitLineLeastSquares(p);
  fit.inlier_indices = indices;
  return fit;
}

}  // namespace

Line2 Line2::FacingPoint(const Eigen::Vector2d& p) const {
  if (SignedDistance(p) >= 0.0) return *this;
  return Line2{-normal, -offset};
}

std::vector<Eigen::Vector2d> ScanPointsInRobot(const LaserScan& scan,
                                               const Pose2& sensor_in_robot) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(scan.ranges.size());
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    if (!scan.IsReturn(k)) continue;
    const double a = scan.BeamAngle(k);
    const double r = scan.ranges[k];
    out.push_back(sensor_in_robot * Eigen::Vector2d(r * std::cos(a), r * std::sin(a)));
  }
  return out;
}

LineFit FitLineLeastSquares(std::span<const Eigen::Vector2d> points) {
  CARTO_CHECK(points.size() >= 2);
  const double n = static_cast<double>(points.size());
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) centroid += p;
  centroid /= n;
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) scatter += (p - centroid) * (p - centroid).transpose();
  scatter /= n;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  LineFit fit;
  fit.line.normal = eig.eigenvectors().col(0).normalized();
  fit.line.offset = -fit.line.normal.dot(centroid);
  fit.centroid = centroid;
  fit.inliers = static_cast<int>(points.size());
  const Eigen::Vector2d dir = fit.line.Direction();
  double sq = 0.0;
  fit.extent_min = std::numeric_limits<double>::infinity();
  fit.extent_max = -std::numeric_limits<double>::infinity();
  for (const Eigen::Vector2d& p : points) {
    sq += std::pow(fit.line.SignedDistance(p), 2);
    const double s = dir.dot(p - centroid);
    fit.extent_min = std::min(fit.extent_min, s);
    fit.extent_max = std::max(fit.extent_max, s);
  }
  fit.rms = std::sqrt(sq / n);
  const double sigma2 = eig.eigenvalues()(0) * n / std::max(1.0, n - 2.0);
  const double spread = std::max(eig.eigenvalues()(1), 1e-12);
  fit.angle_variance = sigma2 / (n * spread);
  fit.offset_variance = sigma2 / n;
  return fit;
}

Result<LineFit> FitLine(std::span<const Eigen::Vector2d> points, const LineFitOptions& options) {
  if (!(options.inlier_distance > 0.0) || options.iterations <= 0 || options.min_inliers < 2 ||
      options.min_length < 0.0 || options.refinements < 0) {
    return InvalidArgumentError(
        "line fit options: inlier_distance and iterations must be positive, min_inliers >= 2, "
        "min_length >= 0, refinements >= 0");
  }
  if (points.size() < static_cast<size_t>(options.min_inliers)) {
    return NotFoundError("line fit: " + std::to_string(points.size()) +
                         " points, fewer than min_inliers " + std::to_string(options.min_inliers));
  }
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
  int best_score = -1;
  Line2 best;
  for (int it = 0; it < options.iterations; ++it) {
    const Eigen::Vector2d& a = points[pick(rng)];
    const Eigen::Vector2d& b = points[pick(rng)];
    const Eigen::Vector2d d = b - a;
    if (d.norm() < 0.05) continue;  // Too close to define a direction.
    const Eigen::Vector2d n = Eigen::Vector2d(-d.y(), d.x()).normalized();
    const Line2 candidate{n, -n.dot(a)};
    int score = 0;
    for (const Eigen::Vector2d& p : points) {
      if (std::abs(candidate.SignedDistance(p)) <= options.inlier_distance) ++score;
    }
    if (score > best_score) {
      best_score = score;
      best = candidate;
    }
  }
  if (best_score < options.min_inliers) {
    return NotFoundError("line fit: no line with " + std::to_string(options.min_inliers) +
                         " inliers among " + std::to_string(points.size()) + " points");
  }
  std::vector<int> inliers = InliersOf(best, points, options.inlier_distance);
  LineFit fit = RefitOn(inliers, points);
  for (int r = 1; r < options.refinements; ++r) {
    inliers = InliersOf(fit.line, points, options.inlier_distance);
    if (inliers.size() < 2) break;
    fit = RefitOn(inliers, points);
  }
  if (fit.inliers < options.min_inliers || fit.Length() < options.min_length) {
    return NotFoundError("line fit: the best line has " + std::to_string(fit.inliers) +
                         " inliers over " + std::to_string(fit.Length()) +
                         " m, below min_inliers / min_length");
  }
  return fit;
}

std::vector<LineFit> ExtractLines(std::span<const Eigen::Vector2d> points,
                                  const LineFitOptions& options, int max_lines) {
  std::vector<LineFit> lines;
  std::vector<int> remaining(points.size());
  for (size_t i = 0; i < points.size(); ++i) remaining[i] = static_cast<int>(i);
  LineFitOptions o = options;
  // A failed candidate (too short) does not end the search at once: its
  // points are set aside and the next largest set tried.
  int failures = 0;
  while (static_cast<int>(lines.size()) < max_lines && failures < 3) {
    std::vector<Eigen::Vector2d> p;
    p.reserve(remaining.size());
    for (const int i : remaining) p.push_back(points[static_cast<size_t>(i)]);
    LineFitOptions relaxed = o;
    relaxed.min_length = 0.0;
    Result<LineFit> fit = FitLine(p, relaxed);
    ++o.seed;
    if (!fit.ok()) break;
    LineFit line = std::move(fit).value();
    TakeInliers(&line.inlier_indices, &remaining);
    if (line.Length() >= options.min_length) {
      lines.push_back(std::move(line));
    } else {
      ++failures;
    }
  }
  return lines;
}

}  // namespace cartomatic::perception
