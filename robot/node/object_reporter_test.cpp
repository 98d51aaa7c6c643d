// ObjectReporter: detections of an RGB-D keyframe carry its pose, stamp and
// LIDAR keyframe, numbered per robot; the queue is bounded; bad options are
// refused (issue 16, the robot side of §4).
#include "robot/node/object_reporter.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "robot/perception/object_training.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/testing/matchers.h"

namespace cartomatic::node {
namespace {

using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

std::shared_ptr<const perception::ObjectClassifier> SmallModel() {
  static const std::shared_ptr<const perception::ObjectClassifier> model = [] {
    perception::ObjectTrainingOptions o;
    o.seed = 3;
    o.instances_per_class = 4;
    o.views_per_instance = 3;
    auto train = perception::GenerateObjectSamples(o, 0);
    auto calibration = perception::GenerateObjectSamples(o, 1);
    CARTO_CHECK(train.ok() && calibration.ok());
    auto c = perception::ObjectClassifier::Train(perception::Labelled(*train),
                                                 perception::Labelled(*calibration), {});
    CARTO_CHECK(c.ok());
    return std::make_shared<const perception::ObjectClassifier>(std::move(c).value());
  }();
  return model;
}

RgbdKeyframe Keyframe(uint32_t seq) {
  Grid2D<uint8_t> g(MapLimits(0.05, Eigen::Vector2d::Zero(), 120, 100), 0);
  for (int i = 0; i < 120; ++i) g.at(i, 0) = g.at(i, 99) = 100;
  for (int j = 0; j < 100; ++j) g.at(0, j) = g.at(119, j) = 100;
  const sim::World world(g);
  sim::World3DDescription d = sim::DefaultDescription(world);
  d.objects.push_back(sim::MakeObject(*sim::FindObjectClass("chair"), {3.0, 2.2}, 0.3));
  d.objects.push_back(sim::MakeObject(*sim::FindObjectClass("ball"), {3.5, 3.2}, 0.0));
  const auto world3d = sim::World3D::Create(world, std::move(d));
  CARTO_CHECK(world3d.ok());
  sim::KinectOptions k;
  k.width = 160;
  k.height = 120;
  std::mt19937_64 rng(seq);
  RgbdKeyframe kf;
  kf.seq = seq;
  kf.pose = Pose2(0.8, 2.5, 0.1);
  kf.camera_in_robot = NominalCameraInRobot();
  kf.lidar_keyframe_seq = 40 + seq;
  kf.frame = sim::RenderRgbd(*world3d, kf.pose, kf.camera_in_robot, k, &rng,
                             Time(std::chrono::seconds(10 + seq)));
  return kf;
}

TEST(ObjectReporterTest, DetectionsCarryTheKeyframesPoseAndAreNumbered) {
  ObjectReporterOptions o;
  o.min_objectness = 0.0;  // Every candidate.
  ObjectReporter reporter(o, SmallModel());
  const RgbdKeyframe a = Keyframe(1), b = Keyframe(2);
  const int na = reporter.OnKeyframe(a, {});
  const int nb = reporter.OnKeyframe(b, {});
  ASSERT_GE(na, 2);  // The chair and the ball at least.
  ASSERT_GE(nb, 2);
  const std::vector<ObjectDetection> d = reporter.Take();
  ASSERT_EQ(d.size(), static_cast<size_t>(na + nb));
  for (size_t i = 0; i < d.size(); ++i) {
    EXPECT_EQ(d[i].seq, i);
    const RgbdKeyframe& kf = i < static_cast<size_t>(na) ? a : b;
    EXPECT_EQ(d[i].stamp, kf.frame.stamp);
    EXPECT_EQ(d[i].lidar_keyframe_seq, kf.lidar_keyframe_seq);
    EXPECT_NEAR(d[i].robot_pose.x(), kf.pose.x(), 1e-12);
    float sum = 0.0F;
    for (const float p : d[i].class_probabilities) sum += p;
    EXPECT_NEAR(sum, 1.0F, 1e-3F);
    EXPECT_FALSE(d[i].crop.empty());
  }
  // The chair is among them, near its true place.
  const bool chair = std::any_of(d.begin(), d.end(), [](const ObjectDetection& x) {
    return (x.MissionCentre() - Eigen::Vector2d(3.0, 2.2)).norm() < 0.3;
  });
  EXPECT_TRUE(chair);
  EXPECT_TRUE(reporter.Take().empty());
  EXPECT_EQ(reporter.stats().frames, 2u);
  EXPECT_EQ(reporter.stats().detections, d.size());
}

TEST(ObjectReporterTest, BoundsTheQueueAndDropsTheOldest) {
  ObjectReporterOptions o;
  o.min_objectness = 0.0;
  o.max_pending = 3;
  o.send_crops = false;
  ObjectReporter reporter(o, SmallModel());
  for (uint32_t s = 0; s < 3; ++s) reporter.OnKeyframe(Keyframe(s), {});
  const std::vector<ObjectDetection> d = reporter.Take();
  ASSERT_EQ(d.size(), 3u);
  EXPECT_GT(reporter.stats().dropped, 0u);
  EXPECT_EQ(d.back().seq + 1, reporter.stats().detections);
  EXPECT_TRUE(d.back().crop.empty());
}

// The candidates' records are bounded: past max_records they are counted, not
// kept, and the detections still go out (and a dropped record is never
// relabelled for another candidate).
TEST(ObjectReporterTest, KeepsAtMostMaxRecordsAndCountsTheRest) {
  ObjectReporterOptions o;
  o.min_objectness = 0.0;
  o.keep_records = true;
  o.max_records = 3;
  o.max_per_frame = 1;
  ObjectReporter reporter(o, SmallModel());
  int sent = 0;
  for (uint32_t s = 0; s < 3; ++s) sent += reporter.OnKeyframe(Keyframe(s), {});
  EXPECT_EQ(sent, 3) << "one detection a frame, records or not";
  EXPECT_EQ(reporter.records().size(), 3u);
  EXPECT_GT(reporter.stats().records_dropped, 0u);
  // Every candidate has one outcome: recorded or counted.
  EXPECT_EQ(reporter.records().size() + reporter.stats().records_dropped,
            reporter.stats().candidates);
}

// Issue 16 leftovers (objects7): the LIDAR veto. A tall candidate through
// whose footprint the scan's beams passed is not sent; the same candidate
// with the beams stopped at its near face is.
TEST(ObjectReporterTest, TheLidarVetoesATallCandidateItSeesThrough) {
  const RgbdKeyframe kf = Keyframe(1);
  const Eigen::Vector2d chair = kf.pose.inverse() * Eigen::Vector2d(3.0, 2.2);  // Robot frame.
  const double bearing = std::atan2(chair.y(), chair.x());
  std::vector<Eigen::Vector2d> through, stopped;
  for (int k = -4; k <= 4; ++k) {
    const Eigen::Vector2d ray(std::cos(bearing + 0.01 * k), std::sin(bearing + 0.01 * k));
    through.push_back(5.0 * ray);
    stopped.push_back((chair.norm() - 0.25) * ray);
  }
  const auto near_chair = [](const std::vector<ObjectDetection>& d) {
    return std::count_if(d.begin(), d.end(), [](const ObjectDetection& x) {
      return (x.MissionCentre() - Eigen::Vector2d(3.0, 2.2)).norm() < 0.3;
    });
  };
  ObjectReporterOptions o;
  o.min_objectness = 0.0;
  ObjectReporter seen_through(o, SmallModel());
  seen_through.OnKeyframe(kf, through);
  EXPECT_EQ(near_chair(seen_through.Take()), 0);
  EXPECT_GE(seen_through.stats().vetoed, 1u);
  ObjectReporter blocked(o, SmallModel());
  blocked.OnKeyframe(kf, stopped);
  EXPECT_EQ(near_chair(blocked.Take()), 1);
  EXPECT_EQ(blocked.stats().vetoed, 0u);
  // The veto off.
  o.lidar_veto_beams = 0;
  ObjectReporter off(o, SmallModel());
  off.OnKeyframe(kf, through);
  EXPECT_EQ(near_chair(off.Take()), 1);
}

// objects8: the LIDAR's wall extent. The chair's visible face continued by
// scan points on its line for 1.5 m each way (a wall there) is not sent; the
// scan stopped at the face alone is. The records say what became of each.
TEST(ObjectReporterTest, AFaceTheScanContinuesAsAWallIsNotSent) {
  const RgbdKeyframe kf = Keyframe(1);
  const Eigen::Vector2d chair = kf.pose.inverse() * Eigen::Vector2d(3.0, 2.2);  // Robot frame.
  const double bearing = std::atan2(chair.y(), chair.x());
  std::vector<Eigen::Vector2d> stopped;
  for (int k = -4; k <= 4; ++k) {
    stopped.push_back((chair.norm() - 0.25) *
                      Eigen::Vector2d(std::cos(bearing + 0.01 * k), std::sin(bearing + 0.01 * k)));
  }
  ObjectReporterOptions o;
  o.min_objectness = 0.0;
  o.keep_records = true;
  ObjectReporter alone(o, SmallModel());
  alone.OnKeyframe(kf, stopped);
  const auto near_chair = [](const std::vector<ObjectDetection>& d) {
    return std::count_if(d.begin(), d.end(), [](const ObjectDetection& x) {
      return (x.MissionCentre() - Eigen::Vector2d(3.0, 2.2)).norm() < 0.3;
    });
  };
  EXPECT_EQ(near_chair(alone.Take()), 1);
  EXPECT_EQ(alone.stats().wall_vetoed, 0u);
  // The chair's record: the face it saw, and a wall on that face's line.
  const ObjectCandidateRecord* record = nullptr;
  for (const ObjectCandidateRecord& r : alone.records()) {
    if ((r.robot_pose * r.detection.footprint_centre - Eigen::Vector2d(3.0, 2.2)).norm() < 0.3) {
      record = &r;
    }
  }
  ASSERT_NE(record, nullptr);
  EXPECT_EQ(record->outcome, "sent");
  EXPECT_GE(record->lidar_wall_extent, 0.0);
  EXPECT_LT(record->lidar_wall_extent, o.lidar_wall_length);
  ObjectDetection seen;  // The visible footprint (before completion).
  seen.footprint_half = record->seen_half;
  seen.footprint_yaw = record->detection.footprint_yaw;
  std::vector<Eigen::Vector2d> wall = stopped;
  {
    // The visible centre: the detector's, before the classifier moved it.
    Result<perception::ObjectDetectionResult> r =
        perception::DetectObjects(kf.frame, kf.camera_in_robot, stopped, o.detection);
    ASSERT_TRUE(r.ok());
    for (const perception::ObjectCandidate& c : r->candidates) {
      if ((kf.pose * c.detection.footprint_centre - Eigen::Vector2d(3.0, 2.2)).norm() < 0.4) {
        seen = c.detection;
      }
    }
  }
  // The wall on the line of the visible footprint's long side nearer the
  // LIDAR (the face it saw), from 1.5 m before it to 1.5 m beyond.
  const int along = seen.footprint_half.x() >= seen.footprint_half.y() ? 0 : 1;
  const double yaw = seen.footprint_yaw + (along == 0 ? 0.0 : 0.5 * std::numbers::pi);
  const Eigen::Vector2d axis(std::cos(yaw), std::sin(yaw));
  Eigen::Vector2d normal(-axis.y(), axis.x());
  if ((o.lidar_origin - seen.footprint_centre).dot(normal) < 0.0) normal = -normal;
  const Eigen::Vector2d face = seen.footprint_centre + seen.footprint_half(1 - along) * normal;
  for (double u = -1.5 - seen.footprint_half(along); u <= 1.5 + seen.footprint_half(along);
       u += 0.03) {
    if (std::abs(u) > seen.footprint_half(along)) wall.push_back(face + u * axis);
  }
  ObjectReporter walled(o, SmallModel());
  walled.OnKeyframe(kf, wall);
  EXPECT_EQ(near_chair(walled.Take()), 0);
  EXPECT_GE(walled.stats().wall_vetoed, 1u);
  bool recorded = false;
  for (const ObjectCandidateRecord& r : walled.records()) {
    if (r.outcome == "wall_extent") {
      recorded = true;
      EXPECT_GE(r.lidar_wall_extent, 3.0);
    }
  }
  EXPECT_TRUE(recorded);
  // The rule off.
  o.lidar_wall_length = 0.0;
  ObjectReporter off(o, SmallModel());
  off.OnKeyframe(kf, wall);
  EXPECT_EQ(near_chair(off.Take()), 1);
}

// objects8: a truncated sliver is a fragment; a whole small view is not, nor
// a truncated view that saw half the class's short side.
TEST(ObjectReporterTest, ATruncatedSliverIsAFragment) {
  const double chair = 0.45;                                  // The class's short side (m).
  EXPECT_TRUE(IsFragment({0.0, 0.01}, true, chair, 0.5));     // Mixed pixels.
  EXPECT_TRUE(IsFragment({0.075, 0.015}, true, chair, 0.5));  // 0.15 m of a corner.
  EXPECT_FALSE(IsFragment({0.12, 0.005}, true, chair, 0.5));  // 0.24 m of a face.
  EXPECT_FALSE(IsFragment({0.05, 0.05}, false, chair, 0.5));  // A whole small view.
  EXPECT_FALSE(IsFragment({0.0, 0.01}, true, chair, 0.0));    // The rule off.
  ObjectReporterOptions o;
  o.min_seen_share = 1.5;
  EXPECT_THAT(ValidateObjectReporterOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("min_seen_share")));
}

// objects11: one column or row of an image box is a silhouette's mixed
// pixels; the smallest object at the range limit spans ~6 px.
TEST(ObjectReporterTest, AOnePixelWideSegmentIsASliver) {
  EXPECT_TRUE(IsSliver(15, 77, 15, 116, 3));   // One column, 40 rows.
  EXPECT_TRUE(IsSliver(145, 70, 159, 70, 3));  // One row.
  EXPECT_TRUE(IsSliver(10, 10, 11, 40, 3));    // Two columns.
  EXPECT_FALSE(IsSliver(68, 69, 72, 74, 3));   // 5 x 6 px: a ball at 4 m.
  EXPECT_FALSE(IsSliver(15, 77, 15, 116, 0));  // The rule off.
  // In the reporter: the test keyframe's chair with a box too small for any
  // segment is a sliver, recorded so; with the rule off it is sent.
  const RgbdKeyframe kf = Keyframe(1);
  ObjectReporterOptions o;
  o.min_objectness = 0.0;
  o.keep_records = true;
  o.min_image_side = 1000;
  ObjectReporter all_slivers(o, SmallModel());
  EXPECT_EQ(all_slivers.OnKeyframe(kf, {}), 0);
  EXPECT_GE(all_slivers.stats().slivers, 1u);
  ASSERT_FALSE(all_slivers.records().empty());
  EXPECT_EQ(all_slivers.records().front().outcome, "sliver");
  o.min_image_side = 0;
  ObjectReporter off(o, SmallModel());
  EXPECT_GE(off.OnKeyframe(kf, {}), 1);
  EXPECT_EQ(off.stats().slivers, 0u);
  o.min_image_side = -1;
  EXPECT_THAT(ValidateObjectReporterOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("min_image_side")));
}

// objects11: a whole view must be as large as its class's smallest instance
// can be at its range (seed 53: 16-37 px "box"es and "bin"s on a table's edge
// 4 m away).
TEST(ObjectReporterTest, AWholeViewSmallerThanItsClassCanBeIsUndersized) {
  const double f = 147.4;  // px: 160 px over 57°.
  // A box's smallest face, 0.22 x 0.22 m, at 4.45 m covers ~53 px.
  EXPECT_TRUE(IsUndersized(23, false, 4.45, f, 0.22, 0.22, 0.5));
  EXPECT_FALSE(IsUndersized(60, false, 4.45, f, 0.22, 0.22, 0.5));
  // A real ball, 0.25 m at 4 m (~53 px of disc), against the smallest ball
  // (0.18 m: ~44 px of square).
  EXPECT_FALSE(IsUndersized(53, false, 4.0, f, 0.18, 0.18, 0.5));
  EXPECT_FALSE(IsUndersized(23, true, 4.45, f, 0.22, 0.22, 0.5));   // Truncated: partial.
  EXPECT_FALSE(IsUndersized(23, false, 4.45, f, 0.22, 0.22, 0.0));  // The rule off.
  // In the reporter: the test keyframe's chair and ball, whole, are as large
  // as their classes are, even at a share of 1.
  ObjectReporterOptions o;
  o.min_objectness = 0.0;
  o.min_pixel_share = 1.0;
  ObjectReporter reporter(o, SmallModel());
  EXPECT_GE(reporter.OnKeyframe(Keyframe(1), {}), 1);
  EXPECT_EQ(reporter.stats().undersized, 0u);
  o.min_pixel_share = 1.5;
  EXPECT_THAT(ValidateObjectReporterOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("min_pixel_share")));
}

TEST(ObjectReporterTest, RefusesBadOptions) {
  ObjectReporterOptions o;
  o.min_objectness = 1.5;
  EXPECT_THAT(ValidateObjectReporterOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("min_objectness")));
  o = {};
  o.detection.min_points = 0;
  EXPECT_THAT(ValidateObjectReporterOptions(o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("objects.detection")));
}

}  // namespace
}  // namespace cartomatic::node
