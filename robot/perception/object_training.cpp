#include "robot/perception/object_training.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "robot/sim/calibration_sequence.h"
#include "robot/sim/world3d_catalogue.h"

namespace cartomatic::perception {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kCell = 0.05;

double Uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

uint8_t Byte(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

// Horizontal distance from p to the object's footprint (0 inside).
double FootprintDistance(const sim::WorldObject& o, const Eigen::Vector2d& p) {
  const Eigen::Vector2d d = p - o.position;
  if (o.shape != sim::ShapeKind::kBox) return std::max(0.0, d.norm() - 0.5 * o.size.x());
  const double c = std::cos(o.yaw), s = std::sin(o.yaw);
  const Eigen::Vector2d local(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const Eigen::Vector2d out =
      (local.cwiseAbs() - 0.5 * o.size.head<2>()).cwiseMax(Eigen::Vector2d::Zero());
  return out.norm();
}

bool Overlaps(const sim::WorldObject& o, const std::vector<sim::WorldObject>& placed, double gap) {
  return std::any_of(placed.begin(), placed.end(), [&](const sim::WorldObject& p) {
    return (p.position - o.position).norm() < p.footprint_radius() + o.footprint_radius() + gap;
  });
}

Grid2D<uint8_t> Room(double w, double h) {
  const int cw = static_cast<int>(std::lround(w / kCell)) + 2;
  const int ch = static_cast<int>(std::lround(h / kCell)) + 2;
  Grid2D<uint8_t> g(MapLimits(kCell, Eigen::Vector2d::Zero(), cw, ch), 0);
  for (int i = 0; i < cw; ++i) g.at(i, 0) = g.at(i, ch - 1) = 100;
  for (int j = 0; j < ch; ++j) g.at(0, j) = g.at(cw - 1, j) = 100;
  return g;
}

// Places o against a random wall of the room [lo, hi] (gap 5 cm) or in the
// open; false when it does not fit.
bool Place(sim::WorldObject& o, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
           bool against_wall, std::mt19937_64& rng) {
  const bool box = o.shape == sim::ShapeKind::kBox;
  const double half_depth = box ? 0.5 * o.size.y() : 0.5 * o.size.x();
  const double half_width = 0.5 * o.size.x();
  if (against_wall) {
    const int side = std::uniform_int_distribution<int>(0, 3)(rng);
    const bool along_x = side < 2;
    if (box) o.yaw = along_x ? 0.0 : 0.5 * std::numbers::pi;
    const double a0 = (along_x ? lo.x() : lo.y()) + half_width + 0.1;
    const double a1 = (along_x ? hi.x() : hi.y()) - half_width - 0.1;
    if (a1 <= a0) return false;
    const double at = Uniform(rng, a0, a1);
    const double inset = half_depth + 0.05;
    switch (side) {
      case 0:
        o.position = {at, lo.y() + inset};
        break;
      case 1:
        o.position = {at, hi.y() - inset};
        break;
      case 2:
        o.position = {lo.x() + inset, at};
        break;
      default:
        o.position = {hi.x() - inset, at};
        break;
    }
    return true;
  }
  const double r = o.footprint_radius() + 0.3;
  if (hi.x() - lo.x() <= 2 * r || hi.y() - lo.y() <= 2 * r) return false;
  o.position = {Uniform(rng, lo.x() + r, hi.x() - r), Uniform(rng, lo.y() + r, hi.y() - r)};
  if (box) o.yaw = Uniform(rng, 0.0, std::numbers::pi);
  return true;
}

// Renders one view (a residual mis-mount the detector is not told), detects
// and labels its candidates against the ground truth.
Status AddView(const sim::World3D& world3d, const std::vector<sim::WorldObject>& objects,
               const Pose2& pose, int instance, const ObjectTrainingOptions& o,
               std::mt19937_64& rng, std::vector<ObjectSample>& samples) {
  const double e = o.mount_error_deg * kDeg, cm = 0.01 * o.mount_offset_cm;
  const Eigen::Isometry3d nominal = NominalCameraInRobot();
  const Eigen::Isometry3d truth =
      CameraInRobot(nominal.translation().x() + Uniform(rng, -cm, cm), Uniform(rng, -cm, cm),
                    nominal.translation().z() + Uniform(rng, -cm, cm), Uniform(rng, -e, e),
                    Uniform(rng, -e, e), Uniform(rng, -e, e));
  const RgbdFrame frame = sim::RenderRgbd(world3d, pose, truth, o.kinect, &rng);
  Result<ObjectDetectionResult> r = DetectObjects(frame, nominal, {}, o.detection);
  if (!r.ok()) return r.status().WithContext("object training");
  for (ObjectCandidate& c : r->candidates) {
    const int which = LabelCandidate(c, pose, objects);
    if (which == -2) continue;
    ObjectSample s;
    s.labelled.features = ComputeObjectFeatures(c, nominal);
    s.labelled.truncated = c.detection.truncated;
    if (which >= 0) {
      const sim::WorldObject& obj = objects[static_cast<size_t>(which)];
      s.labelled.label = ObjectClassIndex(obj.class_name);
      s.labelled.true_size = TrueSize(obj);
      s.true_centre = pose.inverse() * obj.position;
      s.instance = which == 0 ? instance : -1;
    }
    s.detection = c.detection;
    samples.push_back(std::move(s));
  }
  return Status::Ok();
}

// Views from random free places (rooms and corridor) of a generated building
// of the stream: its doors, glass, brick corridor and furniture give the wall
// pieces and clutter of a real mission as "not an object", and more objects.
Status AddBuildingViews(uint64_t building_seed, const ObjectTrainingOptions& o,
                        std::mt19937_64& rng, std::vector<ObjectSample>& samples) {
  sim::BuildingOptions b;
  b.seed = building_seed;
  b.rooms = 6;
  b.length = 4.8 * 3 + 2.0;
  sim::GeneratedWorld3DOptions w;
  w.glass_fraction = 0.25;
  Result<sim::GeneratedScene> scene = sim::GenerateScene3D(b, w);
  if (!scene.ok()) return scene.status().WithContext("object training");
  const std::vector<sim::WorldObject>& objects = scene->world3d->objects();
  std::vector<Eigen::AlignedBox2d> areas = scene->building.rooms;
  areas.push_back(scene->building.corridor);
  for (int v = 0, tries = 0; v < o.building_views && tries < 50 * o.building_views; ++tries) {
    const Eigen::AlignedBox2d& a =
        areas[std::uniform_int_distribution<size_t>(0, areas.size() - 1)(rng)];
    const Eigen::Vector2d at(Uniform(rng, a.min().x(), a.max().x()),
                             Uniform(rng, a.min().y(), a.max().y()));
    if (scene->world->Clearance(at) < 0.35) continue;
    bool clear = true;
    for (const sim::WorldObject& obj : objects) {
      if (FootprintDistance(obj, at) < 0.35) clear = false;
    }
    if (!clear) continue;
    ++v;
    const Pose2 pose(at, Uniform(rng, -std::numbers::pi, std::numbers::pi));
    CARTO_RETURN_IF_ERROR(AddView(*scene->world3d, objects, pose, -1, o, rng, samples));
  }
  return Status::Ok();
}
}  // namespace

sim::WorldObject RandomInstance(int k, const ObjectTrainingOptions& o, std::mt19937_64& rng) {
  const sim::ObjectClass* c = sim::FindObjectClass(kObjectClassNames[static_cast<size_t>(k)]);
  CARTO_CHECK(c != nullptr);
  sim::WorldObject obj = sim::MakeObject(*c, Eigen::Vector2d::Zero(), 0.0);
  const double s = Uniform(rng, o.scale_min, o.scale_max);
  for (int a = 0; a < 3; ++a)
    obj.size(a) *= s * Uniform(rng, 1.0 - o.axis_jitter, 1.0 + o.axis_jitter);
  if (obj.shape == sim::ShapeKind::kSphere) obj.size.y() = obj.size.z() = obj.size.x();
  if (obj.shape == sim::ShapeKind::kCylinder) obj.size.y() = obj.size.x();
  if (Uniform(rng, 0.0, 1.0) < o.random_colour_share) {
    obj.colour = {Byte(Uniform(rng, 30, 240)), Byte(Uniform(rng, 30, 240)),
                  Byte(Uniform(rng, 30, 240))};
  } else {
    const double j = o.colour_jitter;
    const double common = Uniform(rng, 1.0 - j, 1.0 + j);
    obj.colour = {Byte(obj.colour.r * common * Uniform(rng, 1.0 - 0.5 * j, 1.0 + 0.5 * j)),
                  Byte(obj.colour.g * common * Uniform(rng, 1.0 - 0.5 * j, 1.0 + 0.5 * j)),
                  Byte(obj.colour.b * common * Uniform(rng, 1.0 - 0.5 * j, 1.0 + 0.5 * j))};
  }
  return obj;
}

Eigen::Vector3d TrueSize(const sim::WorldObject& o) {
  if (o.shape == sim::ShapeKind::kBox) {
    return {std::max(o.size.x(), o.size.y()), std::min(o.size.x(), o.size.y()), o.size.z()};
  }
  return {o.size.x(), o.size.x(), o.height()};
}

int LabelCandidate(const ObjectCandidate& c, const Pose2& pose,
                   const std::vector<sim::WorldObject>& objects) {
  if (c.points.empty()) return -1;
  std::vector<int> hits(objects.size(), 0);
  for (const Eigen::Vector3f& p : c.points) {
    const Eigen::Vector2d w = pose * Eigen::Vector2d(p.x(), p.y());
    for (size_t i = 0; i < objects.size(); ++i) {
      if (p.z() < objects[i].height() + 0.08 && FootprintDistance(objects[i], w) < 0.08) {
        ++hits[i];
        break;
      }
    }
  }
  const auto best = std::max_element(hits.begin(), hits.end());
  if (best == hits.end()) return -1;
  const double share = static_cast<double>(*best) / static_cast<double>(c.points.size());
  if (share < 0.2) return -1;
  if (share < 0.6) return -2;
  return static_cast<int>(best - hits.begin());
}

Result<std::vector<ObjectSample>> GenerateObjectSamples(const ObjectTrainingOptions& o,
                                                        int stream) {
  if (o.instances_per_class < 1 || o.views_per_instance < 1) {
    return InvalidArgumentError(
        "object training: instances_per_class and views_per_instance must be >= 1");
  }
  if (!(o.min_range > 0.0) || o.max_range <= o.min_range) {
    return InvalidArgumentError("object training: need 0 < min_range < max_range");
  }
  if (Status s = o.kinect.Validate(); !s.ok()) return s.WithContext("object training");
  if (Status s = ValidateObjectDetectionOptions(o.detection); !s.ok()) return s;
  std::mt19937_64 rng(o.seed * 0x9e3779b97f4a7c15ULL +
                      static_cast<uint64_t>(stream) * 0x632be59bd9b4e019ULL + 1);
  std::vector<ObjectSample> samples;
  int instance = 0;
  for (int n = 0; n < o.instances_per_class; ++n) {
    for (int k = 0; k < kNumObjectClasses; ++k, ++instance) {
      const double w = Uniform(rng, 4.5, 8.0), h = Uniform(rng, 4.0, 6.5);
      const sim::World world(Room(w, h));
      const Eigen::Vector2d lo(kCell, kCell), hi(kCell + w, kCell + h);
      sim::World3DDescription d = sim::DefaultDescription(world);
      d.materials[0].colour = {Byte(Uniform(rng, 120, 245)), Byte(Uniform(rng, 120, 245)),
                               Byte(Uniform(rng, 120, 245))};
      d.materials[0].texture =
          Uniform(rng, 0, 1) < 0.3 ? sim::Texture::kStripes : sim::Texture::kPlain;
      sim::WorldObject target = RandomInstance(k, o, rng);
      if (!Place(target, lo, hi, Uniform(rng, 0, 1) < 0.6, rng)) continue;
      d.objects.push_back(target);
      const int distractors = std::uniform_int_distribution<int>(0, o.max_distractors)(rng);
      for (int q = 0, tries = 0; q < distractors && tries < 20; ++tries) {
        sim::WorldObject other = RandomInstance(
            std::uniform_int_distribution<int>(0, kNumObjectClasses - 1)(rng), o, rng);
        if (!Place(other, lo, hi, Uniform(rng, 0, 1) < 0.6, rng) ||
            Overlaps(other, d.objects, 0.1)) {
          continue;
        }
        d.objects.push_back(other);
        ++q;
      }
      const std::vector<sim::WorldObject> objects = d.objects;
      Result<sim::World3D> world3d = sim::World3D::Create(world, std::move(d));
      if (!world3d.ok()) return world3d.status().WithContext("object training");
      for (int v = 0, tries = 0; v < o.views_per_instance && tries < 40 * o.views_per_instance;
           ++tries) {
        const double range = Uniform(rng, o.min_range, o.max_range);
        const double bearing = Uniform(rng, -std::numbers::pi, std::numbers::pi);
        const Eigen::Vector2d at =
            target.position + range * Eigen::Vector2d(std::cos(bearing), std::sin(bearing));
        if (at.x() < lo.x() + 0.35 || at.y() < lo.y() + 0.35 || at.x() > hi.x() - 0.35 ||
            at.y() > hi.y() - 0.35) {
          continue;
        }
        bool clear = true;
        for (const sim::WorldObject& obj : objects) {
          if (FootprintDistance(obj, at) < 0.35) clear = false;
        }
        if (!clear) continue;
        ++v;
        const double heading = bearing + std::numbers::pi + Uniform(rng, -22.0, 22.0) * kDeg;
        if (Status st = AddView(*world3d, objects, Pose2(at, heading), instance, o, rng, samples);
            !st.ok()) {
          return st;
        }
      }
    }
  }
  for (int b = 0; b < o.buildings; ++b) {
    // Building seeds of their own range, per seed and stream.
    const uint64_t building_seed = 0x6f626aULL * 1000003ULL + o.seed * 1009ULL +
                                   static_cast<uint64_t>(stream) * 101ULL +
                                   static_cast<uint64_t>(b);
    CARTO_RETURN_IF_ERROR(AddBuildingViews(building_seed, o, rng, samples));
  }
  return samples;
}

std::vector<LabelledFeatures> Labelled(const std::vector<ObjectSample>& samples) {
  std::vector<LabelledFeatures> out;
  out.reserve(samples.size());
  for (const ObjectSample& s : samples) out.push_back(s.labelled);
  return out;
}

}  // namespace cartomatic::perception
