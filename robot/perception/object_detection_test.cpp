// DetectObjects on frames the simulated Kinect renders (issue 16 tests: two
// touching objects, an object against a wall, a small object at the range
// limit), noise on.
#include "robot/perception/object_detection.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "robot/perception/footprint_fit.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/test_worlds.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/testing/matchers.h"

namespace cartomatic::perception {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

// A 7 x 5 m room (free space [0.05, 7.05] x [0.05, 5.05]) with the objects.
struct Scene {
  explicit Scene(std::vector<sim::WorldObject> objects, bool bricks = false)
      : Scene(sim::testing::BoxRoom(7.0, 5.0, 0.05), std::move(objects), bricks) {}
  Scene(Grid2D<uint8_t> grid, std::vector<sim::WorldObject> objects, bool bricks = false)
      : world(std::move(grid)), world3d(Make(world, std::move(objects), bricks)) {}
  static sim::World3D Make(const sim::World& world, std::vector<sim::WorldObject> objects,
                           bool bricks) {
    sim::World3DDescription d = sim::DefaultDescription(world);
    d.objects = std::move(objects);
    if (bricks) {  // Every wall brick (rows of bricks and mortar of other colours).
      d.materials.push_back({"brick", {168, 84, 60}, sim::Texture::kBricks, 0.45, false, "brick"});
      for (uint8_t& m : d.cell_material.data()) m = static_cast<uint8_t>(d.materials.size() - 1);
    }
    auto w = sim::World3D::Create(world, std::move(d));
    CARTO_CHECK(w.ok());
    return std::move(w).value();
  }
  RgbdFrame Render(const Pose2& pose, uint64_t seed) const {
    sim::KinectOptions k;
    k.width = 160;
    k.height = 120;
    std::mt19937_64 rng(seed);
    return sim::RenderRgbd(world3d, pose, NominalCameraInRobot(), k, &rng);
  }
  sim::World world;
  sim::World3D world3d;
};

sim::WorldObject Object(const char* name, double x, double y, double yaw = 0.0) {
  return sim::MakeObject(*sim::FindObjectClass(name), {x, y}, yaw);
}

// The candidate whose footprint centre (mission frame) is nearest `at`.
const ObjectCandidate* Nearest(const ObjectDetectionResult& r, const Pose2& pose,
                               const Eigen::Vector2d& at, double within) {
  const ObjectCandidate* best = nullptr;
  double best_d = within;
  for (const ObjectCandidate& c : r.candidates) {
    const double d = (pose * c.detection.footprint_centre - at).norm();
    if (d < best_d) {
      best_d = d;
      best = &c;
    }
  }
  return best;
}

TEST(ObjectDetectionTest, SplitsTwoTouchingObjects) {
  // A box (0.4 x 0.3) and a chair (0.45 x 0.45) side by side, touching at y = 2.5.
  const Scene s({Object("box", 3.0, 2.35), Object("chair", 3.0, 2.725)});
  const Pose2 pose(0.8, 2.5, 0.0);
  const Result<ObjectDetectionResult> r =
      DetectObjects(s.Render(pose, 1), NominalCameraInRobot(), {}, ObjectDetectionOptions{});
  ASSERT_THAT(r, IsOk());
  const ObjectCandidate* box = Nearest(*r, pose, {3.0, 2.35}, 0.25);
  const ObjectCandidate* chair = Nearest(*r, pose, {3.0, 2.725}, 0.3);
  ASSERT_NE(box, nullptr);
  ASSERT_NE(chair, nullptr);
  EXPECT_NE(box, chair);
  EXPECT_NEAR(box->detection.height, 0.30, 0.05);
  EXPECT_NEAR(chair->detection.height, 0.90, 0.06);
  // The visible width across the view (along y) is the object's.
  EXPECT_NEAR(2.0 * std::max(box->detection.footprint_half.x(), box->detection.footprint_half.y()),
              0.30, 0.08);
}

TEST(ObjectDetectionTest, KeepsAnObjectAgainstAWallAndDropsTheWall) {
  // A cabinet (0.8 x 0.45 x 1.2) 5 cm off the east wall (x = 7.05), facing west.
  const Scene s({Object("cabinet", 7.05 - 0.05 - 0.225, 2.5, 0.5 * std::numbers::pi)});
  const Pose2 pose(4.0, 2.3, 0.0);
  const Result<ObjectDetectionResult> r =
      DetectObjects(s.Render(pose, 2), NominalCameraInRobot(), {}, ObjectDetectionOptions{});
  ASSERT_THAT(r, IsOk());
  EXPECT_GE(r->wall_planes, 1);
  EXPECT_GT(r->wall_points, 1000);
  const ObjectCandidate* cabinet = Nearest(*r, pose, {6.775, 2.5}, 0.35);
  ASSERT_NE(cabinet, nullptr);
  EXPECT_NEAR(cabinet->detection.height, 1.2, 0.1);
  EXPECT_GT(cabinet->pixels, 300);
  // Nothing else large: wall remnants are small.
  for (const ObjectCandidate& c : r->candidates) {
    if (&c != cabinet) {
      EXPECT_LT(c.pixels, cabinet->pixels / 5) << c.detection.footprint_centre.transpose();
    }
  }
}

TEST(ObjectDetectionTest, DropsTheRowsOfABrickWallThePlaneSearchMissed) {
  // A brick wall (east, x = 7.05) seen 1.4 m away, the wall planes' RANSAC
  // off (as when a short face or a fifth plane escapes it): the mortar splits
  // the wall into rows, the lowest of which stands on the floor like an
  // object. Step 6 drops the rows (the plane goes on above them) and keeps the
  // box standing in front of the wall.
  const Scene s({Object("box", 7.05 - 0.05 - 0.15, 1.8, 0.5 * std::numbers::pi)}, true);
  const Pose2 pose(5.65, 2.3, 0.0);
  ObjectDetectionOptions o;
  o.max_wall_planes = 0;
  const RgbdFrame frame = s.Render(pose, 5);
  const auto on_wall = [&](const ObjectDetectionResult& r) {
    int n = 0;
    for (const ObjectCandidate& c : r.candidates) {
      if ((pose * c.detection.footprint_centre).x() > 6.95 && c.detection.height < 0.6) ++n;
    }
    return n;
  };
  o.wall_piece_margin = 0.0;  // Step 6 off: the rows are candidates.
  const Result<ObjectDetectionResult> without = DetectObjects(frame, NominalCameraInRobot(), {}, o);
  ASSERT_THAT(without, IsOk());
  EXPECT_GE(on_wall(*without), 1);
  o.wall_piece_margin = ObjectDetectionOptions{}.wall_piece_margin;
  const Result<ObjectDetectionResult> with = DetectObjects(frame, NominalCameraInRobot(), {}, o);
  ASSERT_THAT(with, IsOk());
  EXPECT_EQ(on_wall(*with), 0);
  EXPECT_GE(with->wall_pieces, 1);
  const ObjectCandidate* box = Nearest(*with, pose, {6.85, 1.8}, 0.3);
  ASSERT_NE(box, nullptr);
  EXPECT_NEAR(box->detection.height, 0.30, 0.06);
}

TEST(ObjectDetectionTest, FindsASmallObjectNearTheRangeLimit) {
  // A 0.25 m ball 4.0 m ahead, and one 4.45 m ahead (beyond max_range 4.3:
  // partly cut, so truncated).
  const Scene s({Object("ball", 4.8, 2.0), Object("ball", 5.25, 3.0)});
  const Pose2 pose(0.8, 2.5, 0.0);
  const Result<ObjectDetectionResult> r =
      DetectObjects(s.Render(pose, 3), NominalCameraInRobot(), {}, ObjectDetectionOptions{});
  ASSERT_THAT(r, IsOk());
  const ObjectCandidate* near = Nearest(*r, pose, {4.8, 2.0}, 0.25);
  ASSERT_NE(near, nullptr);
  EXPECT_NEAR(near->detection.height, 0.25, 0.06);
  EXPECT_FALSE(near->detection.truncated);
  EXPECT_GT(near->detection.mean_rgb[0], near->detection.mean_rgb[2]);  // Red.
  EXPECT_FALSE(near->detection.crop.empty());
  const ObjectCandidate* far = Nearest(*r, pose, {5.25, 3.0}, 0.3);
  if (far != nullptr) {
    EXPECT_TRUE(far->detection.truncated);
  }
}

TEST(ObjectDetectionTest, TheLidarSharpensATallObjectsFootprint) {
  // A table (1.2 along x, 0.7 along y): its front face at x = 2.9.
  const Scene s({Object("table", 3.5, 2.5)});
  const Pose2 pose(0.5, 2.5, 0.0);
  std::vector<Eigen::Vector2d> lidar;  // The table's front edge at the scan plane (robot frame).
  for (double y = -0.35; y <= 0.35; y += 0.02) lidar.emplace_back(2.9 - 0.5, y);
  const Result<ObjectDetectionResult> r =
      DetectObjects(s.Render(pose, 4), NominalCameraInRobot(), lidar, ObjectDetectionOptions{});
  ASSERT_THAT(r, IsOk());
  const ObjectCandidate* table = Nearest(*r, pose, {3.5, 2.5}, 0.7);
  ASSERT_NE(table, nullptr);
  EXPECT_GT(table->lidar_points, 30);
  EXPECT_NEAR((pose * table->detection.footprint_centre).y(), 2.5, 0.05);
  EXPECT_NEAR(
      2.0 * std::max(table->detection.footprint_half.x(), table->detection.footprint_half.y()), 0.7,
      0.06);
}

// Issue 16 leftovers (objects7): a wall in front of an object cuts its view —
// the object is partial, not smaller, and the cut is on the wall's side.
TEST(ObjectDetectionTest, AWallInFrontCutsTheViewOnItsSide) {
  // A wall stub from the south wall to y = 2.30 at x = 2.0-2.15 (a door
  // jamb); a chair (0.45 x 0.45) behind it at (3.3, 2.35): from (0.8, 2.27)
  // facing east the stub hides the chair's south part (y < 2.33). The stub's
  // face is a wall for the detector (wall_min_length: its 0.7 m in view).
  Grid2D<uint8_t> grid = sim::testing::BoxRoom(7.0, 5.0, 0.05);
  for (int i = 40; i <= 42; ++i) {
    for (int j = 1; j <= 45; ++j) grid.at(i, j) = 100;
  }
  const Pose2 pose(0.8, 2.27, 0.0);
  const Eigen::Vector2d chair(3.3, 2.35);
  ObjectDetectionOptions o;
  o.wall_min_length = 0.5;
  struct Case {
    bool stub, walls_occlude;
  };
  for (const Case k : {Case{false, true}, Case{true, false}, Case{true, true}}) {
    const Scene s(k.stub ? grid : sim::testing::BoxRoom(7.0, 5.0, 0.05),
                  {Object("chair", chair.x(), chair.y())});
    o.walls_occlude = k.walls_occlude;
    const Result<ObjectDetectionResult> r =
        DetectObjects(s.Render(pose, 5), NominalCameraInRobot(), {}, o);
    ASSERT_THAT(r, IsOk());
    const ObjectCandidate* c = Nearest(*r, pose, chair, 0.35);
    ASSERT_NE(c, nullptr) << "stub " << k.stub << ", walls occlude " << k.walls_occlude;
    EXPECT_EQ(c->detection.truncated, k.stub && k.walls_occlude) << "stub " << k.stub;
    if (k.stub && k.walls_occlude) {
      // The image's right is the robot's -y here: cut towards the south.
      EXPECT_LT(c->cut_side.y(), -0.9) << c->cut_side.transpose();
      EXPECT_LT(2.0 * c->detection.footprint_half.maxCoeff(), 0.35);
    } else {
      EXPECT_NEAR(c->cut_side.norm(), 0.0, 1e-12);
    }
    EXPECT_FALSE(c->cut_top);
  }
}

// objects12: whether a view saw an object's top. A 1.2 m cabinet (top
// visible from the 0.45 m camera beyond ~1.84 m) seen square from 3.3 m: top
// seen; from 1.2 m: the image's top border cuts every column (top hidden);
// turned 45 degrees with its near corner at 1.8 m: cut at the corner only, so
// cut_top but most of the top seen.
TEST(ObjectDetectionTest, TellsAViewThatSawTheTopFromOneCutAtTheTop) {
  const Eigen::Vector2d at(4.0, 2.5);
  struct Case {
    double yaw, robot_x;
    bool cut_top, top_hidden;
  };
  // Face at x = 3.6 (yaw 0, the 0.8 m side along x); the camera 0.08 m ahead
  // of the robot; the turned cabinet's near corner at x = 4.0 - 0.442.
  for (const Case k :
       {Case{0.0, 3.6 - 3.3 - 0.08, false, false}, Case{0.0, 3.6 - 1.2 - 0.08, true, true},
        Case{0.25 * std::numbers::pi, 4.0 - 0.442 - 1.8 - 0.08, true, false}}) {
    const Scene s({Object("cabinet", at.x(), at.y(), k.yaw)});
    const Pose2 pose(k.robot_x, at.y(), 0.0);
    const Result<ObjectDetectionResult> r =
        DetectObjects(s.Render(pose, 9), NominalCameraInRobot(), {}, ObjectDetectionOptions{});
    ASSERT_THAT(r, IsOk());
    const ObjectCandidate* c = Nearest(*r, pose, at, 0.6);
    ASSERT_NE(c, nullptr) << "robot at x " << k.robot_x;
    EXPECT_EQ(c->cut_top, k.cut_top) << "robot at x " << k.robot_x;
    EXPECT_EQ(c->detection.top_hidden, k.top_hidden) << "robot at x " << k.robot_x;
  }
}

// The LIDAR veto's geometry: beams through a footprint, not those that end on
// its near face or pass beside it.
TEST(ObjectDetectionTest, CountsTheLidarBeamsThroughAFootprint) {
  ObjectDetection d;
  d.footprint_centre = {2.0, 0.0};
  d.footprint_half = {0.225, 0.225};
  d.footprint_yaw = 0.3;
  std::vector<Eigen::Vector2d> beyond, on_face, beside;
  for (int k = -5; k <= 5; ++k) {
    const double a = 0.01 * k;  // Within the shrunk footprint's +-0.08 rad.
    beyond.emplace_back(5.0 * std::cos(a), 5.0 * std::sin(a));
    // Where the near face stops the beam (within 3 cm of the rotated face).
    on_face.emplace_back(1.76 * std::cos(a), 1.76 * std::sin(a));
    beside.emplace_back(5.0 * std::cos(0.2 + a), 5.0 * std::sin(0.2 + a));
  }
  const Eigen::Vector2d origin(0.1, 0.0);
  EXPECT_EQ(LidarBeamsThrough(d, beyond, origin, 0.06), 11);
  EXPECT_EQ(LidarBeamsThrough(d, on_face, origin, 0.06), 0);
  EXPECT_EQ(LidarBeamsThrough(d, beside, origin, 0.06), 0);
  // A beam ending inside the footprint went through its near part.
  EXPECT_EQ(LidarBeamsThrough(d, std::vector<Eigen::Vector2d>{{2.1, 0.0}}, origin, 0.06), 1);
}

// objects8: a face the scan continues along one line is a piece of a wall; an
// object's face ends with the object (the wall behind it is off the line).
TEST(ObjectDetectionTest, MeasuresTheLidarsWallExtentThroughAFace) {
  const Eigen::Vector2d kOrigin(0.1, 0.0);  // The LIDAR.
  ObjectDetection face;                     // A 0.6 m face 2 m ahead, across the view (along y).
  face.footprint_centre = {2.0, 0.0};
  face.footprint_half = {0.02, 0.3};
  face.footprint_yaw = 0.0;
  std::vector<Eigen::Vector2d> wall, cabinet, door;
  for (double y = -2.0; y <= 2.0; y += 0.02) {
    wall.emplace_back(2.0 + 0.01 * std::sin(7.0 * y), y);  // The wall on, 1 cm of noise.
    // A cabinet 0.8 m wide, its face on the line, a wall 0.5 m behind it.
    cabinet.emplace_back(std::abs(y) <= 0.4 ? 2.0 : 2.5, y);
    // A wall with a door 0.9 m wide from y = 0.5 (beyond: the room behind).
    door.emplace_back(y > 0.5 && y < 1.4 ? 6.0 : 2.0, y);
  }
  EXPECT_NEAR(LidarWallExtent(face, wall, kOrigin, 0.05, 0.15), 4.0, 0.03);
  EXPECT_NEAR(LidarWallExtent(face, cabinet, kOrigin, 0.05, 0.15), 0.8, 0.03);
  // The run stops at the door: from y = -2 to 0.5.
  EXPECT_NEAR(LidarWallExtent(face, door, kOrigin, 0.05, 0.15), 2.5, 0.03);
  // The same face with its axes the other way round (half along x, yaw 90°).
  ObjectDetection turned = face;
  turned.footprint_half = {0.3, 0.02};
  turned.footprint_yaw = 0.5 * std::numbers::pi;
  EXPECT_NEAR(LidarWallExtent(turned, wall, kOrigin, 0.05, 0.15), 4.0, 0.03);
  // Two faces seen (0.3 m deep): the near side, at x = 1.85, is the line.
  ObjectDetection deep = face;
  deep.footprint_half = {0.15, 0.3};
  EXPECT_NEAR(LidarWallExtent(deep, wall, kOrigin, 0.05, 0.15), 0.6, 0.03);
  deep.footprint_centre = {2.15, 0.0};
  EXPECT_NEAR(LidarWallExtent(deep, wall, kOrigin, 0.05, 0.15), 4.0, 0.03);
  // No scan: the face alone.
  EXPECT_NEAR(LidarWallExtent(face, std::vector<Eigen::Vector2d>{}, kOrigin, 0.05, 0.15), 0.6,
              1e-9);
}

// objects11: the wall extent on the scan's own line. The Kinect's rectangle of
// a wall piece is a few centimetres and degrees off the wall: on its near side
// the scan's wall points leave the 5 cm band within a metre, on a line fitted
// to the scan they run on. An object's face still ends with the object, and a
// corner (two faces) falls back to the rectangle's line.
TEST(ObjectDetectionTest, MeasuresTheWallExtentOnTheScansOwnLine) {
  const Eigen::Vector2d kOrigin(0.1, 0.0);
  std::vector<Eigen::Vector2d> wall, cabinet, corner;
  for (double y = -2.0; y <= 2.0; y += 0.02) {
    wall.emplace_back(2.0 + 0.01 * std::sin(7.0 * y), y);  // 4 m of wall, 1 cm of noise.
    cabinet.emplace_back(std::abs(y) <= 0.4 ? 2.0 : 2.5, y);
  }
  for (double t = 0.0; t <= 1.5; t += 0.02) {
    corner.emplace_back(2.0, -t);       // A face along y up to the corner at (2, 0),
    corner.emplace_back(2.0 + t, 0.0);  // and one away from the LIDAR along x.
  }
  // The wall piece as the Kinect fitted it: 4° off and its near side 3 cm in
  // front of the wall.
  ObjectDetection piece;
  piece.footprint_centre = {1.99, 0.1};
  piece.footprint_half = {0.02, 0.35};
  piece.footprint_yaw = 4.0 * std::numbers::pi / 180.0;
  const double on_rectangle = LidarWallExtent(piece, wall, kOrigin, 0.05, 0.15);
  EXPECT_LT(on_rectangle, 2.0);  // objects8's line misses the wall.
  EXPECT_NEAR(LidarWallExtentOnScanLine(piece, wall, kOrigin, 0.05, 0.15), 4.0, 0.05);
  // A cabinet's 0.8 m face with the wall 0.5 m behind it: the face alone.
  ObjectDetection face = piece;
  face.footprint_centre = {2.0, 0.0};
  face.footprint_yaw = 0.0;
  EXPECT_NEAR(LidarWallExtentOnScanLine(face, cabinet, kOrigin, 0.05, 0.15), 0.8, 0.05);
  // Seen at 4° too: still the face alone.
  EXPECT_NEAR(LidarWallExtentOnScanLine(piece, cabinet, kOrigin, 0.05, 0.15), 0.8, 0.05);
  // A footprint on a corner: the scan points on it lie on two lines; the
  // rectangle's line is used.
  ObjectDetection on_corner;
  on_corner.footprint_centre = {2.15, -0.15};
  on_corner.footprint_half = {0.15, 0.15};
  EXPECT_DOUBLE_EQ(LidarWallExtentOnScanLine(on_corner, corner, kOrigin, 0.05, 0.15),
                   LidarWallExtent(on_corner, corner, kOrigin, 0.05, 0.15));
  // Too few scan points on the footprint (none): the rectangle's line.
  EXPECT_NEAR(LidarWallExtentOnScanLine(face, std::vector<Eigen::Vector2d>{}, kOrigin, 0.05, 0.15),
              0.7, 1e-9);
}

// objects11: two faces of a table seen at a corner (an L, no top) have two
// minimum-area rectangles, on the legs and on the diagonal; the closeness of
// the points to the edges picks the legs. A filled footprint and a disc keep
// their minimum-area rectangle's size.
TEST(ObjectDetectionTest, FitsTheFootprintOfTwoFacesOnTheirSides) {
  const double yaw = 0.3;
  const Eigen::Vector2d ax(std::cos(yaw), std::sin(yaw)), ay(-ax.y(), ax.x());
  const Eigen::Vector2d corner(2.0, 0.5);
  std::vector<Eigen::Vector2d> l_shape;
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (double t = 0.0; t <= 1.08; t += 0.01) {
    l_shape.push_back(corner + t * ax + noise(rng) * ay);
  }
  for (double t = 0.0; t <= 0.63; t += 0.01) {
    l_shape.push_back(corner + t * ay + noise(rng) * ax);
  }
  // The diagonal rectangle: the hypotenuse's direction, the same area.
  const Eigen::Vector2d hyp = (0.63 * ay - 1.08 * ax).normalized();
  FootprintRectangle diagonal = BoundingRectangleAt(l_shape, std::atan2(hyp.y(), hyp.x()));
  const FootprintRectangle on_legs = BoundingRectangleAt(l_shape, yaw);
  EXPECT_NEAR(diagonal.area(), on_legs.area(), 0.1 * on_legs.area());
  const FootprintRectangle fitted = FaceAlignedFootprint(l_shape, diagonal);
  const double yaw_error = std::remainder(fitted.yaw - yaw, 0.5 * std::numbers::pi);
  EXPECT_NEAR(yaw_error, 0.0, 0.03);
  const Eigen::Vector2d true_centre = corner + 0.54 * ax + 0.315 * ay;
  EXPECT_LT((fitted.centre - true_centre).norm(), 0.03);
  EXPECT_NEAR(fitted.half.maxCoeff(), 0.54, 0.03);
  EXPECT_NEAR(fitted.half.minCoeff(), 0.315, 0.03);
  // A filled rectangle (a top seen from above) keeps its orientation.
  std::vector<Eigen::Vector2d> filled;
  for (double u = -0.3; u <= 0.3; u += 0.02) {
    for (double v = -0.2; v <= 0.2; v += 0.02) filled.push_back(corner + u * ax + v * ay);
  }
  const FootprintRectangle top = FaceAlignedFootprint(filled, BoundingRectangleAt(filled, yaw));
  EXPECT_NEAR(std::remainder(top.yaw - yaw, 0.5 * std::numbers::pi), 0.0, 0.03);
  EXPECT_NEAR(top.area(), 0.6 * 0.4, 0.02);
  // A disc (a bin's top): any orientation; the area stays near the smallest.
  std::vector<Eigen::Vector2d> disc;
  for (int k = 0; k < 200; ++k) {
    const double a = 2.0 * std::numbers::pi * k / 200.0;
    disc.push_back(corner + 0.16 * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  const FootprintRectangle smallest = BoundingRectangleAt(disc, 0.0);
  EXPECT_LE(FaceAlignedFootprint(disc, smallest).area(), 1.2 * smallest.area() + 1e-9);
  // Fewer than 3 points: the rectangle given.
  EXPECT_DOUBLE_EQ(FaceAlignedFootprint(std::vector<Eigen::Vector2d>{corner}, diagonal).yaw,
                   diagonal.yaw);
}

TEST(ObjectDetectionTest, RejectsBadInput) {
  RgbdFrame f;
  f.intrinsics = CameraIntrinsics::FromFieldOfView(16, 12, 1.0, 0.75);
  f.depth_mm.assign(16 * 12, 1000);
  EXPECT_THAT(DetectObjects(f, NominalCameraInRobot(), {}, ObjectDetectionOptions{}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("no colour")));
  f.rgb.assign(3 * 16 * 12, 100);
  ObjectDetectionOptions o;
  o.pixel_stride = 0;
  EXPECT_THAT(DetectObjects(f, NominalCameraInRobot(), {}, o),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("pixel_stride")));
  f.depth_mm.resize(10);
  EXPECT_THAT(DetectObjects(f, NominalCameraInRobot(), {}, ObjectDetectionOptions{}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("frame")));
}

}  // namespace
}  // namespace cartomatic::perception
