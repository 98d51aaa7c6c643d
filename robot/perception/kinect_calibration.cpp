#include "robot/perception/kinect_calibration.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace cartomatic::perception {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// Optical axes (x right, y down, z forward) in the camera body frame (x
// forward, y left, z up): the fixed part of CameraInRobot.
Eigen::Matrix3d OpticalInBody() {
  Eigen::Matrix3d m;
  m << 0, 0, 1,  //
      -1, 0, 0,  //
      0, -1, 0;
  return m;
}

// Ry(pitch) Rx(roll) * optical: camera points into a robot-aligned frame
// whose z is up and whose yaw is still the camera's.
Eigen::Matrix3d Levelling(double roll, double pitch) {
  return (Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
             .toRotationMatrix() *
         OpticalInBody();
}

// Roll and pitch from the up direction in the camera frame (R^T e_z).
void RollPitchFromUp(const Eigen::Vector3d& up_in_camera, double* roll, double* pitch) {
  // O * up = Rx(-roll) Ry(-pitch) e_z = (-sin p, sin r cos p, cos r cos p).
  const Eigen::Vector3d v = OpticalInBody() * up_in_camera.normalized();
  *pitch = std::atan2(-v.x(), std::hypot(v.y(), v.z()));
  *roll = std::atan2(v.y(), v.z());
}

double Median(std::vector<double> v) {
  CARTO_CHECK(!v.empty());
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  return v[mid];
}

// Indices of values within max(factor * MAD, floor) of the median.
std::vector<bool> KeepNearMedian(const std::vector<double>& values, double factor, double floor) {
  const double med = Median(values);
  std::vector<double> dev;
  dev.reserve(values.size());
  for (const double v : values) dev.push_back(std::abs(v - med));
  const double limit = std::max(floor, factor * 1.4826 * Median(dev));
  std::vector<bool> keep;
  keep.reserve(values.size());
  for (const double d : dev) keep.push_back(d <= limit);
  return keep;
}

struct FloorObservation {
  int view = 0;
  PlaneFit fit;  // Facing the camera.
};

// A wall seen by both sensors.
struct WallObservation {
  int view = 0;
  Eigen::Vector3d normal_camera;  // Depth plane normal, camera frame, facing the camera.
  double d_camera = 0.0;          // Its offset: the camera's distance to the wall.
  Eigen::Vector2d m;              // LIDAR line normal, robot frame, facing the LIDAR.
  double e = 0.0;                 // Its offset in the robot frame.
  double yaw = 0.0;               // The yaw this wall implies.
  double yaw_variance = 0.0;
  double offset_variance = 0.0;
  double plane_rms = 0.0;
  double line_rms = 0.0;
};

Status ValidateOptions(const CalibrationOptions& o) {
  if (o.pixel_stride <= 0 || !(o.max_depth > 0.0) || !(o.max_angle_error > 0.0) ||
      !(o.max_offset_error > 0.0) || o.max_walls_per_view <= 0 || o.max_lines_per_view <= 0 ||
      !(o.wall_vertical_tolerance > 0.0) || o.min_wall_overlap < 0.0 ||
      !(o.min_direction_ratio >= 0.0 && o.min_direction_ratio < 1.0) ||
      !(o.outlier_mad_factor > 0.0)) {
    return InvalidArgumentError(
        "calibration options: pixel_stride, max_depth, max_angle_error, max_offset_error, "
        "max_walls_per_view, max_lines_per_view, wall_vertical_tolerance and outlier_mad_factor "
        "must be positive, min_wall_overlap >= 0, min_direction_ratio in [0, 1)");
  }
  return Status::Ok();
}

DepthPlaneRefineOptions RefineOptions(const CalibrationOptions& o) {
  DepthPlaneRefineOptions r = o.depth_refine;
  r.max_depth = std::min(r.max_depth, o.max_depth);
  return r;
}

// The points measured no deeper than max_depth, for RANSAC (the refinement
// sees them all and cuts on the predicted depth).
DepthPoints NearPoints(const DepthPoints& all, double max_depth) {
  DepthPoints near;
  for (size_t i = 0; i < all.points.size(); ++i) {
    if (all.points[i].z() <= max_depth) {
      near.points.push_back(all.points[i]);
      near.weights.push_back(all.weights[i]);
    }
  }
  return near;
}

// The floor of one view: the largest near-horizontal plane below the camera
// within the prior's height bounds, refined on the depth noise model.
std::optional<PlaneFit> FindFloor(const DepthPoints& depth, const CalibrationOptions& o,
                                  const Eigen::Vector3d& prior_up, double prior_height,
                                  uint64_t seed) {
  PlaneFitOptions fo = o.floor_fit;
  fo.constraint = NormalConstraint::kNearAxis;
  fo.axis = prior_up;
  fo.max_axis_angle = std::sqrt(2.0) * o.max_angle_error;
  fo.seed = seed;
  const DepthPoints near = NearPoints(depth, o.max_depth);
  for (PlaneFit& candidate : ExtractPlanes(near.points, near.weights, fo, 3)) {
    const Plane3 facing = candidate.plane.FacingPoint(Eigen::Vector3d::Zero());
    if (facing.normal.dot(prior_up) <= 0.0) continue;  // A ceiling, a table's underside.
    if (std::abs(facing.offset - prior_height) > o.max_offset_error) continue;
    Result<PlaneFit> refined = RefineDepthPlane(depth.points, facing, RefineOptions(o));
    if (!refined.ok() || refined->inliers < o.floor_fit.min_inliers) continue;
    return std::move(refined).value();
  }
  return std::nullopt;
}

// The view's walls seen by both sensors, given the floor (roll, pitch, the
// floor plane in the camera frame).
std::vector<WallObservation> MatchWalls(int view_index, const CalibrationView& view,
                                        const DepthPoints& depth, const Plane3& floor,
                                        const Eigen::Matrix3d& levelling,
                                        const CalibrationOptions& o, uint64_t seed,
                                        CalibrationViewUse* use) {
  // Wall candidates: points above the floor, vertical planes.
  DepthPoints above;
  for (size_t i = 0; i < depth.points.size(); ++i) {
    if (floor.SignedDistance(depth.points[i]) >= o.wall_min_height) {
      above.points.push_back(depth.points[i]);
      above.weights.push_back(depth.weights[i]);
    }
  }
  PlaneFitOptions wo = o.wall_fit;
  wo.constraint = NormalConstraint::kPerpendicularAxis;
  wo.axis = floor.normal;
  wo.max_axis_angle = o.wall_vertical_tolerance;
  wo.seed = seed;
  const DepthPoints near = NearPoints(above, o.max_depth);
  std::vector<PlaneFit> planes;
  for (const PlaneFit& candidate :
       ExtractPlanes(near.points, near.weights, wo, o.max_walls_per_view)) {
    Result<PlaneFit> refined = RefineDepthPlane(
        above.points, candidate.plane.FacingPoint(Eigen::Vector3d::Zero()), RefineOptions(o));
    if (refined.ok() && refined->inliers >= o.wall_fit.min_inliers) {
      planes.push_back(std::move(refined).value());
    }
  }
  use->wall_planes = static_cast<int>(planes.size());

  const std::vector<Eigen::Vector2d> scan_points = ScanPointsInRobot(view.scan, o.lidar_in_robot);
  LineFitOptions lo = o.line_fit;
  lo.seed = seed;
  std::vector<LineFit> lines = ExtractLines(scan_points, lo, o.max_lines_per_view);
  use->lidar_lines = static_cast<int>(lines.size());

  const MountAngles prior = MountAnglesOf(o.prior_camera_in_robot);
  const Eigen::Vector2d prior_xy = o.prior_camera_in_robot.translation().head<2>();
  std::vector<bool> line_used(lines.size(), false);
  std::vector<WallObservation> out;
  for (PlaneFit& plane : planes) {
    plane.plane = plane.plane.FacingPoint(Eigen::Vector3d::Zero());
    const Eigen::Vector3d u = levelling * plane.plane.normal;
    if (std::abs(u.z()) > std::sin(o.wall_vertical_tolerance)) continue;
    // The plane's inliers in the levelled frame, for the overlap test.
    std::vector<Eigen::Vector2d> levelled;
    levelled.reserve(plane.inlier_indices.size());
    for (const int i : plane.inlier_indices) {
      levelled.push_back((levelling * above.points[static_cast<size_t>(i)]).head<2>());
    }
    int best = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    WallObservation best_obs;
    for (size_t l = 0; l < lines.size(); ++l) {
      if (line_used[l]) continue;
      const Line2 line = lines[l].line.FacingPoint(o.lidar_in_robot.translation());
      const double yaw =
          NormalizeAngle(std::atan2(line.normal.y(), line.normal.x()) - std::atan2(u.y(), u.x()));
      const double dyaw = std::abs(NormalizeAngle(yaw - prior.yaw));
      if (dyaw > o.max_angle_error) continue;
      const double doff = std::abs((plane.plane.offset - line.offset) - line.normal.dot(prior_xy));
      if (doff > std::sqrt(2.0) * o.max_offset_error) continue;
      // Overlap along the wall: the plane's inliers placed with this yaw and
      // the prior's offsets against the line's inliers.
      const Eigen::Rotation2Dd rz(yaw);
      const Eigen::Vector2d dir = line.Direction();
      std::vector<double> s;
      s.reserve(levelled.size());
      for (const Eigen::Vector2d& p : levelled) s.push_back(dir.dot(rz * p + prior_xy));
      std::sort(s.begin(), s.end());
      const double a0 = s[s.size() / 20];
      const double a1 = s[s.size() - 1 - s.size() / 20];
      const double c = dir.dot(lines[l].centroid);
      const double sign = dir.dot(lines[l].line.Direction()) >= 0.0 ? 1.0 : -1.0;
      const double b0 = c + std::min(sign * lines[l].extent_min, sign * lines[l].extent_max);
      const double b1 = c + std::max(sign * lines[l].extent_min, sign * lines[l].extent_max);
      if (std::min(a1, b1) - std::max(a0, b0) < o.min_wall_overlap) continue;
      const double cost = dyaw / o.max_angle_error + doff / o.max_offset_error;
      if (cost >= best_cost) continue;
      best_cost = cost;
      best = static_cast<int>(l);
      best_obs.view = view_index;
      best_obs.normal_camera = plane.plane.normal;
      best_obs.d_camera = plane.plane.offset;
      best_obs.m = line.normal;
      best_obs.e = line.offset;
      best_obs.yaw = yaw;
      best_obs.yaw_variance = lines[l].angle_variance + plane.NormalSigma() * plane.NormalSigma();
      best_obs.offset_variance = lines[l].offset_variance + plane.offset_variance;
      best_obs.plane_rms = plane.rms;
      best_obs.line_rms = lines[l].rms;
    }
    if (best >= 0) {
      line_used[static_cast<size_t>(best)] = true;
      out.push_back(best_obs);
    }
  }
  use->walls_matched = static_cast<int>(out.size());
  return out;
}

// value, stddev and residual of a weighted mean of `values`.
ParameterEstimate WeightedMean(const std::vector<double>& values,
                               const std::vector<double>& variances) {
  ParameterEstimate p;
  double sw = 0.0, swx = 0.0, sw2 = 0.0;
  for (size_t i = 0; i < values.size(); ++i) {
    const double w = 1.0 / variances[i];
    sw += w;
    sw2 += w * w;
    swx += w * values[i];
  }
  p.value = swx / sw;
  p.observations = static_cast<int>(values.size());
  double sq = 0.0, swr = 0.0;
  for (size_t i = 0; i < values.size(); ++i) {
    const double r = values[i] - p.value;
    sq += r * r;
    swr += r * r / variances[i];
  }
  p.residual_rms = std::sqrt(sq / static_cast<double>(values.size()));
  const double formal = std::sqrt(1.0 / sw);
  const double n_eff = sw * sw / sw2;
  const double spread = values.size() > 1 ? std::sqrt(swr / sw / std::max(1.0, n_eff - 1.0)) : 0.0;
  p.stddev = std::max(formal, spread);
  return p;
}

}  // namespace

DepthPoints BackProjectDepth(const RgbdFrame& frame, int stride, double max_depth) {
  DepthPoints out;
  const double far = std::min(frame.depth_max, max_depth);
  const CameraIntrinsics& k = frame.intrinsics;
  for (int v = 0; v < k.height; v += stride) {
    for (int u = 0; u < k.width; u += stride) {
      const double z = 1e-3 * frame.DepthMm(u, v);
      if (z < frame.depth_min || z > far) continue;
      out.points.push_back(BackProject(k, u, v, z));
      out.weights.push_back(1.0 / (z * z * z * z));
    }
  }
  return out;
}

Result<CalibrationResult> CalibrateKinect(const std::vector<CalibrationView>& views,
                                          const CalibrationOptions& options) {
  CARTO_RETURN_IF_ERROR(ValidateOptions(options));
  if (views.empty()) return InvalidArgumentError("calibration: no views");
  for (size_t i = 0; i < views.size(); ++i) {
    const Status s = views[i].frame.Validate();
    if (!s.ok()) return s.WithContext("calibration view " + std::to_string(i));
    if (views[i].scan.ranges.empty() || !(views[i].scan.angle_increment != 0.0)) {
      return InvalidArgumentError("calibration view " + std::to_string(i) +
                                  ": the LIDAR scan has no beams");
    }
  }
  const Eigen::Vector3d prior_up =
      options.prior_camera_in_robot.linear().transpose() * Eigen::Vector3d::UnitZ();
  const double prior_height = options.prior_camera_in_robot.translation().z();

  CalibrationResult result;
  std::vector<DepthPoints> depth(views.size());
  std::vector<FloorObservation> floors;
  for (size_t i = 0; i < views.size(); ++i) {
    CalibrationViewUse use;
    use.view = static_cast<int>(i);
    depth[i] = BackProjectDepth(views[i].frame, options.pixel_stride, views[i].frame.depth_max);
    std::optional<PlaneFit> floor =
        FindFloor(depth[i], options, prior_up, prior_height, options.floor_fit.seed + 7919 * i);
    if (floor) {
      use.floor = true;
      floors.push_back({static_cast<int>(i), std::move(*floor)});
    } else {
      use.note = "no floor";
    }
    result.views.push_back(use);
  }
  if (floors.empty()) {
    return FailedPreconditionError(
        "roll, pitch and height undetermined: no floor seen in any of the " +
        std::to_string(views.size()) + " views (a near-horizontal plane " +
        std::to_string(prior_height) + " +- " + std::to_string(options.max_offset_error) +
        " m below the camera)");
  }

  // Step 1 (paper §IV): roll, pitch and height from the floor planes; a view
  // whose floor disagrees with the others' (a box top, a floor strip too
  // narrow to hold its tilt) is dropped.
  Eigen::Vector3d up = Eigen::Vector3d::Zero();
  for (int pass = 0; pass < 3; ++pass) {
    Eigen::Vector3d up_sum = Eigen::Vector3d::Zero();
    for (const FloorObservation& f : floors) {
      up_sum += f.fit.plane.normal / std::max(f.fit.normal_covariance.trace(), 1e-12);
    }
    up = up_sum.normalized();
    if (floors.size() < 3 || pass == 2) break;
    std::vector<double> deviation;
    for (const FloorObservation& f : floors) {
      deviation.push_back(std::acos(std::clamp(f.fit.plane.normal.dot(up), -1.0, 1.0)));
    }
    const double limit = std::max(options.min_floor_outlier,
                                  options.outlier_mad_factor * 1.4826 * Median(deviation));
    std::vector<FloorObservation> kept;
    for (size_t k = 0; k < floors.size(); ++k) {
      if (deviation[k] <= limit) {
        kept.push_back(std::move(floors[k]));
      } else {
        CalibrationViewUse& use = result.views[static_cast<size_t>(floors[k].view)];
        use.floor = false;
        use.note = "floor disagrees with the other views' by " +
                   std::to_string(deviation[k] * 180.0 / std::numbers::pi) + " deg";
      }
    }
    floors = std::move(kept);
  }
  double roll = 0.0, pitch = 0.0;
  RollPitchFromUp(up, &roll, &pitch);
  {
    std::vector<double> rolls, pitches, heights, angle_var, height_var;
    double floor_rms = 0.0;
    for (const FloorObservation& f : floors) {
      double r = 0.0, p = 0.0;
      RollPitchFromUp(f.fit.plane.normal, &r, &p);
      rolls.push_back(r);
      pitches.push_back(p);
      // The height along the common normal, at the view's floor centroid.
      heights.push_back(-up.dot(f.fit.centroid));
      const double nv = std::max(f.fit.NormalSigma() * f.fit.NormalSigma(), 1e-12);
      angle_var.push_back(nv);
      height_var.push_back(std::max(f.fit.offset_variance, 1e-12));
      floor_rms += f.fit.rms;
    }
    result.roll = WeightedMean(rolls, angle_var);
    result.pitch = WeightedMean(pitches, angle_var);
    result.roll.value = roll;
    result.pitch.value = pitch;
    result.z = WeightedMean(heights, height_var);
    result.floor_rms = floor_rms / static_cast<double>(floors.size());
  }
  const Eigen::Matrix3d levelling = Levelling(roll, pitch);
  const Plane3 floor_plane{up, result.z.value};

  // Step 2: walls seen by both sensors, each giving a yaw and an offset
  // equation.
  std::vector<WallObservation> walls;
  for (const FloorObservation& f : floors) {
    const size_t i = static_cast<size_t>(f.view);
    CalibrationViewUse& use = result.views[i];
    std::vector<WallObservation> w = MatchWalls(f.view, views[i], depth[i], floor_plane, levelling,
                                                options, options.wall_fit.seed + 104729 * i, &use);
    if (w.empty()) {
      use.note = use.wall_planes == 0   ? "no wall plane in the depth image"
                 : use.lidar_lines == 0 ? "no line in the LIDAR scan"
                                        : "no wall seen by both sensors";
    }
    walls.insert(walls.end(), w.begin(), w.end());
  }
  if (walls.empty()) {
    return FailedPreconditionError("yaw undetermined: no wall seen by both sensors in any of the " +
                                   std::to_string(views.size()) + " views (" +
                                   std::to_string(floors.size()) + " saw the floor)");
  }

  // Yaw: the weighted mean of the walls' yaws, outliers dropped.
  {
    std::vector<double> yaws;
    for (const WallObservation& w : walls) yaws.push_back(w.yaw);
    const double ref = Median(yaws);
    for (double& y : yaws) y = ref + NormalizeAngle(y - ref);
    const std::vector<bool> keep =
        KeepNearMedian(yaws, options.outlier_mad_factor, options.min_yaw_outlier);
    std::vector<WallObservation> kept;
    for (size_t i = 0; i < walls.size(); ++i) {
      if (keep[i]) {
        kept.push_back(walls[i]);
        kept.back().yaw = yaws[i];
      }
    }
    result.walls_rejected += static_cast<int>(walls.size() - kept.size());
    walls = std::move(kept);
    std::vector<double> values, variances;
    const double min_var = std::pow(0.02 * kDeg, 2);
    for (const WallObservation& w : walls) {
      values.push_back(w.yaw);
      variances.push_back(std::max(w.yaw_variance, min_var));
    }
    result.yaw = WeightedMean(values, variances);
    result.yaw.value = NormalizeAngle(result.yaw.value);
  }

  // Offsets: m . (x, y) = d - e over the walls, weighted least squares, with
  // the direction spread checked first.
  const auto solve = [&](const std::vector<WallObservation>& ws, Eigen::Matrix2d* normal_matrix,
                         double* sum_w) {
    Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    *sum_w = 0.0;
    for (const WallObservation& w : ws) {
      const double wt = 1.0 / (w.offset_variance + 0.003 * 0.003);
      a += wt * w.m * w.m.transpose();
      b += wt * w.m * (w.d_camera - w.e);
      *sum_w += wt;
    }
    *normal_matrix = a;
    return Eigen::Vector2d(a.ldlt().solve(b));
  };
  const auto direction_check = [&](const std::vector<WallObservation>& ws) -> Status {
    Eigen::Matrix2d a = Eigen::Matrix2d::Zero();
    double sw = 0.0;
    for (const WallObservation& w : ws) {
      const double wt = 1.0 / (w.offset_variance + 0.003 * 0.003);
      a += wt * w.m * w.m.transpose();
      sw += wt;
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(a / sw);
    result.direction_ratio = eig.eigenvalues()(0) / std::max(eig.eigenvalues()(1), 1e-12);
    if (result.direction_ratio >= options.min_direction_ratio) return Status::Ok();
    const Eigen::Vector2d weak = eig.eigenvectors().col(0);
    const std::string which = std::abs(weak.x()) >= 2.0 * std::abs(weak.y())   ? "x offset"
                              : std::abs(weak.y()) >= 2.0 * std::abs(weak.x()) ? "y offset"
                                                                               : "x and y offsets";
    return FailedPreconditionError(
        "walls in one direction only: " + which + " undetermined (" + std::to_string(ws.size()) +
        " walls seen by both sensors, direction spread " + std::to_string(result.direction_ratio) +
        " < " + std::to_string(options.min_direction_ratio) +
        "; turn the robot to see another wall)");
  };
  CARTO_RETURN_IF_ERROR(direction_check(walls));
  Eigen::Matrix2d normal_matrix;
  double sum_w = 0.0;
  Eigen::Vector2d xy = solve(walls, &normal_matrix, &sum_w);
  {
    std::vector<double> residuals;
    for (const WallObservation& w : walls) residuals.push_back(w.m.dot(xy) - (w.d_camera - w.e));
    const std::vector<bool> keep =
        KeepNearMedian(residuals, options.outlier_mad_factor, options.min_offset_outlier);
    std::vector<WallObservation> kept;
    for (size_t i = 0; i < walls.size(); ++i) {
      if (keep[i]) kept.push_back(walls[i]);
    }
    if (kept.size() != walls.size()) {
      result.walls_rejected += static_cast<int>(walls.size() - kept.size());
      walls = std::move(kept);
      CARTO_RETURN_IF_ERROR(direction_check(walls));
      xy = solve(walls, &normal_matrix, &sum_w);
    }
  }
  double sq = 0.0, swr = 0.0;
  for (const WallObservation& w : walls) {
    const double r = w.m.dot(xy) - (w.d_camera - w.e);
    sq += r * r;
    swr += r * r / (w.offset_variance + 0.003 * 0.003);
  }
  const double n = static_cast<double>(walls.size());
  result.residual_rms = std::sqrt(sq / n);
  // Covariance: the formal one scaled by the reduced chi-square when it is
  // above one (more scatter than the fits' own noise explains).
  const double scale = walls.size() > 2 ? std::max(1.0, swr / (n - 2.0)) : 1.0;
  const Eigen::Matrix2d cov = normal_matrix.inverse() * scale;
  result.x.value = xy.x();
  result.y.value = xy.y();
  result.x.stddev = std::sqrt(cov(0, 0));
  result.y.stddev = std::sqrt(cov(1, 1));
  result.x.observations = result.y.observations = static_cast<int>(walls.size());
  {
    double sx = 0.0, sy = 0.0, cx = 0.0, cy = 0.0;
    for (const WallObservation& w : walls) {
      const double r = w.m.dot(xy) - (w.d_camera - w.e);
      sx += std::pow(r * w.m.x(), 2);
      sy += std::pow(r * w.m.y(), 2);
      cx += w.m.x() * w.m.x();
      cy += w.m.y() * w.m.y();
    }
    result.x.residual_rms = cx > 0.0 ? std::sqrt(sx / cx) : 0.0;
    result.y.residual_rms = cy > 0.0 ? std::sqrt(sy / cy) : 0.0;
  }

  result.walls_used = static_cast<int>(walls.size());
  double wall_rms = 0.0, line_rms = 0.0;
  for (const WallObservation& w : walls) {
    wall_rms += w.plane_rms;
    line_rms += w.line_rms;
  }
  result.wall_rms = wall_rms / n;
  result.line_rms = line_rms / n;
  result.camera_in_robot = CameraInRobot(result.x.value, result.y.value, result.z.value,
                                         result.roll.value, result.pitch.value, result.yaw.value);
  return result;
}

}  // namespace cartomatic::perception
