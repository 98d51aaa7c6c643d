// Object detection and classification benchmark (issue 16 targets,
// docs/objects.md).
//
// 1. Classifier: trained as `cartomatic objects-train` trains it (streams 0
//    and 1 of --seed), tested on unseen instances (stream 2): accuracy and
//    per-class confusion against the nearest-colour-and-size baseline.
// 2. Detection on rendered scenes of a generated building (robot/sim world3d
//    and rgbd_camera, 160 x 120 as on the mission): in every room and along
//    the corridor the robot stops and looks around (8 headings); the camera
//    mount carries a residual mis-mount (as after calibration, +/-0.3°), the
//    detections are placed at SLAM-like noisy poses (sigma 3 cm, 0.5°). An
//    object counts as in view when at least min_pixels pixels of the frame
//    see it (an exact ray cast, World3D::CastExact) within 4.3 m. Per view:
//    precision (detections on an object / detections), recall (objects in
//    view found), class correct, position error of the footprint centre.
//    Per object: the views' detections averaged (position) and their class
//    probabilities multiplied — a stand-in for the station's fusion, which
//    objfuse owns — for class correct and position error per object.
// 3. Cost per RGB-D frame on the robot (detection + classification, ms).
//
// --check: the smoke thresholds (CTest objects_bench_smoke).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "robot/perception/object_classifier.h"
#include "robot/perception/object_training.h"
#include "robot/sim/calibration_sequence.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/world3d_catalogue.h"

namespace cartomatic {
namespace {

using perception::ConfusionMatrix;
using perception::LabelledFeatures;
constexpr double kDeg = std::numbers::pi / 180.0;

struct Flags {
  uint64_t seed = 1;
  uint64_t building_seed = 11;
  int rooms = 8;
  int instances = 20;
  int views = 5;
  bool check = false;
  bool verbose = false;  // Print every false detection.
  double min_accuracy = 0.85;
  double min_precision = 0.85;
  double min_recall = 0.8;
  double min_class = 0.85;
  double max_position_error = 0.15;
};

bool ParseFlags(int argc, char** argv, Flags* f) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    const char* v = k + 1 < argc ? argv[k + 1] : nullptr;
    if (a == "--check") {
      f->check = true;
      continue;
    }
    if (a == "--verbose") {
      f->verbose = true;
      continue;
    }
    if (v == nullptr) {
      std::fprintf(stderr,
                   "usage: objects_bench [--seed S] [--building-seed S] [--rooms N] "
                   "[--instances N] [--views N] [--check]\n(bad or incomplete flag '%s')\n",
                   a.c_str());
      return false;
    }
    char* end = nullptr;
    const double x = std::strtod(v, &end);
    if (*end != '\0' || !(x > 0.0)) {
      std::fprintf(stderr, "objects_bench: %s wants a positive number, got '%s'\n", a.c_str(), v);
      return false;
    }
    ++k;
    if (a == "--seed") {
      f->seed = static_cast<uint64_t>(x);
    } else if (a == "--building-seed") {
      f->building_seed = static_cast<uint64_t>(x);
    } else if (a == "--rooms") {
      f->rooms = static_cast<int>(x);
    } else if (a == "--instances") {
      f->instances = static_cast<int>(x);
    } else if (a == "--views") {
      f->views = static_cast<int>(x);
    } else {
      std::fprintf(stderr, "objects_bench: unknown flag '%s'\n", a.c_str());
      return false;
    }
  }
  return true;
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (const double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(q * static_cast<double>(v.size() - 1))];
}

struct PerObject {
  std::vector<Eigen::Vector2d> positions;
  std::array<double, kNumObjectClasses> log_p{};
  int views_in = 0;
};

int Run(const Flags& f) {
  // 1. Classifier on unseen instances.
  perception::ObjectTrainingOptions to;
  to.seed = f.seed;
  to.instances_per_class = f.instances;
  to.views_per_instance = f.views;
  std::array<std::vector<LabelledFeatures>, 3> sets;
  const auto t0 = std::chrono::steady_clock::now();
  for (int s = 0; s < 3; ++s) {
    auto r = perception::GenerateObjectSamples(to, s);
    if (!r.ok()) {
      std::fprintf(stderr, "objects_bench: %s\n", r.status().ToString().c_str());
      return 1;
    }
    sets[static_cast<size_t>(s)] = perception::Labelled(*r);
  }
  const double gen_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto model = perception::ObjectClassifier::Train(sets[0], sets[1], {});
  auto baseline = perception::NearestColourSizeBaseline::Train(sets[0]);
  if (!model.ok() || !baseline.ok()) {
    std::fprintf(stderr, "objects_bench: training failed\n");
    return 1;
  }
  ConfusionMatrix cm, cb;
  for (const LabelledFeatures& s : sets[2]) {
    cm.Add(s.label, model->Predict(s.features));
    cb.Add(s.label, baseline->Predict(s.features));
  }
  std::printf("classifier (svm) on %zu unseen-instance samples (train %zu, rendered in %.1f s):\n",
              sets[2].size(), sets[0].size(), gen_s);
  std::printf("  accuracy %.3f, objects only %.3f; baseline %.3f, objects only %.3f\n",
              cm.Accuracy(), cm.ObjectAccuracy(), cb.Accuracy(), cb.ObjectAccuracy());
  std::printf("%s\nbaseline:\n%s\n", cm.ToString().c_str(), cb.ToString().c_str());

  // 2. Detection in a generated building.
  sim::BuildingOptions bo;
  bo.seed = f.building_seed;
  bo.rooms = f.rooms;
  bo.length = 4.8 * ((f.rooms + 1) / 2) + 2.0;
  auto scene = sim::GenerateScene3D(bo, sim::GeneratedWorld3DOptions{});
  if (!scene.ok()) {
    std::fprintf(stderr, "objects_bench: %s\n", scene.status().ToString().c_str());
    return 1;
  }
  const sim::World3D& world3d = *scene->world3d;
  const std::vector<sim::WorldObject>& objects = world3d.objects();
  std::vector<int> classes_present(kNumObjectClasses, 0);
  for (const auto& o : objects)
    ++classes_present[static_cast<size_t>(ObjectClassIndex(o.class_name))];
  int n_classes = 0;
  for (const int c : classes_present) n_classes += c > 0 ? 1 : 0;
  std::printf("building seed %llu: %d rooms, %zu objects of %d classes\n",
              static_cast<unsigned long long>(f.building_seed), f.rooms, objects.size(), n_classes);

  std::vector<Pose2> stops;
  for (const Eigen::Vector2d& c : scene->building.room_centres) stops.emplace_back(c, 0.0);
  for (double x = scene->building.corridor.min().x() + 1.0; x < scene->building.corridor.max().x();
       x += 4.0) {
    stops.emplace_back(Eigen::Vector2d(x, scene->building.corridor.center().y()), 0.0);
  }
  sim::KinectOptions k = perception::ObjectTrainingOptions::DefaultKinect();
  std::mt19937_64 rng(f.building_seed * 7 + 3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> residual(-0.3 * kDeg, 0.3 * kDeg);
  const Eigen::Isometry3d nominal = NominalCameraInRobot();
  const CameraIntrinsics K = k.Intrinsics();
  constexpr int kMinPixels = 30;
  int detections = 0, true_detections = 0, in_view = 0, found = 0, class_right = 0;
  std::vector<double> position_errors, cost_ms;
  std::vector<PerObject> per_object(objects.size());
  perception::ObjectDetectionOptions det;
  for (const Pose2& stop : stops) {
    for (int h = 0; h < 8; ++h) {
      const Pose2 pose(stop.translation(), h * std::numbers::pi / 4.0);
      const Eigen::Isometry3d mount = nominal *
                                      Eigen::AngleAxisd(residual(rng), Eigen::Vector3d::UnitX()) *
                                      Eigen::AngleAxisd(residual(rng), Eigen::Vector3d::UnitY());
      const RgbdFrame frame = sim::RenderRgbd(world3d, pose, mount, k, &rng);
      // Ground truth: pixels on each object within range.
      std::vector<int> pixels(objects.size(), 0);
      const Eigen::Isometry3d cam = LiftPose2(pose) * mount;
      for (int v = 0; v < K.height; v += 2) {
        for (int u = 0; u < K.width; u += 2) {
          const Eigen::Vector3d dir = cam.linear() * K.Ray(u, v);
          const sim::SurfaceHit hit = world3d.CastExact(cam.translation(), dir, 4.3);
          if (hit.kind == sim::SurfaceKind::kObject && hit.t <= 4.3) {
            pixels[static_cast<size_t>(hit.index)] += 4;
          }
        }
      }
      const auto t1 = std::chrono::steady_clock::now();
      auto r = perception::DetectObjects(frame, nominal, {}, det);
      if (!r.ok()) return 1;
      std::vector<ObjectDetection> out;
      for (perception::ObjectCandidate& c : r->candidates) {
        model->Classify(nominal, c);
        if (c.detection.objectness >= 0.5F) out.push_back(c.detection);
      }
      cost_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
      const Pose2 noisy(pose.x() + 0.03 * noise(rng), pose.y() + 0.03 * noise(rng),
                        pose.theta() + 0.5 * kDeg * noise(rng));
      std::vector<bool> matched(objects.size(), false);
      for (const ObjectDetection& d : out) {
        ++detections;
        const Eigen::Vector2d at = noisy * d.footprint_centre;
        int best = -1;
        double best_d = 1e9;
        for (size_t i = 0; i < objects.size(); ++i) {
          const double dist = (objects[i].position - at).norm();
          if (dist < objects[i].footprint_radius() + 0.15 && dist < best_d) {
            best_d = dist;
            best = static_cast<int>(i);
          }
        }
        if (best < 0) {
          if (f.verbose) {
            std::printf(
                "  false: at (%.2f, %.2f) %s p %.2f obj %.2f h %.2f half %.2f x %.2f n %d%s\n",
                at.x(), at.y(),
                std::string(kObjectClassNames[static_cast<size_t>(d.best_class())]).c_str(),
                d.class_probabilities[static_cast<size_t>(d.best_class())], d.objectness, d.height,
                d.footprint_half.x(), d.footprint_half.y(), d.num_points,
                d.truncated ? " truncated" : "");
          }
          continue;
        }
        ++true_detections;
        const size_t b = static_cast<size_t>(best);
        if (pixels[b] >= kMinPixels && !matched[b]) {
          matched[b] = true;
          if (d.best_class() == ObjectClassIndex(objects[b].class_name)) ++class_right;
          position_errors.push_back(best_d);
        }
        per_object[b].positions.push_back(at);
        for (int c = 0; c < kNumObjectClasses; ++c) {
          per_object[b].log_p[static_cast<size_t>(c)] +=
              std::log(std::max(1e-3F, d.class_probabilities[static_cast<size_t>(c)]));
        }
      }
      for (size_t i = 0; i < objects.size(); ++i) {
        if (pixels[i] < kMinPixels) continue;
        ++in_view;
        ++per_object[i].views_in;
        if (matched[i]) ++found;
      }
    }
  }
  const double precision = detections > 0 ? static_cast<double>(true_detections) / detections : 0;
  const double recall = in_view > 0 ? static_cast<double>(found) / in_view : 0;
  const double class_share = found > 0 ? static_cast<double>(class_right) / found : 0;
  std::printf(
      "per view (%zu frames): precision %.3f (%d/%d), recall %.3f (%d/%d), class correct "
      "%.3f, position error mean %.3f m, p95 %.3f m\n",
      cost_ms.size(), precision, true_detections, detections, recall, found, in_view, class_share,
      Mean(position_errors), Percentile(position_errors, 0.95));
  int seen = 0, seen_found = 0, fused_right = 0;
  std::vector<double> fused_errors;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (per_object[i].views_in == 0) continue;
    ++seen;
    if (per_object[i].positions.empty()) continue;
    ++seen_found;
    Eigen::Vector2d m = Eigen::Vector2d::Zero();
    for (const auto& p : per_object[i].positions) m += p;
    m /= static_cast<double>(per_object[i].positions.size());
    fused_errors.push_back((m - objects[i].position).norm());
    const auto& lp = per_object[i].log_p;
    const int best = static_cast<int>(std::max_element(lp.begin(), lp.end()) - lp.begin());
    if (best == ObjectClassIndex(objects[i].class_name)) ++fused_right;
  }
  const double object_recall = seen > 0 ? static_cast<double>(seen_found) / seen : 0;
  const double object_class = seen_found > 0 ? static_cast<double>(fused_right) / seen_found : 0;
  std::printf(
      "per object (naive fusion): %d/%d in view found (%.3f), class correct %.3f, "
      "position error mean %.3f m\n",
      seen_found, seen, object_recall, object_class, Mean(fused_errors));
  std::printf("cost per frame (detect + classify, 160 x 120): mean %.1f ms, p95 %.1f ms\n",
              Mean(cost_ms), Percentile(cost_ms, 0.95));

  if (!f.check) return 0;
  bool ok = true;
  const auto expect = [&](bool c, const char* what, double value, double limit) {
    if (!c) {
      std::printf("CHECK FAILED: %s %.3f (limit %.3f)\n", what, value, limit);
      ok = false;
    }
  };
  expect(cm.ObjectAccuracy() >= f.min_accuracy, "classifier object accuracy", cm.ObjectAccuracy(),
         f.min_accuracy);
  expect(cm.Accuracy() > cb.Accuracy(), "classifier vs baseline", cm.Accuracy(), cb.Accuracy());
  expect(precision >= f.min_precision, "precision", precision, f.min_precision);
  expect(recall >= f.min_recall, "recall", recall, f.min_recall);
  expect(object_class >= f.min_class, "per-object class correct", object_class, f.min_class);
  expect(Mean(fused_errors) <= f.max_position_error, "per-object position error",
         Mean(fused_errors), f.max_position_error);
  std::printf("%s\n", ok ? "check passed" : "check FAILED");
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic

int main(int argc, char** argv) {
  cartomatic::Flags f;
  if (!cartomatic::ParseFlags(argc, argv, &f)) return 2;
  return cartomatic::Run(f);
}
