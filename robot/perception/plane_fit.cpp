#include "robot/perception/plane_fit.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "robot/perception/inlier_split.h"

namespace cartomatic::perception {
namespace {

// RANSAC scores each candidate on at most this many points (evenly strided);
// the winner's inliers are then taken from all points.
constexpr size_t kMaxScoredPoints = 4000;

double WeightOf(std::span<const double> weights, size_t i) {
  return weights.empty() ? 1.0 : weights[i];
}

bool SatisfiesConstraint(const Eigen::Vector3d& normal, const PlaneFitOptions& options) {
  const double c = std::abs(normal.dot(options.axis));
  switch (options.constraint) {
    case NormalConstraint::kAny:
      return true;
    case NormalConstraint::kNearAxis:
      return c >= std::cos(options.max_axis_angle);
    case NormalConstraint::kPerpendicularAxis:
      return c <= std::sin(options.max_axis_angle);
  }
  return true;
}

Status ValidateOptions(const PlaneFitOptions& o) {
  if (!(o.inlier_distance > 0.0) || o.iterations <= 0 || o.min_inliers < 3 || o.refinements < 0) {
    return InvalidArgumentError(
        "plane fit options: inlier_distance and iterations must be positive, min_inliers >= 3, "
        "refinements >= 0");
  }
  if (o.constraint != NormalConstraint::kAny && std::abs(o.axis.norm() - 1.0) > 1e-6) {
    return InvalidArgumentError("plane fit options: the constraint axis must be a unit vector");
  }
  return Status::Ok();
}

std::vector<int> InliersOf(const Plane3& plane, std::span<const Eigen::Vector3d> points,
                           double distance) {
  std::vector<int> out;
  for (size_t i = 0; i < points.size(); ++i) {
    if (std::abs(plane.SignedDistance(points[i])) <= distance) out.push_back(static_cast<int>(i));
  }
  return out;
}

PlaneFit RefitOn(const std::vector<int>& indices, std::span<const Eigen::Vector3d> points,
                 std::span<const double> weights) {
  std::vector<Eigen::Vector3d> p;
  std::vector<double> w;
  p.reserve(indices.size());
  w.reserve(indices.size());
  for (const int i : indices) {
    p.push_back(points[static_cast<size_t>(i)]);
    w.push_back(WeightOf(weights, static_cast<size_t>(i)));
  }
  PlaneFit fit = FitPlaneLeastSquares(p, w);
  fit.inlier_indices = indices;
  return fit;
}

}  // namespace

Plane3 Plane3::FacingPoint(const Eigen::Vector3d& p) const {
  if (SignedDistance(p) >= 0.0) return *this;
  return Plane3{-normal, -offset};
}

double PlaneFit::NormalSigma() const {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(normal_covariance);
  return std::sqrt(std::max(0.0, eig.eigenvalues()(2)));
}

PlaneFit FitPlaneLeastSquares(std::span<const Eigen::Vector3d> points,
                              std::span<const double> weights) {
  CARTO_CHECK(points.size() >= 3);
  CARTO_CHECK(weights.empty() || weights.size() == points.size());
  double sum_w = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    const double w = WeightOf(weights, i);
    sum_w += w;
    centroid += w * points[i];
  }
  centroid /= sum_w;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d d = points[i] - centroid;
    scatter += WeightOf(weights, i) * d * d.transpose();
  }
  scatter /= sum_w;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);  // Ascending.
  PlaneFit fit;
  fit.plane.normal = eig.eigenvectors().col(0).normalized();
  fit.plane.offset = -fit.plane.normal.dot(centroid);
  fit.centroid = centroid;
  fit.inliers = static_cast<int>(points.size());
  double sq = 0.0;
  for (const Eigen::Vector3d& p : points) sq += std::pow(fit.plane.SignedDistance(p), 2);
  fit.rms = std::sqrt(sq / static_cast<double>(points.size()));
  // Effective sample size of the weights (Kish): the covariance of a weighted
  // mean of n_eff equally noisy points.
  double sum_w2 = 0.0;
  for (size_t i = 0; i < points.size(); ++i) sum_w2 += std::pow(WeightOf(weights, i), 2);
  const double n_eff = sum_w * sum_w / sum_w2;
  const double sigma2 = lambda(0) * static_cast<double>(points.size()) /
                        std::max(1.0, static_cast<double>(points.size()) - 3.0);
  for (int k = 1; k <= 2; ++k) {
    if (lambda(k) > 0.0) {
      const Eigen::Vector3d e = eig.eigenvectors().col(k);
      fit.normal_covariance += sigma2 / (n_eff * lambda(k)) * e * e.transpose();
    }
  }
  fit.offset_variance = sigma2 / n_eff;
  fit.conditioning = lambda(2) > 0.0 ? std::sqrt(lambda(1) / lambda(2)) : 0.0;
  return fit;
}

Result<PlaneFit> FitPlane(std::span<const Eigen::Vector3d> points, std::span<const double> weights,
                          const PlaneFitOptions& options) {
  CARTO_RETURN_IF_ERROR(ValidateOptions(options));
  if (!weights.empty() && weights.size() != points.size()) {
    return InvalidArgumentError("plane fit: " + std::to_string(weights.size()) + " weights for " +
                                std::to_string(points.size()) + " points");
  }
  if (points.size() < static_cast<size_t>(options.min_inliers)) {
    return NotFoundError("plane fit: " + std::to_string(points.size()) +
                         " points, fewer than min_inliers " + std::to_string(options.min_inliers));
  }
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, points.size() - 1);
  const size_t stride = std::max<size_t>(1, points.size() / kMaxScoredPoints);
  const double min_scored =
      static_cast<double>(options.min_inliers) / static_cast<double>(stride) * 0.8;
  int best_score = -1;
  Plane3 best;
  for (int it = 0; it < options.iterations; ++it) {
    const Eigen::Vector3d& a = points[pick(rng)];
    const Eigen::Vector3d& b = points[pick(rng)];
    const Eigen::Vector3d& c = points[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    const double len = n.norm();
    // Degenerate (collinear or repeated) samples.
    if (len < 1e-9 || len < 1e-6 * (b - a).squaredNorm()) continue;
    n /= len;
    if (!SatisfiesConstraint(n, options)) continue;
    const Plane3 candidate{n, -n.dot(a)};
    int score = 0;
    for (size_t i = 0; i < points.size(); i += stride) {
      if (std::abs(candidate.SignedDistance(points[i])) <= options.inlier_distance) ++score;
    }
    if (score > best_score) {
      best_score = score;
      best = candidate;
    }
  }
  if (best_score < 0 || best_score < min_scored) {
    return NotFoundError("plane fit: no plane within the constraint with " +
                         std::to_string(options.min_inliers) + " inliers among " +
                         std::to_string(points.size()) + " points");
  }
  std::vector<int> inliers = InliersOf(best, points, options.inlier_distance);
  if (inliers.size() < 3) return NotFoundError("plane fit: the best candidate lost its inliers");
  PlaneFit fit = RefitOn(inliers, points, weights);
  for (int r = 1; r < options.refinements; ++r) {
    inliers = InliersOf(fit.plane, points, options.inlier_distance);
    if (inliers.size() < 3) break;
    fit = RefitOn(inliers, points, weights);
  }
  if (fit.inliers < options.min_inliers) {
    return NotFoundError("plane fit: the best plane has " + std::to_string(fit.inliers) +
                         " inliers, fewer than min_inliers " + std::to_string(options.min_inliers));
  }
  if (!SatisfiesConstraint(fit.plane.normal, options)) {
    return NotFoundError("plane fit: the refined plane leaves the normal constraint");
  }
  return fit;
}

std::vector<PlaneFit> ExtractPlanes(std::span<const Eigen::Vector3d> points,
                                    std::span<const double> weights, const PlaneFitOptions& options,
                                    int max_planes) {
  std::vector<PlaneFit> planes;
  std::vector<int> remaining(points.size());
  for (size_t i = 0; i < points.size(); ++i) remaining[i] = static_cast<int>(i);
  PlaneFitOptions o = options;
  while (static_cast<int>(planes.size()) < max_planes) {
    std::vector<Eigen::Vector3d> p;
    std::vector<double> w;
    p.reserve(remaining.size());
    for (const int i : remaining) {
      p.push_back(points[static_cast<size_t>(i)]);
      if (!weights.empty()) w.push_back(weights[static_cast<size_t>(i)]);
    }
    Result<PlaneFit> fit = FitPlane(p, w, o);
    if (!fit.ok()) break;
    PlaneFit plane = std::move(fit).value();
    TakeInliers(&plane.inlier_indices, &remaining);
    planes.push_back(std::move(plane));
    ++o.seed;
  }
  return planes;
}

Result<PlaneFit> RefineDepthPlane(std::span<const Eigen::Vector3d> points, const Plane3& initial,
                                  const DepthPlaneRefineOptions& options) {
  if (!(options.axial_noise >= 0.0) || !(options.min_sigma > 0.0) ||
      !(options.inlier_sigmas > 0.0) || !(options.max_depth > options.min_depth) ||
      options.iterations <= 0 || options.min_inliers < 3) {
    return InvalidArgumentError(
        "depth plane refinement options: min_sigma, inlier_sigmas and iterations must be positive, "
        "min_depth < max_depth, min_inliers >= 3");
  }
  Plane3 plane = initial;
  PlaneFit fit;
  for (int it = 0; it < options.iterations; ++it) {
    std::vector<int> indices;
    std::vector<Eigen::Vector3d> kept;
    std::vector<double> weights;
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d& p = points[i];
      if (!(p.z() > 0.0)) continue;
      const Eigen::Vector3d ray = p / p.z();  // Unit depth.
      const double c = plane.normal.dot(ray);
      if (std::abs(c) < 1e-6) continue;
      const double z = -plane.offset / c;
      if (z < options.min_depth || z > options.max_depth) continue;
      const double sigma_z = std::max(options.min_sigma, options.axial_noise * z * z);
      // An axial error e moves the point by e * ray: e * c across the plane.
      const double sigma = sigma_z * std::abs(c);
      if (std::abs(plane.SignedDistance(p)) > options.inlier_sigmas * sigma) continue;
      indices.push_back(static_cast<int>(i));
      kept.push_back(p);
      weights.push_back(1.0 / (sigma * sigma));
    }
    if (static_cast<int>(kept.size()) < options.min_inliers) {
      return NotFoundError("depth plane refinement: " + std::to_string(kept.size()) +
                           " points within range and noise of the plane, fewer than " +
                           std::to_string(options.min_inliers));
    }
    fit = FitPlaneLeastSquares(kept, weights);
    fit.inlier_indices = std::move(indices);
    if (fit.plane.normal.dot(plane.normal) < 0.0) {
      fit.plane.normal = -fit.plane.normal;
      fit.plane.offset = -fit.plane.offset;
    }
    plane = fit.plane;
  }
  return fit;
}

}  // namespace cartomatic::perception
