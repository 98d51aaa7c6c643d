#include "robot/sim/rgbd_camera.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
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
  int side = -1;  // Which edge of `cell` the ray entered by: -x, +x, -y, +y.
  CellIndex cell = CellIndex(0, 0);
  Eigen::Vector2d point = Eigen::Vector2d::Zero();
};

constexpr int kStep[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};

WallHit FaceHit(const World3D& world, const CellIndex& cell, int side, double s,
                const Eigen::Vector2d& point) {
  WallHit out;
  out.s = s;
  out.side = side;
  out.cell = cell;
  out.point = point;
  const CellIndex free_side = cell + CellIndex(kStep[side][0], kStep[side][1]);
  out.material = world.FaceMaterial(cell, free_side);
  out.normal = Eigen::Vector3d(kStep[side][0], kStep[side][1], 0.0);
  return out;
}

WallHit CastWall(const World3D& world, const Eigen::Vector2d& origin, const Eigen::Vector2d& dir,
                 double max_range) {
  const RayCaster& caster = world.opaque_walls();
  const RayHit hit = caster.Cast(origin, std::atan2(dir.y(), dir.x()), max_range);
  if (!hit.hit) return WallHit{};
  // The side the ray entered the wall cell through: the cell edge nearest to
  // the entry point.
  const Eigen::Vector2d point = origin + hit.range * dir;
  const Eigen::Vector2d g = world.limits().WorldToGrid(point) - hit.cell.cast<double>().matrix();
  const double d[4] = {std::abs(g.x()), std::abs(1.0 - g.x()), std::abs(g.y()),
                       std::abs(1.0 - g.y())};
  const int side = static_cast<int>(std::min_element(d, d + 4) - d);
  return FaceHit(world, hit.cell, side, hit.range, point);
}

// Tilted cameras: 2D casts at the boundaries of fine azimuth bins, shared by
// the pixels whose bracketing casts meet the same wall line less than a cell
// apart. No wall cell fits between two such rays, and a wall crossing into
// the wedge would have stopped one of them first, so the pixel's ray meets
// that line first too: its distance is solved analytically, exactly. Other
// pixels (corners, azimuths outside the bins) get their own cast.
//
// Per pixel this costs no trigonometry and no square root: a pixel's bin is
// found by walking from the previous pixel's bin with cross products against
// the bins' boundary directions (the azimuth moves by a fraction of a bin from
// one pixel to the next), and the line's optical depth t = (line − c) / w[axis]
// is taken on the unnormalised ray w. Each bin's line, face side, normal and
// the materials of its two bracketing cells are resolved once per frame.
class AzimuthCache {
 public:
  // What a pixel's ray meets on the walls: optical depth (unit optical-depth
  // ray), material, and the face side (an index into kStep).
  struct Hit {
    double t = kInf;
    int material = 0;
    int side = 0;
  };

  AzimuthCache(const World3D& world, const Eigen::Vector2d& origin, double centre, double lo,
               double hi, int bins, double max_range)
      : world_(world), origin_(origin), max_range_(max_range) {
    const double step = (hi - lo) / bins;
    const bool fine = step * max_range < world.limits().resolution();
    const double res = world.limits().resolution();
    std::vector<WallHit> hits;
    hits.reserve(static_cast<size_t>(bins) + 1);
    dirs_.reserve(static_cast<size_t>(bins) + 1);
    for (int b = 0; b <= bins; ++b) {
      const double a = centre + lo + b * step;
      dirs_.emplace_back(std::cos(a), std::sin(a));
      hits.push_back(CastWall(world, origin, dirs_.back(), max_range));
    }
    bins_.resize(static_cast<size_t>(bins));
    for (int b = 0; b < bins; ++b) {
      const WallHit& h0 = hits[b];
      const WallHit& h1 = hits[b + 1];
      Bin& bin = bins_[b];
      if (h0.s == kInf && h1.s == kInf && fine) {
        bin.kind = Bin::kMiss;
        continue;
      }
      if (!(h0.s < kInf && h1.s < kInf && h0.side == h1.side && (h0.point - h1.point).norm() < res))
        continue;
      const bool x_line = h0.side < 2;
      bin.axis = x_line ? 0 : 1;
      if (x_line ? h0.cell.x() != h1.cell.x() : h0.cell.y() != h1.cell.y()) continue;
      bin.kind = Bin::kLine;
      bin.side = h0.side;
      bin.line = h0.point[bin.axis];
      const int other = 1 - bin.axis;
      bin.other_cell1 = h1.cell[other];
      bin.origin_other = world.limits().origin()[other];
      bin.material0 = h0.material;
      bin.material1 =
          world.FaceMaterial(h1.cell, h1.cell + CellIndex(kStep[h1.side][0], kStep[h1.side][1]));
    }
  }

  // w: the pixel's ray in the world (unit optical depth); *bin: the previous
  // pixel's bin on entry (any value in [0, bins) for the first), this one's on
  // return.
  Hit Lookup(const Eigen::Vector3d& w, int* bin) const {
    const Eigen::Vector2d h = w.head<2>();
    const auto left_of = [&](int b) {  // h at or counter-clockwise of boundary b.
      return dirs_[b].x() * h.y() - dirs_[b].y() * h.x() >= 0.0;
    };
    const int n = static_cast<int>(bins_.size());
    int b = std::clamp(*bin, 0, n - 1);
    while (b >= 0 && !left_of(b)) --b;
    while (b >= 0 && b < n && left_of(b + 1)) ++b;
    if (b >= 0 && b < n) {
      *bin = b;
      const Bin& k = bins_[b];
      if (k.kind == Bin::kMiss) return Hit{};
      if (k.kind == Bin::kLine && std::abs(h[k.axis]) > 1e-12) {
        const double t = (k.line - origin_[k.axis]) / h[k.axis];
        if (t >= 0.0) {
          // The wall cell along the line holding the point: h0's or h1's.
          const int other = 1 - k.axis;
          const double g =
              (origin_[other] + t * h[other] - k.origin_other) / world_.limits().resolution();
          const int material = std::floor(g) == k.other_cell1 ? k.material1 : k.material0;
          return Hit{t, material, k.side};
        }
      }
    }
    const double hlen = h.norm();
    if (hlen <= 1e-12) return Hit{};
    const WallHit hit = CastWall(world_, origin_, h / hlen, max_range_);
    if (hit.s == kInf) return Hit{};
    return Hit{hit.s / hlen, hit.material, hit.side};
  }

 private:
  struct Bin {
    enum Kind : uint8_t { kCast, kMiss, kLine } kind = kCast;
    int axis = 0;
    int side = 0;
    double line = 0.0;
    int other_cell1 = 0;
    double origin_other = 0.0;
    int material0 = 0, material1 = 0;
  };
  const World3D& world_;
  Eigen::Vector2d origin_;
  double max_range_;
  std::vector<Eigen::Vector2d> dirs_;  // Boundary directions, counter-clockwise.
  std::vector<Bin> bins_;
};

inline uint8_t ToByte(double v) { return static_cast<uint8_t>(std::clamp(v, 0.0, 255.0) + 0.5); }

// std::round without the libm call for the usual positive, moderate value.
inline double RoundHalfAway(double x) {
  return x >= 0.0 && x < 1e15 ? static_cast<double>(static_cast<int64_t>(x + 0.5)) : std::round(x);
}

// Per-pixel noise: std::normal_distribution on the caller's engine costs more
// than the rendering, so each frame draws one seed from the caller's rng and
// takes standard normals from a fixed table of 2^16 samples indexed by a
// splitmix64 stream (Steele et al., "Fast splittable pseudorandom number
// generators", OOPSLA 2014): four samples per 64-bit output.
class TableNormals {
 public:
  explicit TableNormals(uint64_t seed) : state_(seed) {}
  double Next() {
    if (left_ == 0) {
      uint64_t z = (state_ += 0x9E3779B97F4A7C15ULL);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      bits_ = z ^ (z >> 31);
      left_ = 4;
    }
    --left_;
    const double x = Table()[bits_ & 0xFFFF];
    bits_ >>= 16;
    return x;
  }

 private:
  static const std::vector<float>& Table() {
    static const std::vector<float> table = [] {
      std::mt19937_64 engine(20121437);  // Fixed: the table is part of the model.
      std::normal_distribution<double> unit(0.0, 1.0);
      std::vector<float> t(1 << 16);
      for (float& x : t) x = static_cast<float>(unit(engine));
      return t;
    }();
    return table;
  }
  uint64_t state_;
  uint64_t bits_ = 0;
  int left_ = 0;
};

inline Rgb Scale(const Rgb& c, double f) {
  return {ToByte(c.r * f), ToByte(c.g * f), ToByte(c.b * f)};
}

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
  struct Near {
    const WorldObject* object;
    double cos_yaw, sin_yaw;
    double azimuth = 0.0, half_angle = 0.0;  // Seen from the camera (tilted case).
  };
  std::vector<Near> near;
  for (const WorldObject& o : world.objects()) {
    if ((o.position - c2).norm() - o.footprint_radius() < reach) {
      const Eigen::Vector2d m = o.position - c2;
      const double r = o.footprint_radius();
      const double d = m.norm();
      near.push_back({&o, std::cos(o.yaw), std::sin(o.yaw), std::atan2(m.y(), m.x()),
                      d > r ? std::asin(r / d) : std::numbers::pi});
    }
  }

  // Disparity noise: σ_d = k f b gives σ_z = k z² to first order.
  const double fb = options.focal_length_px * options.baseline;
  const double sigma_d = options.sigma_z_coefficient * fb;
  TableNormals normals(noisy ? (*rng)() : 0);

  // Tilted: the azimuth span of the image border, binned 4 per column.
  std::optional<AzimuthCache> azimuths;
  if (!level) {
    const Eigen::Vector3d axis = rot * k.Ray(k.cx, k.cy);
    const double centre = std::atan2(axis.y(), axis.x());
    double lo = kInf, hi = -kInf;
    const auto extend = [&](double u, double v) {
      const Eigen::Vector3d w = rot * k.Ray(u, v);
      double rel = std::atan2(w.y(), w.x()) - centre;
      rel -= 2.0 * std::numbers::pi * std::round(rel / (2.0 * std::numbers::pi));
      lo = std::min(lo, rel);
      hi = std::max(hi, rel);
    };
    for (int u = 0; u < k.width; ++u) extend(u, 0), extend(u, k.height - 1);
    for (int v = 0; v < k.height; ++v) extend(0, v), extend(k.width - 1, v);
    if (hi > lo && hi - lo < std::numbers::pi) {
      azimuths.emplace(world, c2, centre, lo - 1e-9, hi + 1e-9, 4 * k.width, reach);
    }
  }
  std::vector<Near> column_objects;
  int column_bin = 0;  // The bin of the previous column's first pixel.
  // The rays of a column: w(v) = w(u, 0) + v · w_step (unit optical depth).
  const Eigen::Vector3d w_step = rot.col(1) / k.fy;
  int bin = 0;  // The azimuth bin of the previous pixel (tilted).
  for (int u = 0; u < k.width; ++u) {
    WallHit column_wall;
    double column_hlen = 0.0;
    if (level) {
      const Eigen::Vector3d w0 = rot * k.Ray(u, k.cy);
      const double len = w0.head<2>().norm();
      column_hlen = len;
      const Eigen::Vector2d dir = w0.head<2>() / len;
      column_wall = CastWall(world, c2, dir, colour_reach * len);
      // Objects whose footprint circle the column's plane crosses in front.
      column_objects.clear();
      for (const Near& n : near) {
        const WorldObject* o = n.object;
        const Eigen::Vector2d m = o->position - c2;
        const double along = m.dot(dir);
        const double across = std::abs(m.x() * dir.y() - m.y() * dir.x());
        if (across <= o->footprint_radius() && along >= -o->footprint_radius() &&
            along - o->footprint_radius() <= column_wall.s) {
          column_objects.push_back(n);
        }
      }
    }
    if (!level) {
      // Objects whose azimuth range meets the column's (its rays' azimuths
      // vary monotonically along it for tilts below 90°), a pixel of margin.
      const auto azimuth = [&](double v) {
        const Eigen::Vector3d w = rot * k.Ray(u, v);
        return std::atan2(w.y(), w.x());
      };
      const double a0 = azimuth(0), a1 = azimuth(k.height - 1), am = azimuth(k.cy);
      const auto rel = [](double a, double ref) {
        return a - 2.0 * std::numbers::pi * std::round((a - ref) / (2.0 * std::numbers::pi)) - ref;
      };
      const double margin = 2.0 / k.fx;
      const double lo = std::min({0.0, rel(a0, am), rel(a1, am)}) - margin;
      const double hi = std::max({0.0, rel(a0, am), rel(a1, am)}) + margin;
      column_objects.clear();
      for (const Near& n : near) {
        const double c = rel(n.azimuth, am);
        if (c + n.half_angle >= lo && c - n.half_angle <= hi) column_objects.push_back(n);
      }
    }
    const Eigen::Vector3d w_top = rot * k.Ray(u, 0);
    bin = column_bin;
    for (int v = 0; v < k.height; ++v) {
      const Eigen::Vector3d w = w_top + v * w_step;
      // The wall the ray meets: optical depth, material, face side.
      AzimuthCache::Hit wall;
      if (level) {
        if (column_wall.s < kInf && column_hlen > 1e-12) {
          wall = {column_wall.s / column_hlen, column_wall.material, column_wall.side};
        }
      } else if (azimuths) {
        wall = azimuths->Lookup(w, &bin);
        if (v == 0) column_bin = bin;
      } else if (const double hlen = w.head<2>().norm(); hlen > 1e-12) {
        const WallHit hit = CastWall(world, c2, w.head<2>() / hlen, reach);
        if (hit.s < kInf) wall = {hit.s / hlen, hit.material, hit.side};
      }
      // Optical depth of each candidate; the ray has unit optical depth.
      double t = kInf;
      enum { kNothing, kWallSurface, kFloorSurface, kObjectSurface } what = kNothing;
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      const WorldObject* object = nullptr;
      if (wall.t < kInf) {
        const double z = c.z() + wall.t * w.z();
        if (z >= 0.0 && z <= height) {
          t = wall.t;
          what = kWallSurface;
          normal = Eigen::Vector3d(kStep[wall.side][0], kStep[wall.side][1], 0.0);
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
      for (const Near& n : column_objects) {
        const auto hit = IntersectObject(*n.object, c, w, 0.0, n.cos_yaw, n.sin_yaw);
        if (hit && hit->t < t) {
          t = hit->t;
          what = kObjectSurface;
          normal = hit->normal;
          object = n.object;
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
        const double distance2 = t * t * w.squaredNorm();
        colour = Scale(albedo,
                       (kAmbient + (1.0 - kAmbient) * lambert) / (1.0 + kAttenuation * distance2));
        double z = t;
        if (noisy) {
          const double d = fb / z + sigma_d * normals.Next();
          const double q = RoundHalfAway(d / options.disparity_step) * options.disparity_step;
          z = q > 0.0 ? fb / q : kInf;
        }
        if (z >= options.depth_min && z <= options.depth_max) {
          frame.depth_mm[index] = static_cast<uint16_t>(z * 1000.0 + 0.5);
        }
      }
      if (noisy) {
        const double cs = options.colour_sigma;
        colour = Rgb{ToByte(colour.r + cs * normals.Next()), ToByte(colour.g + cs * normals.Next()),
                     ToByte(colour.b + cs * normals.Next())};
      }
      frame.rgb[3 * index] = colour.r;
      frame.rgb[3 * index + 1] = colour.g;
      frame.rgb[3 * index + 2] = colour.b;
    }
  }
  return frame;
}

}  // namespace cartomatic::sim
