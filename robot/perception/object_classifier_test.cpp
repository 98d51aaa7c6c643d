// The object classifier on simulator-rendered views (issue 16 tests:
// "classification accuracy on a fixed seed of unseen instances above a
// threshold near the measured figure"), its model round trip, the baseline,
// footprint completion and bad input.
#include "robot/perception/object_classifier.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "robot/perception/object_training.h"
#include "shared/testing/matchers.h"

namespace cartomatic::perception {
namespace {

using ::cartomatic::testing::IsOk;
using ::cartomatic::testing::StatusIs;
using ::testing::HasSubstr;

struct Sets {
  std::vector<LabelledFeatures> train, calibration, test;
};

const Sets& SmallSets() {
  static const Sets sets = [] {
    ObjectTrainingOptions o;
    o.seed = 7;
    o.instances_per_class = 10;
    o.views_per_instance = 4;
    Sets s;
    std::vector<LabelledFeatures>* out[3] = {&s.train, &s.calibration, &s.test};
    for (int stream = 0; stream < 3; ++stream) {
      Result<std::vector<ObjectSample>> r = GenerateObjectSamples(o, stream);
      CARTO_CHECK(r.ok());
      *out[stream] = Labelled(*r);
    }
    return s;
  }();
  return sets;
}

ConfusionMatrix Evaluate(const ObjectClassifier& c, const std::vector<LabelledFeatures>& test) {
  ConfusionMatrix m;
  for (const LabelledFeatures& s : test) m.Add(s.label, c.Predict(s.features));
  return m;
}

TEST(ObjectClassifierTest, ClassifiesUnseenInstancesBetterThanTheBaseline) {
  const Sets& s = SmallSets();
  ASSERT_GT(s.test.size(), 150u);
  ObjectClassifierOptions o;
  Result<ObjectClassifier> c = ObjectClassifier::Train(s.train, s.calibration, o);
  ASSERT_THAT(c, IsOk());
  const ConfusionMatrix m = Evaluate(*c, s.test);
  Result<NearestColourSizeBaseline> b = NearestColourSizeBaseline::Train(s.train);
  ASSERT_THAT(b, IsOk());
  ConfusionMatrix mb;
  for (const LabelledFeatures& f : s.test) mb.Add(f.label, b->Predict(f.features));
  std::printf("unseen instances: accuracy %.3f, objects %.3f; baseline %.3f\n%s", m.Accuracy(),
              m.ObjectAccuracy(), mb.Accuracy(), m.ToString().c_str());
  // Measured (seed 7, 10 instances x 4 views per stream, 2026-12-20): accuracy
  // 0.908, objects only 0.854, baseline 0.563 (with min_height 0.10; the
  // bench's larger set at the default 0.06: 0.911 and 0.882).
  EXPECT_GT(m.ObjectAccuracy(), 0.75) << m.ToString();
  EXPECT_GT(m.Accuracy(), 0.8) << m.ToString();
  EXPECT_GT(m.Accuracy(), mb.Accuracy() + 0.05) << mb.ToString();
  // Precision of "an object" holds: few wall pieces pass as objects.
  EXPECT_GT(m.Recall(kNotAnObject), 0.85) << m.ToString();
}

TEST(ObjectClassifierTest, ModelRoundTripsThroughText) {
  const Sets& s = SmallSets();
  for (const ClassifierKind kind :
       {ClassifierKind::kSvmRbf, ClassifierKind::kMlp, ClassifierKind::kRandomTrees}) {
    ObjectClassifierOptions o;
    o.kind = kind;
    o.trees = 20;
    o.mlp_iterations = 50;
    Result<ObjectClassifier> c = ObjectClassifier::Train(s.train, s.calibration, o);
    ASSERT_THAT(c, IsOk());
    Result<ObjectClassifier> back = ObjectClassifier::Deserialize(c->Serialize());
    ASSERT_THAT(back, IsOk()) << ClassifierKindName(kind);
    EXPECT_EQ(back->kind(), kind);
    for (size_t i = 0; i < 50 && i < s.test.size(); ++i) {
      EXPECT_EQ(back->Predict(s.test[i].features), c->Predict(s.test[i].features));
      const auto p = back->Probabilities(s.test[i].features, s.test[i].truncated);
      float sum = 0.0F;
      for (const float v : p) sum += v;
      EXPECT_NEAR(sum, 1.0F, 1e-4F);
    }
    EXPECT_NEAR(back->class_size(ObjectClassIndex("table")).x(), 1.2, 0.2);
  }
}

TEST(ObjectClassifierTest, CompletesAShallowFootprintAwayFromTheCamera) {
  // A table's front face (1.2 wide, 2 cm deep) 3 m ahead, facing the camera.
  ObjectDetection d;
  d.footprint_centre = {3.0, 0.0};
  d.footprint_half = {0.01, 0.6};
  d.footprint_yaw = 0.0;
  CompleteFootprint(Eigen::Vector2d::Zero(), Eigen::Vector2d(1.2, 0.7), d);
  EXPECT_NEAR(d.footprint_centre.x(), 3.0 + 0.34, 1e-9);
  EXPECT_NEAR(d.footprint_centre.y(), 0.0, 1e-9);
  EXPECT_NEAR(d.footprint_half.x(), 0.35, 1e-9);
  EXPECT_NEAR(d.footprint_half.y(), 0.6, 1e-9);
}

// Issue 16 leftovers (objects7): a view cut on one side (a door jamb, the
// image border) grows towards that side, not by where it lies in the image.
TEST(ObjectClassifierTest, CompletesACutFootprintTowardsTheCutSide) {
  // A table's front face 3 m ahead, its left half (y 0 .. 0.6) seen, the rest
  // hidden on the right (robot -y).
  ObjectDetection d;
  d.truncated = true;
  d.footprint_centre = {3.0, 0.3};
  d.footprint_half = {0.01, 0.3};
  d.footprint_yaw = 0.0;
  ObjectDetection away = d;
  CompleteFootprint(Eigen::Vector2d::Zero(), Eigen::Vector2d(1.2, 0.7), d, {0.0, -1.0});
  EXPECT_NEAR(d.footprint_centre.x(), 3.0 + 0.34, 1e-9);
  EXPECT_NEAR(d.footprint_centre.y(), 0.0, 1e-9);
  EXPECT_NEAR(d.footprint_half.y(), 0.6, 1e-9);
  // Without the cut side it grows away from the optical axis: half a table off.
  CompleteFootprint(Eigen::Vector2d::Zero(), Eigen::Vector2d(1.2, 0.7), away);
  EXPECT_NEAR(away.footprint_centre.y(), 0.6, 1e-9);
}

// Which visible side is the long one does not depend on the order
// minAreaRect gives the rectangle's axes.
TEST(ObjectClassifierTest, CompletionDoesNotDependOnTheRectanglesAxisOrder) {
  const Eigen::Vector2d table(1.2, 0.7);
  for (const bool truncated : {false, true}) {
    // A table's short face (0.7 wide) seen whole 3 m ahead — or, truncated,
    // 0.5 m of a face (taken as the long one).
    const double w = truncated ? 0.5 : 0.7;
    std::vector<Eigen::Vector2d> centres;
    for (const bool swapped : {false, true}) {
      ObjectDetection d;
      d.truncated = truncated;
      d.footprint_centre = {3.0, 0.0};
      d.footprint_half = swapped ? Eigen::Vector2d(0.5 * w, 0.01) : Eigen::Vector2d(0.01, 0.5 * w);
      d.footprint_yaw = swapped ? 0.5 * std::numbers::pi : 0.0;
      CompleteFootprint(Eigen::Vector2d::Zero(), table, d);
      centres.push_back(d.footprint_centre);
      // Its extent along x (the view): 1.2 for the short face, 0.7 for the long.
      const double along_x = swapped ? 2.0 * d.footprint_half.y() : 2.0 * d.footprint_half.x();
      EXPECT_NEAR(along_x, truncated ? 0.7 : 1.2, 1e-9) << truncated << swapped;
    }
    EXPECT_NEAR((centres[0] - centres[1]).norm(), 0.0, 1e-9) << truncated;
    EXPECT_NEAR(centres[0].x(), truncated ? 3.34 : 3.59, 1e-9);
  }
}

TEST(ObjectClassifierTest, TheClassSizeTestRulesOutImpossibleSizes) {
  // A ball's instances 0.18-0.34 m, a cabinet's 0.58-1.1 x 0.32-0.62 x 0.86-1.65.
  const Eigen::Vector3d ball_lo(0.18, 0.18, 0.18), ball_hi(0.34, 0.34, 0.34);
  const Eigen::Vector3d cab_lo(0.58, 0.32, 0.86), cab_hi(1.1, 0.62, 1.65);
  // A 0.64 m high, 0.47 m wide piece of a wall corner is no ball.
  EXPECT_FALSE(ViewFitsClassSize({0.47, 0.33, 0.64}, true, ball_lo, ball_hi));
  EXPECT_TRUE(ViewFitsClassSize({0.27, 0.26, 0.26}, true, ball_lo, ball_hi));
  // A cabinet seen whole is not 0.6 m high; cut at the top it may be.
  EXPECT_FALSE(ViewFitsClassSize({0.8, 0.4, 0.6}, true, cab_lo, cab_hi));
  EXPECT_TRUE(ViewFitsClassSize({0.8, 0.4, 0.6}, false, cab_lo, cab_hi));
  // No cabinet is 2.2 m high or 1.6 m long, cut or not.
  EXPECT_FALSE(ViewFitsClassSize({0.8, 0.4, 2.2}, false, cab_lo, cab_hi));
  EXPECT_FALSE(ViewFitsClassSize({1.6, 0.4, 1.2}, false, cab_lo, cab_hi));
}

TEST(ObjectClassifierTest, ADetectionNoClassCanBeIsNoObject) {
  const Sets& s = SmallSets();
  Result<ObjectClassifier> c = ObjectClassifier::Train(s.train, s.calibration, {});
  ASSERT_THAT(c, IsOk());
  // The class ranges come from the training instances.
  const int table = ObjectClassIndex("table");
  EXPECT_LT(c->class_size_min(table).x(), c->class_size(table).x());
  EXPECT_GT(c->class_size_max(table).x(), c->class_size(table).x());
  // A 2.4 m high column, 0.2 m wide, 2.5 m ahead, seen whole.
  ObjectCandidate col;
  for (int i = 0; i < 12; ++i) {
    for (int j = 0; j < 40; ++j) {
      col.points.emplace_back(2.5F, -0.1F + 0.018F * i, 0.06F * j);
      col.normals.emplace_back(-1.0F, 0.0F, 0.0F);
      col.colours.push_back({150, 140, 130});
    }
  }
  col.pixels = static_cast<int>(col.points.size());
  col.u0 = 70;
  col.u1 = 81;
  col.v0 = 20;
  col.v1 = 59;
  col.range = 2.5;
  col.detection.footprint_centre = {2.5, 0.0};
  col.detection.footprint_half = {0.01, 0.1};
  col.detection.height = 2.4;
  col.detection.num_points = col.pixels;
  c->Classify(NominalCameraInRobot(), col);
  EXPECT_EQ(col.detection.objectness, 0.0F);
  // Probabilities stay a distribution.
  float sum = 0.0F;
  for (const float p : col.detection.class_probabilities) sum += p;
  EXPECT_NEAR(sum, 1.0F, 1e-5F);
}

TEST(ObjectClassifierTest, RejectsBadInput) {
  EXPECT_THAT(ObjectClassifier::Train({}, {}, ObjectClassifierOptions{}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("no training")));
  std::vector<LabelledFeatures> one(3);
  EXPECT_THAT(ObjectClassifier::Train(one, one, ObjectClassifierOptions{}),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("no training sample of class")));
  EXPECT_THAT(ObjectClassifier::Deserialize("%YAML:1.0\nformat: something-else\n"),
              StatusIs(StatusCode::kInvalidArgument, HasSubstr("format")));
  EXPECT_FALSE(ObjectClassifier::Deserialize("{{{ not yaml").ok());
  EXPECT_THAT(ParseClassifierKind("knn"), StatusIs(StatusCode::kInvalidArgument, HasSubstr("svm")));
}

}  // namespace
}  // namespace cartomatic::perception
