#include "robot/perception/object_classifier.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <opencv2/core.hpp>
#include <opencv2/ml.hpp>

namespace cartomatic::perception {

struct ObjectClassifier::Model {
  cv::Ptr<cv::ml::StatModel> model;
};

namespace {

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = static_cast<size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

cv::Mat Standardised(const ObjectFeatures& f, const ObjectFeatures& mean,
                     const ObjectFeatures& scale) {
  cv::Mat row(1, kNumObjectFeatures, CV_32F);
  for (int i = 0; i < kNumObjectFeatures; ++i) {
    const size_t k = static_cast<size_t>(i);
    row.at<float>(0, i) = (f[k] - mean[k]) / scale[k];
  }
  return row;
}

cv::Ptr<cv::ml::StatModel> Create(ClassifierKind kind, const ObjectClassifierOptions& o) {
  switch (kind) {
    case ClassifierKind::kSvmRbf: {
      cv::Ptr<cv::ml::SVM> svm = cv::ml::SVM::create();
      svm->setType(cv::ml::SVM::C_SVC);
      svm->setKernel(cv::ml::SVM::RBF);
      svm->setC(o.svm_c);
      svm->setGamma(o.svm_gamma);
      svm->setTermCriteria(
          cv::TermCriteria(cv::TermCriteria::MAX_ITER | cv::TermCriteria::EPS, 20000, 1e-4));
      return svm;
    }
    case ClassifierKind::kMlp: {
      cv::Ptr<cv::ml::ANN_MLP> mlp = cv::ml::ANN_MLP::create();
      cv::Mat layers = (cv::Mat_<int>(1, 3) << kNumObjectFeatures, o.mlp_hidden, kNumObjectLabels);
      mlp->setLayerSizes(layers);
      mlp->setActivationFunction(cv::ml::ANN_MLP::SIGMOID_SYM, 1.0, 1.0);
      mlp->setTrainMethod(cv::ml::ANN_MLP::RPROP);
      mlp->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER | cv::TermCriteria::EPS,
                                            o.mlp_iterations, 1e-5));
      return mlp;
    }
    case ClassifierKind::kRandomTrees: {
      cv::Ptr<cv::ml::RTrees> trees = cv::ml::RTrees::create();
      trees->setMaxDepth(o.tree_depth);
      trees->setMinSampleCount(2);
      trees->setActiveVarCount(0);
      trees->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, o.trees, 0.0));
      return trees;
    }
  }
  return nullptr;
}

cv::Ptr<cv::ml::StatModel> CreateEmpty(ClassifierKind kind) {
  switch (kind) {
    case ClassifierKind::kSvmRbf:
      return cv::ml::SVM::create();
    case ClassifierKind::kMlp:
      return cv::ml::ANN_MLP::create();
    case ClassifierKind::kRandomTrees:
      return cv::ml::RTrees::create();
  }
  return nullptr;
}

int PredictWith(ClassifierKind kind, const cv::ml::StatModel& model, const cv::Mat& row) {
  if (kind == ClassifierKind::kMlp) {
    cv::Mat out;
    model.predict(row, out);
    cv::Point best;
    cv::minMaxLoc(out, nullptr, nullptr, nullptr, &best);
    return best.x;
  }
  return static_cast<int>(std::lround(model.predict(row)));
}

}  // namespace

std::string_view ObjectLabelName(int label) {
  if (label >= 0 && label < kNumObjectClasses) return kObjectClassNames[static_cast<size_t>(label)];
  return "none";
}

const std::array<std::string_view, kNumObjectFeatures>& ObjectFeatureNames() {
  static constexpr std::array<std::string_view, kNumObjectFeatures> kNames = {
      "height",   "footprint_long", "footprint_short", "visible_width", "visible_height",
      "bottom",   "image_fill",     "up_normals",      "normal_z_std",  "boxness",
      "chroma_r", "chroma_g",       "chroma_spread",   "brightness",    "saturation",
      "range",    "truncated",      "aspect",          "flatness",      "depth_spread"};
  return kNames;
}

ObjectFeatures ComputeObjectFeatures(const ObjectCandidate& c,
                                     const Eigen::Isometry3d& camera_in_robot) {
  ObjectFeatures f{};
  const ObjectDetection& d = c.detection;
  const size_t n = c.points.size();
  if (n == 0) return f;
  const Eigen::Vector2d cam = camera_in_robot.translation().head<2>();
  Eigen::Vector2d view = d.footprint_centre - cam;
  view = view.norm() > 1e-6 ? view.normalized() : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d across(-view.y(), view.x());

  std::vector<double> z, lateral, depth;
  z.reserve(n);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : c.points) {
    z.push_back(p.z());
    lateral.push_back(across.dot(p.head<2>().cast<double>()));
    depth.push_back(view.dot(p.head<2>().cast<double>()));
    mean += p.cast<double>();
  }
  mean /= static_cast<double>(n);
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3f& p : c.points) {
    const Eigen::Vector3d q = p.cast<double>() - mean;
    scatter += q * q.transpose();
  }
  const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(scatter).eigenvalues();

  // Normals: upward share, tilt spread, and how the horizontal ones fold onto
  // two perpendicular directions (the mean resultant length of 4 x azimuth).
  int valid = 0, up = 0, side = 0;
  double nz_sum = 0.0, nz_sq = 0.0, c4 = 0.0, s4 = 0.0;
  for (const Eigen::Vector3f& nv : c.normals) {
    if (nv.squaredNorm() < 0.5F) continue;
    ++valid;
    nz_sum += nv.z();
    nz_sq += nv.z() * nv.z();
    if (nv.z() > 0.8F) ++up;
    if (std::abs(nv.z()) < 0.5F) {
      const double a = std::atan2(nv.y(), nv.x());
      c4 += std::cos(4.0 * a);
      s4 += std::sin(4.0 * a);
      ++side;
    }
  }
  const double nz_mean = valid > 0 ? nz_sum / valid : 0.0;

  Eigen::Vector2d chroma_sum = Eigen::Vector2d::Zero(), chroma_sq = Eigen::Vector2d::Zero();
  double bright = 0.0;
  for (const auto& col : c.colours) {
    const double s = std::max(1.0, static_cast<double>(col[0]) + col[1] + col[2]);
    const Eigen::Vector2d ch(col[0] / s, col[1] / s);
    chroma_sum += ch;
    chroma_sq += ch.cwiseProduct(ch);
    bright += s / 3.0;
  }
  const double m = static_cast<double>(std::max<size_t>(1, c.colours.size()));
  const Eigen::Vector2d chroma = chroma_sum / m;
  const Eigen::Vector2d chroma_var = (chroma_sq / m - chroma.cwiseProduct(chroma)).cwiseMax(0.0);
  const double mr = d.mean_rgb[0], mg = d.mean_rgb[1], mb = d.mean_rgb[2];
  const double mx = std::max({mr, mg, mb, 1.0}), mn = std::min({mr, mg, mb});

  const double top = d.height;
  const double bottom = Percentile(z, 0.02);
  const double width = Percentile(lateral, 0.98) - Percentile(lateral, 0.02);
  const double box_area =
      static_cast<double>(c.u1 - c.u0 + 1) * static_cast<double>(c.v1 - c.v0 + 1);
  const double stride_area = box_area > 0 ? static_cast<double>(c.pixels) / box_area : 0.0;

  f[0] = static_cast<float>(top);
  f[1] = static_cast<float>(2.0 * d.footprint_half.maxCoeff());
  f[2] = static_cast<float>(2.0 * d.footprint_half.minCoeff());
  f[3] = static_cast<float>(width);
  f[4] = static_cast<float>(top - bottom);
  f[5] = static_cast<float>(bottom);
  f[6] = static_cast<float>(std::min(1.0, stride_area));
  f[7] = valid > 0 ? static_cast<float>(up) / static_cast<float>(valid) : 0.0F;
  f[8] = valid > 0 ? static_cast<float>(std::sqrt(std::max(0.0, nz_sq / valid - nz_mean * nz_mean)))
                   : 0.0F;
  f[9] = side > 0 ? static_cast<float>(std::hypot(c4, s4) / side) : 0.0F;
  f[10] = static_cast<float>(chroma.x());
  f[11] = static_cast<float>(chroma.y());
  f[12] = static_cast<float>(std::sqrt(chroma_var.sum()));
  f[13] = static_cast<float>(bright / m / 255.0);
  f[14] = static_cast<float>((mx - mn) / mx);
  f[15] = static_cast<float>(c.range);
  f[16] = d.truncated ? 1.0F : 0.0F;
  f[17] = static_cast<float>(top / std::max(0.05, width));
  f[18] = static_cast<float>(std::sqrt(std::max(0.0, ev(0)) / std::max(1e-12, ev(2))));
  f[19] = static_cast<float>(Percentile(depth, 0.98) - Percentile(depth, 0.02));
  return f;
}

std::string_view ClassifierKindName(ClassifierKind kind) {
  switch (kind) {
    case ClassifierKind::kSvmRbf:
      return "svm";
    case ClassifierKind::kMlp:
      return "mlp";
    case ClassifierKind::kRandomTrees:
      return "trees";
  }
  return "?";
}

Result<ClassifierKind> ParseClassifierKind(std::string_view name) {
  for (const ClassifierKind k :
       {ClassifierKind::kSvmRbf, ClassifierKind::kMlp, ClassifierKind::kRandomTrees}) {
    if (ClassifierKindName(k) == name) return k;
  }
  return InvalidArgumentError("classifier must be svm, mlp or trees, got '" + std::string(name) +
                              "'");
}

int ConfusionMatrix::Total() const {
  int t = 0;
  for (const auto& row : counts) {
    for (const int v : row) t += v;
  }
  return t;
}

double ConfusionMatrix::Accuracy() const {
  int right = 0;
  for (int k = 0; k < kNumObjectLabels; ++k) right += counts[k][k];
  const int t = Total();
  return t > 0 ? static_cast<double>(right) / t : 0.0;
}

double ConfusionMatrix::ObjectAccuracy() const {
  int right = 0, total = 0;
  for (int k = 0; k < kNumObjectClasses; ++k) {
    right += counts[k][k];
    for (const int v : counts[k]) total += v;
  }
  return total > 0 ? static_cast<double>(right) / total : 0.0;
}

double ConfusionMatrix::Recall(int label) const {
  int row = 0;
  for (const int v : counts[label]) row += v;
  return row > 0 ? static_cast<double>(counts[label][label]) / row : 0.0;
}

double ConfusionMatrix::Precision(int label) const {
  int col = 0;
  for (int k = 0; k < kNumObjectLabels; ++k) col += counts[k][label];
  return col > 0 ? static_cast<double>(counts[label][label]) / col : 0.0;
}

std::string ConfusionMatrix::ToString() const {
  std::string s = "true \\ predicted";
  char buf[64];
  for (int k = 0; k < kNumObjectLabels; ++k) {
    std::snprintf(buf, sizeof(buf), " %8s", std::string(ObjectLabelName(k)).c_str());
    s += buf;
  }
  s += "   recall\n";
  for (int t = 0; t < kNumObjectLabels; ++t) {
    std::snprintf(buf, sizeof(buf), "%-16s", std::string(ObjectLabelName(t)).c_str());
    s += buf;
    for (int p = 0; p < kNumObjectLabels; ++p) {
      std::snprintf(buf, sizeof(buf), " %8d", counts[t][p]);
      s += buf;
    }
    std::snprintf(buf, sizeof(buf), "   %.3f\n", Recall(t));
    s += buf;
  }
  return s;
}

ObjectClassifier::ObjectClassifier() : model_(std::make_unique<Model>()) {}
ObjectClassifier::~ObjectClassifier() = default;
ObjectClassifier::ObjectClassifier(ObjectClassifier&&) noexcept = default;
ObjectClassifier& ObjectClassifier::operator=(ObjectClassifier&&) noexcept = default;

Result<ObjectClassifier> ObjectClassifier::Train(const std::vector<LabelledFeatures>& train,
                                                 const std::vector<LabelledFeatures>& calibration,
                                                 const ObjectClassifierOptions& options) {
  if (train.empty()) return InvalidArgumentError("object classifier: no training samples");
  if (calibration.empty()) return InvalidArgumentError("object classifier: no calibration samples");
  std::array<int, kNumObjectLabels> per_label{};
  for (const LabelledFeatures& s : train) {
    if (s.label < 0 || s.label >= kNumObjectLabels) {
      return InvalidArgumentError("object classifier: label " + std::to_string(s.label) +
                                  " out of range");
    }
    ++per_label[static_cast<size_t>(s.label)];
  }
  for (int k = 0; k < kNumObjectLabels; ++k) {
    if (per_label[static_cast<size_t>(k)] == 0) {
      return InvalidArgumentError("object classifier: no training sample of class '" +
                                  std::string(ObjectLabelName(k)) + "'");
    }
  }
  ObjectClassifier c;
  c.kind_ = options.kind;
  // Standardise.
  const double n = static_cast<double>(train.size());
  for (int i = 0; i < kNumObjectFeatures; ++i) {
    const size_t k = static_cast<size_t>(i);
    double sum = 0.0, sq = 0.0;
    for (const LabelledFeatures& s : train) {
      sum += s.features[k];
      sq += static_cast<double>(s.features[k]) * s.features[k];
    }
    const double mean = sum / n;
    c.mean_[k] = static_cast<float>(mean);
    c.scale_[k] =
        static_cast<float>(std::max(1e-3, std::sqrt(std::max(0.0, sq / n - mean * mean))));
  }
  cv::Mat samples(static_cast<int>(train.size()), kNumObjectFeatures, CV_32F);
  cv::Mat labels(static_cast<int>(train.size()), 1, CV_32S);
  cv::Mat one_hot(static_cast<int>(train.size()), kNumObjectLabels, CV_32F, cv::Scalar(-1.0F));
  for (size_t r = 0; r < train.size(); ++r) {
    Standardised(train[r].features, c.mean_, c.scale_).copyTo(samples.row(static_cast<int>(r)));
    labels.at<int>(static_cast<int>(r), 0) = train[r].label;
    one_hot.at<float>(static_cast<int>(r), train[r].label) = 1.0F;
  }
  c.model_->model = Create(options.kind, options);
  try {
    const cv::Ptr<cv::ml::TrainData> data = cv::ml::TrainData::create(
        samples, cv::ml::ROW_SAMPLE, options.kind == ClassifierKind::kMlp ? one_hot : labels);
    if (!c.model_->model->train(data)) return InternalError("object classifier: training failed");
  } catch (const cv::Exception& e) {
    return InternalError(std::string("object classifier: training failed: ") + e.what());
  }
  // Class sizes: medians of the training instances, and their range.
  for (int k = 0; k < kNumObjectClasses; ++k) {
    std::array<std::vector<double>, 3> v;
    for (const LabelledFeatures& s : train) {
      if (s.label != k) continue;
      for (int a = 0; a < 3; ++a) v[static_cast<size_t>(a)].push_back(s.true_size(a));
    }
    const size_t kk = static_cast<size_t>(k);
    for (int a = 0; a < 3; ++a) {
      const std::vector<double>& va = v[static_cast<size_t>(a)];
      c.class_size_[kk](a) = Percentile(va, 0.5);
      c.class_size_min_[kk](a) = Percentile(va, 0.0);
      c.class_size_max_[kk](a) = Percentile(va, 1.0);
    }
  }
  // Calibration: held-out confusion per truncation, Laplace prior.
  std::array<std::array<std::array<double, kNumObjectLabels>, kNumObjectLabels>, 2> counts{};
  for (auto& t : counts) {
    for (auto& p : t) p.fill(0.5);
  }
  for (const LabelledFeatures& s : calibration) {
    if (s.label < 0 || s.label >= kNumObjectLabels) continue;
    counts[s.truncated ? 1 : 0][static_cast<size_t>(c.Predict(s.features))]
          [static_cast<size_t>(s.label)] += 1.0;
  }
  for (size_t t = 0; t < 2; ++t) {
    for (size_t p = 0; p < kNumObjectLabels; ++p) {
      double sum = 0.0;
      for (const double v : counts[t][p]) sum += v;
      for (size_t k = 0; k < kNumObjectLabels; ++k) {
        c.calibration_[t][p][k] = static_cast<float>(counts[t][p][k] / sum);
      }
    }
  }
  return c;
}

int ObjectClassifier::Predict(const ObjectFeatures& features) const {
  return std::clamp(PredictWith(kind_, *model_->model, Standardised(features, mean_, scale_)), 0,
                    kNumObjectLabels - 1);
}

std::array<float, kNumObjectLabels> ObjectClassifier::Probabilities(const ObjectFeatures& features,
                                                                    bool truncated) const {
  return calibration_[truncated ? 1 : 0][static_cast<size_t>(Predict(features))];
}

void ObjectClassifier::Classify(const Eigen::Isometry3d& camera_in_robot,
                                ObjectCandidate& candidate,
                                const ObjectClassifyOptions& options) const {
  const ObjectFeatures f = ComputeObjectFeatures(candidate, camera_in_robot);
  const std::array<float, kNumObjectLabels> p = Probabilities(f, candidate.detection.truncated);
  ObjectDetection& d = candidate.detection;
  // The class-size test (header): the classes the visible extent rules out
  // lose their probability; the objectness keeps the consistent share.
  const Eigen::Vector3d seen(2.0 * d.footprint_half.maxCoeff(), 2.0 * d.footprint_half.minCoeff(),
                             d.height);
  float consistent = 0.0F;
  std::array<float, kNumObjectClasses> q{};
  for (int k = 0; k < kNumObjectClasses; ++k) {
    const size_t kk = static_cast<size_t>(k);
    if (!options.size_test ||
        ViewFitsClassSize(seen, !candidate.cut_top, class_size_min_[kk], class_size_max_[kk])) {
      q[kk] = p[kk];
      consistent += p[kk];
    }
  }
  if (consistent <= 0.0F) {  // No class has this size: not an object.
    d.objectness = 0.0F;
    for (int k = 0; k < kNumObjectClasses; ++k) {
      d.class_probabilities[static_cast<size_t>(k)] = 1.0F / kNumObjectClasses;
    }
    return;
  }
  d.objectness = consistent;
  for (int k = 0; k < kNumObjectClasses; ++k) {
    d.class_probabilities[static_cast<size_t>(k)] = q[static_cast<size_t>(k)] / consistent;
  }
  const int best = d.best_class();
  CompleteFootprint(camera_in_robot.translation().head<2>(), class_size(best).head<2>(), d,
                    options.complete_towards_cut ? candidate.cut_side : Eigen::Vector2d::Zero(),
                    options.resolve_side_ties);
}

bool ViewFitsClassSize(const Eigen::Vector3d& seen, bool top_seen, const Eigen::Vector3d& size_min,
                       const Eigen::Vector3d& size_max) {
  constexpr double kShare = 0.10, kFootprintSlack = 0.12, kHeightSlack = 0.08;
  if (seen.x() > size_max.x() * (1.0 + kShare) + kFootprintSlack) return false;
  if (seen.y() > size_max.y() * (1.0 + kShare) + kFootprintSlack) return false;
  if (seen.z() > size_max.z() * (1.0 + kShare) + kHeightSlack) return false;
  if (top_seen && seen.z() < size_min.z() * (1.0 - kShare) - kHeightSlack) return false;
  return true;
}

void CompleteFootprint(const Eigen::Vector2d& camera, const Eigen::Vector2d& class_sides,
                       ObjectDetection& d, const Eigen::Vector2d& cut_side, bool resolve_ties) {
  const Eigen::Vector2d a(std::cos(d.footprint_yaw), std::sin(d.footprint_yaw));
  const Eigen::Vector2d b(-a.y(), a.x());
  const Eigen::Vector2d seen = 2.0 * d.footprint_half;
  const auto excess = [&](double along_a, double along_b) {
    return std::pow(std::max(0.0, seen.x() - along_a), 2) +
           std::pow(std::max(0.0, seen.y() - along_b), 2);
  };
  // Which visible axis is the class's long side: the assignment the view
  // exceeds least. When both fit (the view saw less than the class's short
  // side on either axis), a whole view's longer visible side is a side of the
  // object — the class side nearest its length — and a partial view's longer
  // visible side is taken as the long one (furniture stands with a long side
  // along the wall it is seen from). Without this the tie went by the order
  // minAreaRect gave the axes: half a table's partial views grew the wrong way.
  const double excess_a = excess(class_sides.x(), class_sides.y());
  const double excess_b = excess(class_sides.y(), class_sides.x());
  bool long_on_a = excess_a <= excess_b;
  if (resolve_ties && std::abs(excess_a - excess_b) < 1e-9) {
    const int i = seen.x() >= seen.y() ? 0 : 1;
    const bool long_here =
        d.truncated || std::abs(seen(i) - class_sides.x()) < std::abs(seen(i) - class_sides.y());
    long_on_a = (i == 0) == long_here;
  }
  const Eigen::Vector2d target =
      long_on_a ? class_sides : Eigen::Vector2d(class_sides.y(), class_sides.x());
  const Eigen::Vector2d away = d.footprint_centre - camera;
  // The axis nearest the cut side grows towards it (the rest of the object is
  // where the view was cut); the other away from the camera.
  const int cut_axis = cut_side.squaredNorm() < 0.25                            ? -1
                       : std::abs(cut_side.dot(a)) >= std::abs(cut_side.dot(b)) ? 0
                                                                                : 1;
  Eigen::Vector2d centre = d.footprint_centre;
  Eigen::Vector2d half = d.footprint_half;
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector2d axis = i == 0 ? a : b;
    const double grow = target(i) - seen(i);
    if (grow <= 0.0) continue;
    const Eigen::Vector2d towards = i == cut_axis ? cut_side : away;
    const double sign = towards.dot(axis) >= 0.0 ? 1.0 : -1.0;
    centre += 0.5 * grow * sign * axis;
    half(i) = 0.5 * target(i);
  }
  d.footprint_centre = centre;
  d.footprint_half = half;
}

std::string ObjectClassifier::Serialize() const {
  cv::FileStorage fs("objects.yml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY |
                                        cv::FileStorage::FORMAT_YAML);
  fs << "format"
     << "cartomatic-object-classifier-1";
  fs << "kind" << std::string(ClassifierKindName(kind_));
  fs << "mean" << std::vector<float>(mean_.begin(), mean_.end());
  fs << "scale" << std::vector<float>(scale_.begin(), scale_.end());
  std::vector<float> cal;
  for (const auto& t : calibration_) {
    for (const auto& p : t) cal.insert(cal.end(), p.begin(), p.end());
  }
  fs << "calibration" << cal;
  std::vector<double> sizes;
  for (const Eigen::Vector3d& s : class_size_) sizes.insert(sizes.end(), {s.x(), s.y(), s.z()});
  fs << "class_size" << sizes;
  std::vector<double> lo, hi;
  for (size_t k = 0; k < class_size_min_.size(); ++k) {
    lo.insert(lo.end(), {class_size_min_[k].x(), class_size_min_[k].y(), class_size_min_[k].z()});
    hi.insert(hi.end(), {class_size_max_[k].x(), class_size_max_[k].y(), class_size_max_[k].z()});
  }
  fs << "class_size_min" << lo;
  fs << "class_size_max" << hi;
  fs << "model"
     << "{";
  model_->model->write(fs);
  fs << "}";
  return fs.releaseAndGetString();
}

Result<ObjectClassifier> ObjectClassifier::Deserialize(std::string_view text) {
  ObjectClassifier c;
  try {
    cv::FileStorage fs(std::string(text), cv::FileStorage::READ | cv::FileStorage::MEMORY);
    if (!fs.isOpened()) return DataLossError("object model: not a YAML document");
    std::string format, kind;
    fs["format"] >> format;
    if (format != "cartomatic-object-classifier-1") {
      return InvalidArgumentError(
          "object model: format must be cartomatic-object-classifier-1, got '" + format + "'");
    }
    fs["kind"] >> kind;
    Result<ClassifierKind> k = ParseClassifierKind(kind);
    if (!k.ok()) return k.status().WithContext("object model");
    c.kind_ = *k;
    std::vector<float> mean, scale, cal;
    std::vector<double> sizes, lo, hi;
    fs["class_size_min"] >> lo;
    fs["class_size_max"] >> hi;
    fs["mean"] >> mean;
    fs["scale"] >> scale;
    fs["calibration"] >> cal;
    fs["class_size"] >> sizes;
    if (mean.size() != kNumObjectFeatures || scale.size() != kNumObjectFeatures) {
      return InvalidArgumentError("object model: mean and scale need " +
                                  std::to_string(kNumObjectFeatures) + " features each");
    }
    if (cal.size() != 2 * kNumObjectLabels * kNumObjectLabels) {
      return InvalidArgumentError("object model: calibration has the wrong size");
    }
    if (sizes.size() != 3 * kNumObjectClasses) {
      return InvalidArgumentError("object model: class_size has the wrong size");
    }
    std::copy(mean.begin(), mean.end(), c.mean_.begin());
    std::copy(scale.begin(), scale.end(), c.scale_.begin());
    size_t q = 0;
    for (auto& t : c.calibration_) {
      for (auto& p : t) {
        for (float& v : p) v = cal[q++];
      }
    }
    if (lo.size() != sizes.size() || hi.size() != sizes.size()) {
      return InvalidArgumentError(
          "object model: class_size_min and class_size_max need 3 sizes per class (a model "
          "from before the class-size test: train it again)");
    }
    for (size_t i = 0; i < c.class_size_.size(); ++i) {
      c.class_size_[i] = {sizes[3 * i], sizes[3 * i + 1], sizes[3 * i + 2]};
      c.class_size_min_[i] = {lo[3 * i], lo[3 * i + 1], lo[3 * i + 2]};
      c.class_size_max_[i] = {hi[3 * i], hi[3 * i + 1], hi[3 * i + 2]};
    }
    const cv::FileNode node = fs["model"];
    if (node.empty()) return InvalidArgumentError("object model: no 'model' node");
    c.model_->model = CreateEmpty(c.kind_);
    c.model_->model->read(node);
    if (!c.model_->model->isTrained()) {
      return InvalidArgumentError("object model: the 'model' node holds no trained model");
    }
  } catch (const cv::Exception& e) {
    return DataLossError(std::string("object model: ") + e.what());
  }
  return c;
}

Result<NearestColourSizeBaseline> NearestColourSizeBaseline::Train(
    const std::vector<LabelledFeatures>& train) {
  if (train.empty()) return InvalidArgumentError("baseline: no training samples");
  constexpr std::array<int, 4> kUsed = {10, 11, 0, 1};  // chroma r, g, height, long side.
  NearestColourSizeBaseline b;
  std::array<std::array<double, 4>, kNumObjectLabels> sum{};
  std::array<int, kNumObjectLabels> count{};
  std::array<double, 4> mean{}, sq{};
  for (const LabelledFeatures& s : train) {
    for (size_t i = 0; i < 4; ++i) {
      const double v = s.features[static_cast<size_t>(kUsed[i])];
      sum[static_cast<size_t>(s.label)][i] += v;
      mean[i] += v;
      sq[i] += v * v;
    }
    ++count[static_cast<size_t>(s.label)];
  }
  const double n = static_cast<double>(train.size());
  for (size_t i = 0; i < 4; ++i) {
    const double m = mean[i] / n;
    b.scale_[i] = std::max(1e-3, std::sqrt(std::max(0.0, sq[i] / n - m * m)));
  }
  for (size_t k = 0; k < kNumObjectLabels; ++k) {
    for (size_t i = 0; i < 4; ++i) {
      b.centroid_[k][i] = count[k] > 0 ? sum[k][i] / count[k] : 1e9;
    }
  }
  return b;
}

int NearestColourSizeBaseline::Predict(const ObjectFeatures& f) const {
  constexpr std::array<int, 4> kUsed = {10, 11, 0, 1};
  int best = kNotAnObject;
  double best_d = 1e300;
  for (size_t k = 0; k < kNumObjectLabels; ++k) {
    double d = 0.0;
    for (size_t i = 0; i < 4; ++i) {
      d += std::pow((f[static_cast<size_t>(kUsed[i])] - centroid_[k][i]) / scale_[i], 2);
    }
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(k);
    }
  }
  return best;
}

}  // namespace cartomatic::perception
