// The object classifier on simulator-rendered views (issue 16 tests:
// "classification accuracy on a fixed seed of unseen instances above a
// threshold near the measured figure"), its model round trip, the baseline,
// footprint completion and bad input.
#include "robot/perception/object_classifier.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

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
