// What an object candidate is (issue 16 §2; paper §I and its reference [14],
// which classified RGB-D segments with radial-basis-function networks).
// Pure: no I/O (models serialise to and from strings).
//
// Features (ComputeObjectFeatures, docs/objects.md): what a 2012 system would
// compute — 3D extent (height, footprint sides, visible width and height, the
// bottom's height), shape (the silhouette's fill of its image box; from the
// depth's normals the share of upward surface, the spread of the normals'
// tilt — a ball's turns continuously — and how the horizontal normals fold
// onto two perpendicular directions, a box's do, a bin's do not), colour in a
// lighting-robust space (rg chromaticity (r, g) / (r + g + b), which a
// Lambertian shading factor leaves unchanged, its spread, the brightness) and
// the view (range, truncation).
//
// Classifiers: OpenCV ml — an RBF-kernel SVM (C-SVC, one-vs-one; Vapnik
// 1995), a multilayer perceptron (RPROP; Riedmiller & Braun 1993) or random
// trees (Breiman 2001) on standardised features, over the catalogue's classes
// plus "not an object" (wall pieces, clutter). Probabilities are calibrated
// on held-out instances: P(true class | predicted class, truncated or not),
// the columns of the held-out confusion matrix (with a Laplace prior), so a
// partial view says less than a full one. objectness = 1 - P(not an object).
//
// Class-size test (docs/objects.md): a view whose visible extent no instance
// of a class can have (taller than the class's tallest, or — its top seen —
// shorter than its shortest; a footprint side longer than the class's) is not
// of that class; the class's probability goes to zero and the objectness
// keeps only the consistent classes' share, so a detection that no class
// fits is no object (a wall corner's 0.6 m "ball").
//
// Footprint completion: one view sees an object's near faces only, so the
// visible footprint is shallow. Once classified, the footprint is grown to
// the class's typical extent (medians of the training instances, stored in
// the model) where the view saw less: away from the camera, and across the
// view towards the side that was cut (ObjectCandidate::cut_side: the image
// border or an occluder hid the rest there).
#ifndef CARTOMATIC_ROBOT_PERCEPTION_OBJECT_CLASSIFIER_H_
#define CARTOMATIC_ROBOT_PERCEPTION_OBJECT_CLASSIFIER_H_

#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "robot/perception/object_detection.h"
#include "shared/core/objects.h"
#include "shared/core/status.h"

namespace cartomatic::perception {

// Labels: the classes of kObjectClassNames, then "not an object".
inline constexpr int kNotAnObject = kNumObjectClasses;
inline constexpr int kNumObjectLabels = kNumObjectClasses + 1;
std::string_view ObjectLabelName(int label);  // "none" for kNotAnObject.

inline constexpr int kNumObjectFeatures = 20;
const std::array<std::string_view, kNumObjectFeatures>& ObjectFeatureNames();
using ObjectFeatures = std::array<float, kNumObjectFeatures>;

// camera_in_robot: the camera's position gives the viewing direction.
ObjectFeatures ComputeObjectFeatures(const ObjectCandidate& candidate,
                                     const Eigen::Isometry3d& camera_in_robot);

enum class ClassifierKind { kSvmRbf, kMlp, kRandomTrees };
std::string_view ClassifierKindName(ClassifierKind kind);
Result<ClassifierKind> ParseClassifierKind(std::string_view name);

struct ObjectClassifierOptions {
  ClassifierKind kind = ClassifierKind::kSvmRbf;
  double svm_c = 10.0;     // Soft margin.
  double svm_gamma = 0.1;  // RBF width on standardised features.
  int mlp_hidden = 24;     // One hidden layer.
  int mlp_iterations = 300;
  int trees = 100;
  int tree_depth = 12;
};

// How Classify uses what the view saw beyond the features.
struct ObjectClassifyOptions {
  bool size_test = true;             // The class-size test (header).
  bool complete_towards_cut = true;  // Completion towards the cut side (header).
  bool resolve_side_ties = true;     // Completion: which side is long when both fit (header).
};

struct LabelledFeatures {
  ObjectFeatures features{};
  int label = kNotAnObject;
  bool truncated = false;
  // The true object's footprint (long side, short side) and height (m) for
  // objects, for the class priors; unused for kNotAnObject.
  Eigen::Vector3d true_size = Eigen::Vector3d::Zero();
};

// Confusion matrix: counts[true][predicted].
struct ConfusionMatrix {
  std::array<std::array<int, kNumObjectLabels>, kNumObjectLabels> counts{};
  void Add(int truth, int predicted) { ++counts[truth][predicted]; }
  int Total() const;
  double Accuracy() const;
  // Over the object classes only (rows 0..kNumObjectClasses-1).
  double ObjectAccuracy() const;
  double Recall(int label) const;
  double Precision(int label) const;
  std::string ToString() const;  // A table with the label names.
};

class ObjectClassifier {
 public:
  // Trains on `train`; calibrates the probabilities on `calibration` (other
  // instances). kInvalidArgument when a set is empty or a class is missing
  // from `train`.
  static Result<ObjectClassifier> Train(const std::vector<LabelledFeatures>& train,
                                        const std::vector<LabelledFeatures>& calibration,
                                        const ObjectClassifierOptions& options);
  // From Serialize()'s text; kInvalidArgument (or kDataLoss) naming what is
  // missing or malformed.
  static Result<ObjectClassifier> Deserialize(std::string_view text);
  std::string Serialize() const;  // OpenCV FileStorage YAML.

  int Predict(const ObjectFeatures& features) const;
  // Probabilities over kNumObjectLabels (sum 1) for a view.
  std::array<float, kNumObjectLabels> Probabilities(const ObjectFeatures& features,
                                                    bool truncated) const;
  // Fills class_probabilities and objectness, and completes the footprint
  // with the class's typical extent (see the header comment).
  void Classify(const Eigen::Isometry3d& camera_in_robot, ObjectCandidate& candidate,
                const ObjectClassifyOptions& options = {}) const;

  ClassifierKind kind() const { return kind_; }
  // Median (footprint long side, short side, height) of a class's training
  // instances (m).
  const Eigen::Vector3d& class_size(int k) const { return class_size_[static_cast<size_t>(k)]; }
  // The smallest and largest (long side, short side, height) of a class's
  // training instances (m): the class-size test's range.
  const Eigen::Vector3d& class_size_min(int k) const {
    return class_size_min_[static_cast<size_t>(k)];
  }
  const Eigen::Vector3d& class_size_max(int k) const {
    return class_size_max_[static_cast<size_t>(k)];
  }

  ObjectClassifier();
  ~ObjectClassifier();
  ObjectClassifier(ObjectClassifier&&) noexcept;
  ObjectClassifier& operator=(ObjectClassifier&&) noexcept;

 private:
  struct Model;
  ClassifierKind kind_ = ClassifierKind::kSvmRbf;
  std::unique_ptr<Model> model_;
  ObjectFeatures mean_{}, scale_{};
  // calibration_[truncated][predicted][true], each column summing to 1.
  std::array<std::array<std::array<float, kNumObjectLabels>, kNumObjectLabels>, 2> calibration_{};
  std::array<Eigen::Vector3d, kNumObjectClasses> class_size_{};
  std::array<Eigen::Vector3d, kNumObjectClasses> class_size_min_{}, class_size_max_{};
};

// The class-size test (header): can a view that saw `seen` = (footprint long
// side, short side, height), m, be of a class whose instances span
// [size_min, size_max]? top_seen: the view saw the object's top (not cut by
// the image or an occluder), so its height is the object's; else only an
// upper bound applies. Margins: 10 % and 12 cm on the footprint (mixed
// pixels, the LIDAR's points joining), 10 % and 8 cm on the height.
bool ViewFitsClassSize(const Eigen::Vector3d& seen, bool top_seen, const Eigen::Vector3d& size_min,
                       const Eigen::Vector3d& size_max);

// Grows the footprint of a classified detection to the class's long and
// short sides where the view saw less: along the footprint axis nearest the
// view's cut side (`cut_side`, robot frame, zero when none) towards it, along
// the other axes away from the camera (robot frame position `camera`). Which
// visible axis takes the long side: the one the view exceeds least; when both
// fit (resolve_ties), a whole view's longer visible side takes the class side
// nearest its length, a truncated view's the long side. Pure geometry;
// exposed for the tests.
void CompleteFootprint(const Eigen::Vector2d& camera, const Eigen::Vector2d& class_sides,
                       ObjectDetection& detection,
                       const Eigen::Vector2d& cut_side = Eigen::Vector2d::Zero(),
                       bool resolve_ties = true);

// The baseline: nearest class centroid in (chromaticity r, g, height,
// footprint long side), standardised. What the learned model has to beat.
class NearestColourSizeBaseline {
 public:
  static Result<NearestColourSizeBaseline> Train(const std::vector<LabelledFeatures>& train);
  int Predict(const ObjectFeatures& features) const;

 private:
  std::array<std::array<double, 4>, kNumObjectLabels> centroid_{};
  std::array<double, 4> scale_{};
};

}  // namespace cartomatic::perception

#endif  // CARTOMATIC_ROBOT_PERCEPTION_OBJECT_CLASSIFIER_H_
