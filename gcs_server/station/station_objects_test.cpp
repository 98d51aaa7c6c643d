#include "gcs_server/station/station_objects.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace cartomatic::gcs {
namespace {

constexpr int kChair = 0;
constexpr int kTable = 1;
constexpr int kBox = 2;

// A view of an object at `centre` (mission frame, footprint half extents
// `half`, yaw `yaw`) from a robot at `robot_pose`, with noise of `noise` m on
// the centre, class `cls` at probability `p` (the rest spread evenly).
ObjectDetection View(const Pose2& robot_pose, const Eigen::Vector2d& centre,
                     const Eigen::Vector2d& half, double yaw, int cls, float p, double t,
                     std::mt19937* rng, double noise = 0.02) {
  std::normal_distribution<double> n(0.0, noise);
  ObjectDetection d;
  d.stamp = TimeFromSeconds(t);
  d.robot_pose = robot_pose;
  const Eigen::Vector2d seen = centre + Eigen::Vector2d(n(*rng), n(*rng));
  d.footprint_centre = robot_pose.inverse() * seen;
  d.footprint_half = half + Eigen::Vector2d(n(*rng), n(*rng)) * 0.5;
  d.footprint_yaw = yaw - robot_pose.theta() + n(*rng);
  d.height = 0.5;
  d.position_sigma = 0.03;
  d.class_probabilities.fill((1.0F - p) / (kNumObjectClasses - 1));
  d.class_probabilities[static_cast<size_t>(cls)] = p;
  d.objectness = 0.9F;
  d.num_points = 500;
  return d;
}

Pose2 Identity(int, Time, const Pose2& p) { return p; }

class StationObjectsTest : public ::testing::Test {
 protected:
  ManualClock clock_{TimeFromSeconds(1.77e9)};
  std::mt19937 rng_{7};
  uint32_t seq_[3] = {0, 0, 0};
  void Add(StationObjects* objects, int robot, ObjectDetection d) {
    d.seq = seq_[robot]++;
    ASSERT_TRUE(objects->Add(robot, d).ok());
  }
};

TEST_F(StationObjectsTest, TwoRobotsViewsOfOneObjectMerge) {
  StationObjects objects({}, &clock_);
  const Eigen::Vector2d table(4.0, 2.0);
  const Eigen::Vector2d half(0.6, 0.4);
  // Robot 0 from the south-west, robot 1 from the north-east, in their own
  // frames; robot 1 sees the rectangle with its axes swapped (yaw + pi/2).
  for (int i = 0; i < 6; ++i) {
    Add(&objects, 0,
        View(Pose2(1.0 + 0.2 * i, 0.5, 0.5), table, half, 0.1, kTable, 0.8F, i, &rng_));
    Add(&objects, 1,
        View(Pose2(6.0, 4.0 - 0.2 * i, -2.5), table, Eigen::Vector2d(0.4, 0.6),
             0.1 + std::numbers::pi / 2, kTable, 0.7F, 10 + i, &rng_));
  }
  const ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
  ASSERT_EQ(snap.objects.size(), 1u);
  const FusedObject& o = snap.objects[0].object;
  EXPECT_EQ(snap.objects[0].id, 1);
  EXPECT_EQ(o.views, 12);
  EXPECT_EQ(o.robots, (std::set<int>{0, 1}));
  EXPECT_LT((o.position - table).norm(), 0.03);
  EXPECT_EQ(o.best_class, kTable);
  EXPECT_GT(o.confidence, 0.95);
  // The halves aligned to one yaw modulo pi/2.
  EXPECT_NEAR(std::abs(std::remainder(o.yaw - 0.1, std::numbers::pi / 2)), 0.0, 0.05);
  const Eigen::Vector2d h = std::abs(std::remainder(o.yaw - 0.1, std::numbers::pi)) < 0.1
                                ? o.half
                                : Eigen::Vector2d(o.half.y(), o.half.x());
  EXPECT_NEAR(h.x(), 0.6, 0.03);
  EXPECT_NEAR(h.y(), 0.4, 0.03);
  EXPECT_EQ(o.first_seen, TimeFromSeconds(0));
  EXPECT_EQ(o.last_seen, TimeFromSeconds(15));
}

TEST_F(StationObjectsTest, TwoCloseObjectsStayApart) {
  StationObjects objects({}, &clock_);
  // Two boxes 0.45 m apart, centre to centre (5 cm between them), and a ball
  // and a bin side by side; seen by both robots, noisy.
  const Eigen::Vector2d a(3.0, 1.0), b(3.45, 1.0);
  const Eigen::Vector2d half(0.2, 0.2);
  for (int i = 0; i < 8; ++i) {
    const Pose2 pose(1.0, 0.2 * i, 0.2);
    Add(&objects, i % 2, View(pose, a, half, 0.0, kBox, 0.8F, i, &rng_, 0.03));
    Add(&objects, i % 2, View(pose, b, half, 0.0, kBox, 0.8F, i, &rng_, 0.03));
  }
  const ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
  ASSERT_EQ(snap.objects.size(), 2u);
  std::vector<Eigen::Vector2d> found;
  for (const StationObject& o : snap.objects) {
    EXPECT_EQ(o.object.views, 8);
    found.push_back(o.object.position);
  }
  if (found[0].x() > found[1].x()) std::swap(found[0], found[1]);
  EXPECT_LT((found[0] - a).norm(), 0.05);
  EXPECT_LT((found[1] - b).norm(), 0.05);
}

TEST_F(StationObjectsTest, AWrongSingleViewIsOutvoted) {
  StationObjects objects({}, &clock_);
  const Eigen::Vector2d chair(2.0, -1.0);
  for (int i = 0; i < 5; ++i) {
    Add(&objects, 0, View(Pose2(0, 0, 0), chair, {0.25, 0.25}, 0.0, kChair, 0.7F, i, &rng_));
  }
  // One confident wrong view (a table at 0.9) of the same object.
  Add(&objects, 1, View(Pose2(4, 0, 3.0), chair, {0.25, 0.25}, 0.0, kTable, 0.9F, 9, &rng_));
  const ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
  ASSERT_EQ(snap.objects.size(), 1u);
  const FusedObject& o = snap.objects[0].object;
  EXPECT_EQ(o.views, 6);
  EXPECT_EQ(o.best_class, kChair);
  EXPECT_GT(o.confidence, 0.8);
  EXPECT_GT(o.class_probabilities[kTable], o.class_probabilities[kBox]);
}

TEST_F(StationObjectsTest, ASingleViewIsNotReportedAndWeakViewsAreIgnored) {
  StationObjects objects({}, &clock_);
  Add(&objects, 0, View(Pose2(0, 0, 0), {2, 2}, {0.2, 0.2}, 0.0, kBox, 0.9F, 0, &rng_));
  ObjectDetection weak = View(Pose2(0, 0, 0), {5, 5}, {0.2, 0.2}, 0.0, kBox, 0.9F, 1, &rng_);
  weak.objectness = 0.2F;
  Add(&objects, 0, weak);
  Add(&objects, 0, weak);
  const ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
  EXPECT_TRUE(snap.objects.empty());
  EXPECT_EQ(snap.stats.fusion.ignored, 2);
  EXPECT_EQ(snap.stats.fusion.views, 1);
}

TEST_F(StationObjectsTest, ObjectsAreReplacedWhenThePosesAreOptimised) {
  StationObjects objects({.min_refuse_interval = Duration::zero()}, &clock_);
  const Eigen::Vector2d box(3.0, 0.0);
  for (int i = 0; i < 4; ++i) {
    Add(&objects, 0, View(Pose2(0, 0, 0), box, {0.2, 0.2}, 0.0, kBox, 0.8F, i, &rng_, 0.0));
  }
  const ObjectsSnapshot before = objects.Snapshot(Identity, 0);
  ASSERT_EQ(before.objects.size(), 1u);
  EXPECT_LT((before.objects[0].object.position - box).norm(), 1e-6);
  // The graph moved robot 0 by 0.3 m in y.
  const auto shifted = [](int, Time, const Pose2& p) {
    return Pose2(p.x(), p.y() + 0.3, p.theta());
  };
  const ObjectsSnapshot same = objects.Snapshot(shifted, 0);  // Same optimisation: no re-fusion.
  EXPECT_EQ(same.version, before.version);
  EXPECT_LT((same.objects[0].object.position - box).norm(), 1e-6);
  const ObjectsSnapshot after = objects.Snapshot(shifted, 1);
  ASSERT_EQ(after.objects.size(), 1u);
  EXPECT_GT(after.version, before.version);
  EXPECT_LT((after.objects[0].object.position - Eigen::Vector2d(3.0, 0.3)).norm(), 1e-6);
  EXPECT_EQ(after.stats.refusions, 2);
}

TEST_F(StationObjectsTest, TheBestViewsCropIsKept) {
  StationObjects objects({}, &clock_);
  const Eigen::Vector2d bin(1.5, 1.5);
  for (int i = 0; i < 4; ++i) {
    ObjectDetection d = View(Pose2(0, 0, 0.7), bin, {0.15, 0.15}, 0.0, kChair + 4, 0.8F, i, &rng_);
    d.num_points = 100 * (i + 1);
    d.truncated = i == 3;  // The most points, but cut by the image border.
    d.crop.width = 2;
    d.crop.height = 1;
    d.crop.rgb.assign(6, static_cast<uint8_t>(i));
    Add(&objects, 0, d);
  }
  const ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
  ASSERT_EQ(snap.objects.size(), 1u);
  ASSERT_NE(snap.objects[0].object.crop, nullptr);
  EXPECT_EQ(snap.objects[0].object.crop->rgb[0], 2);  // 300 complete points beat 400 truncated.
  EXPECT_EQ(snap.objects[0].object.crop_seq, 2u);
  EXPECT_EQ(snap.stats.crops, 4u);
}

TEST_F(StationObjectsTest, DuplicatesAreIgnoredAndTheCapacityIsKept) {
  StationObjects objects({.max_detections = 2}, &clock_);
  const ObjectDetection d = View(Pose2(0, 0, 0), {1, 1}, {0.2, 0.2}, 0, kBox, 0.9F, 0, &rng_);
  EXPECT_TRUE(objects.Add(0, d).ok());
  EXPECT_TRUE(objects.Add(0, d).ok());  // The same (robot, seq, stamp) again.
  EXPECT_TRUE(objects.Add(1, d).ok());
  const Status full = objects.Add(2, d);
  EXPECT_EQ(full.code(), StatusCode::kUnavailable);
  EXPECT_NE(full.message().find("robot 2 seq 0 refused"), std::string::npos);
  const StationObjectsStats s = objects.Stats();
  EXPECT_EQ(s.detections, 2u);
  EXPECT_EQ(s.duplicates, 1u);
  EXPECT_EQ(s.refused, 1u);
}

// The id of the listed object nearest `at` (0: none within 0.3 m).
int IdNear(const ObjectsSnapshot& snap, const Eigen::Vector2d& at) {
  for (const StationObject& o : snap.objects) {
    if ((o.object.position - at).norm() < 0.3) return o.id;
  }
  return 0;
}

TEST_F(StationObjectsTest, AnObjectKeepsItsIdAcrossUpdatesAndRefusions) {
  StationObjects objects({.min_refuse_interval = Duration::zero()}, &clock_);
  const Eigen::Vector2d box(3.0, 0.0), table(5.0, 2.0), chair(1.0, 3.0), late(6.0, -1.0);
  for (int i = 0; i < 3; ++i) {
    Add(&objects, 0, View(Pose2(0, 0, 0), box, {0.2, 0.2}, 0.0, kBox, 0.8F, 10 + i, &rng_));
    Add(&objects, 1, View(Pose2(4, 4, 0), table, {0.6, 0.4}, 0.0, kTable, 0.8F, 20 + i, &rng_));
  }
  const ObjectsSnapshot first = objects.Snapshot(Identity, 0);
  ASSERT_EQ(first.objects.size(), 2u);
  const int box_id = IdNear(first, box), table_id = IdNear(first, table);
  EXPECT_EQ(box_id, 1);
  EXPECT_EQ(table_id, 2);
  // A late robot's views of an object it saw before the others (earlier
  // stamps: first in first_seen order): a new id, the others keep theirs.
  for (int i = 0; i < 3; ++i) {
    Add(&objects, 2, View(Pose2(0, 4, 0), chair, {0.22, 0.22}, 0.0, kChair, 0.8F, 1 + i, &rng_));
  }
  const ObjectsSnapshot second = objects.Snapshot(Identity, 0);
  ASSERT_EQ(second.objects.size(), 3u);
  EXPECT_EQ(second.objects[0].object.first_seen, TimeFromSeconds(1));  // Listed first ...
  EXPECT_EQ(second.objects[0].id, 3);                                  // ... with a new id.
  EXPECT_EQ(IdNear(second, box), box_id);
  EXPECT_EQ(IdNear(second, table), table_id);
  // The graph moves robot 0 (a re-fusion from scratch, in another order):
  // the same ids at the new places; more views change nothing.
  const auto shifted = [](int robot, Time, const Pose2& p) {
    return robot == 0 ? Pose2(p.x(), p.y() + 0.1, p.theta()) : p;
  };
  for (int i = 0; i < 3; ++i) {
    Add(&objects, 1, View(Pose2(4, 4, 0), table, {0.6, 0.4}, 0.0, kTable, 0.8F, 30 + i, &rng_));
  }
  const ObjectsSnapshot third = objects.Snapshot(shifted, 1);
  EXPECT_EQ(third.stats.refusions, 2);
  ASSERT_EQ(third.objects.size(), 3u);
  EXPECT_EQ(IdNear(third, box + Eigen::Vector2d(0.0, 0.1)), box_id);
  EXPECT_EQ(IdNear(third, table), table_id);
  EXPECT_EQ(IdNear(third, chair), 3);
  // A fourth object: the next id, never one in use.
  for (int i = 0; i < 2; ++i) {
    Add(&objects, 0, View(Pose2(4, 0, 0), late, {0.2, 0.2}, 0.0, kBox, 0.8F, 40 + i, &rng_));
  }
  const ObjectsSnapshot fourth = objects.Snapshot(shifted, 1);
  ASSERT_EQ(fourth.objects.size(), 4u);
  EXPECT_EQ(IdNear(fourth, late + Eigen::Vector2d(0.0, 0.1)), 4);
  EXPECT_EQ(IdNear(fourth, box + Eigen::Vector2d(0.0, 0.1)), box_id);
}

TEST_F(StationObjectsTest, TwoEntriesThatMergeKeepTheLargersId) {
  // One box seen by two robots, robot 1's pose 0.9 m off: two objects, until
  // the graph corrects robot 1 and they are one; the merged object keeps the
  // id of the entry with more views.
  StationObjects objects({.min_refuse_interval = Duration::zero()}, &clock_);
  const Eigen::Vector2d a(3.0, 0.0), b(3.9, 0.0);
  for (int i = 0; i < 3; ++i) {
    Add(&objects, 0, View(Pose2(0, 0, 0), a, {0.2, 0.2}, 0.0, kBox, 0.8F, 1 + i, &rng_, 0.0));
  }
  for (int i = 0; i < 2; ++i) {
    Add(&objects, 1, View(Pose2(6, 0, 3.1), b, {0.2, 0.2}, 0.0, kBox, 0.8F, 5 + i, &rng_, 0.0));
  }
  const ObjectsSnapshot apart = objects.Snapshot(Identity, 0);
  ASSERT_EQ(apart.objects.size(), 2u);
  const int id_a = IdNear(apart, a), id_b = IdNear(apart, b);
  ASSERT_NE(id_a, 0);
  ASSERT_NE(id_b, 0);
  // The graph finds robot 1 was 0.9 m off: both entries are one box at a.
  const auto corrected = [](int robot, Time, const Pose2& p) {
    return robot == 1 ? Pose2(p.x() - 0.9, p.y(), p.theta()) : p;
  };
  const ObjectsSnapshot merged = objects.Snapshot(corrected, 1);
  ASSERT_EQ(merged.objects.size(), 1u);
  EXPECT_EQ(merged.objects[0].id, id_a);  // Three views against two.
  EXPECT_EQ(merged.objects[0].object.views, 5);
}

// Confirmation (issue 16 leftovers, objects4; docs/objects.md): views from
// one place, however many and by however many robots, leave an object
// tentative; a view from 0.5 m away confirms it; a class near chance keeps it
// tentative whatever the places.
TEST_F(StationObjectsTest, AnObjectIsConfirmedFromTwoPlacesWithAConfidentClass) {
  StationObjects objects({}, &clock_);
  const Eigen::Vector2d box(3.0, 1.0);
  const Eigen::Vector2d cabinet(6.0, 1.0);
  const Eigen::Vector2d half(0.2, 0.2);
  // Two robots turning on (almost) one spot: 4 views each, 0.1 m apart.
  for (int i = 0; i < 4; ++i) {
    Add(&objects, 0, View(Pose2(1.0, 1.0, 0.1 * i), box, half, 0.0, kBox, 0.9F, i, &rng_));
    Add(&objects, 1, View(Pose2(1.1, 1.0, -0.1 * i), box, half, 0.0, kBox, 0.9F, 10 + i, &rng_));
    // The cabinet's views split between two classes: confidence about 1/2.
    ObjectDetection d =
        View(Pose2(4.0 + 0.3 * i, 0.0, 0.5), cabinet, half, 0.0, 5, 0.45F, i, &rng_);
    d.class_probabilities.fill(0.1F / 4);
    d.class_probabilities[5] = 0.45F;
    d.class_probabilities[kChair] = 0.45F;
    Add(&objects, 2, d);
  }
  ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
  ASSERT_EQ(snap.objects.size(), 2u);
  for (const StationObject& so : snap.objects) {
    EXPECT_FALSE(so.object.confirmed) << "at " << so.object.position.transpose();
  }
  const FusedObject* b = nullptr;
  for (const StationObject& so : snap.objects) {
    if ((so.object.position - box).norm() < 0.1) b = &so.object;
  }
  ASSERT_NE(b, nullptr);
  EXPECT_NEAR(b->baseline, 0.1, 1e-6);
  EXPECT_EQ(b->robots.size(), 2u);
  // The cabinet: 0.9 m of baseline, but its class near a coin toss.
  for (const StationObject& so : snap.objects) {
    if ((so.object.position - cabinet).norm() < 0.1) {
      EXPECT_NEAR(so.object.baseline, 0.9, 1e-6);
      EXPECT_LT(so.object.confidence, 0.6);
    }
  }
  // One more view of the box from 0.6 m away.
  Add(&objects, 0, View(Pose2(1.0, 1.6, -0.3), box, half, 0.0, kBox, 0.9F, 20, &rng_));
  snap = objects.Snapshot(Identity, -1);
  ASSERT_EQ(snap.objects.size(), 2u);
  int confirmed = 0;
  for (const StationObject& so : snap.objects) {
    if (so.object.confirmed) {
      ++confirmed;
      EXPECT_LT((so.object.position - box).norm(), 0.05);
      EXPECT_GE(so.object.baseline, 0.6);
    }
  }
  EXPECT_EQ(confirmed, 1);
}

// Issue 16 leftovers (objects7; docs/objects.md): one table seen from two
// sides, each side's views completed to a whole table, gives two entries half
// a table apart — beyond the gate, their footprints overlapping by a third.
// One's centre lies inside the other's footprint: they are one table. A chair
// whose centre lies inside that table's footprint stays apart (another class).
TEST_F(StationObjectsTest, EntriesMergeWhenOnesCentreIsInsideTheOthersFootprint) {
  const Eigen::Vector2d half(0.6, 0.35);
  const Eigen::Vector2d a(4.0, 2.0), b(4.45, 2.3), chair(4.5, 2.3);
  for (const bool rule : {false, true}) {
    StationObjectsOptions o;
    o.fusion.merge_centre_inside = rule;
    StationObjects objects(o, &clock_);
    for (int i = 0; i < 4; ++i) {
      Add(&objects, 0,
          View(Pose2(1.0 + 0.3 * i, 0.5, 0.5), a, half, 0.0, kTable, 0.9F, i, &rng_, 0.0));
      Add(&objects, 1,
          View(Pose2(7.0, 4.0 - 0.3 * i, -2.5), b, half, 0.0, kTable, 0.9F, 10 + i, &rng_, 0.0));
    }
    const ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
    ASSERT_EQ(snap.objects.size(), rule ? 1u : 2u);
    if (rule) {
      EXPECT_EQ(snap.objects[0].object.views, 8);
      EXPECT_LT((snap.objects[0].object.position - 0.5 * (a + b)).norm(), 0.05);
    }
  }
  StationObjects objects({}, &clock_);
  for (int i = 0; i < 4; ++i) {
    Add(&objects, 0,
        View(Pose2(1.0 + 0.3 * i, 0.5, 0.5), a, half, 0.0, kTable, 0.9F, i, &rng_, 0.0));
    Add(&objects, 1,
        View(Pose2(7.0, 4.0 - 0.3 * i, -2.5), chair, {0.22, 0.22}, 0.0, kChair, 0.9F, 10 + i, &rng_,
             0.0));
  }
  EXPECT_EQ(objects.Snapshot(Identity, -1).objects.size(), 2u);
}

// objects12 (docs/objects.md "The top, heights"): a piece of a wall seen from
// close by never shows its top. Six confident "cabinet" views from places a
// metre apart, all with the top cut, leave it tentative (confirmed with the
// rule off); one view that saw the top confirms it.
TEST_F(StationObjectsTest, AnObjectIsConfirmedOnlyOnceAViewSawItsTop) {
  const Eigen::Vector2d piece(3.0, 2.0), half(0.24, 0.43);
  for (const bool rule : {false, true}) {
    StationObjectsOptions o;
    o.fusion.require_top_view = rule;
    StationObjects objects(o, &clock_);
    for (int i = 0; i < 6; ++i) {
      ObjectDetection d =
          View(Pose2(1.0 + 0.2 * i, 0.5 + 0.2 * i, 0.6), piece, half, 0.0, 5, 0.9F, i, &rng_);
      d.height = 0.8 + 0.05 * i;
      d.truncated = d.top_hidden = true;
      Add(&objects, i % 2, d);
    }
    ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
    ASSERT_EQ(snap.objects.size(), 1u);
    EXPECT_EQ(snap.objects[0].object.top_views, 0);
    EXPECT_GE(snap.objects[0].object.baseline, 1.0);
    EXPECT_EQ(snap.objects[0].object.confirmed, !rule);
    // A view from 2.5 m that saw a 1.2 m top.
    ObjectDetection d = View(Pose2(0.5, 1.0, 0.4), piece, half, 0.0, 5, 0.9F, 10, &rng_);
    d.height = 1.2;
    Add(&objects, 2, d);
    snap = objects.Snapshot(Identity, -1);
    ASSERT_EQ(snap.objects.size(), 1u);
    EXPECT_EQ(snap.objects[0].object.top_views, 1);
    EXPECT_TRUE(snap.objects[0].object.confirmed);
  }
}

// objects12: each view bounds the object's height, from below by what it saw
// and from above when it was whole. A whole 0.24 m "ball" and the 0.8 m of a
// jamb 0.3 m beside it (its top cut, completed to a cabinet's footprint that
// covers the ball), their classes doubtful enough to be compatible, are one entry without the gate
// and two with it; a cabinet's whole 1.25 m views and its close views cut at 0.85-0.95 m stay one;
// two whole views 0.3 and 0.9 m high do not join.
TEST_F(StationObjectsTest, ViewsOfHeightsNoOneObjectHasStayApart) {
  constexpr int kBall = 3, kCabinet = 5;
  const Eigen::Vector2d ball(3.0, 2.0), jamb(3.0, 2.3), cabinet(7.0, 2.0);
  for (const bool gate : {false, true}) {
    StationObjectsOptions o;
    o.fusion.height_gate = gate;
    StationObjects objects(o, &clock_);
    for (int i = 0; i < 3; ++i) {
      ObjectDetection b =
          View(Pose2(1.0, 0.5 + 0.4 * i, 0.6), ball, {0.12, 0.12}, 0.0, kBall, 0.6F, i, &rng_, 0.0);
      b.height = 0.24;
      Add(&objects, 0, b);
      ObjectDetection j = View(Pose2(1.5 + 0.4 * i, 3.0, -0.4), jamb, {0.24, 0.43}, 0.0, kCabinet,
                               0.6F, 5 + i, &rng_, 0.0);
      j.height = 0.8 + 0.05 * i;
      j.truncated = j.top_hidden = true;
      Add(&objects, 1, j);
      ObjectDetection c = View(Pose2(4.5, 1.0 + 0.5 * i, 0.3), cabinet, {0.42, 0.24}, 0.0, kCabinet,
                               0.9F, 10 + i, &rng_, 0.02);
      c.height = 1.23 + 0.01 * i;
      Add(&objects, 2, c);
      ObjectDetection close = View(Pose2(6.0, 1.2 + 0.3 * i, 0.8), cabinet, {0.42, 0.24}, 0.0,
                                   kCabinet, 0.9F, 20 + i, &rng_, 0.02);
      close.height = 0.85 + 0.05 * i;
      close.truncated = close.top_hidden = true;
      Add(&objects, 2, close);
    }
    const ObjectsSnapshot snap = objects.Snapshot(Identity, -1);
    int near_ball = 0;
    for (const StationObject& so : snap.objects) {
      if ((so.object.position - cabinet).norm() < 0.1) {
        EXPECT_EQ(so.object.views, 6);
        EXPECT_TRUE(so.object.confirmed);
      } else {
        ++near_ball;
      }
    }
    EXPECT_EQ(near_ball, gate ? 2 : 1);
    EXPECT_EQ(snap.objects.size(), gate ? 3u : 2u);
  }
  // Two whole views of 0.3 and 0.9 m at one place: never one object.
  StationObjects objects({}, &clock_);
  for (int i = 0; i < 2; ++i) {
    ObjectDetection low =
        View(Pose2(1.0, 0.5 + 0.6 * i, 0.6), ball, {0.2, 0.2}, 0.0, kBox, 0.9F, 2 * i, &rng_, 0.0);
    low.height = 0.3;
    Add(&objects, 0, low);
    ObjectDetection high = low;
    high.stamp = TimeFromSeconds(2 * i + 1);
    high.height = 0.9;
    Add(&objects, 0, high);
  }
  EXPECT_EQ(objects.Snapshot(Identity, -1).objects.size(), 2u);
}

TEST(StationObjectsOptionsTest, BadOptionsAreRefused) {
  EXPECT_TRUE(ValidateStationObjectsOptions({}).ok());
  StationObjectsOptions o;
  o.fusion.gate = 0.0;
  EXPECT_FALSE(ValidateStationObjectsOptions(o).ok());
  o = {};
  o.fusion.class_floor = 0.5;
  EXPECT_FALSE(ValidateStationObjectsOptions(o).ok());
  o = {};
  o.max_detections = 0;
  EXPECT_FALSE(ValidateStationObjectsOptions(o).ok());
  o = {};
  o.fusion.min_baseline = -0.1;
  EXPECT_FALSE(ValidateStationObjectsOptions(o).ok());
  o = {};
  o.fusion.min_confidence = 1.5;
  EXPECT_FALSE(ValidateStationObjectsOptions(o).ok());
  o = {};
  o.fusion.height_tolerance = -0.01;
  EXPECT_FALSE(ValidateStationObjectsOptions(o).ok());
}

TEST(FootprintOverlapTest, CoversRotatedAndDisjointRectangles) {
  const Eigen::Vector2d c(0, 0);
  EXPECT_NEAR(FootprintOverlap(c, {0.5, 0.5}, 0.0, c, {1, 1}, 0.3), 1.0, 1e-9);
  EXPECT_NEAR(FootprintOverlap(c, {0.5, 0.5}, 0.0, {0.5, 0}, {0.5, 0.5}, 0.0), 0.5, 1e-9);
  EXPECT_EQ(FootprintOverlap(c, {0.2, 0.2}, 0.0, {0.45, 0}, {0.2, 0.2}, 0.0), 0.0);
}

}  // namespace
}  // namespace cartomatic::gcs
