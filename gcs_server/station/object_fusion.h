// Fusion of object detections into one entry per object (issue 16 §3): every
// robot's views of the building's objects, placed in the mission frame, become
// a list of objects with combined class probabilities, a position and
// footprint, a size, when and by whom each was seen, and the crop of its best
// view. Pure and incremental; the station's wrapper (station_objects.h) feeds
// it at the best poses it has and rebuilds it when the pose graph moves them.
//
// Method (docs/objects.md "Fusion and serving"):
//  - Association, nearest neighbour with gating (Bar-Shalom & Fortmann,
//    "Tracking and Data Association", 1988, §2.3): a view joins the entry
//    with the smallest cost among those it is compatible with — its centre
//    within `gate` Mahalanobis distance of the entry's (the view's sigma and
//    the entry's, each floored, summed in quadrature) or its footprint
//    overlapping the entry's by at least `min_overlap` of the smaller one, and
//    within max_distance; and classes compatible: the Bhattacharyya
//    coefficient of the two class distributions at least `min_class_overlap`
//    (a view certain of another class does not join). Otherwise it starts an
//    entry.
//  - Classes: independent-opinion product (naive Bayes under a uniform prior,
//    i.e. summed log-probabilities), each view's probabilities floored at
//    `class_floor` so that one confident wrong view cannot veto the others,
//    and weighted by the view's objectness (a truncated view by
//    truncated_weight). Many consistent views outvote a wrong one.
//  - Position: inverse-variance weighted mean of the centres for association;
//    the reported position an M-estimate of them (Cauchy weights, iteratively
//    reweighted least squares; Huber, "Robust Statistics", 1981), which
//    the views far from the consensus (completions of partial views that went
//    the wrong way) do not drag; footprint and
//    height: weighted means with truncated views down-weighted (they
//    under-measure the extent), the rectangle's yaw averaged modulo pi/2 (a
//    rectangle's axes are interchangeable) with the half extents aligned to it.
//  - Entries that drifted together (early uncertain views) are merged when
//    read (their statistics add): when compatible as above, or when one's
//    centre lies inside the other's footprint and both have the same most
//    probable class (a
//    large object seen in parts — a table's halves from two sides, each
//    completed to a whole table — gives two entries whose centres are more
//    than the gate apart but inside each other's footprints); an entry is
//    reported once it has min_views views.
//  - Confirmation (issue 16 leftovers, objects4): an entry is *confirmed*
//    once two of its views were taken from places at least min_baseline
//    apart and its class confidence reached min_confidence; until then it is
//    listed as tentative. A detector's false positive comes from one
//    viewpoint's geometry (a wall corner, mixed depth pixels along a
//    silhouette) and repeats when the same place is revisited, by the same
//    robot later or by another robot, but rarely from elsewhere (in the spirit
//    of the existence probability of Fusion++, McCormac et al., 3DV 2018,
//    which keeps an object instance only once it was detected again). A
//    confidence near the
//    prior (six classes: 1/6; two confused classes: 1/2) says nothing.
//  - The top (objects12, require_top_view, off by default): a confirmed
//    entry also needs one view that saw the object's top (PlacedView::
//    top_hidden false). A piece of a wall seen from close by (a jamb, the wall
//    between a door and a corner) never shows its top — a wall is higher than
//    the camera's view reaches at any range it detects — but neither does a
//    real cabinet that the robots only passed close by.
//  - Heights (objects12): each view bounds the object's height — from below
//    by what it saw (h - tol), from above only when it was whole (h + tol;
//    tol = height_tolerance + height_tolerance_share * h, the class-size
//    test's allowance for a measured height): a view joins an entry, and two
//    entries merge, only when their bounds intersect. A 0.24 m ball and the
//    0.8 m of a jamb beside it are two things, whatever their centres.
#ifndef CARTOMATIC_GCS_SERVER_STATION_OBJECT_FUSION_H_
#define CARTOMATIC_GCS_SERVER_STATION_OBJECT_FUSION_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <set>
#include <utility>
#include <vector>

#include "shared/core/objects.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {

struct ObjectFusionOptions {
  double gate = 3.5;               // Mahalanobis distance of the centres (sigmas).
  double min_sigma = 0.05;         // m, floor of a view's and an entry's sigma (pose error).
  double min_overlap = 0.5;        // Of the smaller footprint, the other way to associate.
  double max_distance = 1.0;       // m, between centres, whatever the sigmas.
  double min_class_overlap = 0.1;  // Bhattacharyya coefficient of the class distributions.
  double class_floor = 0.02;       // Per class probability floor of a view.
  double truncated_weight = 0.3;   // Of a truncated view (classes, extent, best view).
  double min_objectness = 0.5;     // Views below are ignored (counted).
  int min_views = 2;               // An entry is reported from this many views on.
  // Views of one object are not independent (consecutive frames, one pose
  // error): the product counts at most this much evidence (summed weights),
  // so that confidence stays a probability and a new view can still move it.
  double max_evidence = 10.0;
  // Confirmation (header): two viewpoints at least this far apart (m), and
  // the class confidence at least min_confidence. 0 turns either test off.
  double min_baseline = 0.5;
  double min_confidence = 0.6;
  // The reported position: an M-estimate of the views' centres (Cauchy
  // weights of this scale, m, iteratively reweighted from the weighted mean;
  // header), which a few bad views (a truncated table completed the wrong
  // way) cannot drag as they drag the mean. 0: the weighted mean.
  double robust_scale = 0.1;
  // Merge two entries when one's centre lies inside the other's footprint
  // (and their most probable classes agree; header).
  bool merge_centre_inside = true;
  // objects12 (header): confirmation needs a view that saw the object's top.
  // Off by default: it removed a wall piece on one seed and a real cabinet
  // seen only from too close on another (docs/benchmarks.md "objects12").
  bool require_top_view = false;
  // objects12 (header): views and entries whose height bounds do not
  // intersect are not one object; tolerance (m) + share of the height.
  bool height_gate = true;
  double height_tolerance = 0.08;
  double height_tolerance_share = 0.1;
};

Status ValidateObjectFusionOptions(const ObjectFusionOptions& options);

// A view's identity: (robot, its seq).
using ViewKey = std::pair<int, uint32_t>;

// One detection in the mission frame (the station placed it).
struct PlacedView {
  int robot = 0;
  uint32_t seq = 0;
  Time stamp;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();  // Mission frame (m).
  // Where the robot was (mission frame, m): confirmation needs two places.
  Eigen::Vector2d viewpoint = Eigen::Vector2d::Zero();
  Eigen::Vector2d half = Eigen::Vector2d::Zero();
  double yaw = 0.0;  // Mission frame (rad).
  double height = 0.0;
  double sigma = 0.0;
  std::array<float, kNumObjectClasses> class_probabilities{};
  double objectness = 0.0;
  int num_points = 0;
  bool truncated = false;
  bool top_hidden = false;                   // Its top was hidden: `height` is a lower bound.
  std::shared_ptr<const RgbThumbnail> crop;  // May be null.
};

// A fused object.
struct FusedObject {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  // Footprint centre, mission frame.
  double sigma = 0.0;                                  // Of the position (m).
  Eigen::Vector2d half = Eigen::Vector2d::Zero();      // Footprint half extents.
  double yaw = 0.0;                                    // In [-pi/4, pi/4).
  double height = 0.0;
  std::array<double, kNumObjectClasses> class_probabilities{};
  int best_class = 0;
  double confidence = 0.0;  // class_probabilities[best_class].
  int views = 0;
  std::set<int> robots;
  Time first_seen;
  Time last_seen;
  std::shared_ptr<const RgbThumbnail> crop;  // The best view's, or null (no view had one).
  int crop_robot = -1;
  uint32_t crop_seq = 0;
  std::vector<ViewKey> members;  // The views fused into it (for stable ids).
  // The largest distance between two of its views' viewpoints (m), and
  // whether it is confirmed (header) rather than tentative.
  double baseline = 0.0;
  bool confirmed = false;
  int top_views = 0;  // Views that saw its top (require_top_view).
};

struct ObjectFusionStats {
  int64_t views = 0;    // Fused.
  int64_t ignored = 0;  // Below min_objectness.
  int64_t entries = 0;  // Started.
};

class ObjectFuser {
 public:
  // REQUIRES: ValidateObjectFusionOptions(options).ok().
  explicit ObjectFuser(const ObjectFusionOptions& options = {});

  void Add(const PlacedView& view);
  // The objects with at least min_views views, entries that overlap merged,
  // ordered by first_seen (then position).
  std::vector<FusedObject> Objects() const;
  const ObjectFusionStats& stats() const { return stats_; }
  void Clear();

 private:
  // Additive statistics of one entry.
  struct Entry {
    double w_pos = 0.0;
    Eigen::Vector2d sum_pos = Eigen::Vector2d::Zero();
    double w_ext = 0.0;
    Eigen::Vector2d sum_half = Eigen::Vector2d::Zero();
    Eigen::Vector2d sum_yaw4 = Eigen::Vector2d::Zero();  // Weighted (cos 4y, sin 4y).
    double sum_height = 0.0;
    std::array<double, kNumObjectClasses> log_p{};  // Weighted sums of log(floored p).
    double w_cls = 0.0;
    int views = 0;
    std::set<int> robots;
    Time first_seen;
    Time last_seen;
    double best_score = -1.0;
    std::shared_ptr<const RgbThumbnail> crop;
    int crop_robot = -1;
    uint32_t crop_seq = 0;
    std::vector<ViewKey> members;
    std::vector<Eigen::Vector2d> viewpoints;  // One per view.
    double baseline = 0.0;                    // Their largest distance.
    // Each view's centre and inverse-variance weight (the robust position).
    std::vector<std::pair<Eigen::Vector2d, double>> centres;
    int top_views = 0;
    // The object's height as its views bound it (height_gate): the largest
    // lower bound and the smallest upper bound (infinite: no whole view).
    double height_lo = 0.0;
    double height_hi = std::numeric_limits<double>::infinity();

    Eigen::Vector2d Position() const { return sum_pos / w_pos; }
    double Sigma() const;
    double Yaw() const;
    Eigen::Vector2d Half() const { return sum_half / w_ext; }
    std::array<double, kNumObjectClasses> Probabilities() const;
  };

  void Absorb(const PlacedView& view, Entry* entry) const;
  // The M-estimate of the entry's position (robust_scale; header).
  Eigen::Vector2d RobustPosition(const Entry& entry) const;
  static void Merge(const Entry& from, Entry* into);
  // Whether the entries a and b are one object (the merge when read).
  bool SameObject(const Entry& a, const Entry& b) const;
  // Association cost of a view (or another entry's summary) to an entry;
  // infinite: not compatible.
  // height_lo, height_hi: the view's (or other entry's) height bounds.
  double Cost(const Eigen::Vector2d& centre, double sigma, const Eigen::Vector2d& half, double yaw,
              const std::array<double, kNumObjectClasses>& p, double height_lo, double height_hi,
              const Entry& entry) const;
  // A view's height bounds (height_gate; header).
  std::pair<double, double> HeightBounds(const PlacedView& view) const;

  ObjectFusionOptions options_;
  std::vector<Entry> entries_;
  ObjectFusionStats stats_;
};

// Fraction of the smaller of two oriented rectangles (centre, half extents,
// yaw) that the other covers, in [0, 1] (sampled on a 10 x 10 grid).
double FootprintOverlap(const Eigen::Vector2d& ca, const Eigen::Vector2d& ha, double ya,
                        const Eigen::Vector2d& cb, const Eigen::Vector2d& hb, double yb);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_OBJECT_FUSION_H_
