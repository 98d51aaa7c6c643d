// Object candidates from one RGB-D frame (issue 16 §1; paper §I "location and
// classification of objects", its reference [14]: objects segmented from the
// Kinect's depth above the floor). Pure: no I/O, deterministic.
//
// Method (docs/objects.md):
// 1. Lift every valid depth pixel into the robot base frame with the
//    calibrated camera_in_robot (shared/core/rgbd.h).
// 2. Floor: a robust plane fit (plane_fit.h, normal near z) to the points near
//    z = 0 corrects the residual calibration error; points within
//    floor_tolerance (+ the Kinect's depth noise) of it are floor.
// 3. Walls: large vertical planes. RANSAC (plane_fit.h, normal perpendicular
//    to z) finds vertical planes one after the other; a plane is a wall when
//    its inliers reach above max_object_height or spread along it by more
//    than wall_min_length. Only points within wall_tolerance of a wall plane
//    go, so an object standing in front of a wall (its face a few centimetres
//    off the plane) survives. The LIDAR map is not used for this: the LIDAR
//    also sees chairs, tables and cabinets.
// 4. Segments: connected components on the depth image (4-neighbours) of the
//    remaining pixels, neighbours joined when their 3D gap is small for the
//    range and their chromaticity (r, g) / (r + g + b) agrees — shading scales
//    a colour, it does not change its chromaticity — so two touching objects
//    of different colours split.
// 5. Per segment: footprint as the minimum-area rectangle of the points on
//    the floor (rotating calipers, OpenCV minAreaRect; Freeman & Shapira
//    1975), the LIDAR's points on it where the object reaches the LIDAR's
//    plane (more precise than the Kinect's depth), height above the floor,
//    colour statistics, truncation (image border, range limit, a nearer
//    neighbour — another segment or a wall: a door jamb in front of an
//    object hides part of it, it does not make it a smaller object) with the
//    side the view was cut on, and a crop.
// 6. Wall pieces: a segment that is a vertical plane whose surface goes on
//    above the segment's top (points of the frame on the same plane, within
//    the segment's width, more than wall_piece_margin higher) is part of a
//    wall the RANSAC of step 3 did not take (a short face: a door jamb, a wall
//    end, a wall seen only low), split off by a texture's colour (a brick's
//    row): it is dropped. An object ends at its top; a wall goes on.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_OBJECT_DETECTION_H_
#define CARTOMATIC_ROBOT_PERCEPTION_OBJECT_DETECTION_H_

#include <Eigen/Geometry>
#include <array>
#include <span>
#include <vector>

#include "shared/core/objects.h"
#include "shared/core/rgbd.h"
#include "shared/core/status.h"

namespace cartomatic::perception {

struct ObjectDetectionOptions {
  int pixel_stride = 1;            // Use every n-th pixel in u and v (1 at 160 x 120).
  double floor_tolerance = 0.03;   // Above the floor plane by less: floor (m).
  double wall_tolerance = 0.035;   // Off a wall plane by less: wall (m).
  double max_object_height = 1.5;  // A vertical plane reaching higher is a wall (m).
  double wall_min_length = 1.6;    // A vertical plane spreading further is a wall (m).
  int max_wall_planes = 4;         // RANSAC rounds for walls.
  int min_wall_inliers = 150;      // At stride 1, 160 x 120 (scaled by the pixel count).
  double max_range = 4.3;          // Points farther (along the optical axis) are ignored (m).
  double neighbour_gap = 0.04;     // Neighbours joined within gap + gap_per_metre * z (m).
  double gap_per_metre = 0.02;
  double chroma_tolerance = 0.045;  // Max chromaticity difference of joined neighbours.
  int min_points = 15;              // Smaller segments are dropped (at stride 1, 160 x 120).
  double min_height = 0.06;         // Segments lower than this are dropped (m).
  double max_footprint = 2.0;       // Segments with a longer footprint side are dropped (m).
  double lidar_height = 0.40;       // The LIDAR's scan plane above the floor (m).
  double lidar_margin = 0.08;       // LIDAR points this close to a segment's footprint join it.
  int crop_max_side = 48;           // Crops are scaled down to at most this (pixels).
  bool fit_floor = true;            // Fit the floor plane (else z = 0 exactly).
  // Step 6: a vertical planar segment whose plane has points this much above
  // its top is a wall piece (m); 0 turns the test off.
  double wall_piece_margin = 0.08;
  // A nearer wall pixel next to a segment truncates it (step 5), as a nearer
  // segment does.
  bool walls_occlude = true;
  // objects11: the footprint's orientation by the closeness of the points to
  // its edges (footprint_fit.h: two faces seen at a corner, whose minimum-area
  // rectangle may lie on the diagonal), not by the minimum area alone.
  bool face_aligned_footprint = true;
};

// A candidate with what the classifier needs beyond the ObjectDetection.
struct ObjectCandidate {
  ObjectDetection detection;  // Geometry, colour, truncation, crop; no class yet.
  // Robot-frame points of the segment (decimated as the options say).
  std::vector<Eigen::Vector3f> points;
  std::vector<Eigen::Vector3f> normals;  // Unit, per point (zero where unknown).
  std::vector<std::array<uint8_t, 3>> colours;
  // Image bounding box (pixels, inclusive) and the segment's pixel count in it.
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  int pixels = 0;
  double range = 0.0;  // Median distance from the camera (m).
  int lidar_points = 0;
  // Where a truncated view was cut (robot frame): the unit direction across
  // the view towards the side the image border or a nearer occluder hid,
  // zero when neither side (or both) was; footprint completion grows that way
  // (object_classifier.h). cut_top: the top was hidden (the border or an
  // occluder above), so the height is a lower bound.
  Eigen::Vector2d cut_side = Eigen::Vector2d::Zero();
  bool cut_top = false;
  // objects12: detection.top_hidden — the top was cut in most of the
  // segment's image columns (cut_top: in any), so the view did not see it.
};

struct ObjectDetectionResult {
  std::vector<ObjectCandidate> candidates;
  bool floor_fitted = false;
  int wall_planes = 0;
  int floor_points = 0;
  int wall_points = 0;
  int wall_pieces = 0;  // Segments dropped by step 6.
};

// Bad frames (sizes that disagree with the intrinsics, no colour) or options:
// kInvalidArgument naming what is wrong. lidar_points: the LIDAR's scan points
// in the robot base frame at the frame's time (may be empty).
Result<ObjectDetectionResult> DetectObjects(const RgbdFrame& frame,
                                            const Eigen::Isometry3d& camera_in_robot,
                                            std::span<const Eigen::Vector2d> lidar_points,
                                            const ObjectDetectionOptions& options);

Status ValidateObjectDetectionOptions(const ObjectDetectionOptions& options);

// The LIDAR veto (docs/objects.md "The LIDAR veto"): how many of the scan's
// beams (robot frame points, from `lidar_origin`) pass through the footprint
// of a detection shrunk by `margin` on every side — through where a solid
// object reaching the scan plane would have stopped them. A tall candidate
// with several is not an object there (mixed depth pixels, a wall corner, a
// view through a door). Pure geometry.
int LidarBeamsThrough(const ObjectDetection& detection,
                      std::span<const Eigen::Vector2d> lidar_points,
                      const Eigen::Vector2d& lidar_origin, double margin);

// The LIDAR's wall extent (objects8, docs/objects.md "The LIDAR's wall
// extent"): the length (m) of the run of scan points (robot frame) that lie
// on the line of a detection's visible face — the footprint's long side
// nearer `viewpoint` (the LIDAR), within `tolerance` across — and continue it
// with no gap longer than `max_gap` along the line, the face's own extent
// included. The camera's 57° sees a piece of a wall (a door jamb, the wall
// between two doors, a wall seen close with its top cut by the image) as a
// short plane; the LIDAR's wider view sees the wall go on. An object's face
// ends where the object does: beyond it the scan meets what stands behind (a
// wall at the object's depth or more), off the line. Pure geometry.
double LidarWallExtent(const ObjectDetection& detection,
                       std::span<const Eigen::Vector2d> lidar_points,
                       const Eigen::Vector2d& viewpoint, double tolerance, double max_gap);

// The LIDAR's wall extent on the scan's own line (objects11, docs/objects.md
// "The scan's own line"): as LidarWallExtent, but the line is fitted to the
// scan points (total least squares) that lie on the detection's footprint
// grown by `tolerance`, and refitted as the run grows along it — not the
// Kinect rectangle's near side, whose few centimetres of offset and few
// degrees of yaw put a wall's scan points off a 5 cm band within a metre
// (seen: a wall seen obliquely measured 0.4–1.5 m). Falls back to
// LidarWallExtent when fewer than 4 scan points lie on the footprint, when
// they spread less than 0.1 m along their line, or when they do not lie on
// one line (rms across above tolerance / 2: a corner). Pure geometry.
double LidarWallExtentOnScanLine(const ObjectDetection& detection,
                                 std::span<const Eigen::Vector2d> lidar_points,
                                 const Eigen::Vector2d& viewpoint, double tolerance,
                                 double max_gap);

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_OBJECT_DETECTION_H_
