#include "robot/sim/world3d.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

namespace cartomatic::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Cell categories for the face derivation.
enum Category : uint8_t { kFreeCell = 0, kGlassCell = 1, kOpaqueCell = 2 };

Eigen::Vector2d Rotate(const Eigen::Vector2d& v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x() - s * v.y(), s * v.x() + c * v.y()};
}

// Slab test of a ray against the axis-aligned box [lo, hi] (N dimensions):
// entry parameter and the axis it enters through (-1 when inside at t_min).
template <int N>
std::optional<std::pair<double, int>> SlabEntry(const Eigen::Matrix<double, N, 1>& o,
                                                const Eigen::Matrix<double, N, 1>& d,
                                                const Eigen::Matrix<double, N, 1>& lo,
                                                const Eigen::Matrix<double, N, 1>& hi,
                                                double t_min) {
  double t0 = -kInf, t1 = kInf;
  int axis = -1;
  for (int k = 0; k < N; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::nullopt;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    if (a > t0) {
      t0 = a;
      axis = k;
    }
    t1 = std::min(t1, b);
  }
  if (t0 > t1 || t1 < t_min) return std::nullopt;
  if (t0 < t_min) return std::pair{t_min, -1};
  return std::pair{t0, axis};
}

SurfaceHit MakeHit(SurfaceKind kind, double t, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                   Eigen::Vector3d normal, int index) {
  SurfaceHit hit;
  hit.kind = kind;
  hit.t = t;
  hit.point = o + t * d;
  if (normal.dot(d) > 0.0) normal = -normal;
  hit.normal = normal;
  hit.index = index;
  return hit;
}

double PointFaceDistance(const WallFace& f, const Eigen::Vector3d& p) {
  const Eigen::Vector2d u = (f.b - f.a) / f.length();
  const Eigen::Vector2d q = p.head<2>() - f.a;
  const double s = std::clamp(q.dot(u), 0.0, f.length());
  const double z = std::clamp(p.z(), 0.0, f.height);
  const Eigen::Vector2d nearest = f.a + s * u;
  return std::hypot((p.head<2>() - nearest).norm(), p.z() - z);
}

double PointObjectDistance(const WorldObject& o, const Eigen::Vector3d& p) {
  switch (o.shape) {
    case ShapeKind::kSphere: {
      const double r = 0.5 * o.size.x();
      const Eigen::Vector3d c(o.position.x(), o.position.y(), r);
      return std::abs((p - c).norm() - r);
    }
    case ShapeKind::kCylinder: {
      const double r = 0.5 * o.size.x(), h = o.size.z();
      const Eigen::Vector2d d(std::hypot(p.x() - o.position.x(), p.y() - o.position.y()) - r,
                              std::abs(p.z() - 0.5 * h) - 0.5 * h);
      const double outside = d.cwiseMax(0.0).norm();
      return outside > 0.0 ? outside : -d.maxCoeff();
    }
    case ShapeKind::kBox: {
      const Eigen::Vector2d q = Rotate(p.head<2>() - o.position, -o.yaw);
      const Eigen::Vector3d local(q.x(), q.y(), p.z() - 0.5 * o.size.z());
      const Eigen::Vector3d d = local.cwiseAbs() - 0.5 * o.size;
      const double outside = d.cwiseMax(0.0).norm();
      return outside > 0.0 ? outside : -d.maxCoeff();
    }
  }
  return kInf;
}

}  // namespace

double WorldObject::footprint_radius() const {
  if (shape == ShapeKind::kBox) return 0.5 * std::hypot(size.x(), size.y());
  return 0.5 * size.x();
}

std::optional<double> RaySectionDistance(const Eigen::Vector2d& origin,
                                         const Eigen::Vector2d& direction, const ObjectSection& s) {
  if (s.circle) {
    const Eigen::Vector2d m = origin - s.centre;
    const double b = m.dot(direction);
    const double c = m.squaredNorm() - s.radius * s.radius;
    if (c <= 0.0) return 0.0;
    const double disc = b * b - c;
    if (b > 0.0 || disc < 0.0) return std::nullopt;
    return -b - std::sqrt(disc);
  }
  const Eigen::Vector2d o = Rotate(origin - s.centre, -s.yaw);
  const Eigen::Vector2d d = Rotate(direction, -s.yaw);
  const auto entry = SlabEntry<2>(o, d, -s.half, s.half, 0.0);
  if (!entry) return std::nullopt;
  return entry->first;
}

std::optional<SurfaceHit> IntersectFace(const WallFace& f, const Eigen::Vector3d& o,
                                        const Eigen::Vector3d& d, double t_min) {
  const double denom = f.normal.dot(d.head<2>());
  if (std::abs(denom) < 1e-15) return std::nullopt;
  const double t = f.normal.dot(f.a - o.head<2>()) / denom;
  if (!(t >= t_min)) return std::nullopt;
  const Eigen::Vector3d p = o + t * d;
  const double len = f.length();
  const double s = (p.head<2>() - f.a).dot((f.b - f.a) / len);
  if (s < 0.0 || s > len || p.z() < 0.0 || p.z() > f.height) return std::nullopt;
  return MakeHit(SurfaceKind::kWall, t, o, d, Eigen::Vector3d(f.normal.x(), f.normal.y(), 0.0), -1);
}

std::optional<SurfaceHit> IntersectObject(const WorldObject& obj, const Eigen::Vector3d& o,
                                          const Eigen::Vector3d& d, double t_min) {
  return IntersectObject(obj, o, d, t_min, std::cos(obj.yaw), std::sin(obj.yaw));
}

std::optional<SurfaceHit> IntersectObject(const WorldObject& obj, const Eigen::Vector3d& o,
                                          const Eigen::Vector3d& d, double t_min, double cos_yaw,
                                          double sin_yaw) {
  // Rotations by -yaw and +yaw with the given cosine and sine.
  const auto to_local = [&](const Eigen::Vector2d& v) {
    return Eigen::Vector2d(cos_yaw * v.x() + sin_yaw * v.y(), -sin_yaw * v.x() + cos_yaw * v.y());
  };
  const auto to_world = [&](const Eigen::Vector2d& v) {
    return Eigen::Vector2d(cos_yaw * v.x() - sin_yaw * v.y(), sin_yaw * v.x() + cos_yaw * v.y());
  };
  switch (obj.shape) {
    case ShapeKind::kSphere: {
      const double r = 0.5 * obj.size.x();
      const Eigen::Vector3d c(obj.position.x(), obj.position.y(), r);
      const Eigen::Vector3d m = o - c;
      const double a = d.squaredNorm(), b = m.dot(d), cc = m.squaredNorm() - r * r;
      const double disc = b * b - a * cc;
      if (disc < 0.0) return std::nullopt;
      const double sq = std::sqrt(disc);
      double t = (-b - sq) / a;
      if (t < t_min) t = (-b + sq) / a;
      if (t < t_min) return std::nullopt;
      return MakeHit(SurfaceKind::kObject, t, o, d, (o + t * d - c) / r, -1);
    }
    case ShapeKind::kCylinder: {
      const double r = 0.5 * obj.size.x(), h = obj.size.z();
      std::optional<SurfaceHit> best;
      // Side.
      const Eigen::Vector2d m = o.head<2>() - obj.position;
      const Eigen::Vector2d dd = d.head<2>();
      const double a = dd.squaredNorm();
      if (a > 0.0) {
        const double b = m.dot(dd), c = m.squaredNorm() - r * r;
        const double disc = b * b - a * c;
        if (disc >= 0.0) {
          const double sq = std::sqrt(disc);
          for (const double t : {(-b - sq) / a, (-b + sq) / a}) {
            if (t < t_min) continue;
            const double z = o.z() + t * d.z();
            if (z < 0.0 || z > h) continue;
            const Eigen::Vector2d n = (m + t * dd) / r;
            best = MakeHit(SurfaceKind::kObject, t, o, d, Eigen::Vector3d(n.x(), n.y(), 0.0), -1);
            break;
          }
        }
      }
      // Top cap.
      if (d.z() != 0.0) {
        const double t = (h - o.z()) / d.z();
        if (t >= t_min && (!best || t < best->t) && (m + t * dd).squaredNorm() <= r * r) {
          best = MakeHit(SurfaceKind::kObject, t, o, d, Eigen::Vector3d::UnitZ(), -1);
        }
      }
      return best;
    }
    case ShapeKind::kBox: {
      const Eigen::Vector2d q = to_local(o.head<2>() - obj.position);
      const Eigen::Vector2d dq = to_local(d.head<2>());
      const Eigen::Vector3d lo(-0.5 * obj.size.x(), -0.5 * obj.size.y(), 0.0);
      const Eigen::Vector3d hi(0.5 * obj.size.x(), 0.5 * obj.size.y(), obj.size.z());
      const auto entry = SlabEntry<3>(Eigen::Vector3d(q.x(), q.y(), o.z()),
                                      Eigen::Vector3d(dq.x(), dq.y(), d.z()), lo, hi, t_min);
      if (!entry) return std::nullopt;
      Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
      if (entry->second >= 0) {
        n = Eigen::Vector3d::Zero();
        n[entry->second] = 1.0;
        const Eigen::Vector2d nw = to_world(n.head<2>());
        n.head<2>() = nw;
      }
      return MakeHit(SurfaceKind::kObject, entry->first, o, d, n, -1);
    }
  }
  return std::nullopt;
}

Result<World3D> World3D::Create(const World& world, World3DDescription d) {
  if (!(d.wall_height > 0.0 && d.wall_height <= 20.0)) {
    return InvalidArgumentError("world3d: wall_height must be in (0, 20] m, got " +
                                std::to_string(d.wall_height));
  }
  if (d.materials.empty() || d.materials.size() >= kPaintOfFreeSide) {
    return InvalidArgumentError("world3d: 1..254 materials needed, got " +
                                std::to_string(d.materials.size()));
  }
  for (const Material& m : d.materials) {
    if (!(m.remission >= 0.0 && m.remission <= 1.0)) {
      return InvalidArgumentError("world3d: material '" + m.name + "' remission must be in [0, 1]");
    }
  }
  const int n = static_cast<int>(d.materials.size());
  if (d.floor_material < 0 || d.floor_material >= n || d.materials[d.floor_material].glass) {
    return InvalidArgumentError("world3d: floor material " + std::to_string(d.floor_material) +
                                " is not an opaque material of the list");
  }
  const Grid2D<uint8_t>& walls = world.ray_caster().walls();
  if (d.cell_material.data().empty()) {
    d.cell_material = Grid2D<uint8_t>(walls.limits(), 0);
    for (size_t k = 0; k < walls.data().size(); ++k) {
      if (walls.data()[k] != 0) d.cell_material.data()[k] = kPaintOfFreeSide;
    }
  } else if (!(d.cell_material.limits() == walls.limits())) {
    return InvalidArgumentError("world3d: cell materials grid does not match the world's grid");
  }
  for (size_t k = 0; k < walls.data().size(); ++k) {
    const uint8_t m = d.cell_material.data()[k];
    const bool wall = walls.data()[k] != 0;
    if (m == kPaintOfFreeSide ? !wall : m >= n) {
      return InvalidArgumentError("world3d: cell " + std::to_string(k) + " has material " +
                                  std::to_string(m) + " (" + (wall ? "wall" : "free") + " cell, " +
                                  std::to_string(n) + " materials)");
    }
    if (!wall && d.materials[m].glass) {
      return InvalidArgumentError("world3d: free cell " + std::to_string(k) +
                                  " is painted with glass material '" + d.materials[m].name + "'");
    }
  }
  for (const WorldObject& o : d.objects) {
    const bool finite = o.size.allFinite() && o.position.allFinite() && std::isfinite(o.yaw);
    if (!finite || !(o.size.minCoeff() > 0.0)) {
      return InvalidArgumentError("world3d: object '" + o.class_name +
                                  "' needs a positive, finite size and position");
    }
    if (!walls.limits().Contains(o.position)) {
      return InvalidArgumentError("world3d: object '" + o.class_name + "' at (" +
                                  std::to_string(o.position.x()) + ", " +
                                  std::to_string(o.position.y()) + ") is outside the map");
    }
  }
  return World3D(world, std::move(d));
}

World3D::World3D(const World& world, World3DDescription d)
    : walls_(world.ray_caster().walls()),
      opaque_(Grid2D<uint8_t>(MapLimits(world.limits().resolution(), world.limits().origin(), 1, 1),
                              0)),
      wall_height_(d.wall_height),
      materials_(std::move(d.materials)),
      floor_material_(d.floor_material),
      cell_material_(std::move(d.cell_material)),
      objects_(std::move(d.objects)) {
  const Grid2D<uint8_t>& walls = walls_.walls();
  Grid2D<uint8_t> opaque = walls;
  for (size_t k = 0; k < walls.data().size(); ++k) {
    const uint8_t m = cell_material_.data()[k];
    if (walls.data()[k] != 0 && m != kPaintOfFreeSide && materials_[m].glass) {
      opaque.data()[k] = 0;
      has_glass_ = true;
    }
  }
  if (has_glass_) opaque_ = RayCaster(opaque);
  BuildFaces(walls);
  BucketFaces();
}

bool World3D::IsGlass(const CellIndex& c) const {
  if (!cell_material_.Contains(c) || walls_.walls().at(c) == 0) return false;
  const uint8_t m = cell_material_.at(c);
  return m != kPaintOfFreeSide && materials_[m].glass;
}

int World3D::FaceMaterial(const CellIndex& wall, const CellIndex& free_side) const {
  const uint8_t own = cell_material_.ValueOr(wall, kPaintOfFreeSide);
  if (own != kPaintOfFreeSide) return own;
  if (!cell_material_.Contains(free_side) || walls_.walls().at(free_side) != 0) return 0;
  return cell_material_.at(free_side);
}

void World3D::BuildFaces(const Grid2D<uint8_t>& walls) {
  const MapLimits& lim = walls.limits();
  const auto category = [&](int i, int j) -> Category {
    const CellIndex c(i, j);
    if (!lim.Contains(c) || (walls.at(c) != 0 && !IsGlass(c))) return kOpaqueCell;
    return walls.at(c) == 0 ? kFreeCell : kGlassCell;
  };
  // The material of the face between interior cell a and cell b, or -1 when
  // there is no face (both on the same side of every surface).
  const auto face_material = [&](const CellIndex& a, const CellIndex& b) -> int {
    const Category ca = category(a.x(), a.y()), cb = category(b.x(), b.y());
    if (cb == kOpaqueCell && ca != kOpaqueCell) return FaceMaterial(b, a);
    if (cb == kGlassCell && ca == kFreeCell) return cell_material_.at(b);
    return -1;
  };
  const double res = lim.resolution();
  const Eigen::Vector2d origin = lim.origin();
  // Four directions from the interior cell to the wall: -x, +x, -y, +y.
  const int steps[4][2] = {{-1, 0}, {1, 0}, {0, -1}, {0, 1}};
  for (const auto& step : steps) {
    const bool along_y = step[0] != 0;  // Faces at constant x run along y.
    const int lines = along_y ? lim.width() : lim.height();
    const int cells = along_y ? lim.height() : lim.width();
    const Eigen::Vector2d normal(-step[0], -step[1]);
    for (int line = 0; line < lines; ++line) {
      int run_start = 0, run_material = -1;
      for (int k = 0; k <= cells; ++k) {
        int m = -1;
        if (k < cells) {
          const CellIndex a = along_y ? CellIndex(line, k) : CellIndex(k, line);
          m = face_material(a, a + CellIndex(step[0], step[1]));
        }
        if (m == run_material) continue;
        if (run_material >= 0) {
          // Close the run [run_start, k).
          const double fixed = (line + (step[0] + step[1] > 0 ? 1 : 0)) * res;
          Eigen::Vector2d p0, p1;
          if (along_y) {
            p0 = origin + Eigen::Vector2d(fixed, run_start * res);
            p1 = origin + Eigen::Vector2d(fixed, k * res);
          } else {
            p0 = origin + Eigen::Vector2d(run_start * res, fixed);
            p1 = origin + Eigen::Vector2d(k * res, fixed);
          }
          const Eigen::Vector2d dir = p1 - p0;
          WallFace face;
          // Free side on the left of a -> b.
          const bool keep = Eigen::Vector2d(-dir.y(), dir.x()).dot(normal) > 0.0;
          face.a = keep ? p0 : p1;
          face.b = keep ? p1 : p0;
          face.normal = normal;
          face.height = wall_height_;
          face.material = run_material;
          faces_.push_back(face);
        }
        run_material = m;
        run_start = k;
      }
    }
  }
}

void World3D::BucketFaces() {
  const MapLimits& lim = limits();
  const Eigen::Vector2d extent = lim.max() - lim.origin();
  bucket_w_ = std::max(1, static_cast<int>(std::ceil(extent.x() / bucket_size_)));
  bucket_h_ = std::max(1, static_cast<int>(std::ceil(extent.y() / bucket_size_)));
  buckets_.assign(static_cast<size_t>(bucket_w_) * bucket_h_, {});
  const auto bucket = [&](double v, double o, int count) {
    return std::clamp(static_cast<int>(std::floor((v - o) / bucket_size_)), 0, count - 1);
  };
  for (size_t f = 0; f < faces_.size(); ++f) {
    const Eigen::Vector2d lo = faces_[f].a.cwiseMin(faces_[f].b);
    const Eigen::Vector2d hi = faces_[f].a.cwiseMax(faces_[f].b);
    for (int j = bucket(lo.y(), lim.origin().y(), bucket_h_);
         j <= bucket(hi.y(), lim.origin().y(), bucket_h_); ++j) {
      for (int i = bucket(lo.x(), lim.origin().x(), bucket_w_);
           i <= bucket(hi.x(), lim.origin().x(), bucket_w_); ++i) {
        buckets_[static_cast<size_t>(j) * bucket_w_ + i].push_back(static_cast<int>(f));
      }
    }
  }
}

std::vector<ObjectSection> World3D::SectionsAt(double z) const {
  std::vector<ObjectSection> sections;
  for (const WorldObject& o : objects_) {
    ObjectSection s;
    s.centre = o.position;
    s.remission = o.remission;
    if (o.shape == ShapeKind::kSphere) {
      const double r = 0.5 * o.size.x();
      if (std::abs(z - r) >= r) continue;
      s.radius = std::sqrt(r * r - (z - r) * (z - r));
    } else {
      if (z < 0.0 || z > o.size.z()) continue;
      s.radius = o.footprint_radius();
      if (o.shape == ShapeKind::kBox) {
        s.circle = false;
        s.yaw = o.yaw;
        s.half = 0.5 * o.size.head<2>();
      }
    }
    sections.push_back(s);
  }
  return sections;
}

SurfaceHit World3D::CastExact(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                              double t_max, bool skip_glass) const {
  SurfaceHit best;
  best.t = t_max;
  if (direction.z() < 0.0) {
    const double t = -origin.z() / direction.z();
    if (t >= 0.0 && t < best.t) {
      best = MakeHit(SurfaceKind::kFloor, t, origin, direction, Eigen::Vector3d::UnitZ(), -1);
    }
  }
  for (size_t f = 0; f < faces_.size(); ++f) {
    if (skip_glass && materials_[faces_[f].material].glass) continue;
    const auto hit = IntersectFace(faces_[f], origin, direction);
    if (hit && hit->t < best.t) {
      best = *hit;
      best.index = static_cast<int>(f);
    }
  }
  for (size_t k = 0; k < objects_.size(); ++k) {
    const auto hit = IntersectObject(objects_[k], origin, direction);
    if (hit && hit->t < best.t) {
      best = *hit;
      best.index = static_cast<int>(k);
    }
  }
  return best;
}

double World3D::DistanceToSurface(const Eigen::Vector3d& p, double max_distance) const {
  double best = max_distance;
  const CellIndex cell = limits().WorldToCell(p.head<2>());
  const bool over_opaque =
      !limits().Contains(cell) || (walls_.walls().at(cell) != 0 && !IsGlass(cell));
  if (!over_opaque) best = std::min(best, std::abs(p.z()));
  const MapLimits& lim = limits();
  const auto bucket = [&](double v, double o, int count) {
    return std::clamp(static_cast<int>(std::floor((v - o) / bucket_size_)), 0, count - 1);
  };
  const int i0 = bucket(p.x() - max_distance, lim.origin().x(), bucket_w_);
  const int i1 = bucket(p.x() + max_distance, lim.origin().x(), bucket_w_);
  const int j0 = bucket(p.y() - max_distance, lim.origin().y(), bucket_h_);
  const int j1 = bucket(p.y() + max_distance, lim.origin().y(), bucket_h_);
  for (int j = j0; j <= j1; ++j) {
    for (int i = i0; i <= i1; ++i) {
      for (const int f : buckets_[static_cast<size_t>(j) * bucket_w_ + i]) {
        best = std::min(best, PointFaceDistance(faces_[f], p));
      }
    }
  }
  for (const WorldObject& o : objects_) {
    if ((o.position - p.head<2>()).norm() - o.footprint_radius() > best) continue;
    best = std::min(best, PointObjectDistance(o, p));
  }
  return best;
}

double World3D::WallAreaBelow(double z) const {
  const double h = std::clamp(z, 0.0, wall_height_);
  double area = 0.0;
  for (const WallFace& f : faces_) area += f.length() * h;
  return area;
}

}  // namespace cartomatic::sim
