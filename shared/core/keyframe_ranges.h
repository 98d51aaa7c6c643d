// Which keyframes of a robot a side holds, as ranges of sequence numbers: the
// vocabulary of the keyframe upload (issue 13 item 5, docs/protocol.md
// "KeyframeRequest"). The station keeps a SeqSet of what it has stored per
// robot and asks for the gaps below what the robot says it has recorded; the
// robot re-sends them from its journal. Pure value types, no I/O.
#ifndef CARTOMATIC_SHARED_CORE_KEYFRAME_RANGES_H_
#define CARTOMATIC_SHARED_CORE_KEYFRAME_RANGES_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

namespace cartomatic {

// Sequence numbers [first, first + count). count >= 1 in a request.
struct SeqRange {
  uint32_t first = 0;
  uint32_t count = 0;
  uint64_t end() const { return static_cast<uint64_t>(first) + count; }
  bool operator==(const SeqRange&) const = default;
};

// The station asks one robot for these keyframes (KeyframeRequest on the wire).
struct KeyframeRequest {
  int robot = 0;
  std::vector<SeqRange> ranges;  // Ascending, disjoint, at most kMaxRequestRanges.
};
inline constexpr size_t kMaxRequestRanges = 16;  // The IDL's MAX_REQUEST_RANGES.

// A set of sequence numbers kept as disjoint intervals (a robot's keyframes
// arrive mostly in order, so the set stays a handful of intervals).
class SeqSet {
 public:
  // Adds `seq`; false if it was there already (a duplicate).
  bool Insert(uint32_t seq);
  bool Contains(uint32_t seq) const;
  size_t size() const { return size_; }
  // Numbers in [0, end) not in the set, ascending: at most `max_ranges`
  // ranges and `max_seqs` numbers in all (the last range cut short).
  std::vector<SeqRange> Missing(uint32_t end, size_t max_ranges, size_t max_seqs) const;
  // How many of [0, end) are missing.
  size_t MissingCount(uint32_t end) const;

 private:
  std::map<uint32_t, uint64_t> intervals_;  // first -> one past the last.
  size_t size_ = 0;
};

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_KEYFRAME_RANGES_H_
