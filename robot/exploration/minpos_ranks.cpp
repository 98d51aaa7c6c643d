#include "robot/exploration/minpos_ranks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "robot/exploration/cost_matrix.h"
#include "robot/exploration/minpos_allocator.h"

namespace cartomatic::exploration {
namespace {

// The wavefront's fixed point (shared/core/wavefront.cpp): the same step
// costs, so the same keys and the same float costs.
constexpr int kFracBits = 32;
constexpr int64_t kStraight = int64_t{1} << kFracBits;
constexpr int64_t kDiagonal = 6074001000;  // round(sqrt(2) * 2^32).
constexpr int kRing = 4;
constexpr int kMaxRobots = 32;
// Queue entries whose cells are prefetched ahead of their pop.
constexpr size_t kPrefetchAhead = 8;

struct PassOutput {
  CostMatrix partial{0, 0};
  bool overflow = false;
  int64_t settled = 0;
  uint32_t pruned = 0;  // Robots whose label was dropped somewhere (their row is partial).
};

// A label is one integer holding a robot and its path length to the cell; a
// step adds a constant to it. Two encodings:
//  - Narrow (<= 16 robots, paths < 16,000 cells): (straight steps << 18) |
//    (diagonal steps << 4) | robot in 32 bits; the key is a * 2^32 + b * kDiagonal,
//    the wavefront's key of the same path. 8 bytes a cell at K = 1.
//  - Wide: (key << 5) | robot in 64 bits.
struct NarrowLabel {
  using T = uint32_t;
  static constexpr T kEmpty = 0xFFFFFFFFu;
  static constexpr T kBlocked = 0xFFFFFFFEu;  // Slot 0 of a cell that is not passable.
  static constexpr T kStep = T{1} << 18;
  static constexpr T kDiag = T{1} << 4;
  static constexpr int kMaxRobots = 16;
  static constexpr double kMaxCells = 16000;  // Steps of either kind stay below 2^14.
  static int Robot(T v) { return static_cast<int>(v & 15); }
  static int64_t Key(T v) {
    return (static_cast<int64_t>(v >> 18) << kFracBits) + int64_t{(v >> 4) & 0x3FFF} * kDiagonal;
  }
};
struct WideLabel {
  using T = int64_t;
  static constexpr T kEmpty = std::numeric_limits<int64_t>::max();
  static constexpr T kBlocked = -1;
  static constexpr T kStep = kStraight << 5;
  static constexpr T kDiag = kDiagonal << 5;
  static constexpr int kMaxRobots = 32;
  static constexpr double kMaxCells = 1 << 24;  // (key << 5) stays below 2^61.
  static int Robot(T v) { return static_cast<int>(v & 31); }
  static int64_t Key(T v) { return v >> 5; }
};
static_assert(WideLabel::kMaxRobots == kMaxRobots, "a wide label holds any robot the kernel takes");

// A bucket of the ring: a plain growable array whose push is inlined into the
// relaxation (std::vector::push_back was an out-of-line call there: 6 % of the
// pass, kernels3). Capacity is kept across passes on the thread.
class Bucket {
 public:
  Bucket() = default;
  Bucket(const Bucket&) = delete;
  Bucket& operator=(const Bucket&) = delete;
  ~Bucket() { std::free(data_); }
  __attribute__((always_inline)) void Push(uint64_t e) {
    if (size_ == capacity_) [[unlikely]]
      Grow();
    data_[size_++] = e;
  }
  const uint64_t* begin() const { return data_; }
  const uint64_t* end() const { return data_ + size_; }
  size_t size() const { return size_; }
  void Clear() { size_ = 0; }

 private:
  __attribute__((noinline)) void Grow() {
    capacity_ = std::max<size_t>(1024, 2 * capacity_);
    void* grown = std::realloc(data_, capacity_ * sizeof(uint64_t));
    CARTO_CHECK(grown != nullptr);
    data_ = static_cast<uint64_t*>(grown);
  }
  uint64_t* data_ = nullptr;
  size_t size_ = 0;
  size_t capacity_ = 0;
};

// One pruned wave keeping the labels of a cell's K nearest robots (plus those
// within delta of them), in S >= K + 1 slots per cell. bound_cells: no path
// is longer (else the pass reports an overflow).
template <typename Codec, int S>
PassOutput PrunedPass(const Grid2D<uint8_t>& passable, std::span<const CellIndex> robots,
                      std::span<const Frontier> frontiers, int k_labels, double bound_cells,
                      int64_t delta) {
  using T = typename Codec::T;
  constexpr T kEmpty = Codec::kEmpty;
  constexpr T kBlocked = Codec::kBlocked;
  const int n = static_cast<int>(robots.size());
  const int m = static_cast<int>(frontiers.size());
  PassOutput out;
  out.partial = CostMatrix(n, m);
  const int w = passable.width();
  const int h = passable.height();
  if (w == 0 || h == 0) return out;
  const double res = passable.limits().resolution();
  const int64_t bound_bucket = static_cast<int64_t>(bound_cells);

  // Padded layout as in wavefront.cpp: guard cells are blocked.
  const int64_t stride = int64_t{w} + 1;
  const int64_t padded_size = 1 + (int64_t{h} + 2) * stride;
  CARTO_CHECK(padded_size < (int64_t{1} << 32));
  auto pad = [stride](int i, int j) {
    return static_cast<uint32_t>(1 + (int64_t{j} + 1) * stride + i);
  };
  thread_local std::vector<T> slots;
  thread_local std::array<Bucket, kRing> ring;
  // Every slot is written once: slot 0 says blocked or empty, the rest empty.
  if (slots.size() < static_cast<size_t>(padded_size) * S) {
    slots.resize(static_cast<size_t>(padded_size) * S);
  }
  T* const cells = slots.data();
  auto fill = [cells](int64_t from, int64_t to, const uint8_t* open) {
    for (int64_t p = from; p < to; ++p) {
      T* L = cells + p * S;
      L[0] = open != nullptr && open[p - from] ? kEmpty : kBlocked;
      for (int s = 1; s < S; ++s) L[s] = kEmpty;
    }
  };
  fill(0, pad(0, 0), nullptr);
  for (int j = 0; j < h; ++j) {
    fill(pad(0, j), pad(0, j) + w, &passable.at(0, j));
    fill(pad(0, j) + w, pad(0, j) + w + 1, nullptr);  // The guard column.
  }
  fill(pad(0, h), padded_size, nullptr);
  for (Bucket& bucket : ring) bucket.Clear();

  int64_t pending = 0;
  bool overflow = false;
  uint32_t pruned = 0;
  // An entry: cell, robot and the slot it was put in (a hint: an eviction may move it).
  auto push = [&](uint32_t q, int r, int s, int64_t key) __attribute__((always_inline)) {
    ring[(key >> kFracBits) & (kRing - 1)].Push(uint64_t{q} | (uint64_t(r) << 32) |
                                                (uint64_t(s) << 40));
    ++pending;
  };
  // Offers `label` (robot r, key nd) to cell q.
  auto relax = [&](uint32_t q, int r, T label) __attribute__((always_inline)) {
    T* L = cells + int64_t{q} * S;
    if (L[0] == kBlocked) return;
    const int64_t nd = Codec::Key(label);
    const int64_t needed = nd - delta;
    int better = 0;
    for (int s = 0; s < S; ++s) {
      const T v = L[s];
      if (v == kEmpty) {  // r is not here and there is room.
        L[s] = label;
        push(q, r, s, nd);
        return;
      }
      const int64_t key = Codec::Key(v);
      if (Codec::Robot(v) == r) {
        if (nd >= key) return;
        L[s] = label;
        if ((key >> kFracBits) != (nd >> kFracBits)) push(q, r, s, nd);
        return;
      }
      better += key <= needed;
      if (better >= k_labels) {  // K robots closer by delta: not needed here.
        pruned |= uint32_t{1} << r;
        return;
      }
    }
    // Full: replace the farthest label if K others are closer than it by delta.
    std::array<int64_t, S> keys;
    int far = 0;
    for (int s = 0; s < S; ++s) {
      keys[s] = Codec::Key(L[s]);
      far = keys[s] > keys[far] ? s : far;
    }
    const int64_t limit = keys[far] - delta;
    int closer = nd <= limit;
    for (int s = 0; s < S; ++s) closer += s != far && keys[s] <= limit;
    if (closer < k_labels) {
      overflow = true;  // Too many near-ties for S slots.
      return;
    }
    pruned |= uint32_t{1} << Codec::Robot(L[far]);
    L[far] = label;
    push(q, r, far, nd);
  };

  for (int r = 0; r < n; ++r) {
    const CellIndex& c = robots[r];
    if (!passable.Contains(c) || !passable.at(c)) continue;
    relax(pad(c.x(), c.y()), r, static_cast<T>(r));
  }

  const int64_t up = stride;
  int64_t settled = 0;
  for (int64_t k = 0; pending > 0 && !overflow; ++k) {
    Bucket& bucket = ring[k & (kRing - 1)];
    const uint64_t* const entries = bucket.begin();
    const size_t count = bucket.size();
    for (size_t i = 0; i < count; ++i) {
      // The bucket is in push order, not memory order: the cells of a few
      // entries ahead are fetched now (their row and the rows above and
      // below), so the loads below rarely wait for memory (kernels3: the load
      // of the popped cell's slots was 12 % of the pass).
      if (i + kPrefetchAhead < count) {
        const uint32_t ahead = static_cast<uint32_t>(entries[i + kPrefetchAhead]);
        __builtin_prefetch(cells + int64_t{ahead} * S);
        __builtin_prefetch(cells + (int64_t{ahead} + up) * S);
        __builtin_prefetch(cells + (int64_t{ahead} - up) * S);
      }
      const uint64_t e = entries[i];
      const uint32_t p = static_cast<uint32_t>(e);
      const int r = static_cast<int>((e >> 32) & 0xFF);
      const T* L = cells + int64_t{p} * S;
      int s = static_cast<int>(e >> 40);
      if (L[s] == kEmpty || Codec::Robot(L[s]) != r) [[unlikely]] {
        s = 0;
        while (s < S && L[s] != kEmpty && Codec::Robot(L[s]) != r) ++s;
        if (s == S || L[s] == kEmpty) continue;  // Replaced by closer robots.
      }
      const T label = L[s];
      if ((Codec::Key(label) >> kFracBits) != k) continue;  // Stale: moved to an earlier bucket.
      ++settled;
      const bool east = cells[int64_t{p + 1} * S] != kBlocked;
      const bool west = cells[int64_t{p - 1} * S] != kBlocked;
      const bool north = cells[int64_t{p + up} * S] != kBlocked;
      const bool south = cells[int64_t{p - up} * S] != kBlocked;
      const T straight = label + Codec::kStep;
      const T diagonal = label + Codec::kDiag;
      relax(p + 1, r, straight);
      relax(p - 1, r, straight);
      relax(p + up, r, straight);
      relax(p - up, r, straight);
      if (east || north) relax(p + up + 1, r, diagonal);
      if (west || north) relax(p + up - 1, r, diagonal);
      if (east || south) relax(p - up + 1, r, diagonal);
      if (west || south) relax(p - up - 1, r, diagonal);
    }
    pending -= static_cast<int64_t>(bucket.size());
    bucket.Clear();
    if (k > bound_bucket) overflow = true;  // A path longer than the bound.
  }
  out.settled = settled;
  out.overflow = overflow;
  out.pruned = pruned;
  if (overflow) return out;

  const double scale = res / static_cast<double>(kStraight);
  for (int j = 0; j < m; ++j) {
    for (const CellIndex& c : frontiers[j].cells) {
      if (!passable.Contains(c)) continue;
      const T* L = cells + int64_t{pad(c.x(), c.y())} * S;
      for (int s = 0; s < S && L[s] != kEmpty && L[s] != kBlocked; ++s) {
        float& cost = out.partial.at(Codec::Robot(L[s]), j);
        const double d = static_cast<double>(Codec::Key(L[s]));
        cost = std::min(cost, static_cast<float>(d * scale));
      }
    }
  }
  return out;
}

template <typename Codec>
PassOutput RunPassAs(const Grid2D<uint8_t>& passable, std::span<const CellIndex> robots,
                     std::span<const Frontier> frontiers, int k_labels, double bound_cells,
                     int64_t delta) {
  auto run = [&]<int S>(int k) {
    return PrunedPass<Codec, S>(passable, robots, frontiers, k, bound_cells, delta);
  };
  if (k_labels <= 1) return run.template operator()<2>(1);
  if (k_labels <= 2) return run.template operator()<3>(2);
  if (k_labels <= 4) return run.template operator()<6>(4);
  return run.template operator()<10>(std::min(k_labels, 8));
}

PassOutput RunPass(const Grid2D<uint8_t>& passable, std::span<const CellIndex> robots,
                   std::span<const Frontier> frontiers, int k_labels) {
  // delta: two float ulps at a bound of every path (twice the grid's
  // perimeter, rounded up to a power of two of metres); a longer path makes
  // the pass report an overflow (then the reference decides).
  const double res = passable.limits().resolution();
  const double bound_m = std::exp2(
      std::ceil(std::log2(std::max(1.0, 2.0 * (passable.width() + passable.height()) * res))));
  const double bound_cells = bound_m / res;
  const double ulp = std::exp2(std::floor(std::log2(bound_m)) - 23);
  const int64_t delta =
      static_cast<int64_t>(std::ceil(2.0 * ulp / res * static_cast<double>(kStraight)));
  const int n = static_cast<int>(robots.size());
  if (n <= NarrowLabel::kMaxRobots && bound_cells < NarrowLabel::kMaxCells) {
    return RunPassAs<NarrowLabel>(passable, robots, frontiers, k_labels, bound_cells, delta);
  }
  if (bound_cells < WideLabel::kMaxCells) {
    return RunPassAs<WideLabel>(passable, robots, frontiers, k_labels, bound_cells, delta);
  }
  PassOutput out;
  out.overflow = true;
  return out;
}

}  // namespace

MinPosPartialCosts PrunedMinPosCosts(const Grid2D<uint8_t>& passable,
                                     std::span<const CellIndex> robot_cells,
                                     std::span<const Frontier> frontiers, int labels) {
  MinPosPartialCosts p;
  p.labels = std::clamp(labels, 1, 8);
  if (robot_cells.size() > static_cast<size_t>(kMaxRobots)) return p;
  PassOutput pass = RunPass(passable, robot_cells, frontiers, p.labels);
  p.settled_labels = pass.settled;
  if (pass.overflow) return p;
  p.ok = true;
  p.costs = std::move(pass.partial);
  p.exact_rows = ~pass.pruned;
  return p;
}

bool IsExactMinPosDecision(const MinPosPartialCosts& p, int robot,
                           const Result<Assignment>& decision) {
  if (!p.ok) return false;
  // Every rank below K and its cost is exact; ranks >= K read >= K. A robot
  // never pruned has its exact row: no frontier in it is no frontier.
  if (decision.ok()) return decision->rank < p.labels;
  return decision.status().code() == StatusCode::kNotFound && (p.exact_rows >> robot & 1) != 0;
}

MinPosRanksResult AssignMinPosAll(const Grid2D<uint8_t>& passable,
                                  std::span<const CellIndex> robot_cells,
                                  std::span<const Frontier> frontiers,
                                  const MinPosRanksOptions& options) {
  const int n = static_cast<int>(robot_cells.size());
  MinPosRanksResult result;
  result.decisions.assign(n, NotFoundError("undecided"));
  std::vector<bool> open(n, true);
  int left = n;
  const int max_labels = std::min(options.max_labels, 8);
  for (int k = std::max(1, options.first_labels);
       left > 0 && n <= kMaxRobots && k <= max_labels && k < n; k *= 2) {
    const MinPosPartialCosts pass = PrunedMinPosCosts(passable, robot_cells, frontiers, k);
    ++result.passes;
    result.last_labels = k;
    result.settled_labels += pass.settled_labels;
    if (!pass.ok) continue;  // More slots next time.
    for (int i = 0; i < n; ++i) {
      if (!open[i]) continue;
      Result<Assignment> a = AssignMinPos(pass.costs, i, frontiers);
      if (IsExactMinPosDecision(pass, i, a)) {
        result.decisions[i] = std::move(a);
        open[i] = false;
        --left;
      }
    }
  }
  if (left > 0) {
    const CostMatrix full = CostsFromRobotWavefronts(passable, robot_cells, frontiers);
    for (int i = 0; i < n; ++i) {
      if (!open[i]) continue;
      result.decisions[i] = AssignMinPos(full, i, frontiers);
      ++result.reference_robots;
    }
  }
  return result;
}

}  // namespace cartomatic::exploration
