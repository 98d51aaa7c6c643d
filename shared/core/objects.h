// Objects in the building (issue 16; paper §I "location and classification of
// objects", Fig. 14): what a robot reports of one object candidate it saw in
// one RGB-D frame, and the class vocabulary both sides share. The robot's
// detector and classifier (robot/perception) produce detections; the ground
// station fuses the detections of every robot and view into one entry per
// object (gcs_server/station). Messages (DDS) convert to these in one place
// (shared/dds).
//
// Frames as in rgbd.h: the robot base frame (x forward, y left, z up, origin
// on the floor) and the mission frame the robot's 2D pose is in.
#ifndef CARTOMATIC_SHARED_CORE_OBJECTS_H_
#define CARTOMATIC_SHARED_CORE_OBJECTS_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/time.h"

namespace cartomatic {

// The classes a classifier may answer, in this order (the index is the wire
// value). kObjectClassNames[k] names class k; the simulator's catalogue uses
// the same names (its test checks that).
inline constexpr std::array<std::string_view, 6> kObjectClassNames = {"chair", "table", "box",
                                                                      "ball",  "bin",   "cabinet"};
inline constexpr int kNumObjectClasses = static_cast<int>(kObjectClassNames.size());

// Index of `name` in kObjectClassNames, or -1.
constexpr int ObjectClassIndex(std::string_view name) {
  for (int k = 0; k < kNumObjectClasses; ++k) {
    if (kObjectClassNames[static_cast<size_t>(k)] == name) return k;
  }
  return -1;
}

// A small colour image (row-major RGB8), e.g. an object's crop.
struct RgbThumbnail {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3 bytes.

  bool empty() const { return width == 0 || height == 0; }
};

// One object candidate seen by one robot in one RGB-D frame.
struct ObjectDetection {
  uint32_t seq = 0;  // Increases by one per detection of a robot.
  Time stamp;        // Of the RGB-D frame.
  Pose2 robot_pose;  // Robot pose in the mission frame at `stamp` (SLAM estimate).
  // The LIDAR keyframe (fleet.h Keyframe::seq) nearest in time, so the
  // station can re-place the detection at that keyframe's optimised pose.
  uint32_t lidar_keyframe_seq = 0;

  // Geometry in the robot base frame: the footprint is an oriented rectangle
  // on the floor (centre, half extents along its own axes, yaw about z), the
  // object spans [0, height] above the floor.
  Eigen::Vector2d footprint_centre = Eigen::Vector2d::Zero();  // m.
  Eigen::Vector2d footprint_half = Eigen::Vector2d::Zero();    // m.
  double footprint_yaw = 0.0;                                  // rad.
  double height = 0.0;                                         // m.
  // 1-sigma uncertainty of footprint_centre (m), from the points' spread,
  // the range and the calibration.
  double position_sigma = 0.0;

  // Class probabilities in kObjectClassNames order (sum 1), and the
  // classifier's confidence that the candidate is an object at all (0..1).
  std::array<float, kNumObjectClasses> class_probabilities{};
  float objectness = 0.0F;

  // What the view saw: points of the segment, mean colour, and whether the
  // segment touches the image border or the range limit (a partial view).
  int num_points = 0;
  std::array<uint8_t, 3> mean_rgb{};
  bool truncated = false;
  // The view did not see the object's top: in most of the segment's image
  // columns its topmost pixel lies on the image's top border or under a
  // nearer occluder (objects12; the station confirms an object only once one
  // of its views saw the top). A view cut at the top in a few columns only (a
  // cabinet's near corner at the border) saw most of the top and is not.
  bool top_hidden = false;
  // Optional crop of the object in this frame (small, see docs/protocol.md);
  // empty when the robot does not send one.
  RgbThumbnail crop;

  // The most probable class (index into kObjectClassNames).
  int best_class() const {
    int best = 0;
    for (int k = 1; k < kNumObjectClasses; ++k) {
      if (class_probabilities[static_cast<size_t>(k)] >
          class_probabilities[static_cast<size_t>(best)]) {
        best = k;
      }
    }
    return best;
  }
  // Footprint centre in the mission frame (with robot_pose).
  Eigen::Vector2d MissionCentre() const { return robot_pose * footprint_centre; }
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_OBJECTS_H_
