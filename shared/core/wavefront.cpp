// Wavefront propagation as an exact Dijkstra with a bucket queue (Dial 1969).
//
// The graph: passable cells, 4- or 8-connected. A straight step costs 1 cell, a
// diagonal step sqrt(2) cells and is allowed unless both cells it passes
// between are blocked (otherwise the wave would leak through a one-cell
// diagonal wall). Edges are symmetric, so the distance from A to B equals the
// distance from B to A: MinPos may propagate from robots instead of frontiers
// (robot/exploration/cost_matrix.h).
//
// Keys are fixed point, kFracBits fractional bits of a cell, so path lengths
// are sums of two integer step costs: exact, associative and therefore
// independent of the order cells are processed in. Any correct Dijkstra over
// this graph returns bit-identical values (wavefront_test.cpp checks it against
// a binary-heap Dijkstra); the rounding of sqrt(2) costs < 1.2e-11 cells a step.
//
// Why popping a bucket in any order is exact. Bucket k holds the cells whose
// tentative key lies in [k, k + 1) cells, and the cheapest edge costs exactly
// one bucket width. Claim: when bucket k is reached, every cell with true
// distance D < k + 1 has key D, so every key in bucket k is exact. Induction on
// k: below 1 there are only sources (key 0). Any other v with D(v) < k + 1 has
// a predecessor u on a shortest path with D(u) <= D(v) - 1 < k, so u had its
// exact key when bucket floor(D(u)) < k was reached, was popped there and
// relaxed v to D(v). Relaxing a cell of bucket k yields keys >= k + 1, so nothing is added
// to the bucket being popped, and keys < k + 1 + sqrt(2) < k + 3: a ring of 4
// buckets suffices. A width equal to (not below) the minimal edge cost is
// enough because keys are integers and a straight step is exactly one width.
//
// Consequences used below: (1) when propagation stops inside bucket k (stop_at
// popped, or max_distance passed), every key in buckets <= k is exact and every
// larger key is only an upper bound, so those cells are reported kUnreached;
// (2) each cell is queued at most once per bucket (a decrease inside the same
// bucket does not re-queue), so entries whose key moved to an earlier bucket
// are the only stale ones.
#include "shared/core/wavefront.h"

#include <array>
#include <cmath>
#include <vector>

namespace cartomatic {
namespace {

constexpr int kFracBits = 32;
constexpr int64_t kStraight = int64_t{1} << kFracBits;
constexpr int64_t kDiagonal = 6074001000;  // round(sqrt(2) * 2^32).
constexpr int64_t kBlocked = -1;           // Never improves: every key is >= 0.
constexpr int64_t kOpen = std::numeric_limits<int64_t>::max();
constexpr int kRing = 4;  // Buckets k, k + 1, k + 2 live at once (see above).

}  // namespace

Wavefront Wavefront::Propagate(const Grid2D<uint8_t>& passable, std::span<const CellIndex> sources,
                               const WavefrontOptions& options, std::optional<CellIndex> stop_at) {
  Wavefront result;
  result.distance_ = Grid2D<float>(passable.limits(), kUnreached);
  const int w = passable.width();
  const int h = passable.height();
  if (w == 0 || h == 0) return result;

  // Padded layout: a guard column (shared by the right end of a row and the
  // left end of the next) and a guard row below and above, so neighbour
  // offsets need no bounds checks. Cell (i, j) lives at 1 + (j + 1) * stride + i.
  const int64_t stride = int64_t{w} + 1;
  const int64_t padded_size = 1 + (int64_t{h} + 2) * stride;
  CARTO_CHECK(padded_size < (int64_t{1} << 32));
  auto pad = [stride](int i, int j) {
    return static_cast<uint32_t>(1 + (int64_t{j} + 1) * stride + i);
  };
  // Scratch reused by the calls on this thread: a planning round propagates
  // one wave per robot, and a fresh megabyte-sized buffer each time costs more
  // in page faults than the propagation itself on small maps.
  thread_local std::vector<int64_t> key;
  thread_local std::array<std::vector<uint32_t>, kRing> ring;
  key.assign(static_cast<size_t>(padded_size), kBlocked);
  for (std::vector<uint32_t>& bucket : ring) bucket.clear();
  for (int j = 0; j < h; ++j) {
    const uint8_t* in = &passable.at(0, j);
    int64_t* out = &key[pad(0, j)];
    for (int i = 0; i < w; ++i) out[i] = in[i] ? kOpen : kBlocked;
  }

  int64_t pending = 0;
  for (const CellIndex& s : sources) {
    if (!passable.Contains(s) || !passable.at(s)) continue;
    const uint32_t p = pad(s.x(), s.y());
    if (key[p] == 0) continue;  // Duplicate source.
    key[p] = 0;
    ring[0].push_back(p);
    ++pending;
  }
  int64_t stop = -1;
  if (stop_at && passable.Contains(*stop_at) && passable.at(*stop_at)) {
    stop = pad(stop_at->x(), stop_at->y());
  }
  // Buckets are processed while their lower bound is within max_distance.
  const double max_cells = options.max_distance / passable.limits().resolution();

  auto relax = [&](uint32_t q, int64_t nd) {
    const int64_t old = key[q];
    if (nd >= old) return;  // Also rejects blocked cells.
    key[q] = nd;
    const int64_t b = nd >> kFracBits;
    if (old != kOpen && (old >> kFracBits) == b) return;  // Already queued there.
    ring[b % kRing].push_back(q);
    ++pending;
  };

  const int64_t up = stride;
  int64_t k = 0;
  int64_t settled = 0;
  bool stopped = false;
  while (pending > 0 && !stopped && static_cast<double>(k) <= max_cells) {
    std::vector<uint32_t>& bucket = ring[k % kRing];
    // Relaxations push into buckets k + 1 and k + 2 only, never into this one.
    for (const uint32_t p : bucket) {
      const int64_t d = key[p];
      if ((d >> kFracBits) != k) continue;  // Stale: moved to an earlier bucket.
      ++settled;
      if (static_cast<int64_t>(p) == stop) {
        stopped = true;
        break;
      }
      relax(p + 1, d + kStraight);
      relax(p - 1, d + kStraight);
      relax(p + up, d + kStraight);
      relax(p - up, d + kStraight);
      if (options.eight_connected) {
        const bool east = key[p + 1] >= 0, west = key[p - 1] >= 0;
        const bool north = key[p + up] >= 0, south = key[p - up] >= 0;
        if (east || north) relax(p + up + 1, d + kDiagonal);
        if (west || north) relax(p + up - 1, d + kDiagonal);
        if (east || south) relax(p - up + 1, d + kDiagonal);
        if (west || south) relax(p - up - 1, d + kDiagonal);
      }
    }
    if (stopped) break;
    pending -= static_cast<int64_t>(bucket.size());
    bucket.clear();
    ++k;
  }

  // Keys in buckets <= k are exact (see the file comment); larger ones are
  // upper bounds of cells the propagation did not finish.
  const double scale = passable.limits().resolution() / static_cast<double>(kStraight);
  for (int j = 0; j < h; ++j) {
    const int64_t* in = &key[pad(0, j)];
    float* out = &result.distance_.at(0, j);
    for (int i = 0; i < w; ++i) {
      const int64_t d = in[i];
      if (d >= 0 && d != kOpen && (d >> kFracBits) <= k) {
        out[i] = static_cast<float>(static_cast<double>(d) * scale);
      }
    }
  }
  result.settled_ = settled;
  return result;
}

}  // namespace cartomatic
