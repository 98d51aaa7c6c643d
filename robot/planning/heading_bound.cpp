#include "robot/planning/heading_bound.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <numbers>
#include <tuple>
#include <utility>

namespace cartomatic::planning {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Whether primitive a costs no more than b from every cell: the same cells
// visited in the same order, no longer in any of them, no longer overall.
bool Dominates(const MotionPrimitive& a, const MotionPrimitive& b) {
  if (a.visits.size() != b.visits.size() || a.duration > b.duration) return false;
  for (size_t i = 0; i < a.visits.size(); ++i) {
    const CellVisit& va = a.visits[i];
    const CellVisit& vb = b.visits[i];
    if (va.dx != vb.dx || va.dy != vb.dy || va.dt > vb.dt) return false;
  }
  return true;
}

}  // namespace

HeadingBound::HeadingBound(const MotionPrimitiveSet& primitives, const HeadingBoundGrids& grids)
    : primitives_(primitives), grids_(grids), limits_(grids.passable->limits()) {
  CARTO_CHECK(grids.passable != nullptr && grids.cell_class != nullptr &&
              grids.penalty_rate != nullptr && grids.wave_passable != nullptr);
  // Group the primitives by (end heading, start heading, end offset); keep the
  // variants no other variant of the group dominates.
  std::map<std::tuple<int, int, int, int>, std::vector<int>> groups;
  for (size_t id = 0; id < primitives.all().size(); ++id) {
    const MotionPrimitive& p = primitives.all()[id];
    groups[{p.end_heading, p.start_heading, p.dx, p.dy}].push_back(static_cast<int>(id));
  }
  by_end_heading_.resize(kNumHeadings);
  std::vector<double> excess(primitives.all().size(), 0.0);
  for (const auto& [key, ids] : groups) {
    const auto [end_heading, start_heading, dx, dy] = key;
    Edge edge{start_heading, dx, dy, static_cast<int>(variants_.size()), 0};
    for (size_t i = 0; i < ids.size(); ++i) {
      bool dominated = false;
      for (size_t j = 0; j < ids.size() && !dominated; ++j) {
        if (i == j) continue;
        const MotionPrimitive& a = primitives.primitive(ids[j]);
        const MotionPrimitive& b = primitives.primitive(ids[i]);
        // Of two variants that dominate each other keep the first.
        dominated = Dominates(a, b) && (j < i || !Dominates(b, a));
      }
      if (!dominated) variants_.push_back(ids[i]);
    }
    edge.num_variants = static_cast<int>(variants_.size()) - edge.first_variant;
    by_end_heading_[end_heading].push_back(edge);
    for (const int i : ids) {  // Excess over the fastest variant that dominates it.
      double fastest = primitives.primitive(i).duration;
      for (const int j : ids) {
        if (Dominates(primitives.primitive(j), primitives.primitive(i))) {
          fastest = std::min(fastest, primitives.primitive(j).duration);
        }
      }
      excess[i] = primitives.primitive(i).duration - fastest;
    }
  }
  // Speed excess. The relaxed edge of a primitive p costs at most the cost of
  // any variant q of its group that dominates p, and p's cost exceeds q's by
  // at least dur(p) - dur(q) (its penalty is no smaller, cell by cell), so a
  // path's cost is at least its relaxed cost plus the sum of its primitives'
  // excess e. A path from (c, θ, v) with c off the goal cell to rest at the
  // goal has at least one moving primitive (turns in place do not move); its
  // first moving one starts at v (turns in place need rest) and its last
  // moving one ends at 0. One moving primitive: e >= min e over v -> 0; two or
  // more: e >= min e from v + min e into 0. The excess is the smaller.
  constexpr double kNever = std::numeric_limits<double>::infinity();
  const int speeds = primitives.num_speeds();
  std::vector<double> from(speeds, kNever), single(speeds, kNever);
  double into_rest = kNever;
  for (size_t id = 0; id < primitives.all().size(); ++id) {
    const MotionPrimitive& p = primitives.all()[id];
    if (p.kind == MotionPrimitive::Kind::kTurnInPlace) continue;
    from[p.start_speed] = std::min(from[p.start_speed], excess[id]);
    if (p.end_speed == 0) {
      into_rest = std::min(into_rest, excess[id]);
      single[p.start_speed] = std::min(single[p.start_speed], excess[id]);
    }
  }
  speed_excess_.assign(speeds, 0.0);
  for (int v = 0; v < speeds; ++v) {
    const double e = std::min(single[v], from[v] + into_rest);
    speed_excess_[v] = e == kNever ? 0.0 : std::max(0.0, e - 1e-9);
  }
  // The backward search's heuristic is the start's wavefront distance d over
  // wave_passable. That grid is the planner's relaxed by half a lattice cell
  // diagonal plus a fine cell diagonal, so it holds every cell whose centre is
  // within half a cell diagonal of a clear sample (the distance map is
  // 1-Lipschitz between fine cell centres): for a clear primitive, d(end) <=
  // d(start) + the shortest wavefront path through those cells (a diagonal
  // step needs one of its two side cells, as in wavefront.cpp), and the edge
  // costs at least length / top speed. Dividing d by the top speed and the
  // largest such path / length ratio (about 1.08 on the default lattice) makes
  // it consistent; the shrink covers d's float rounding (< 1e-5 m, the
  // shortest move is 0.1 m).
  const double res = limits_.resolution();
  // Within half a diagonal, the boundary included (1e-12 for the rounding of hypot).
  const double reach = 0.5 * std::numbers::sqrt2 * res * (1.0 + 1e-12);
  for (const MotionPrimitive& p : primitives.all()) {
    if (p.kind == MotionPrimitive::Kind::kTurnInPlace) continue;
    std::vector<std::pair<int, int>> cells = {{0, 0}};
    for (const PrimitiveSample& sample : p.samples) {
      const int i0 = static_cast<int>(std::floor(sample.x / res));
      const int j0 = static_cast<int>(std::floor(sample.y / res));
      for (int j = j0; j <= j0 + 1; ++j) {
        for (int i = i0; i <= i0 + 1; ++i) {
          if (std::hypot(i * res - sample.x, j * res - sample.y) > reach) continue;
          if (std::find(cells.begin(), cells.end(), std::pair{i, j}) == cells.end()) {
            cells.emplace_back(i, j);
          }
        }
      }
    }
    const auto held = [&](int x, int y) {
      return std::find(cells.begin(), cells.end(), std::pair{x, y}) != cells.end();
    };
    const size_t n = cells.size();
    std::vector<double> d(n, kInf);
    d[0] = 0.0;  // Bellman-Ford over the handful of cells.
    for (size_t round = 0; round < n; ++round) {
      for (size_t a = 0; a < n; ++a) {
        for (size_t b = 0; b < n; ++b) {
          const auto [ax0, ay0] = cells[a];
          const auto [bx0, by0] = cells[b];
          const int ax = std::abs(bx0 - ax0), ay = std::abs(by0 - ay0);
          if (ax > 1 || ay > 1 || ax + ay == 0) continue;
          if (ax + ay == 2 && !held(ax0, by0) && !held(bx0, ay0)) continue;
          d[b] = std::min(d[b], d[a] + (ax + ay == 2 ? std::numbers::sqrt2 : 1.0));
        }
      }
    }
    double to_end = kInf;
    for (size_t b = 0; b < n; ++b) {
      if (cells[b] == std::pair{p.dx, p.dy}) to_end = d[b];
    }
    if (to_end == kInf) {  // The end cell holds the last sample.
      std::fprintf(stderr, "HeadingBound: primitive to (%d, %d) has no path through its cells\n",
                   p.dx, p.dy);
      std::abort();
    }
    chain_ratio_ = std::max(chain_ratio_, to_end * res / p.length);
  }
  lb_scale_ = 1.0 / (primitives.top_speed() * chain_ratio_) * (1.0 - 1e-4);
  // The Euclidean bound too (every edge costs at least its displacement at top
  // speed); the max of two consistent bounds is consistent.
  euclid_scale_ = res / primitives.top_speed() * (1.0 - 1e-9);
}

int HeadingBound::num_edges() const {
  int n = 0;
  for (const std::vector<Edge>& edges : by_end_heading_) n += static_cast<int>(edges.size());
  return n;
}

double HeadingBound::Lb(const CellIndex& cell) const {
  // Cells the stopped wavefront did not settle are at least as far as the goal.
  const double wave = lb_scale_ * std::min(start_wave_->Distance(cell), stop_distance_);
  const double euclid =
      euclid_scale_ * std::hypot(cell.x() - start_cell_.x(), cell.y() - start_cell_.y());
  return std::max(wave, euclid);
}

double HeadingBound::Lb(uint32_t cell_index) const {
  return Lb(CellIndex(static_cast<int>(cell_index % static_cast<uint32_t>(limits_.width())),
                      static_cast<int>(cell_index / static_cast<uint32_t>(limits_.width()))));
}

void HeadingBound::Start(const CellIndex& goal_cell, int goal_heading,
                         const CellIndex& start_cell) {
  const size_t num_states = static_cast<size_t>(limits_.num_cells()) * kNumHeadings;
  if (g_.size() != num_states) {
    g_.assign(num_states, kInf);
    stamp_.assign(num_states, 0);
    generation_ = 0;
  }
  if (++generation_ >= (1u << 31)) {  // stamp_ holds 2 * generation + 1.
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    generation_ = 1;
  }
  start_cell_ = start_cell;
  const CellIndex sources[] = {start_cell};
  start_wave_ = Wavefront::Propagate(*grids_.wave_passable, sources, {}, goal_cell);
  stop_distance_ = start_wave_->Distance(goal_cell);
  open_.clear();
  expansions_ = 0;
  const uint32_t cell = static_cast<uint32_t>(limits_.Index(goal_cell));
  for (int h = 0; h < kNumHeadings; ++h) {
    if (goal_heading < 0 || h == goal_heading) Push(cell * kNumHeadings + h, 0.0);
  }
}

void HeadingBound::Push(uint32_t state, double g) {
  if (stamp_[state] >> 1 == generation_ && g >= g_[state]) return;  // Closed, or no better.
  stamp_[state] = 2 * generation_;
  g_[state] = g;
  open_.push_back({g + Lb(state / kNumHeadings), g, state});
  std::push_heap(open_.begin(), open_.end(), [](const Entry& a, const Entry& b) {
    return a.key > b.key || (a.key == b.key && a.g < b.g);
  });
}

double HeadingBound::OpenMinKey() const { return open_.empty() ? kInf : open_.front().key; }

void HeadingBound::ExpandOne() {
  const auto worse = [](const Entry& a, const Entry& b) {
    return a.key > b.key || (a.key == b.key && a.g < b.g);
  };
  std::pop_heap(open_.begin(), open_.end(), worse);
  const Entry top = open_.back();
  open_.pop_back();
  const uint32_t state = top.state;
  if (stamp_[state] != 2 * generation_ || top.g > g_[state]) return;  // Closed or stale.
  stamp_[state] = 2 * generation_ + 1;
  ++expansions_;
  const int heading = static_cast<int>(state % kNumHeadings);
  const uint32_t cell_index = state / kNumHeadings;
  const CellIndex cell(static_cast<int>(cell_index % static_cast<uint32_t>(limits_.width())),
                       static_cast<int>(cell_index / static_cast<uint32_t>(limits_.width())));
  const Grid2D<uint8_t>& passable = *grids_.passable;
  const Grid2D<uint8_t>& cell_class = *grids_.cell_class;
  const Grid2D<float>& rate = *grids_.penalty_rate;
  for (const Edge& e : by_end_heading_[heading]) {
    const CellIndex from = cell - CellIndex(e.dx, e.dy);
    if (!limits_.Contains(from) || !passable.at(from)) continue;
    double best = kInf;
    for (int k = e.first_variant; k < e.first_variant + e.num_variants; ++k) {
      const MotionPrimitive& p = primitives_.primitive(variants_[k]);
      double cost = p.duration;
      bool blocked = false;
      for (const CellVisit& v : p.visits) {
        const CellIndex c = from + CellIndex(v.dx, v.dy);
        if (!limits_.Contains(c) || cell_class.at(c) == grids_.blocked_class) {
          blocked = true;
          break;
        }
        cost += v.dt * rate.at(c);
      }
      if (!blocked) best = std::min(best, cost);
    }
    if (best == kInf) continue;
    Push(static_cast<uint32_t>(limits_.Index(from)) * kNumHeadings + e.start_heading, top.g + best);
  }
}

double HeadingBound::Bound(const CellIndex& cell, int heading, double enough) {
  const uint32_t cell_index = static_cast<uint32_t>(limits_.Index(cell));
  const uint32_t state = cell_index * kNumHeadings + static_cast<uint32_t>(heading);
  const double lb = Lb(cell);
  while (stamp_[state] != 2 * generation_ + 1) {
    // Not closed: g* >= K - lb (file comment); K is the least key on the heap,
    // stale entries included, which only lowers it.
    const double bound = std::max(0.0, OpenMinKey() - lb);
    if (bound > enough || open_.empty()) return open_.empty() ? kInf : bound;
    ExpandOne();
  }
  return g_[state];
}

}  // namespace cartomatic::planning
