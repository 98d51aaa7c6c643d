// Training data for the object classifier (issue 16 §2), rendered by the
// simulator: for each instance of each catalogue class (size, proportions and
// colour varied; a share of instances in colours the catalogue does not use),
// a room with random paint, the instance against a wall or in the open with a
// few other objects around, and views from random ranges, bearings and
// residual mis-mounts (the detector is told the nominal mount). Each view runs
// the detector (object_detection.h) and labels its candidates against the
// ground truth: the object most of a candidate's points lie on, or "not an
// object" (wall pieces, floor edges) when none. Views in generated
// buildings add the wall pieces and clutter of a real mission. Deterministic per seed and
// stream; different streams draw different instances (train / calibration /
// test sets never share an instance). Pure: no I/O.
#ifndef CARTOMATIC_ROBOT_PERCEPTION_OBJECT_TRAINING_H_
#define CARTOMATIC_ROBOT_PERCEPTION_OBJECT_TRAINING_H_

#include <cstdint>
#include <vector>

#include "robot/perception/object_classifier.h"
#include "robot/perception/object_detection.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/world3d.h"
#include "shared/core/status.h"

namespace cartomatic::perception {

struct ObjectTrainingOptions {
  uint64_t seed = 1;
  int instances_per_class = 20;
  int views_per_instance = 5;
  int max_distractors = 2;  // Other random objects in an instance's room.
  double scale_min = 0.8;   // Uniform size factor range.
  double scale_max = 1.25;
  double axis_jitter = 0.1;          // Further per-axis factor in [1 - j, 1 + j].
  double colour_jitter = 0.2;        // Per-channel factor in [1 - j, 1 + j].
  double random_colour_share = 0.2;  // Instances in a random colour.
  double mount_error_deg = 1.5;      // Residual roll, pitch, yaw in [-e, e] (deg).
  double mount_offset_cm = 1.5;      // Residual offsets in [-e, e] (cm).
  double min_range = 0.9;            // Camera to the object's centre (m).
  double max_range = 4.3;
  // Views from random free places of generated buildings (seeds of their
  // own, per seed and stream): doors, glass, brick, furniture in context.
  int buildings = 2;
  int building_views = 40;
  sim::KinectOptions kinect = DefaultKinect();
  // The detector as on the robot, but keeping the wall pieces its step 6
  // drops (object_detection.h): they stay "not an object" examples, so the
  // classifier also learns the wall pieces step 6 misses. (Trained without
  // them, it took the remaining brick rows and corridor ends for objects:
  // objects_fusion_bench precision 0.73 instead of 0.94.)
  ObjectDetectionOptions detection = TrainingDetection();

  static ObjectDetectionOptions TrainingDetection() {
    ObjectDetectionOptions o;
    o.wall_piece_margin = 0.0;
    return o;
  }
  static sim::KinectOptions DefaultKinect() {
    sim::KinectOptions k;
    k.width = 160;  // The mission resolution (scenario_3d.h RgbdSpec).
    k.height = 120;
    return k;
  }
};

struct ObjectSample {
  LabelledFeatures labelled;
  int instance = -1;  // Of the stream; -1 for "not an object".
  // The labelled object's true footprint centre in the robot frame (objects).
  Eigen::Vector2d true_centre = Eigen::Vector2d::Zero();
  ObjectDetection detection;  // Unclassified.
};

// A random instance of catalogue class k (kObjectClassNames order).
sim::WorldObject RandomInstance(int k, const ObjectTrainingOptions& options, std::mt19937_64& rng);

// The object (index into `objects`) most of the candidate's points lie on,
// with the share; -1 when under 20 %, -2 when ambiguous (20-60 %).
int LabelCandidate(const ObjectCandidate& candidate, const Pose2& robot_pose,
                   const std::vector<sim::WorldObject>& objects);

// True (long side, short side, height) of an object (m).
Eigen::Vector3d TrueSize(const sim::WorldObject& object);

// The samples of one stream (0 = train, 1 = calibration, 2 = test, ...).
Result<std::vector<ObjectSample>> GenerateObjectSamples(const ObjectTrainingOptions& options,
                                                        int stream);

std::vector<LabelledFeatures> Labelled(const std::vector<ObjectSample>& samples);

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_OBJECT_TRAINING_H_
