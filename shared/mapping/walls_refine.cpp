#include "shared/mapping/walls_refine.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <set>

namespace cartomatic::mapping::walls_internal {
namespace {

enum Class { kNone = -1, kPlaster = 0, kBrick = 1, kGlass = 2 };

const char* ClassName(int c) {
  switch (c) {
    case kPlaster:
      return "plaster";
    case kBrick:
      return "brick";
    case kGlass:
      return "glass";
    default:
      return "unknown";
  }
}

int ClassOfRemission(double rho, const WallOptions& o) {
  if (rho < o.glass_max_remission) return kGlass;
  return rho < o.plaster_min_remission ? kBrick : kPlaster;
}

float Median(std::vector<float> v) {
  if (v.empty()) return 0.0f;
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(m), v.end());
  return v[m];
}

struct Run {
  int cls = kNone;
  int b0 = 0, b1 = 0;  // Bins [b0, b1).
};

// The piece [ta, tb] of `w` (line centre + t dir), its beam counts scaled by
// its share of the length.
Wall Piece(const Wall& w, const Eigen::Vector2d& centre, const Eigen::Vector2d& dir, double ta,
           double tb, double t0, double t1) {
  Wall p = w;
  p.a = centre + ta * dir;
  p.b = centre + tb * dir;
  const double share = std::clamp((tb - ta) / std::max(t1 - t0, 1e-9), 1e-3, 1.0);
  p.observations = static_cast<int>(std::lround(w.observations * share));
  p.map_points = static_cast<int>(std::lround(w.map_points * share));
  p.offset_sigma = w.offset_sigma / std::sqrt(share);
  p.angle_sigma = w.angle_sigma / (share * std::sqrt(share));
  return p;
}

// The total-least-squares line of two segments taken as uniform mass along
// their length (mean and second moments in closed form): centre, unit
// direction, and the largest distance of an endpoint from it.
struct UnionLine {
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  Eigen::Vector2d dir = Eigen::Vector2d::Zero();
  double worst = 0.0;
};

UnionLine FitUnion(const Wall& x, const Wall& y) {
  double w = 0.0;
  Eigen::Vector2d m = Eigen::Vector2d::Zero();
  Eigen::Matrix2d s = Eigen::Matrix2d::Zero();
  for (const Wall* k : {&x, &y}) {
    const double len = std::max(k->length(), 1e-6);
    const Eigen::Vector2d c = 0.5 * (k->a + k->b), d = k->b - k->a;
    w += len;
    m += len * c;
    s += len * (c * c.transpose() + d * d.transpose() / 12.0);
  }
  UnionLine u;
  u.centre = m / w;
  const Eigen::Matrix2d cov = s / w - u.centre * u.centre.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  u.dir = eig.eigenvectors().col(1);
  const Eigen::Vector2d n(-u.dir.y(), u.dir.x());
  for (const Eigen::Vector2d& p : {x.a, x.b, y.a, y.b}) {
    u.worst = std::max(u.worst, std::abs(n.dot(p - u.centre)));
  }
  return u;
}

}  // namespace

double ClassifyWall(Wall& w, const TypeEvidence& e, double t0, double t1, const WallOptions& o) {
  const double inner = 0.15 * (t1 - t0);
  std::vector<float> rho;
  for (const Eigen::Vector2f& r : e.remissions) {
    if (r.x() >= t0 - 0.05 && r.x() <= t1 + 0.05) rho.push_back(r.y());
  }
  const auto inside = [&](float t) { return t > t0 + inner && t < t1 - inner; };
  const int hits = static_cast<int>(std::count_if(e.hits.begin(), e.hits.end(), inside));
  const int passes = static_cast<int>(std::count_if(e.passes.begin(), e.passes.end(), inside));
  w.remission = Median(rho);
  w.typed_beams = static_cast<int>(rho.size());
  const int reaching = passes + hits;
  w.pass_fraction = reaching > 0 ? static_cast<double>(passes) / reaching : 0.0;
  w.type = "unknown";
  if (reaching >= o.min_type_beams && w.pass_fraction >= o.glass_min_pass_fraction) {
    w.type = "glass";
    return std::min(1.0, w.pass_fraction / (2.0 * o.glass_min_pass_fraction));
  }
  if (w.typed_beams < o.min_type_beams) return 0.0;
  w.type = ClassName(ClassOfRemission(w.remission, o));
  const double to_edge = std::min(std::abs(w.remission - o.glass_max_remission),
                                  std::abs(w.remission - o.plaster_min_remission));
  return std::min(1.0, to_edge / 0.1);
}

std::vector<Wall> SplitByType(const Wall& w, const Eigen::Vector2d& centre,
                              const Eigen::Vector2d& dir, double t0, double t1,
                              const TypeEvidence& e, const WallOptions& o,
                              std::vector<double>* margins) {
  Wall whole = w;
  const double whole_margin = ClassifyWall(whole, e, t0, t1, o);
  margins->assign(1, whole_margin);
  const double length = t1 - t0;
  if (o.min_type_run <= 0 || length < 2.0 * o.min_type_run) return {whole};
  // Each bin's class from its own beams (fewer than the bin minimum: none).
  const int nb = std::max(1, static_cast<int>(std::ceil(length / o.type_bin)));
  const double bin = length / nb;
  std::vector<std::vector<float>> rho(static_cast<size_t>(nb));
  std::vector<int> hits(static_cast<size_t>(nb), 0), passes(static_cast<size_t>(nb), 0);
  const auto bin_of = [&](float t) {
    return std::clamp(static_cast<int>(std::floor((t - t0) / bin)), 0, nb - 1);
  };
  for (const Eigen::Vector2f& r : e.remissions)
    rho[static_cast<size_t>(bin_of(r.x()))].push_back(r.y());
  for (float t : e.hits) {
    if (t >= t0 && t <= t1) ++hits[static_cast<size_t>(bin_of(t))];
  }
  for (float t : e.passes) {
    if (t >= t0 && t <= t1) ++passes[static_cast<size_t>(bin_of(t))];
  }
  constexpr int kBinBeams = 6;
  std::vector<int> cls(static_cast<size_t>(nb), kNone);
  for (size_t b = 0; b < cls.size(); ++b) {
    const int reaching = hits[b] + passes[b];
    if (reaching >= kBinBeams &&
        passes[b] >= o.glass_min_pass_fraction * static_cast<double>(reaching)) {
      cls[b] = kGlass;
    } else if (static_cast<int>(rho[b].size()) >= kBinBeams) {
      cls[b] = ClassOfRemission(Median(rho[b]), o);
    }
  }
  // Bins without evidence take the class of the evidence before them (after
  // them at the start).
  int last = kNone;
  for (int& c : cls) {
    if (c != kNone) {
      last = c;
    } else {
      c = last;
    }
  }
  for (int b = nb - 1; b >= 0; --b) {
    int& c = cls[static_cast<size_t>(b)];
    if (c != kNone) {
      last = c;
    } else {
      c = last;
    }
  }
  if (std::all_of(cls.begin(), cls.end(), [](int c) { return c == kNone; })) return {whole};
  std::vector<Run> runs;
  for (int b = 0; b < nb; ++b) {
    if (runs.empty() || runs.back().cls != cls[static_cast<size_t>(b)]) {
      runs.push_back({cls[static_cast<size_t>(b)], b, b + 1});
    } else {
      runs.back().b1 = b + 1;
    }
  }
  // Runs shorter than min_type_run go to their longer neighbour.
  const int min_bins = static_cast<int>(std::ceil(o.min_type_run / bin - 1e-9));
  while (runs.size() > 1) {
    size_t shortest = 0;
    for (size_t k = 1; k < runs.size(); ++k) {
      if (runs[k].b1 - runs[k].b0 < runs[shortest].b1 - runs[shortest].b0) shortest = k;
    }
    if (runs[shortest].b1 - runs[shortest].b0 >= min_bins) break;
    const bool left = shortest > 0 && (shortest + 1 == runs.size() ||
                                       runs[shortest - 1].b1 - runs[shortest - 1].b0 >=
                                           runs[shortest + 1].b1 - runs[shortest + 1].b0);
    const size_t into = left ? shortest - 1 : shortest + 1;
    runs[into].b0 = std::min(runs[into].b0, runs[shortest].b0);
    runs[into].b1 = std::max(runs[into].b1, runs[shortest].b1);
    runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(shortest));
    // Neighbours of one class become one run.
    for (size_t k = 1; k < runs.size();) {
      if (runs[k].cls == runs[k - 1].cls) {
        runs[k - 1].b1 = runs[k].b1;
        runs.erase(runs.begin() + static_cast<std::ptrdiff_t>(k));
      } else {
        ++k;
      }
    }
  }
  if (runs.size() == 1) return {whole};
  // The pieces, classified on their pooled beams; neighbours that come out
  // of one type, or either too close to a threshold to tell, join again.
  std::vector<std::pair<double, double>> extents;
  for (const Run& r : runs) extents.emplace_back(t0 + r.b0 * bin, t0 + r.b1 * bin);
  std::vector<Wall> pieces;
  std::vector<double> piece_margins;
  const auto classify = [&]() {
    pieces.clear();
    piece_margins.clear();
    for (const auto& [ta, tb] : extents) {
      pieces.push_back(Piece(w, centre, dir, ta, tb, t0, t1));
      piece_margins.push_back(ClassifyWall(pieces.back(), e, ta, tb, o));
    }
  };
  classify();
  for (bool merged = true; merged && extents.size() > 1;) {
    merged = false;
    for (size_t k = 1; k < extents.size(); ++k) {
      if (pieces[k].type == pieces[k - 1].type ||
          std::min(piece_margins[k], piece_margins[k - 1]) < o.min_type_split_margin) {
        extents[k - 1].second = extents[k].second;
        extents.erase(extents.begin() + static_cast<std::ptrdiff_t>(k));
        classify();
        merged = true;
        break;
      }
    }
  }
  if (extents.size() == 1) return {whole};
  *margins = piece_margins;
  return pieces;
}

void JoinCollinear(std::vector<Wall>& walls, const Grid2D<uint8_t>& map,
                   const std::vector<uint8_t>& cells, const WallOptions& o) {
  if (o.join_gap < 0) return;
  const MapLimits& lim = map.limits();
  const double res = lim.resolution();
  const double tol = std::max(o.join_offset, res);
  const double cos_max = std::cos(o.join_angle);
  // -1 outside or unknown, 0 free, 1 neither, 2 obstacle.
  const auto cell = [&](const Eigen::Vector2d& p) {
    const CellIndex c = lim.WorldToCell(p);
    if (!lim.Contains(c)) return -1;
    const uint8_t v = map.at(c.x(), c.y());
    const uint8_t kind = cells[lim.Index(c)];  // 1 surface, 2 range noise.
    if (kind == 2) return 0;
    if (kind == 1 || (v != kUnknownCell && v >= o.occupied_percent)) return 2;
    if (v == kUnknownCell) return -1;
    return v <= o.free_percent ? 0 : 1;
  };
  const auto joinable = [&](const Wall& x, const Wall& y) {
    if (x.normal.dot(y.normal) < cos_max) return false;
    if (x.type != y.type && x.type != "unknown" && y.type != "unknown") return false;
    if (FitUnion(x, y).worst > tol) return false;
    const Eigen::Vector2d d = (x.b - x.a).normalized();
    const double x1 = (x.b - x.a).norm();
    const double ya = d.dot(y.a - x.a), yb = d.dot(y.b - x.a);
    const double y0 = std::min(ya, yb), y1 = std::max(ya, yb);
    // The gap between [0, x1] and [y0, y1] along x is [lo, hi] when hi > lo.
    const double lo = y0 > x1 ? x1 : y1, hi = y0 > x1 ? y0 : 0.0;
    if (hi - lo > o.join_gap) return false;
    if (hi <= lo) return true;  // They overlap or touch.
    // The gap: the wall goes on behind it (no free cell: no door), nothing
    // crosses it in front (no occupied cell: no wall meeting this one).
    int samples = 0, open_behind = 0, blocked_front = 0;
    for (double t = lo; t <= hi; t += 0.5 * res) {
      const Eigen::Vector2d p = x.a + t * d;
      ++samples;
      if (cell(p - 0.5 * res * x.normal) == 0) ++open_behind;
      if (cell(p + 1.5 * res * x.normal) == 2) ++blocked_front;
    }
    return open_behind <= 0.2 * samples && blocked_front <= 0.2 * samples;
  };
  for (bool joined = true; joined;) {
    joined = false;
    for (size_t i = 0; i < walls.size() && !joined; ++i) {
      for (size_t j = i + 1; j < walls.size() && !joined; ++j) {
        if (!joinable(walls[i], walls[j])) continue;
        Wall& x = walls[i];
        const Wall& y = walls[j];
        const double lx = x.length(), ly = y.length();
        const UnionLine u = FitUnion(x, y);
        const Eigen::Vector2d d = u.dir;
        Eigen::Vector2d n(-d.y(), d.x());
        if (n.dot(x.normal) < 0) n = -n;
        double t0 = 1e300, t1 = -1e300;
        for (const Eigen::Vector2d& p : {x.a, x.b, y.a, y.b}) {
          t0 = std::min(t0, d.dot(p - u.centre));
          t1 = std::max(t1, d.dot(p - u.centre));
        }
        Wall m = x;
        m.normal = n;
        // Free side on the left of a -> b.
        const Eigen::Vector2d along(n.y(), -n.x());
        const Eigen::Vector2d pa = u.centre + t0 * d, pb = u.centre + t1 * d;
        m.a = along.dot(pb - pa) > 0 ? pa : pb;
        m.b = along.dot(pb - pa) > 0 ? pb : pa;
        if (x.type == "unknown") m.type = y.type;
        const int typed = x.typed_beams + y.typed_beams;
        m.remission =
            typed > 0 ? (x.remission * x.typed_beams + y.remission * y.typed_beams) / typed : 0.0;
        m.typed_beams = typed;
        const int obs = x.observations + y.observations;
        m.pass_fraction =
            obs > 0 ? (x.pass_fraction * x.observations + y.pass_fraction * y.observations) / obs
                    : 0.5 * (x.pass_fraction + y.pass_fraction);
        m.observations = obs;
        m.map_points = x.map_points + y.map_points;
        std::set<int> robots(x.robots.begin(), x.robots.end());
        robots.insert(y.robots.begin(), y.robots.end());
        m.robots.assign(robots.begin(), robots.end());
        m.confidence = (lx * x.confidence + ly * y.confidence) / (lx + ly);
        const auto combine = [](double s1, double s2) {
          return s1 > 0 && s2 > 0 ? 1.0 / std::sqrt(1.0 / (s1 * s1) + 1.0 / (s2 * s2))
                                  : std::max(s1, s2);
        };
        m.offset_sigma = combine(x.offset_sigma, y.offset_sigma);
        m.angle_sigma = combine(x.angle_sigma, y.angle_sigma);
        x = std::move(m);
        walls.erase(walls.begin() + static_cast<std::ptrdiff_t>(j));
        joined = true;
      }
    }
  }
}

namespace {

// Overlap along `k`'s direction of `w`'s extent, and `w`'s ends' distances
// to `k`'s line (signed, along k's normal).
struct Relation {
  double gap = 0.0;      // Between the two extents along k (<= 0: they overlap).
  double overlap = 0.0;  // Length of the overlap (m).
  double offset = 0.0;   // Of w's middle from k's line, along k's normal.
  double spread = 0.0;   // |difference| of w's ends' offsets.
};

Relation Relate(const Wall& w, const Wall& k) {
  const Eigen::Vector2d d = (k.b - k.a).normalized();
  const double k0 = 0.0, k1 = (k.b - k.a).norm();
  const double wa = d.dot(w.a - k.a), wb = d.dot(w.b - k.a);
  const double w0 = std::min(wa, wb), w1 = std::max(wa, wb);
  Relation r;
  r.overlap = std::max(0.0, std::min(k1, w1) - std::max(k0, w0));
  r.gap = std::max(w0 - k1, k0 - w1);
  const double oa = k.normal.dot(w.a - k.a), ob = k.normal.dot(w.b - k.a);
  r.offset = 0.5 * (oa + ob);
  r.spread = std::abs(oa - ob);
  return r;
}

// Views of one face that became two segments (a glass pane's cells seen from
// both layers of its hits): the one with fewer beams goes when it lies within
// `duplicate_offset` of the other's line and half of it overlaps.
}  // namespace

void DropDuplicates(std::vector<Wall>& walls, const WallOptions& o) {
  std::vector<size_t> order(walls.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) {
    return walls[x].observations > walls[y].observations;
  });
  std::vector<bool> drop(walls.size(), false);
  const double cos_max = std::cos(o.duplicate_angle);
  for (size_t i = 0; i < order.size(); ++i) {
    const Wall& w = walls[order[i]];
    for (size_t j = 0; j < i && !drop[order[i]]; ++j) {
      if (drop[order[j]]) continue;
      const Wall& k = walls[order[j]];
      if (w.normal.dot(k.normal) < cos_max) continue;
      const Relation r = Relate(w, k);
      if (std::abs(r.offset) + 0.5 * r.spread <= o.duplicate_offset &&
          r.overlap >= 0.5 * w.length()) {
        drop[order[i]] = true;
      }
    }
  }
  std::vector<Wall> kept;
  for (size_t k = 0; k < walls.size(); ++k) {
    if (!drop[k]) kept.push_back(std::move(walls[k]));
  }
  walls.swap(kept);
}

// Furniture against a wall: a short face with a face of the same facing
// behind it (by furniture_min_depth..furniture_max_depth), that face's extent
// ending next to its own (the wall goes on beside the object). Then the
// object's sides: short faces across the front, one end at a front's end.
void DropFurniture(std::vector<Wall>& walls, const WallOptions& o) {
  if (o.furniture_max_length <= 0) return;
  std::vector<bool> front(walls.size(), false);
  const double cos_same = std::cos(o.duplicate_angle);
  for (size_t i = 0; i < walls.size(); ++i) {
    const Wall& w = walls[i];
    if (w.length() > o.furniture_max_length) continue;
    for (size_t j = 0; j < walls.size() && !front[i]; ++j) {
      const Wall& k = walls[j];
      if (j == i || k.length() < w.length() || w.normal.dot(k.normal) < cos_same) continue;
      const Relation r = Relate(w, k);
      if (r.offset >= o.furniture_min_depth && r.offset <= o.furniture_max_depth &&
          r.gap <= o.furniture_end_gap && r.overlap <= 0.5 * w.length()) {
        front[i] = true;
      }
    }
  }
  std::vector<bool> drop = front;
  for (size_t i = 0; i < walls.size(); ++i) {
    const Wall& w = walls[i];
    if (drop[i] || w.length() > o.furniture_max_depth) continue;
    for (size_t j = 0; j < walls.size() && !drop[i]; ++j) {
      if (!front[j] || std::abs(w.normal.dot(walls[j].normal)) > 0.3) continue;
      const Wall& f = walls[j];
      for (const Eigen::Vector2d* e : {&w.a, &w.b}) {
        if ((*e - f.a).norm() <= o.furniture_end_gap || (*e - f.b).norm() <= o.furniture_end_gap) {
          drop[i] = true;
        }
      }
    }
  }
  std::vector<Wall> kept;
  for (size_t k = 0; k < walls.size(); ++k) {
    if (!drop[k]) kept.push_back(std::move(walls[k]));
  }
  walls.swap(kept);
}

}  // namespace cartomatic::mapping::walls_internal
