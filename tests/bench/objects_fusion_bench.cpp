// The station's object fusion on the robots' real detections (issue 16 §3
// targets, docs/objects.md "Fusion and serving"): a generated building with
// >= 30 objects of 6 classes; 5 robots, each with its own persistent pose
// bias (SLAM drift: 4 cm, 0.5°) and per-view noise (3 cm, 0.5°), each
// stopping at a random subset of the room centres and corridor stops and
// looking around (8 headings); every frame rendered (robot/sim, 160 x 120 as
// on the mission), detected and classified as on the robot (robot/perception,
// the model trained as `cartomatic objects-train` trains it), sent through
// the wire conversion (shared/dds), and fused by the station
// (gcs_server/station StationObjects). Against the world's objects (ground
// truth, evaluation only):
//  - precision: fused objects that are a real object, counted once (a second
//    entry of the same object counts as false);
//  - recall over the objects that came within range (>= 30 pixels of one
//    frame within 4.3 m, an exact ray cast);
//  - class correct and position error (footprint centre) of the found ones;
//  - detections' bytes (CDR, crops included) per robot, per frame;
//  - fusion rate: detections fused per second, incremental and from scratch.
// This is the fusion on stops, not a mission: the mission's figure comes from
// tests/mission_test.cpp (3 robots) when the detector runs in the node.
//
// --check: the smoke thresholds (CTest objects_fusion_bench_smoke).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "gcs_server/station/station_objects.h"
#include "robot/perception/object_classifier.h"
#include "robot/perception/object_training.h"
#include "robot/sim/calibration_sequence.h"
#include "robot/sim/rgbd_camera.h"
#include "robot/sim/world3d_catalogue.h"
#include "shared/dds/object_conversions.h"
#include "shared/dds/topic_traits.h"

namespace cartomatic {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr int kRobots = 5;

struct Flags {
  uint64_t seed = 1;
  uint64_t building_seed = 11;
  int rooms = 8;
  int instances = 20;
  int views = 5;
  double visit_share = 0.5;  // Of the stops, each robot visits this share.
  // Each robot stops within this radius of a stop (m, uniform on the disc, in
  // free space): no two robots stand on the same spot, as on a mission.
  double stop_jitter = 0.6;
  bool all_objects = false;  // Score tentative objects too (before objects4).
  double robust_scale = gcs::ObjectFusionOptions{}.robust_scale;
  bool check = false;
  bool verbose = false;
  perception::ObjectDetectionOptions detection;
  perception::ObjectClassifyOptions classify;
  std::string model;  // A trained model (YAML) instead of training one here.
  // Near the measured figures (docs/benchmarks.md, objects4: confirmed objects,
  // stops jittered): 1.000, 0.906, 1.000, 0.106 m. Precision at the issue's
  // target; recall one object below the measured.
  double min_precision = 0.95;
  double min_recall = 0.85;
  double min_class = 0.9;
  double max_position_error = 0.12;
};

bool ParseFlags(int argc, char** argv, Flags* f) {
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--check") {
      f->check = true;
      continue;
    }
    if (a == "--verbose") {
      f->verbose = true;
      continue;
    }
    if (a == "--wall-piece-margin" && k + 1 < argc) {  // 0: step 6 off.
      f->detection.wall_piece_margin = std::strtod(argv[++k], nullptr);
      continue;
    }
    // objects7's rules off, one at a time (docs/objects.md), to measure each.
    if (a == "--no-walls-occlude") {
      f->detection.walls_occlude = false;
      continue;
    }
    if (a == "--no-size-test") {
      f->classify.size_test = false;
      continue;
    }
    if (a == "--no-cut-completion") {
      f->classify.complete_towards_cut = false;
      continue;
    }
    if (a == "--no-side-ties") {
      f->classify.resolve_side_ties = false;
      continue;
    }
    if (a == "--all-objects") {
      f->all_objects = true;
      continue;
    }
    if (a == "--robust-scale" && k + 1 < argc) {  // 0: the weighted mean.
      f->robust_scale = std::strtod(argv[++k], nullptr);
      continue;
    }
    if (a == "--stop-jitter" && k + 1 < argc) {  // 0: every robot on the stop.
      f->stop_jitter = std::strtod(argv[++k], nullptr);
      continue;
    }
    if (a == "--model" && k + 1 < argc) {
      f->model = argv[++k];
      continue;
    }
    const char* v = k + 1 < argc ? argv[k + 1] : nullptr;
    char* end = nullptr;
    const double x = v ? std::strtod(v, &end) : 0.0;
    if (v == nullptr || *end != '\0' || !(x > 0.0)) {
      std::fprintf(stderr,
                   "usage: objects_fusion_bench [--seed S] [--building-seed S] [--rooms N] "
                   "[--visit-share F] [--stop-jitter M] [--robust-scale M] [--all-objects] "
                   "[--model MODEL.yml] [--no-walls-occlude] [--no-size-test] "
                   "[--no-cut-completion] [--no-side-ties] [--verbose] "
                   "[--check]\n(flag '%s' wants "
                   "a positive number)\n",
                   a.c_str());
      return false;
    }
    ++k;
    if (a == "--seed") {
      f->seed = static_cast<uint64_t>(x);
    } else if (a == "--building-seed") {
      f->building_seed = static_cast<uint64_t>(x);
    } else if (a == "--rooms") {
      f->rooms = static_cast<int>(x);
    } else if (a == "--visit-share" && x <= 1.0) {
      f->visit_share = x;
    } else {
      std::fprintf(stderr, "objects_fusion_bench: unknown or bad flag '%s'\n", a.c_str());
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

// A place within `radius` of `centre` (uniform on the disc) at least 0.35 m
// from every wall and object (a horizontal ray cast at 0.3 m in 16
// directions); `centre` itself after 50 tries.
Eigen::Vector2d JitteredStop(const sim::World3D& world, const Eigen::Vector2d& centre,
                             double radius, std::mt19937_64* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int attempt = 0; radius > 0.0 && attempt < 50; ++attempt) {
    const double rho = radius * std::sqrt(unit(*rng));
    const double phi = 2.0 * std::numbers::pi * unit(*rng);
    const Eigen::Vector2d p = centre + rho * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    bool free = true;
    for (int k = 0; k < 16 && free; ++k) {
      const double a = k * std::numbers::pi / 8.0;
      const sim::SurfaceHit hit = world.CastExact(
          Eigen::Vector3d(p.x(), p.y(), 0.3), Eigen::Vector3d(std::cos(a), std::sin(a), 0.0), 0.35);
      free = hit.kind == sim::SurfaceKind::kNone || hit.t > 0.35;
    }
    if (free) return p;
  }
  return centre;
}

Result<perception::ObjectClassifier> LoadOrTrain(const Flags& f) {
  if (!f.model.empty()) {
    std::ifstream in(f.model);
    if (!in) return NotFoundError("--model " + f.model + ": cannot read the file");
    std::stringstream text;
    text << in.rdbuf();
    return perception::ObjectClassifier::Deserialize(text.str());
  }
  perception::ObjectTrainingOptions to;
  to.seed = f.seed;
  to.instances_per_class = f.instances;
  to.views_per_instance = f.views;
  std::array<std::vector<perception::LabelledFeatures>, 2> sets;
  for (int s = 0; s < 2; ++s) {
    auto r = perception::GenerateObjectSamples(to, s);
    if (!r.ok()) return r.status();
    sets[static_cast<size_t>(s)] = perception::Labelled(*r);
  }
  return perception::ObjectClassifier::Train(sets[0], sets[1], {});
}

int Run(const Flags& f) {
  // The classifier, trained as the build trains the robots' model (or
  // --model: one it trained).
  auto model = LoadOrTrain(f);
  if (!model.ok()) {
    std::fprintf(stderr, "objects_fusion_bench: %s\n", model.status().ToString().c_str());
    return 1;
  }

  sim::BuildingOptions bo;
  bo.seed = f.building_seed;
  bo.rooms = f.rooms;
  bo.length = 4.8 * ((f.rooms + 1) / 2) + 2.0;
  auto scene = sim::GenerateScene3D(bo, sim::GeneratedWorld3DOptions{});
  if (!scene.ok()) {
    std::fprintf(stderr, "objects_fusion_bench: %s\n", scene.status().ToString().c_str());
    return 1;
  }
  const sim::World3D& world3d = *scene->world3d;
  const std::vector<sim::WorldObject>& objects = world3d.objects();
  std::set<int> classes;
  for (const auto& o : objects) classes.insert(ObjectClassIndex(o.class_name));
  std::printf("building seed %llu: %d rooms, %zu objects of %zu classes, %d robots\n",
              static_cast<unsigned long long>(f.building_seed), f.rooms, objects.size(),
              classes.size(), kRobots);

  std::vector<Eigen::Vector2d> stops(scene->building.room_centres.begin(),
                                     scene->building.room_centres.end());
  for (double x = scene->building.corridor.min().x() + 1.0; x < scene->building.corridor.max().x();
       x += 4.0) {
    stops.emplace_back(x, scene->building.corridor.center().y());
  }
  sim::KinectOptions k = perception::ObjectTrainingOptions::DefaultKinect();
  const CameraIntrinsics K = k.Intrinsics();
  const Eigen::Isometry3d nominal = NominalCameraInRobot();
  std::mt19937_64 rng(f.building_seed * 13 + 5);
  // Its own stream: the visits and the noise stay those of --stop-jitter 0.
  std::mt19937_64 jitter_rng(f.building_seed * 17 + 3);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  constexpr int kMinPixels = 30;

  ManualClock clock(TimeFromSeconds(1.77e9));
  gcs::StationObjectsOptions so;
  so.min_refuse_interval = Duration::zero();
  so.fusion.robust_scale = f.robust_scale;
  gcs::StationObjects station(so, &clock);
  std::vector<bool> in_range(objects.size(), false);
  std::array<int64_t, kRobots> bytes{}, frames{}, sent{};
  std::array<uint32_t, kRobots> seq{};
  double t = 0.0;
  double detect_ms = 0.0;
  std::map<gcs::ViewKey, ObjectDetection> kept;  // The views (diagnostics, --verbose).
  std::map<gcs::ViewKey, Pose2> true_pose;       // Each view's true robot pose.
  for (int r = 0; r < kRobots; ++r) {
    // The robot's drift: one bias for its whole visit, as SLAM's error is.
    const Pose2 bias(0.04 * noise(rng), 0.04 * noise(rng), 0.5 * kDeg * noise(rng));
    for (const Eigen::Vector2d& centre : stops) {
      if (unit(rng) > f.visit_share) continue;
      const Eigen::Vector2d stop = JitteredStop(world3d, centre, f.stop_jitter, &jitter_rng);
      for (int h = 0; h < 8; ++h) {
        t += 1.0;  // At most one RGB-D keyframe a second (rgbd_keyframer.h).
        const Pose2 pose(stop, h * std::numbers::pi / 4.0 + 0.2 * r);
        const RgbdFrame frame = sim::RenderRgbd(world3d, pose, nominal, k, &rng);
        const Eigen::Isometry3d cam = LiftPose2(pose) * nominal;
        std::vector<int> pixels(objects.size(), 0);
        for (int v = 0; v < K.height; v += 2) {
          for (int u = 0; u < K.width; u += 2) {
            const sim::SurfaceHit hit =
                world3d.CastExact(cam.translation(), cam.linear() * K.Ray(u, v), 4.3);
            if (hit.kind == sim::SurfaceKind::kObject && hit.t <= 4.3) {
              pixels[static_cast<size_t>(hit.index)] += 4;
            }
          }
        }
        for (size_t i = 0; i < objects.size(); ++i)
          in_range[i] = in_range[i] || pixels[i] >= kMinPixels;
        const auto t0 = std::chrono::steady_clock::now();
        auto result = perception::DetectObjects(frame, nominal, {}, f.detection);
        if (!result.ok()) return 1;
        ++frames[static_cast<size_t>(r)];
        const Pose2 estimate =
            bias * Pose2(pose.x() + 0.03 * noise(rng), pose.y() + 0.03 * noise(rng),
                         pose.theta() + 0.5 * kDeg * noise(rng));
        for (perception::ObjectCandidate& c : result->candidates) {
          model->Classify(nominal, c, f.classify);
          ObjectDetection d = c.detection;
          d.seq = seq[static_cast<size_t>(r)]++;
          d.stamp = TimeFromSeconds(t);
          d.robot_pose = estimate;
          // Through the wire, as the station receives it.
          dds::Sample<cartomatic_msgs_ObjectDetection> s = dds::ToMessage(r, d);
          bytes[static_cast<size_t>(r)] += static_cast<int64_t>(
              dds::TopicTraits<cartomatic_msgs_ObjectDetection>::WireSize(s.get()));
          Result<dds::RobotSample<ObjectDetection>> back = dds::FromMessage(s.get(), {});
          if (!back.ok()) {
            std::fprintf(stderr, "objects_fusion_bench: %s\n", back.status().ToString().c_str());
            return 1;
          }
          if (!station.Add(r, back->data).ok()) return 1;
          kept[{r, d.seq}] = d;
          true_pose[{r, d.seq}] = pose;
          ++sent[static_cast<size_t>(r)];
        }
        detect_ms +=
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count();
      }
    }
  }
  const auto identity = [](int, Time, const Pose2& p) { return p; };
  const auto f0 = std::chrono::steady_clock::now();
  gcs::ObjectsSnapshot snap = station.Snapshot(identity, 0);
  const double incremental_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - f0).count();
  const auto f1 = std::chrono::steady_clock::now();
  snap = station.Snapshot(identity, 1);  // A re-optimisation: everything from scratch.
  const double refuse_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - f1).count();

  // Evaluation: each fused object to the nearest real one within its reach.
  std::vector<int> claimed(objects.size(), 0);
  int true_objects = 0, duplicates = 0, spurious = 0, class_right = 0;
  int tentative = 0, tentative_real = 0;
  std::vector<double> errors;
  // Per view of a found object: its centre's error along the ray from the
  // robot and across it, at the true pose (the detector's) and at the
  // estimate (with the pose error).
  std::vector<double> along, across, along_est;
  const auto nearest = [&](const Eigen::Vector2d& p, double* dist) {
    int best = -1;
    *dist = 1e9;
    for (size_t i = 0; i < objects.size(); ++i) {
      const double d = (objects[i].position - p).norm();
      if (d < objects[i].footprint_radius() + 0.15 && d < *dist) {
        *dist = d;
        best = static_cast<int>(i);
      }
    }
    return best;
  };
  size_t n = 0;
  for (const gcs::StationObject& so_ : snap.objects) {
    const gcs::FusedObject& o = so_.object;
    double best_d = 1e9;
    const int best = nearest(o.position, &best_d);
    if (!f.all_objects && !o.confirmed) {
      ++tentative;
      if (best >= 0) ++tentative_real;
      if (f.verbose) {
        std::printf("  tentative: #%d %s %.2f at (%.2f, %.2f), %d views, baseline %.2f m, %s\n",
                    so_.id,
                    std::string(kObjectClassNames[static_cast<size_t>(o.best_class)]).c_str(),
                    o.confidence, o.position.x(), o.position.y(), o.views, o.baseline,
                    best >= 0 ? objects[static_cast<size_t>(best)].class_name.c_str() : "nothing");
      }
      continue;
    }
    ++n;
    if (best >= 0) {
      const Eigen::Vector2d truth = objects[static_cast<size_t>(best)].position;
      for (const gcs::ViewKey& key : o.members) {
        const ObjectDetection& d = kept[key];
        const Pose2& pose = true_pose[key];
        const Eigen::Vector2d ray = (truth - pose.translation()).normalized();
        const Eigen::Vector2d e = pose * d.footprint_centre - truth;
        along.push_back(e.dot(ray));
        across.push_back(ray.x() * e.y() - ray.y() * e.x());
        along_est.push_back((d.MissionCentre() - truth).dot(ray));
      }
    }
    if (best < 0) {
      ++spurious;
      std::printf("  spurious: #%d %s %.2f at (%.2f, %.2f), %d views\n", so_.id,
                  std::string(kObjectClassNames[static_cast<size_t>(o.best_class)]).c_str(),
                  o.confidence, o.position.x(), o.position.y(), o.views);
      if (f.verbose) {
        std::printf("    height %.2f, footprint %.2f x %.2f, %zu robots\n", o.height,
                    2 * o.half.x(), 2 * o.half.y(), o.robots.size());
        for (size_t i = 0; i < objects.size(); ++i) {
          const double d = (objects[i].position - o.position).norm();
          if (d < 1.5) {
            std::printf("    near %s (%.2f x %.2f x %.2f) at (%.2f, %.2f), %.2f m\n",
                        objects[i].class_name.c_str(), objects[i].size.x(), objects[i].size.y(),
                        objects[i].size.z(), objects[i].position.x(), objects[i].position.y(), d);
          }
        }
        for (const gcs::ViewKey& key : o.members) {
          const ObjectDetection& d = kept[key];
          std::printf(
              "    robot %d seq %u at (%.2f, %.2f): range %.2f, height %.2f, %.2f x %.2f, %d "
              "points, %s, objectness %.2f\n",
              key.first, key.second, d.robot_pose.x(), d.robot_pose.y(), d.footprint_centre.norm(),
              d.height, 2 * d.footprint_half.x(), 2 * d.footprint_half.y(), d.num_points,
              d.truncated ? "truncated" : "whole", d.objectness);
          // What the camera sees there (the view's own pose: within a few cm).
          const Eigen::Vector3d from = (LiftPose2(d.robot_pose) * nominal).translation();
          const Eigen::Vector3d to(o.position.x(), o.position.y(), 0.5 * d.height);
          const sim::SurfaceHit hit =
              world3d.CastExact(from, (to - from).normalized(), (to - from).norm() + 0.5);
          std::printf("      ray to it: %s %d at %.2f of %.2f m, z %.2f\n",
                      hit.kind == sim::SurfaceKind::kWall     ? "wall"
                      : hit.kind == sim::SurfaceKind::kFloor  ? "floor"
                      : hit.kind == sim::SurfaceKind::kObject ? "object"
                                                              : "nothing",
                      hit.index, hit.t, (to - from).norm(), hit.point.z());
          if (hit.kind == sim::SurfaceKind::kWall) {
            const sim::WallFace& face = world3d.faces()[static_cast<size_t>(hit.index)];
            std::printf("      face (%.2f, %.2f)-(%.2f, %.2f) normal (%.1f, %.1f) material %d\n",
                        face.a.x(), face.a.y(), face.b.x(), face.b.y(), face.normal.x(),
                        face.normal.y(), face.material);
          }
        }
      }
      continue;
    }
    if (claimed[static_cast<size_t>(best)]++ > 0) {
      ++duplicates;
      std::printf("  counted twice: #%d at (%.2f, %.2f), %d views\n", so_.id, o.position.x(),
                  o.position.y(), o.views);
      continue;
    }
    ++true_objects;
    errors.push_back(best_d);
    if (o.best_class == ObjectClassIndex(objects[static_cast<size_t>(best)].class_name)) {
      ++class_right;
    }
  }
  int reachable = 0, found = 0;
  for (size_t i = 0; i < objects.size(); ++i) {
    if (!in_range[i]) continue;
    ++reachable;
    if (claimed[i] > 0) {
      ++found;
    } else if (f.verbose) {
      std::printf("  missed: %s (%.2f x %.2f x %.2f) at (%.2f, %.2f)\n",
                  objects[i].class_name.c_str(), objects[i].size.x(), objects[i].size.y(),
                  objects[i].size.z(), objects[i].position.x(), objects[i].position.y());
      for (const auto& [key, d] : kept) {
        const Eigen::Vector2d c = d.MissionCentre();
        if ((c - objects[i].position).norm() > objects[i].footprint_radius() + 0.3) continue;
        std::printf(
            "    view robot %d seq %u: %s p %.2f objectness %.2f at (%.2f, %.2f), %d points%s\n",
            key.first, key.second,
            std::string(kObjectClassNames[static_cast<size_t>(d.best_class())]).c_str(),
            d.class_probabilities[static_cast<size_t>(d.best_class())], d.objectness, c.x(), c.y(),
            d.num_points, d.truncated ? ", truncated" : "");
      }
    }
  }
  const auto rms = [](const std::vector<double>& v) {
    double s2 = 0.0;
    for (const double x : v) s2 += x * x;
    return v.empty() ? 0.0 : std::sqrt(s2 / static_cast<double>(v.size()));
  };
  std::printf(
      "views of found objects (%zu): centre error along the ray mean %+.3f m (rms %.3f), across "
      "rms %.3f m at the true pose; along the ray at the estimate mean %+.3f m\n",
      along.size(), Mean(along), rms(along), rms(across), Mean(along_est));
  std::printf("%s: %zu listed, %d tentative (%d of them on a real object)\n",
              f.all_objects ? "all objects scored" : "confirmed objects scored",
              snap.objects.size(), tentative, tentative_real);
  const double precision = n > 0 ? static_cast<double>(true_objects) / static_cast<double>(n) : 0;
  const double recall = reachable > 0 ? static_cast<double>(found) / reachable : 0;
  const double class_share = true_objects > 0 ? static_cast<double>(class_right) / true_objects : 0;
  int64_t all_frames = 0, all_sent = 0, all_bytes = 0;
  for (int r = 0; r < kRobots; ++r) {
    all_frames += frames[static_cast<size_t>(r)];
    all_sent += sent[static_cast<size_t>(r)];
    all_bytes += bytes[static_cast<size_t>(r)];
  }
  std::printf(
      "fused: %zu objects from %lld detections in %lld frames: precision %.3f (%d real, %d "
      "twice, %d spurious), recall %.3f (%d/%d in range), class correct %.3f, position error "
      "mean %.3f m, max %.3f m\n",
      n, static_cast<long long>(all_sent), static_cast<long long>(all_frames), precision,
      true_objects, duplicates, spurious, recall, found, reachable, class_share, Mean(errors),
      errors.empty() ? 0.0 : *std::max_element(errors.begin(), errors.end()));
  std::printf(
      "detections' bandwidth: %.0f bytes a frame per robot (%.2f detections, crops included) = "
      "%.0f B/s per robot at one keyframe a second\n",
      static_cast<double>(all_bytes) / all_frames, static_cast<double>(all_sent) / all_frames,
      static_cast<double>(all_bytes) / all_frames);
  std::printf(
      "fusion: %lld detections incremental in %.1f ms (%.0f /s), from scratch in %.1f ms (%.0f "
      "/s); detection + classification %.1f ms a frame\n",
      static_cast<long long>(all_sent), incremental_s * 1e3, all_sent / incremental_s,
      refuse_s * 1e3, all_sent / refuse_s, detect_ms / all_frames);

  if (!f.check) return 0;
  bool ok = true;
  const auto expect = [&](bool c, const char* what, double value, double limit) {
    if (!c) {
      std::printf("CHECK FAILED: %s %.3f (limit %.3f)\n", what, value, limit);
      ok = false;
    }
  };
  expect(objects.size() >= 30 && classes.size() >= 6, "objects in the building",
         static_cast<double>(objects.size()), 30);
  expect(precision >= f.min_precision, "precision", precision, f.min_precision);
  expect(recall >= f.min_recall, "recall", recall, f.min_recall);
  expect(class_share >= f.min_class, "class correct", class_share, f.min_class);
  expect(Mean(errors) <= f.max_position_error, "position error", Mean(errors),
         f.max_position_error);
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
