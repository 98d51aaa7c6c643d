// Robust plane fit for depth points: RANSAC (Fischler & Bolles 1981) on
// three-point samples, then a weighted total least-squares refit of the
// inliers (the plane through the weighted centroid whose normal is the
// smallest eigenvector of the weighted scatter; Pearson 1901), repeated once
// with the inliers of the refined plane. The result carries what a caller
// needs to trust or weigh the plane: inliers, RMS residual, the normal's and
// offset's covariance and the conditioning of the inlier spread.
//
// Used by the LIDAR–Kinect calibration (paper §IV): the floor plane gives
// roll, pitch and the camera's height, wall planes give yaw and offsets.
// Pure functions: deterministic for a given options.seed, no I/O.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_PLANE_FIT_H_
#define CARTOMATIC_ROBOT_PERCEPTION_PLANE_FIT_H_

#include <Eigen/Geometry>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "shared/core/status.h"

namespace cartomatic::perception {

// The plane {p : normal . p + offset = 0}, |normal| = 1.
struct Plane3 {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0.0;

  double SignedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
  // The same plane with the normal pointing to the side of `p` (offset >= 0
  // when p is the origin).
  Plane3 FacingPoint(const Eigen::Vector3d& p) const;
};

// A prior on the plane's orientation, so that RANSAC only scores candidates
// of the kind the caller looks for (a floor, a vertical wall).
enum class NormalConstraint {
  kAny,
  kNearAxis,           // Normal within max_axis_angle of +/- axis.
  kPerpendicularAxis,  // Normal within max_axis_angle of the plane orthogonal to axis.
};

struct PlaneFitOptions {
  double inlier_distance = 0.02;  // A point within this of the plane is an inlier (m).
  int iterations = 300;           // RANSAC samples.
  int min_inliers = 200;          // Fewer inliers than this: no plane.
  int refinements = 2;            // Least-squares refits after RANSAC.
  uint64_t seed = 1;              // RANSAC's sample stream.
  NormalConstraint constraint = NormalConstraint::kAny;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();          // For the constraint (unit).
  double max_axis_angle = 10.0 * std::numbers::pi / 180.0;  // For the constraint (rad).
};

struct PlaneFit {
  Plane3 plane;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // Weighted centroid of the inliers.
  std::vector<int> inlier_indices;                     // Into the input points, ascending.
  int inliers = 0;
  double rms = 0.0;  // Unweighted RMS point-to-plane distance of the inliers (m).
  // Covariance of the unit normal (rank 2, 1/rad^2 units: rad^2) and the
  // variance of the offset at the centroid (m^2), from the residual variance
  // and the inlier spread: sigma^2 / (sum w) * (e_k e_k^T / lambda_k).
  Eigen::Matrix3d normal_covariance = Eigen::Matrix3d::Zero();
  double offset_variance = 0.0;
  // sqrt(lambda_mid / lambda_max) of the inlier scatter, in [0, 1]: near 0
  // the inliers are close to a line and the plane's tilt about it is weak.
  double conditioning = 0.0;

  // Standard deviation of the normal's direction in its worst direction (rad).
  double NormalSigma() const;
};

// REQUIRES: weights empty or one positive weight per point. NOT_FOUND when no
// candidate within the constraint reaches options.min_inliers;
// INVALID_ARGUMENT on bad options (non-positive distances, counts).
Result<PlaneFit> FitPlane(std::span<const Eigen::Vector3d> points, std::span<const double> weights,
                          const PlaneFitOptions& options);

// Weighted total least squares through `points` (all of them), for the
// refinement and for callers that already know the inliers. REQUIRES: at
// least 3 points, weights empty or one per point.
PlaneFit FitPlaneLeastSquares(std::span<const Eigen::Vector3d> points,
                              std::span<const double> weights);

// Sequential RANSAC: the largest plane, its inliers removed, the next, until
// max_planes are found or none reaches min_inliers. Inlier indices refer to
// `points`.
std::vector<PlaneFit> ExtractPlanes(std::span<const Eigen::Vector3d> points,
                                    std::span<const double> weights, const PlaneFitOptions& options,
                                    int max_planes);

// Depth-image refinement of a plane (camera frame, the camera at the origin,
// depth along z): the axial noise of a structured-light sensor grows with the
// square of the depth (Khoshelham & Elberink 2012: sigma_z = k z^2), so each
// point is weighted by the noise its *predicted* depth on the plane implies,
// and kept when its predicted depth is within [min_depth, max_depth] and it
// lies within inlier_sigmas of the plane. Predicting from the plane instead of
// using the measured depth keeps the weights and the depth cut independent of
// the noise, which otherwise pulls far points towards the camera and tilts
// the plane.
struct DepthPlaneRefineOptions {
  double axial_noise = 1.425e-3;  // k in sigma_z = k z^2 (1/m).
  double min_sigma = 0.0015;      // Floor on sigma_z: millimetre rounding, near range (m).
  double inlier_sigmas = 3.0;     // Inliers within this many sigmas of the plane.
  double min_depth = 0.5;         // Predicted depth range of the kept points (m).
  double max_depth = 3.5;
  int iterations = 3;  // Reweighted refits.
  int min_inliers = 50;
};

// NOT_FOUND when fewer than min_inliers points are kept.
Result<PlaneFit> RefineDepthPlane(std::span<const Eigen::Vector3d> points, const Plane3& initial,
                                  const DepthPlaneRefineOptions& options);

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_PLANE_FIT_H_
