#include "robot/node/localisation_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace cartomatic::node {

Status ValidateLocalisationMonitorOptions(const LocalisationMonitorOptions& o) {
  auto fraction = [](double v) { return v >= 0.0 && v <= 1.0; };
  if (!(o.near_distance > 0.0)) return InvalidArgumentError("near_distance must be positive");
  if (o.min_points < 1) return InvalidArgumentError("min_points must be at least 1");
  if (!fraction(o.good_near_fraction) || !fraction(o.bad_near_fraction) ||
      o.bad_near_fraction >= o.good_near_fraction) {
    return InvalidArgumentError(
        "near fractions must be in [0, 1] with bad_near_fraction < good_near_fraction");
  }
  if (!(o.good_score > 0.0)) return InvalidArgumentError("good_score must be positive");
  if (!(o.bad_odometry_offset > 0.0) || !(o.bad_odometry_turn > 0.0)) {
    return InvalidArgumentError("bad_odometry_offset and bad_odometry_turn must be positive");
  }
  if (o.degraded_after < 1 || o.lost_after < 1 || o.recover_after < 1) {
    return InvalidArgumentError("degraded_after, lost_after and recover_after must be at least 1");
  }
  if (!(o.max_weak_slide > 0.0)) return InvalidArgumentError("max_weak_slide must be positive");
  if (!(o.jump_window > 0.0) || !(o.max_jump > 0.0)) {
    return InvalidArgumentError("jump_window and max_jump must be positive");
  }
  if (!(o.quality_alpha > 0.0) || o.quality_alpha > 1.0) {
    return InvalidArgumentError("quality_alpha must be in (0, 1]");
  }
  return Status::Ok();
}

MapAgreement MeasureMapAgreement(const OccupancyGrid& grid, const DistanceMap& distances,
                                 std::span<const Eigen::Vector2f> points, const Pose2& pose,
                                 double near_distance) {
  MapAgreement a;
  const MapLimits& limits = grid.limits();
  for (const Eigen::Vector2f& p : points) {
    const Eigen::Vector2d w = pose * p.cast<double>();
    const CellIndex c = limits.WorldToCell(w);
    if (distances.Interpolate(w) <= near_distance) {
      ++a.near;
    } else if (grid.IsUnknown(c)) {
      ++a.unknown;
    } else {
      ++a.contradicting;
    }
  }
  return a;
}

LocalisationMonitor::LocalisationMonitor(const LocalisationMonitorOptions& options)
    : options_(options) {
  CARTO_CHECK(ValidateLocalisationMonitorOptions(options).ok());
}

ScanVerdict LocalisationMonitor::Classify(const LocalisationEvidence& e, std::string* why) const {
  const LocalisationMonitorOptions& o = options_;
  char buffer[96];
  if (e.odometry_offset && e.odometry_offset->norm() > o.bad_odometry_offset) {
    std::snprintf(buffer, sizeof(buffer), "match %.2f m from the wheels",
                  e.odometry_offset->norm());
    *why = buffer;
    return ScanVerdict::kBad;
  }
  if (e.odometry_turn && std::abs(*e.odometry_turn) > o.bad_odometry_turn) {
    std::snprintf(buffer, sizeof(buffer), "match %.0f deg from the wheels",
                  std::abs(*e.odometry_turn) * 180.0 / M_PI);
    *why = buffer;
    return ScanVerdict::kBad;
  }
  if (e.known_points < o.min_points) {
    std::snprintf(buffer, sizeof(buffer), "%d points on the map", e.known_points);
    *why = buffer;
    return ScanVerdict::kWeak;
  }
  if (e.near_fraction <= o.bad_near_fraction) {
    std::snprintf(buffer, sizeof(buffer), "scan off the map (%.0f %% on walls, %.2f m)",
                  100.0 * e.near_fraction, e.match_score);
    *why = buffer;
    return ScanVerdict::kBad;
  }
  if (e.translation_slope < o.min_translation_slope) {
    *why = "weakly constrained match";
    return ScanVerdict::kWeak;
  }
  if (e.near_fraction < o.good_near_fraction || e.match_score > o.good_score) {
    std::snprintf(buffer, sizeof(buffer), "poor match (%.0f %% on walls, %.2f m)",
                  100.0 * e.near_fraction, e.match_score);
    *why = buffer;
    return ScanVerdict::kWeak;
  }
  why->clear();
  return ScanVerdict::kGood;
}

void LocalisationMonitor::Set(LocalisationState state, std::string reason) {
  assessment_.changed = state != assessment_.state;
  assessment_.state = state;
  assessment_.reason = std::move(reason);
}

const LocalisationAssessment& LocalisationMonitor::Observe(const LocalisationEvidence& e) {
  const LocalisationMonitorOptions& o = options_;
  std::string why;
  ScanVerdict verdict = Classify(e, &why);
  // A jump the wheels did not make: bad for as long as the estimate stays
  // displaced from the wheels' track since (the matcher's fit at the new
  // place is no evidence; docs/node.md "Knowing when it is lost").
  if (e.odometry_offset) {
    const double turn = e.odometry_turn.value_or(0.0);
    auto displaced = [&](const Eigen::Vector2d& offset, double t) {
      return offset.norm() > o.bad_odometry_offset || std::abs(t) > o.bad_odometry_turn;
    };
    if (held_jump_) {
      held_jump_->offset += *e.odometry_offset;
      held_jump_->turn += turn;
      if (!displaced(held_jump_->offset, held_jump_->turn)) {
        held_jump_.reset();
      } else if (verdict != ScanVerdict::kBad) {
        char buffer[96];
        std::snprintf(buffer, sizeof(buffer), "estimate held %.2f m, %.0f deg from the wheels",
                      held_jump_->offset.norm(), std::abs(held_jump_->turn) * 180.0 / M_PI);
        why = buffer;
        verdict = ScanVerdict::kBad;
      }
    } else if (displaced(*e.odometry_offset, turn)) {
      held_jump_ = HeldJump{*e.odometry_offset, turn};
    }
  }
  assessment_.last = verdict;
  assessment_.changed = false;

  // Quality: the share of the scan on the map times how well it is
  // constrained, smoothed; a bad scan counts as 0.
  const double constraint =
      std::clamp(e.translation_slope / (2.0 * o.min_translation_slope), 0.0, 1.0);
  const double sample = verdict == ScanVerdict::kBad ? 0.0 : e.near_fraction * constraint;
  assessment_.quality += o.quality_alpha * (sample - assessment_.quality);

  switch (verdict) {
    case ScanVerdict::kGood:
      ++good_streak_;
      bad_streak_ = 0;
      weak_streak_ = 0;
      weak_slide_.setZero();
      break;
    case ScanVerdict::kBad:
      ++bad_streak_;
      good_streak_ = 0;
      break;
    case ScanVerdict::kWeak:
      ++weak_streak_;
      good_streak_ = 0;
      bad_streak_ = 0;
      if (e.odometry_offset) weak_slide_ += *e.odometry_offset;
      break;
  }

  if (e.odometry_offset) {
    recent_.emplace_back(e.stamp, *e.odometry_offset);
    recent_sum_ += *e.odometry_offset;
  }
  while (!recent_.empty() &&
         ToSeconds(e.stamp) - ToSeconds(recent_.front().first) > o.jump_window) {
    recent_sum_ -= recent_.front().second;
    recent_.pop_front();
  }

  const LocalisationState state = assessment_.state;
  if (state == LocalisationState::kLost) {
    // Only an accepted relocalisation (Relocalised) leaves this state.
    return assessment_;
  }
  char buffer[128];
  if (bad_streak_ >= o.lost_after) {
    std::snprintf(buffer, sizeof(buffer), "lost: %d bad scans, %s", bad_streak_, why.c_str());
  } else if (recent_sum_.norm() > o.max_jump) {
    std::snprintf(buffer, sizeof(buffer), "lost: jumped %.2f m from the wheels within %.0f s",
                  recent_sum_.norm(), o.jump_window);
  } else if (weak_slide_.norm() > o.max_weak_slide) {
    std::snprintf(buffer, sizeof(buffer), "lost: slid %.1f m from the wheels in %d weak scans",
                  weak_slide_.norm(), weak_streak_);
  } else {
    buffer[0] = '\0';
  }
  if (buffer[0] != '\0') {
    Set(LocalisationState::kLost, buffer);
    ++losses_;
    lost_since_ = e.stamp;
    held_jump_.reset();
    bad_streak_ = 0;
    weak_streak_ = 0;
    weak_slide_.setZero();
    recent_.clear();
    recent_sum_.setZero();
    return assessment_;
  }
  if (state == LocalisationState::kOk) {
    if (verdict == ScanVerdict::kBad || weak_streak_ >= o.degraded_after) {
      Set(LocalisationState::kDegraded, why);
    }
  } else if (good_streak_ >= o.recover_after) {
    Set(LocalisationState::kOk, "");
  } else if (verdict != ScanVerdict::kGood) {
    assessment_.reason = why;
  }
  return assessment_;
}

void LocalisationMonitor::Relocalised() {
  if (!lost()) return;
  Set(LocalisationState::kDegraded, "relocalised");
  lost_since_.reset();
  held_jump_.reset();
  good_streak_ = 0;
  bad_streak_ = 0;
  weak_streak_ = 0;
  weak_slide_.setZero();
  recent_.clear();
  recent_sum_.setZero();
}

}  // namespace cartomatic::node
