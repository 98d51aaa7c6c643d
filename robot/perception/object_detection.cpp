#include "robot/perception/object_detection.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <string>
#include <utility>

#include "robot/perception/footprint_fit.h"
#include "robot/perception/plane_fit.h"

namespace cartomatic::perception {
namespace {

constexpr int kFloor = -2;
constexpr int kWall = -3;
constexpr int kUnused = -1;  // Valid, not yet in a segment.
constexpr int kInvalid = -4;

// Kinect v1 axial noise (Khoshelham & Elberink 2012): sigma_z = k z^2.
constexpr double kAxialNoise = 1.43e-3;

struct Grid {
  int w = 0, h = 0;                     // Decimated size.
  std::vector<Eigen::Vector3f> p;       // Robot frame.
  std::vector<float> z;                 // Optical depth (m), 0 = none.
  std::vector<Eigen::Vector2f> chroma;  // (r, g) / (r + g + b).
  std::vector<float> brightness;        // (r + g + b) / 3.
  std::vector<int> label;
  int idx(int i, int j) const { return j * w + i; }
};

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// The crop of the segment's bounding box (pixels of other segments kept:
// it is a picture), scaled down to max_side.
RgbThumbnail Crop(const RgbdFrame& frame, int u0, int v0, int u1, int v1, int max_side) {
  const int w = frame.intrinsics.width;
  const int cw = u1 - u0 + 1, ch = v1 - v0 + 1;
  const double s = std::min(1.0, static_cast<double>(max_side) / std::max(cw, ch));
  RgbThumbnail t;
  t.width = std::max(1, static_cast<int>(std::lround(cw * s)));
  t.height = std::max(1, static_cast<int>(std::lround(ch * s)));
  t.rgb.resize(static_cast<size_t>(3 * t.width * t.height));
  for (int y = 0; y < t.height; ++y) {
    for (int x = 0; x < t.width; ++x) {
      const int u = std::min(u1, u0 + static_cast<int>((x + 0.5) / s));
      const int v = std::min(v1, v0 + static_cast<int>((y + 0.5) / s));
      const size_t src =
          3 * (static_cast<size_t>(v) * static_cast<size_t>(w) + static_cast<size_t>(u));
      const size_t dst =
          3 * (static_cast<size_t>(y) * static_cast<size_t>(t.width) + static_cast<size_t>(x));
      for (int c = 0; c < 3; ++c)
        t.rgb[dst + static_cast<size_t>(c)] = frame.rgb[src + static_cast<size_t>(c)];
    }
  }
  return t;
}

// Step 6 (header): the segment is a vertical plane and the frame has points
// on that plane above the segment's top, within its width.
bool IsWallPiece(const Grid& g, const std::vector<float>& height, const std::vector<int>& seg,
                 double top, const ObjectDetectionOptions& o) {
  // The vertical plane through the points: a line fit to their floor
  // projection (a thin strip's 3D scatter may be flattest along z).
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const int id : seg) mean += g.p[static_cast<size_t>(id)].cast<double>();
  mean /= static_cast<double>(seg.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const int id : seg) {
    const Eigen::Vector2d d = (g.p[static_cast<size_t>(id)].cast<double>() - mean).head<2>();
    cov += d * d.transpose();
  }
  cov /= static_cast<double>(seg.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector3d normal(eig.eigenvectors()(0, 0), eig.eigenvectors()(1, 0), 0.0);
  // Flat: 2 cm rms off the plane.
  if (std::sqrt(std::max(0.0, eig.eigenvalues()(0))) > 0.02) return false;
  const Eigen::Vector3d along = normal.cross(Eigen::Vector3d::UnitZ()).normalized();
  double s0 = std::numeric_limits<double>::infinity(), s1 = -s0;
  for (const int id : seg) {
    const double s = along.dot(g.p[static_cast<size_t>(id)].cast<double>() - mean);
    s0 = std::min(s0, s);
    s1 = std::max(s1, s);
  }
  // The surface above must span the segment's width (5 cm bins), not only
  // touch it: the plane of a box's side face meets the wall behind it in a
  // narrow vertical strip.
  constexpr double kBin = 0.05;
  const int bins = std::max(1, static_cast<int>(std::ceil((s1 - s0) / kBin)));
  std::vector<int> in_bin(static_cast<size_t>(bins), 0);
  int above = 0;
  double reach = 0.0;
  bool to_image_top = false;
  for (size_t id = 0; id < g.p.size(); ++id) {
    if (g.label[id] == kInvalid || g.label[id] == kFloor) continue;
    if (height[id] < top + o.wall_piece_margin) continue;
    const Eigen::Vector3d d = g.p[id].cast<double>() - mean;
    const double z = g.z[id];
    if (std::abs(normal.dot(d)) > o.wall_tolerance + kAxialNoise * z * z) continue;
    const double s = along.dot(d);
    if (s < s0 || s > s1) continue;
    ++above;
    reach = std::max(reach, static_cast<double>(height[id]));
    if (static_cast<int>(id) / g.w <= 1) to_image_top = true;
    ++in_bin[static_cast<size_t>(std::clamp(static_cast<int>((s - s0) / kBin), 0, bins - 1))];
  }
  const int covered =
      static_cast<int>(std::count_if(in_bin.begin(), in_bin.end(), [](int c) { return c >= 2; }));
  // And it goes on higher than an object (or out of the image): an object's
  // own face split by an occluder ends at the object's top.
  return above >= std::max<int>(10, static_cast<int>(seg.size()) / 2) && covered * 3 >= bins * 2 &&
         (reach >= o.max_object_height || to_image_top);
}

}  // namespace

Status ValidateObjectDetectionOptions(const ObjectDetectionOptions& o) {
  if (o.pixel_stride < 1)
    return InvalidArgumentError("object detection: pixel_stride must be >= 1");
  if (!(o.floor_tolerance > 0.0)) {
    return InvalidArgumentError("object detection: floor_tolerance must be positive");
  }
  if (!(o.wall_tolerance > 0.0)) {
    return InvalidArgumentError("object detection: wall_tolerance must be positive");
  }
  if (!(o.max_range > 0.0))
    return InvalidArgumentError("object detection: max_range must be positive");
  if (!(o.neighbour_gap > 0.0) || o.gap_per_metre < 0.0) {
    return InvalidArgumentError("object detection: neighbour_gap must be positive");
  }
  if (!(o.chroma_tolerance > 0.0)) {
    return InvalidArgumentError("object detection: chroma_tolerance must be positive");
  }
  if (o.min_points < 3) return InvalidArgumentError("object detection: min_points must be >= 3");
  if (!(o.wall_piece_margin >= 0.0)) {
    return InvalidArgumentError("object detection: wall_piece_margin must be >= 0");
  }
  if (o.max_wall_planes < 0) {
    return InvalidArgumentError("object detection: max_wall_planes must be >= 0");
  }
  if (o.crop_max_side < 0)
    return InvalidArgumentError("object detection: crop_max_side must be >= 0");
  return Status::Ok();
}

Result<ObjectDetectionResult> DetectObjects(const RgbdFrame& frame,
                                            const Eigen::Isometry3d& camera_in_robot,
                                            std::span<const Eigen::Vector2d> lidar_points,
                                            const ObjectDetectionOptions& o) {
  if (Status s = ValidateObjectDetectionOptions(o); !s.ok()) return s;
  if (Status s = frame.Validate(); !s.ok()) return s.WithContext("object detection: frame");
  if (!frame.HasColour()) {
    return InvalidArgumentError("object detection: the frame has no colour image");
  }
  const CameraIntrinsics& k = frame.intrinsics;
  const int stride = o.pixel_stride;
  // Counts are given for 160 x 120 at stride 1; scale them to this grid.
  const double count_scale =
      static_cast<double>(k.PixelCount()) / (160.0 * 120.0) / (stride * stride);
  const int min_points = std::max(3, static_cast<int>(std::lround(o.min_points * count_scale)));
  const int min_wall_inliers =
      std::max(20, static_cast<int>(std::lround(o.min_wall_inliers * count_scale)));

  // 1. Lift.
  Grid g;
  g.w = (k.width + stride - 1) / stride;
  g.h = (k.height + stride - 1) / stride;
  const size_t n = static_cast<size_t>(g.w) * static_cast<size_t>(g.h);
  g.p.assign(n, Eigen::Vector3f::Zero());
  g.z.assign(n, 0.0F);
  g.chroma.assign(n, Eigen::Vector2f::Zero());
  g.brightness.assign(n, 0.0F);
  g.label.assign(n, kInvalid);
  const double max_range = std::min(o.max_range, frame.depth_max);
  for (int j = 0; j < g.h; ++j) {
    for (int i = 0; i < g.w; ++i) {
      const int u = i * stride, v = j * stride;
      const uint16_t mm = frame.DepthMm(u, v);
      if (mm == 0) continue;
      const double z = mm * 1e-3;
      if (z > max_range) continue;
      const int id = g.idx(i, j);
      g.p[static_cast<size_t>(id)] = (camera_in_robot * BackProject(k, u, v, z)).cast<float>();
      g.z[static_cast<size_t>(id)] = static_cast<float>(z);
      const size_t c =
          3 * (static_cast<size_t>(v) * static_cast<size_t>(k.width) + static_cast<size_t>(u));
      const float r = frame.rgb[c], gg = frame.rgb[c + 1], b = frame.rgb[c + 2];
      const float sum = std::max(1.0F, r + gg + b);
      g.chroma[static_cast<size_t>(id)] = {r / sum, gg / sum};
      g.brightness[static_cast<size_t>(id)] = sum / 3.0F;
      g.label[static_cast<size_t>(id)] = kUnused;
    }
  }

  // 2. Floor.
  ObjectDetectionResult result;
  Plane3 floor;  // z = 0 unless fitted.
  if (o.fit_floor) {
    std::vector<Eigen::Vector3d> near_floor;
    // RANSAC on every third point is enough for the plane; all points are
    // then tested against it.
    for (size_t id = 0; id < n; id += 3) {
      if (g.label[id] == kUnused && std::abs(g.p[id].z()) < 0.12) {
        near_floor.push_back(g.p[id].cast<double>());
      }
    }
    PlaneFitOptions fo;
    fo.inlier_distance = 0.02;
    fo.iterations = 100;
    fo.min_inliers = std::max(20, min_wall_inliers / 3);
    fo.constraint = NormalConstraint::kNearAxis;
    fo.axis = Eigen::Vector3d::UnitZ();
    fo.max_axis_angle = 6.0 * std::numbers::pi / 180.0;
    if (static_cast<int>(near_floor.size()) >= fo.min_inliers) {
      Result<PlaneFit> fit = FitPlane(near_floor, {}, fo);
      if (fit.ok()) {
        Plane3 p = fit->plane;
        if (p.normal.z() < 0.0) p = {-p.normal, -p.offset};
        if (std::abs(p.offset) < 0.08) {
          floor = p;
          result.floor_fitted = true;
        }
      }
    }
  }
  std::vector<float> height(n, 0.0F);
  for (size_t id = 0; id < n; ++id) {
    if (g.label[id] != kUnused) continue;
    height[id] = static_cast<float>(floor.SignedDistance(g.p[id].cast<double>()));
    const double z = g.z[id];
    if (height[id] < o.floor_tolerance + kAxialNoise * z * z) {
      g.label[id] = kFloor;
      ++result.floor_points;
    }
  }

  // 3. Walls: large vertical planes.
  if (o.max_wall_planes > 0) {
    std::vector<Eigen::Vector3d> pts;
    std::vector<int> ids;
    for (size_t id = 0; id < n; id += 3) {
      if (g.label[id] == kUnused) {
        pts.push_back(g.p[id].cast<double>());
        ids.push_back(static_cast<int>(id));
      }
    }
    PlaneFitOptions wo;
    wo.inlier_distance = o.wall_tolerance;
    wo.iterations = 150;
    wo.min_inliers = std::max(20, min_wall_inliers / 3);
    wo.constraint = NormalConstraint::kPerpendicularAxis;
    wo.axis = Eigen::Vector3d::UnitZ();
    wo.max_axis_angle = 6.0 * std::numbers::pi / 180.0;
    wo.refinements = 1;
    if (static_cast<int>(pts.size()) >= wo.min_inliers) {
      const std::vector<PlaneFit> planes = ExtractPlanes(pts, {}, wo, o.max_wall_planes);
      for (const PlaneFit& plane : planes) {
        const Eigen::Vector3d along =
            plane.plane.normal.cross(Eigen::Vector3d::UnitZ()).normalized();
        std::vector<double> s, top;
        s.reserve(plane.inlier_indices.size());
        for (const int q : plane.inlier_indices) {
          s.push_back(along.dot(pts[static_cast<size_t>(q)]));
          top.push_back(height[static_cast<size_t>(ids[static_cast<size_t>(q)])]);
        }
        const double spread = Percentile(s, 0.98) - Percentile(s, 0.02);
        const double reach = Percentile(top, 0.98);
        if (spread < o.wall_min_length && reach < o.max_object_height) continue;
        ++result.wall_planes;
        // Every unused point near this plane goes (not only RANSAC's inliers,
        // which exclude points of earlier planes).
        for (size_t id = 0; id < n; ++id) {
          if (g.label[id] != kUnused) continue;
          const double d = std::abs(plane.plane.SignedDistance(g.p[id].cast<double>()));
          const double z = g.z[id];
          if (d < o.wall_tolerance + kAxialNoise * z * z) {
            g.label[id] = kWall;
            ++result.wall_points;
          }
        }
      }
    }
  }

  // 4. Connected components.
  const auto joined = [&](size_t a, size_t b) {
    const double z = std::min(g.z[a], g.z[b]);
    const double gap = stride * (o.neighbour_gap + o.gap_per_metre * z) + 3.0 * kAxialNoise * z * z;
    if ((g.p[a] - g.p[b]).norm() > gap) return false;
    // Dark pixels have noisy chromaticity: widen the tolerance.
    const double dark = 60.0 / std::max(30.0F, std::min(g.brightness[a], g.brightness[b]));
    return (g.chroma[a] - g.chroma[b]).norm() < o.chroma_tolerance * std::max(1.0, dark);
  };
  std::vector<std::vector<int>> segments;
  std::vector<int> stack;
  for (size_t seed = 0; seed < n; ++seed) {
    if (g.label[seed] != kUnused) continue;
    const int label = static_cast<int>(segments.size());
    segments.emplace_back();
    g.label[seed] = label;
    stack.assign(1, static_cast<int>(seed));
    while (!stack.empty()) {
      const int id = stack.back();
      stack.pop_back();
      segments.back().push_back(id);
      const int i = id % g.w, j = id / g.w;
      const int ni[4] = {i - 1, i + 1, i, i};
      const int nj[4] = {j, j, j - 1, j + 1};
      for (int q = 0; q < 4; ++q) {
        if (ni[q] < 0 || nj[q] < 0 || ni[q] >= g.w || nj[q] >= g.h) continue;
        const int nb = g.idx(ni[q], nj[q]);
        if (g.label[static_cast<size_t>(nb)] != kUnused) continue;
        if (!joined(static_cast<size_t>(id), static_cast<size_t>(nb))) continue;
        g.label[static_cast<size_t>(nb)] = label;
        stack.push_back(nb);
      }
    }
  }

  // 5. Per segment.
  for (size_t sidx = 0; sidx < segments.size(); ++sidx) {
    const std::vector<int>& seg = segments[sidx];
    if (static_cast<int>(seg.size()) < min_points) continue;
    ObjectCandidate c;
    c.u0 = k.width;
    c.v0 = k.height;
    c.u1 = 0;
    c.v1 = 0;
    std::vector<double> heights, ranges;
    std::vector<cv::Point2f> floor_pts;
    bool truncated = false;
    int cut_left = 0, cut_right = 0;  // Pixels cut on the image's left and right.
    bool cut_top = false;
    // Per image column, the segment's topmost pixel and whether it was cut
    // there (the border or a nearer occluder above): top_hidden (objects12).
    std::vector<int> column_top(static_cast<size_t>(g.w), g.h);
    std::vector<char> column_cut(static_cast<size_t>(g.w), 0);
    Eigen::Vector3d rgb_sum = Eigen::Vector3d::Zero();
    const int label = static_cast<int>(sidx);
    for (const int id : seg) {
      const size_t sid = static_cast<size_t>(id);
      const int i = id % g.w, j = id / g.w;
      const int u = i * stride, v = j * stride;
      c.u0 = std::min(c.u0, u);
      c.v0 = std::min(c.v0, v);
      c.u1 = std::max(c.u1, u);
      c.v1 = std::max(c.v1, v);
      c.points.push_back(g.p[sid]);
      heights.push_back(height[sid]);
      ranges.push_back(g.p[sid].cast<double>().norm());
      floor_pts.emplace_back(g.p[sid].x(), g.p[sid].y());
      const size_t ci =
          3 * (static_cast<size_t>(v) * static_cast<size_t>(k.width) + static_cast<size_t>(u));
      const std::array<uint8_t, 3> col = {frame.rgb[ci], frame.rgb[ci + 1], frame.rgb[ci + 2]};
      c.colours.push_back(col);
      rgb_sum += Eigen::Vector3d(col[0], col[1], col[2]);
      // Normal from the right and lower neighbours of the same segment.
      Eigen::Vector3f normal = Eigen::Vector3f::Zero();
      if (i + 1 < g.w && j + 1 < g.h && g.label[static_cast<size_t>(g.idx(i + 1, j))] == label &&
          g.label[static_cast<size_t>(g.idx(i, j + 1))] == label) {
        const Eigen::Vector3f a = g.p[static_cast<size_t>(g.idx(i + 1, j))] - g.p[sid];
        const Eigen::Vector3f b = g.p[static_cast<size_t>(g.idx(i, j + 1))] - g.p[sid];
        normal = a.cross(b);
        if (normal.norm() > 1e-9F) {
          normal.normalize();
          // Against the viewing ray.
          const Eigen::Vector3f cam = camera_in_robot.translation().cast<float>();
          if (normal.dot(cam - g.p[sid]) < 0.0F) normal = -normal;
        } else {
          normal.setZero();
        }
      }
      c.normals.push_back(normal);
      // Truncation: the image border, the range limit, a nearer neighbour
      // (occluded) — another segment or a wall (a door jamb, a wall end in
      // front of the object). A missing neighbour is background beyond the
      // range; a floor pixel in front of the object's foot is not an
      // occluder. Each cut counts for the side (image left, right, top) it
      // hides.
      if (i == 0 || j == 0 || i == g.w - 1 || j == g.h - 1) truncated = true;
      cut_left += i == 0;
      cut_right += i == g.w - 1;
      cut_top = cut_top || j == 0;
      if (g.z[sid] > max_range - 0.15) truncated = true;
      const int ni[4] = {i - 1, i + 1, i, i};
      const int nj[4] = {j, j, j - 1, j + 1};
      const bool column_topmost = j < column_top[static_cast<size_t>(i)];
      if (column_topmost) {
        column_top[static_cast<size_t>(i)] = j;
        column_cut[static_cast<size_t>(i)] = j == 0;
      }
      for (int q = 0; q < 4; ++q) {
        if (ni[q] < 0 || nj[q] < 0 || ni[q] >= g.w || nj[q] >= g.h) continue;
        const size_t nb = static_cast<size_t>(g.idx(ni[q], nj[q]));
        const bool occluder =
            (g.label[nb] >= 0 && g.label[nb] != label) || (o.walls_occlude && g.label[nb] == kWall);
        if (occluder && g.z[nb] < g.z[sid] - 0.1F) {
          truncated = true;
          cut_left += q == 0;
          cut_right += q == 1;
          cut_top = cut_top || q == 2;
          if (q == 2 && column_topmost) column_cut[static_cast<size_t>(i)] = 1;
        }
      }
    }
    const double top = Percentile(heights, 0.98);
    if (top < o.min_height) continue;
    if (o.wall_piece_margin > 0.0 && IsWallPiece(g, height, seg, top, o)) {
      ++result.wall_pieces;
      continue;
    }
    c.pixels = static_cast<int>(seg.size());
    c.range = Percentile(ranges, 0.5);

    // The LIDAR's view: scan points within the segment's footprint (+margin)
    // when the object reaches the scan plane.
    cv::RotatedRect rect = cv::minAreaRect(floor_pts);
    if (top > o.lidar_height + 0.03 && !lidar_points.empty()) {
      const Eigen::Vector2d centre(rect.center.x, rect.center.y);
      const double yaw = rect.angle * std::numbers::pi / 180.0;
      const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw));
      const Eigen::Vector2d ay(-ax.y(), ax.x());
      const double hx = 0.5 * rect.size.width + o.lidar_margin;
      const double hy = 0.5 * rect.size.height + o.lidar_margin;
      std::vector<cv::Point2f> with_lidar = floor_pts;
      for (const Eigen::Vector2d& q : lidar_points) {
        const Eigen::Vector2d d = q - centre;
        if (std::abs(d.dot(ax)) <= hx && std::abs(d.dot(ay)) <= hy) {
          with_lidar.emplace_back(static_cast<float>(q.x()), static_cast<float>(q.y()));
          ++c.lidar_points;
        }
      }
      if (c.lidar_points >= 3) {
        rect = cv::minAreaRect(with_lidar);
        floor_pts = std::move(with_lidar);
      }
    }
    FootprintRectangle footprint;
    footprint.centre = {rect.center.x, rect.center.y};
    footprint.half = {0.5 * rect.size.width, 0.5 * rect.size.height};
    footprint.yaw = rect.angle * std::numbers::pi / 180.0;
    // objects11: the orientation the faces give, not the minimum area's coin
    // toss for an L of two faces (footprint_fit.h).
    if (o.face_aligned_footprint) {
      std::vector<Eigen::Vector2d> pts;
      pts.reserve(floor_pts.size());
      for (const cv::Point2f& q : floor_pts) pts.emplace_back(q.x, q.y);
      footprint = FaceAlignedFootprint(pts, footprint);
    }
    const double side = 2.0 * footprint.half.maxCoeff();
    if (side > o.max_footprint) continue;

    ObjectDetection& d = c.detection;
    d.stamp = frame.stamp;
    d.footprint_centre = footprint.centre;
    d.footprint_half = footprint.half;
    d.footprint_yaw = footprint.yaw;
    d.height = top;
    const double sigma_z = kAxialNoise * c.range * c.range;
    d.position_sigma = std::sqrt(0.01 * 0.01 + sigma_z * sigma_z + 0.0025 * c.range * c.range);
    d.num_points = c.pixels;
    const Eigen::Vector3d mean = rgb_sum / static_cast<double>(seg.size());
    d.mean_rgb = {static_cast<uint8_t>(std::lround(mean.x())),
                  static_cast<uint8_t>(std::lround(mean.y())),
                  static_cast<uint8_t>(std::lround(mean.z()))};
    d.truncated = truncated;
    // The side that was cut, across the view: the camera's x axis (image u)
    // in the robot frame, when one side has clearly more cut pixels.
    const Eigen::Vector2d image_right = camera_in_robot.linear().col(0).head<2>();
    if (image_right.norm() > 1e-6) {
      if (cut_right > 2 * cut_left) c.cut_side = image_right.normalized();
      if (cut_left > 2 * cut_right) c.cut_side = -image_right.normalized();
    }
    c.cut_top = cut_top;
    {
      int columns = 0, cut_columns = 0;
      for (size_t i = 0; i < column_top.size(); ++i) {
        if (column_top[i] >= g.h) continue;
        ++columns;
        cut_columns += column_cut[i];
      }
      d.top_hidden = 2 * cut_columns > columns;
    }
    if (o.crop_max_side > 0) d.crop = Crop(frame, c.u0, c.v0, c.u1, c.v1, o.crop_max_side);
    result.candidates.push_back(std::move(c));
  }
  return result;
}

int LidarBeamsThrough(const ObjectDetection& d, std::span<const Eigen::Vector2d> lidar_points,
                      const Eigen::Vector2d& lidar_origin, double margin) {
  const Eigen::Vector2d half = (d.footprint_half.array() - margin).matrix();
  if (half.x() <= 0.0 || half.y() <= 0.0) return 0;
  // In the rectangle's frame: a beam from the origin to its point (stopping
  // `margin` short of it: the point is a surface) meets the shrunk box
  // (slab test, Kay & Kajiya 1986).
  const Eigen::Rotation2Dd to_box(-d.footprint_yaw);
  const Eigen::Vector2d o = to_box * (lidar_origin - d.footprint_centre);
  int through = 0;
  for (const Eigen::Vector2d& p : lidar_points) {
    const Eigen::Vector2d e = to_box * (p - d.footprint_centre);
    const Eigen::Vector2d dir = e - o;
    const double length = dir.norm();
    if (length <= margin) continue;
    const double t_end = (length - margin) / length;
    double t0 = 0.0, t1 = t_end;
    bool hit = true;
    for (int a = 0; a < 2 && hit; ++a) {
      if (std::abs(dir(a)) < 1e-12) {
        hit = std::abs(o(a)) <= half(a);
        continue;
      }
      double lo = (-half(a) - o(a)) / dir(a), hi = (half(a) - o(a)) / dir(a);
      if (lo > hi) std::swap(lo, hi);
      t0 = std::max(t0, lo);
      t1 = std::min(t1, hi);
      hit = t0 <= t1;
    }
    through += hit;
  }
  return through;
}

double LidarWallExtent(const ObjectDetection& d, std::span<const Eigen::Vector2d> lidar_points,
                       const Eigen::Vector2d& viewpoint, double tolerance, double max_gap) {
  // The face's line: the footprint's long side nearer the viewpoint.
  const int along = d.footprint_half.x() >= d.footprint_half.y() ? 0 : 1;
  const double yaw = d.footprint_yaw + (along == 0 ? 0.0 : 0.5 * std::numbers::pi);
  const Eigen::Vector2d a(std::cos(yaw), std::sin(yaw));
  Eigen::Vector2d b(-a.y(), a.x());
  if ((viewpoint - d.footprint_centre).dot(b) < 0.0) b = -b;
  const double half = d.footprint_half(along);
  const Eigen::Vector2d on_face = d.footprint_centre + d.footprint_half(1 - along) * b;
  std::vector<double> right, left;  // Distances along the line beyond the face.
  for (const Eigen::Vector2d& p : lidar_points) {
    const Eigen::Vector2d r = p - on_face;
    if (std::abs(r.dot(b)) > tolerance) continue;
    const double u = r.dot(a);
    if (u > half) right.push_back(u - half);
    if (u < -half) left.push_back(-u - half);
  }
  // How far a side's points continue the face with gaps of at most max_gap.
  const auto reach = [max_gap](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    double end = 0.0;
    for (const double u : v) {
      if (u > end + max_gap) break;
      end = std::max(end, u);
    }
    return end;
  };
  return 2.0 * half + reach(right) + reach(left);
}

namespace {

// A line through `points` (total least squares: the centroid and the
// principal axis of their scatter) and the rms distance of the points from
// it. REQUIRES: points not empty.
struct FittedLine {
  Eigen::Vector2d centre;
  Eigen::Vector2d direction;  // Unit.
  double rms_across = 0.0;
};

FittedLine FitLine(const std::vector<Eigen::Vector2d>& points) {
  FittedLine line;
  line.centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) line.centre += p;
  line.centre /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) {
    const Eigen::Vector2d r = p - line.centre;
    scatter += r * r.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(scatter);
  line.direction = eig.eigenvectors().col(1).normalized();  // The larger eigenvalue's.
  line.rms_across =
      std::sqrt(std::max(0.0, eig.eigenvalues()(0)) / static_cast<double>(points.size()));
  return line;
}

}  // namespace

double LidarWallExtentOnScanLine(const ObjectDetection& d,
                                 std::span<const Eigen::Vector2d> lidar_points,
                                 const Eigen::Vector2d& viewpoint, double tolerance,
                                 double max_gap) {
  const Eigen::Vector2d ax(std::cos(d.footprint_yaw), std::sin(d.footprint_yaw));
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  // The scan's points on the footprint (grown by the tolerance): the face as
  // the LIDAR saw it.
  std::vector<Eigen::Vector2d> on;
  for (const Eigen::Vector2d& p : lidar_points) {
    const Eigen::Vector2d r = p - d.footprint_centre;
    if (std::abs(r.dot(ax)) <= d.footprint_half.x() + tolerance &&
        std::abs(r.dot(ay)) <= d.footprint_half.y() + tolerance) {
      on.push_back(p);
    }
  }
  const double fallback = LidarWallExtent(d, lidar_points, viewpoint, tolerance, max_gap);
  constexpr size_t kMinPoints = 4;
  constexpr double kMinSpread = 0.1;  // m along the line.
  if (on.size() < kMinPoints) return fallback;
  FittedLine line = FitLine(on);
  if (line.rms_across > 0.5 * tolerance) return fallback;
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (const Eigen::Vector2d& p : on) {
    const double u = (p - line.centre).dot(line.direction);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  if (hi - lo < kMinSpread) return fallback;
  // Grow the run along the line from the face's points, refitting the line to
  // the run (a few times: each refit straightens it over a longer base).
  constexpr int kRefits = 3;
  for (int pass = 0; pass < kRefits; ++pass) {
    const Eigen::Vector2d normal(-line.direction.y(), line.direction.x());
    std::vector<std::pair<double, Eigen::Vector2d>> band;  // (u, point) within the tolerance.
    for (const Eigen::Vector2d& p : lidar_points) {
      const Eigen::Vector2d r = p - line.centre;
      if (std::abs(r.dot(normal)) <= tolerance) band.emplace_back(r.dot(line.direction), p);
    }
    std::sort(band.begin(), band.end(),
              [](const auto& a, const auto& b) { return a.first < b.first; });
    // The run: from the face's extent [lo, hi], on each side while the gaps
    // stay at most max_gap.
    double run_lo = lo, run_hi = hi;
    for (const auto& [u, p] : band) {
      if (u <= hi) continue;
      if (u > run_hi + max_gap) break;
      run_hi = u;
    }
    for (auto it = band.rbegin(); it != band.rend(); ++it) {
      if (it->first >= lo) continue;
      if (it->first < run_lo - max_gap) break;
      run_lo = it->first;
    }
    std::vector<Eigen::Vector2d> run;
    for (const auto& [u, p] : band) {
      if (u >= run_lo && u <= run_hi) run.push_back(p);
    }
    const double length = run_hi - run_lo;
    if (pass + 1 == kRefits || run.size() < kMinPoints) return std::max(fallback, length);
    const FittedLine refit = FitLine(run);
    if (refit.rms_across > 0.5 * tolerance) return std::max(fallback, length);
    // The face's extent on the refitted line.
    line = refit;
    lo = std::numeric_limits<double>::infinity();
    hi = -lo;
    for (const Eigen::Vector2d& p : on) {
      const double u = (p - line.centre).dot(line.direction);
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
  }
  return fallback;
}

}  // namespace cartomatic::perception
