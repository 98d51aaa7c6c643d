#include "robot/sim/rgbd_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace cartomatic::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kAmbient = 0.45;      // Shading: ambient share.
constexpr double kAttenuation = 0.02;  // 1 / (1 + k d²), d the ray length (m).
const Rgb kSky{235, 235, 240};         // Above the walls (no ceiling modelled).

// What the 2D cast of one vertical ray plane meets: the wall face's
// horizontal distance, its material and normal.
struct WallHit {
  double s = kInf;  // Horizontal distance (m); inf = no wall within range.
  int material = 0;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

WallHit CastWall(const World3D& world, const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                 double max_range) {
  WallHit out;
  const RayCaster& caster = world.opaque_walls();
  const RayHit hit = caster.Cast(origin, std::atan2(dir.y(), dir.x()), max_range);
  if (!hit.hit) return out;
  out.s = hit.range;
  // The side the ray entered the wall cell through: the cell edge nearest to
  // the entry point.
  const MapLimits& lim = world.limits();
  const Eigen::Vector2d g =
      lim.WorldToGrid(origin + hit.range * dir) - hit.cell.cast<double>().matrix();
  const double d[4] = {std::abs(g.x()), std::abs(1.0 - g.x()), std::abs(g.y()),
                       std::abs(1.0 - g.y())};
  const int side = static_cast<int>(std::min_element(d, d + 4) - d);
  static constexpr int kStep[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
  const CellIndex free_side = hit.cell + CellIndex(kStep[side][0], kStep[side][1]);
  out.material = world.FaceMaterial(hit.cell, free_side);
  out.normal = Eigen::Vector3d(kStep[side][0], kStep[side][1], 0.0);
  return out;
}

uint8_t ToByte(double v) { return static_cast<uint8_t>(std::clamp(std::lround(v), 0L, 255L)); }

Rgb Scale(const Rgb& c, double f) { return {ToByte(c.r * f), ToByte(c.g * f), ToByte(c.b * f)}; }

}  // namespace

Status KinectOptions::Validate() const {
  const auto bad = [](const std::string& what) {
    return InvalidArgumentError("kinect options: " + what);
  };
  if (width < 8 || width > 4096 || height < 8 || height > 4096) {
    return bad("size " + std::to_string(width) + " x " + std::to_string(height) +
               " must be 8..4096 per side");
  }
  if (!(horizontal_fov > 0.0 && horizontal_fov < std::numbers::pi && vertical_fov > 0.0 &&
        vertical_fov < std::numbers::pi)) {
    return bad("field of view must be in (0, 180)°");
  }
  if (!(depth_min > 0.0 && depth_max > depth_min && depth_max <= 60.0)) {
    return bad("depth range must satisfy 0 < depth_min < depth_max <= 60 m");
  }
  if (!(focal_length_px > 0.0 && baseline > 0.0 && disparity_step > 0.0 &&
        sigma_z_coefficient >= 0.0 && colour_sigma >= 0.0)) {
    return bad("noise model needs focal_length_px, baseline, disparity_step > 0 and sigmas >= 0");
  }
  if (period <= Duration::zero()) return bad("period must be positive");
  return Status::Ok();
}

bool IsLevelCamera(const Eigen::Isometry3d& camera_in_robot) {
  // The optical frame's y axis (image down) must be the world's -z.
  return camera_in_robot.linear()(2, 1) < -1.0 + 1e-9;
}

Rgb SurfaceAlbedo(const Material& m, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  // Texture coordinates: along a vertical surface and up, or x, y on the floor.
  const bool vertical = std::abs(n.z()) < 0.5;
  const double s = vertical ? -n.y() * p.x() + n.x() * p.y() : p.x();
  const double t = vertical ? p.z() : p.y();
  switch (m.texture) {
    case Texture::kPlain:
      return m.colour;
    case Texture::kStripes:
      return Scale(m.colour, (static_cast<int64_t>(std::floor(s / 0.1)) & 1) ? 0.85 : 1.0);
    case Texture::kTiles: {
      const int64_t k = static_cast<int64_t>(std::floor(s / 0.5) + std::floor(t / 0.5));
      return Scale(m.colour, (k & 1) ? 0.8 : 1.0);
    }
    case Texture::kBricks: {
      const double row = std::floor(t / 0.08);
      const double offset = std::fmod(row, 2.0) == 0.0 ? 0.0 : 0.125;
      const double fs = s + offset - 0.25 * std::floor((s + offset) / 0.25);
      if (t - 0.08 * row < 0.01 || fs < 0.01) return Rgb{190, 190, 185};
      return m.colour;
    }
  }
  return m.colour;
}

RgbdFrame RenderRgbd(const World3D& world, const Pose2& robot_pose,
                     const Eigen::Isometry3d& camera_in_robot, const KinectOptions& options,
                     std::mt19937_64* rng, Time stamp) {
  CARTO_CHECK(options.Validate().ok());
  const CameraIntrinsics k = options.Intrinsics();
  RgbdFrame frame;
  frame.stamp = stamp;
  frame.intrinsics = k;
  frame.depth_min = options.depth_min;
  frame.depth_max = options.depth_max;
  frame.depth_mm.assign(k.PixelCount(), 0);
  frame.rgb.assign(3 * k.PixelCount(), 0);

  const Eigen::Isometry3d cam = LiftPose2(robot_pose) * camera_in_robot;
  const Eigen::Matrix3d rot = cam.linear();
  const Eigen::Vector3d c = cam.translation();
  const Eigen::Vector2d c2 = c.head<2>();
  const bool level = IsLevelCamera(cam);
  const bool noisy = rng != nullptr && options.noise;
  const double height = world.wall_height();
  const Material& floor = world.floor_material();
  const Eigen::Vector3d light = Eigen::Vector3d(0.4, 0.25, 1.0).normalized();

  // Surfaces beyond depth_max are still coloured (the colour camera sees
  // them) up to a few metres more; the 2D casts stop there.
  const double colour_reach = options.depth_max + 4.0;
  // Longest horizontal reach of a ray with unit optical depth.
  const double corner = k.Ray(0, 0).norm();
  const double reach = colour_reach * corner + world.limits().resolution();
  std::vector<const WorldObject*> near;
  for (const WorldObject& o : world.objects()) {
    if ((o.position - c2).norm() - o.footprint_radius() < reach) near.push_back(&o);
  }

  // Disparity noise: σ_d = k f b gives σ_z = k z² to first order.
  const double fb = options.focal_length_px * options.baseline;
  std::normal_distribution<double> disparity_noise(0.0, options.sigma_z_coefficient * fb);
  std::normal_distribution<double> colour_noise(0.0, options.colour_sigma);

  std::vector<const WorldObject*> column_objects;
  for (int u = 0; u < k.width; ++u) {
    WallHit column_wall;
    if (level) {
      const Eigen::Vector3d w0 = rot * k.Ray(u, k.cy);
      const double len = w0.head<2>().norm();
      const Eigen::Vector2d dir = w0.head<2>() / len;
      column_wall = CastWall(world, c2, dir, colour_reach * len);
      // Objects whose footprint circle the column's plane crosses in front.
      column_objects.clear();
      for (const WorldObject* o : near) {
        const Eigen::Vector2d m = o->position - c2;
        const double along = m.dot(dir);
        const double across = std::abs(m.x() * dir.y() - m.y() * dir.x());
        if (across <= o->footprint_radius() && along >= -o->footprint_radius() &&
            along - o->footprint_radius() <= column_wall.s) {
          column_objects.push_back(o);
        }
      }
    }
    for (int v = 0; v < k.height; ++v) {
      const Eigen::Vector3d w = rot * k.Ray(u, v);
      const double hlen = w.head<2>().norm();
      WallHit wall = column_wall;
      if (!level && hlen > 1e-12) {
        wall = CastWall(world, c2, w.head<2>() / hlen, colour_reach * hlen);
      }
      // Optical depth of each candidate; the ray has unit optical depth.
      double t = kInf;
      enum { kNothing, kWallSurface, kFloorSurface, kObjectSurface } what = kNothing;
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      const WorldObject* object = nullptr;
      if (wall.s < kInf && hlen > 1e-12) {
        const double tw = wall.s / hlen;
        const double z = c.z() + tw * w.z();
        if (z >= 0.0 && z <= height) {
          t = tw;
          what = kWallSurface;
          normal = wall.normal;
        }
      }
      if (w.z() < 0.0) {
        const double tf = -c.z() / w.z();
        if (tf < t) {
          t = tf;
          what = kFloorSurface;
          normal = Eigen::Vector3d::UnitZ();
        }
      }
      for (const WorldObject* o : level ? column_objects : near) {
        const auto hit = IntersectObject(*o, c, w);
        if (hit && hit->t < t) {
          t = hit->t;
          what = kObjectSurface;
          normal = hit->normal;
          object = o;
        }
      }
      const size_t index = static_cast<size_t>(v) * k.width + u;
      Rgb colour = kSky;
      if (what != kNothing) {
        const Eigen::Vector3d p = c + t * w;
        Rgb albedo;
        if (what == kWallSurface) {
          albedo = SurfaceAlbedo(world.materials()[wall.material], p, normal);
        } else if (what == kFloorSurface) {
          albedo = SurfaceAlbedo(floor, p, normal);
        } else {
          albedo = object->colour;
        }
        const double lambert = std::max(0.0, normal.dot(light));
        const double distance = t * w.norm();
        colour = Scale(albedo, (kAmbient + (1.0 - kAmbient) * lambert) /
                                   (1.0 + kAttenuation * distance * distance));
        double z = t;
        if (noisy) {
          const double d = fb / z + disparity_noise(*rng);
          const double q = std::round(d / options.disparity_step) * options.disparity_step;
          z = q > 0.0 ? fb / q : kInf;
        }
        if (z >= options.depth_min && z <= options.depth_max) {
          frame.depth_mm[index] = static_cast<uint16_t>(std::lround(z * 1000.0));
        }
      }
      if (noisy) {
        colour = Rgb{ToByte(colour.r + colour_noise(*rng)), ToByte(colour.g + colour_noise(*rng)),
                     ToByte(colour.b + colour_noise(*rng))};
      }
      frame.rgb[3 * index] = colour.r;
      frame.rgb[3 * index + 1] = colour.g;
      frame.rgb[3 * index + 2] = colour.b;
    }
  }
  return frame;
}

}  // namespace cartomatic::sim
