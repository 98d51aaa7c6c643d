#include "gcs_server/station/object_fusion.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>

namespace cartomatic::gcs {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kQuarter = std::numbers::pi / 2;

double Wrap(double a) { return std::remainder(a, 2 * std::numbers::pi); }

// The representation of the rectangle (half, yaw) whose yaw is nearest
// `reference` among yaw + k pi/2 (the halves swapped for odd k).
std::pair<Eigen::Vector2d, double> AlignTo(const Eigen::Vector2d& half, double yaw,
                                           double reference) {
  const double k = std::round(Wrap(reference - yaw) / kQuarter);
  const int odd = static_cast<int>(std::abs(k)) % 2;
  return {odd ? Eigen::Vector2d(half.y(), half.x()) : half, yaw + k * kQuarter};
}

double Bhattacharyya(const std::array<double, kNumObjectClasses>& p,
                     const std::array<double, kNumObjectClasses>& q) {
  double bc = 0.0;
  for (int k = 0; k < kNumObjectClasses; ++k) {
    bc += std::sqrt(std::max(0.0, p[static_cast<size_t>(k)] * q[static_cast<size_t>(k)]));
  }
  return bc;
}

}  // namespace

Status ValidateObjectFusionOptions(const ObjectFusionOptions& o) {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(o.gate)) return InvalidArgumentError("object fusion: gate must be positive");
  if (!positive(o.min_sigma)) {
    return InvalidArgumentError("object fusion: min_sigma must be positive");
  }
  if (!(o.min_overlap > 0.0 && o.min_overlap <= 1.0)) {
    return InvalidArgumentError("object fusion: min_overlap must be in (0, 1]");
  }
  if (!positive(o.max_distance)) {
    return InvalidArgumentError("object fusion: max_distance must be positive");
  }
  if (!(o.min_class_overlap >= 0.0 && o.min_class_overlap <= 1.0)) {
    return InvalidArgumentError("object fusion: min_class_overlap must be in [0, 1]");
  }
  if (!(o.class_floor > 0.0 && o.class_floor * kNumObjectClasses < 1.0)) {
    return InvalidArgumentError("object fusion: class_floor must be in (0, 1 / classes)");
  }
  if (!(o.truncated_weight > 0.0 && o.truncated_weight <= 1.0)) {
    return InvalidArgumentError("object fusion: truncated_weight must be in (0, 1]");
  }
  if (!(o.min_objectness >= 0.0 && o.min_objectness < 1.0)) {
    return InvalidArgumentError("object fusion: min_objectness must be in [0, 1)");
  }
  if (o.min_views < 1) return InvalidArgumentError("object fusion: min_views must be >= 1");
  if (!positive(o.max_evidence)) {
    return InvalidArgumentError("object fusion: max_evidence must be positive");
  }
  if (!(std::isfinite(o.min_baseline) && o.min_baseline >= 0.0)) {
    return InvalidArgumentError("object fusion: min_baseline must be >= 0 (m)");
  }
  if (!(o.min_confidence >= 0.0 && o.min_confidence <= 1.0)) {
    return InvalidArgumentError("object fusion: min_confidence must be in [0, 1]");
  }
  if (!(std::isfinite(o.robust_scale) && o.robust_scale >= 0.0)) {
    return InvalidArgumentError("object fusion: robust_scale must be >= 0 (m)");
  }
  if (!(std::isfinite(o.height_tolerance) && o.height_tolerance >= 0.0) ||
      !(std::isfinite(o.height_tolerance_share) && o.height_tolerance_share >= 0.0)) {
    return InvalidArgumentError(
        "object fusion: height_tolerance (m) and height_tolerance_share must be >= 0");
  }
  return Status::Ok();
}

double FootprintOverlap(const Eigen::Vector2d& ca, const Eigen::Vector2d& ha, double ya,
                        const Eigen::Vector2d& cb, const Eigen::Vector2d& hb, double yb) {
  // Sample the smaller rectangle, test the samples against the other.
  const bool a_smaller = ha.x() * ha.y() <= hb.x() * hb.y();
  const Eigen::Vector2d& cs = a_smaller ? ca : cb;
  const Eigen::Vector2d& hs = a_smaller ? ha : hb;
  const double ys = a_smaller ? ya : yb;
  const Eigen::Vector2d& cl = a_smaller ? cb : ca;
  const Eigen::Vector2d& hl = a_smaller ? hb : ha;
  const double yl = a_smaller ? yb : ya;
  const Eigen::Rotation2Dd rs(ys);
  const Eigen::Rotation2Dd rl_inv(-yl);
  constexpr int kN = 10;
  int inside = 0;
  for (int i = 0; i < kN; ++i) {
    for (int j = 0; j < kN; ++j) {
      const Eigen::Vector2d local(hs.x() * ((2.0 * i + 1.0) / kN - 1.0),
                                  hs.y() * ((2.0 * j + 1.0) / kN - 1.0));
      const Eigen::Vector2d q = rl_inv * (cs + rs * local - cl);
      if (std::abs(q.x()) <= hl.x() && std::abs(q.y()) <= hl.y()) ++inside;
    }
  }
  return static_cast<double>(inside) / (kN * kN);
}

double ObjectFuser::Entry::Sigma() const { return std::sqrt(1.0 / w_pos); }

double ObjectFuser::Entry::Yaw() const { return 0.25 * std::atan2(sum_yaw4.y(), sum_yaw4.x()); }

std::array<double, kNumObjectClasses> ObjectFuser::Entry::Probabilities() const {
  std::array<double, kNumObjectClasses> p{};
  p.fill(1.0 / kNumObjectClasses);
  if (w_cls <= 0.0) return p;
  const double m = *std::max_element(log_p.begin(), log_p.end());
  double sum = 0.0;
  for (size_t k = 0; k < p.size(); ++k) {
    p[k] = std::exp(log_p[k] - m);
    sum += p[k];
  }
  for (double& v : p) v /= sum;
  return p;
}

ObjectFuser::ObjectFuser(const ObjectFusionOptions& options) : options_(options) {
  CARTO_CHECK(ValidateObjectFusionOptions(options).ok());
}

void ObjectFuser::Clear() {
  entries_.clear();
  stats_ = {};
}

std::pair<double, double> ObjectFuser::HeightBounds(const PlacedView& v) const {
  const double tol = options_.height_tolerance + options_.height_tolerance_share * v.height;
  // What a view saw of an object's height is at most its height (up to the
  // measure's tolerance); only a whole view saw all of it.
  return {v.height - tol, v.truncated || v.top_hidden ? kInf : v.height + tol};
}

double ObjectFuser::Cost(const Eigen::Vector2d& centre, double sigma, const Eigen::Vector2d& half,
                         double yaw, const std::array<double, kNumObjectClasses>& p,
                         double height_lo, double height_hi, const Entry& e) const {
  if (options_.height_gate && std::max(height_lo, e.height_lo) > std::min(height_hi, e.height_hi)) {
    return kInf;  // Heights no one object can have (header).
  }
  const Eigen::Vector2d pos = e.Position();
  const double dist = (centre - pos).norm();
  if (dist > options_.max_distance) return kInf;
  const double sv = std::max(sigma, options_.min_sigma);
  const double se = std::max(e.Sigma(), options_.min_sigma);
  const double d = dist / std::sqrt(sv * sv + se * se);
  const double overlap = FootprintOverlap(centre, half, yaw, pos, e.Half(), e.Yaw());
  if (d > options_.gate && overlap < options_.min_overlap) return kInf;
  const double bc = Bhattacharyya(p, e.Probabilities());
  if (bc < options_.min_class_overlap) return kInf;
  return d * d - 2.0 * overlap - std::log(std::max(bc, 1e-9));
}

void ObjectFuser::Absorb(const PlacedView& v, Entry* e) const {
  const double tw = v.truncated ? options_.truncated_weight : 1.0;
  const double sigma = std::max(v.sigma, options_.min_sigma) / std::sqrt(tw);
  const double w = 1.0 / (sigma * sigma);
  e->w_pos += w;
  e->sum_pos += w * v.centre;
  e->centres.emplace_back(v.centre, w);
  const auto [half, yaw] =
      e->w_ext > 0.0 ? AlignTo(v.half, v.yaw, e->Yaw()) : AlignTo(v.half, v.yaw, 0.0);
  e->w_ext += tw;
  e->sum_half += tw * half;
  e->sum_yaw4 += tw * Eigen::Vector2d(std::cos(4 * yaw), std::sin(4 * yaw));
  e->sum_height += tw * v.height;
  const auto [height_lo, height_hi] = HeightBounds(v);
  e->height_lo = e->views == 0 ? height_lo : std::max(e->height_lo, height_lo);
  e->height_hi = std::min(e->height_hi, height_hi);
  if (!v.top_hidden) ++e->top_views;
  const double wc = v.objectness * tw;
  for (size_t k = 0; k < e->log_p.size(); ++k) {
    e->log_p[k] += wc * std::log(std::max<double>(v.class_probabilities[k], options_.class_floor));
  }
  e->w_cls += wc;
  if (e->views == 0 || v.stamp < e->first_seen) e->first_seen = v.stamp;
  if (e->views == 0 || v.stamp > e->last_seen) e->last_seen = v.stamp;
  ++e->views;
  e->robots.insert(v.robot);
  e->members.emplace_back(v.robot, v.seq);
  for (const Eigen::Vector2d& p : e->viewpoints) {
    e->baseline = std::max(e->baseline, (p - v.viewpoint).norm());
  }
  e->viewpoints.push_back(v.viewpoint);
  // The best view: the most points of a complete, confident view.
  const double score = wc * v.num_points;
  if (v.crop != nullptr && !v.crop->empty() && score > e->best_score) {
    e->best_score = score;
    e->crop = v.crop;
    e->crop_robot = v.robot;
    e->crop_seq = v.seq;
  }
}

void ObjectFuser::Merge(const Entry& from, Entry* into) {
  into->w_pos += from.w_pos;
  into->sum_pos += from.sum_pos;
  // Halves along the receiving entry's axes.
  const Eigen::Vector2d half =
      AlignTo(from.sum_half, from.Yaw(), into->w_ext > 0 ? into->Yaw() : 0.0).first;
  into->w_ext += from.w_ext;
  into->sum_half += half;
  into->sum_yaw4 += from.sum_yaw4;
  into->sum_height += from.sum_height;
  for (size_t k = 0; k < into->log_p.size(); ++k) into->log_p[k] += from.log_p[k];
  into->w_cls += from.w_cls;
  into->first_seen = std::min(into->first_seen, from.first_seen);
  into->last_seen = std::max(into->last_seen, from.last_seen);
  into->views += from.views;
  into->robots.insert(from.robots.begin(), from.robots.end());
  into->members.insert(into->members.end(), from.members.begin(), from.members.end());
  into->baseline = std::max(into->baseline, from.baseline);
  for (const Eigen::Vector2d& p : from.viewpoints) {
    for (const Eigen::Vector2d& q : into->viewpoints) {
      into->baseline = std::max(into->baseline, (p - q).norm());
    }
  }
  into->viewpoints.insert(into->viewpoints.end(), from.viewpoints.begin(), from.viewpoints.end());
  into->centres.insert(into->centres.end(), from.centres.begin(), from.centres.end());
  into->top_views += from.top_views;
  into->height_lo = std::max(into->height_lo, from.height_lo);
  into->height_hi = std::min(into->height_hi, from.height_hi);
  if (from.best_score > into->best_score) {
    into->best_score = from.best_score;
    into->crop = from.crop;
    into->crop_robot = from.crop_robot;
    into->crop_seq = from.crop_seq;
  }
}

bool ObjectFuser::SameObject(const Entry& a, const Entry& b) const {
  if (std::isfinite(Cost(b.Position(), b.Sigma(), b.Half(), b.Yaw(), b.Probabilities(), b.height_lo,
                         b.height_hi, a))) {
    return true;
  }
  if (!options_.merge_centre_inside) return false;
  if (options_.height_gate &&
      std::max(a.height_lo, b.height_lo) > std::min(a.height_hi, b.height_hi)) {
    return false;
  }
  const auto inside = [](const Eigen::Vector2d& p, const Entry& e) {
    const Eigen::Vector2d local = Eigen::Rotation2Dd(-e.Yaw()) * (p - e.Position());
    const Eigen::Vector2d half = e.Half();
    return std::abs(local.x()) <= half.x() && std::abs(local.y()) <= half.y();
  };
  if (!inside(a.Position(), b) && !inside(b.Position(), a)) return false;
  // The same most probable class: a chair pushed under a table stays apart.
  const std::array<double, kNumObjectClasses> pa = a.Probabilities(), pb = b.Probabilities();
  return std::max_element(pa.begin(), pa.end()) - pa.begin() ==
         std::max_element(pb.begin(), pb.end()) - pb.begin();
}

Eigen::Vector2d ObjectFuser::RobustPosition(const Entry& e) const {
  Eigen::Vector2d p = e.Position();
  if (options_.robust_scale <= 0.0 || e.centres.size() < 3) return p;
  const double c2 = options_.robust_scale * options_.robust_scale;
  for (int iteration = 0; iteration < 10; ++iteration) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double wsum = 0.0;
    for (const auto& [centre, w] : e.centres) {
      const double wi = w / (1.0 + (centre - p).squaredNorm() / c2);
      sum += wi * centre;
      wsum += wi;
    }
    const Eigen::Vector2d next = sum / wsum;
    const double step = (next - p).norm();
    p = next;
    if (step < 1e-4) break;
  }
  return p;
}

void ObjectFuser::Add(const PlacedView& v) {
  if (v.objectness < options_.min_objectness) {
    ++stats_.ignored;
    return;
  }
  ++stats_.views;
  std::array<double, kNumObjectClasses> p{};
  for (size_t k = 0; k < p.size(); ++k) p[k] = v.class_probabilities[k];
  double best = kInf;
  Entry* into = nullptr;
  const auto [height_lo, height_hi] = HeightBounds(v);
  for (Entry& e : entries_) {
    const double c = Cost(v.centre, v.sigma, v.half, v.yaw, p, height_lo, height_hi, e);
    if (c < best) {
      best = c;
      into = &e;
    }
  }
  if (into == nullptr) {
    entries_.emplace_back();
    into = &entries_.back();
    ++stats_.entries;
  }
  Absorb(v, into);
}

std::vector<FusedObject> ObjectFuser::Objects() const {
  std::vector<Entry> entries = entries_;
  // Entries that came together (early uncertain views): merge, until none do.
  for (bool merged = true; merged;) {
    merged = false;
    for (size_t i = 0; i < entries.size() && !merged; ++i) {
      for (size_t j = i + 1; j < entries.size() && !merged; ++j) {
        const Entry& b = entries[j];
        if (SameObject(entries[i], b)) {
          Merge(b, &entries[i]);
          entries.erase(entries.begin() + static_cast<std::ptrdiff_t>(j));
          merged = true;
        }
      }
    }
  }
  std::vector<FusedObject> out;
  for (const Entry& e : entries) {
    if (e.views < options_.min_views) continue;
    FusedObject o;
    o.position = RobustPosition(e);
    o.sigma = e.Sigma();
    o.half = e.Half();
    o.yaw = e.Yaw();
    o.height = e.sum_height / e.w_ext;
    // The product of the views' opinions, its evidence capped (header).
    Entry tempered = e;
    if (e.w_cls > options_.max_evidence) {
      for (double& l : tempered.log_p) l *= options_.max_evidence / e.w_cls;
    }
    o.class_probabilities = tempered.Probabilities();
    o.best_class = static_cast<int>(
        std::max_element(o.class_probabilities.begin(), o.class_probabilities.end()) -
        o.class_probabilities.begin());
    o.confidence = o.class_probabilities[static_cast<size_t>(o.best_class)];
    o.views = e.views;
    o.robots = e.robots;
    o.first_seen = e.first_seen;
    o.last_seen = e.last_seen;
    o.crop = e.crop;
    o.crop_robot = e.crop_robot;
    o.crop_seq = e.crop_seq;
    o.members = e.members;
    o.baseline = e.baseline;
    o.top_views = e.top_views;
    o.confirmed = e.baseline >= options_.min_baseline && o.confidence >= options_.min_confidence &&
                  (!options_.require_top_view || e.top_views > 0);
    out.push_back(std::move(o));
  }
  std::sort(out.begin(), out.end(), [](const FusedObject& a, const FusedObject& b) {
    return std::make_tuple(a.first_seen, a.position.x(), a.position.y()) <
           std::make_tuple(b.first_seen, b.position.x(), b.position.y());
  });
  return out;
}

}  // namespace cartomatic::gcs
