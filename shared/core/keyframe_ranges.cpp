#include "shared/core/keyframe_ranges.h"

#include <algorithm>
#include <iterator>

namespace cartomatic {

bool SeqSet::Insert(uint32_t seq) {
  if (Contains(seq)) return false;
  const uint64_t s = seq;
  auto next = intervals_.upper_bound(seq);  // First interval starting after seq.
  const bool joins_next = next != intervals_.end() && next->first == s + 1;
  if (next != intervals_.begin()) {
    auto prev = std::prev(next);
    if (prev->second == s) {  // Extends the previous interval.
      prev->second = s + 1;
      if (joins_next) {
        prev->second = next->second;
        intervals_.erase(next);
      }
      ++size_;
      return true;
    }
  }
  if (joins_next) {
    const uint64_t end = next->second;
    intervals_.erase(next);
    intervals_[seq] = end;
  } else {
    intervals_[seq] = s + 1;
  }
  ++size_;
  return true;
}

bool SeqSet::Contains(uint32_t seq) const {
  auto it = intervals_.upper_bound(seq);
  if (it == intervals_.begin()) return false;
  return std::prev(it)->second > seq;
}

std::vector<SeqRange> SeqSet::Missing(uint32_t end, size_t max_ranges, size_t max_seqs) const {
  std::vector<SeqRange> out;
  uint64_t cursor = 0;
  size_t budget = max_seqs;
  auto gap = [&](uint64_t from, uint64_t to) {
    if (to <= from || out.size() >= max_ranges || budget == 0) return;
    const uint64_t n = std::min<uint64_t>(to - from, budget);
    out.push_back(SeqRange{static_cast<uint32_t>(from), static_cast<uint32_t>(n)});
    budget -= static_cast<size_t>(n);
  };
  for (const auto& [first, last] : intervals_) {
    if (first >= end) break;
    gap(cursor, first);
    cursor = std::max<uint64_t>(cursor, last);
  }
  gap(cursor, end);
  return out;
}

size_t SeqSet::MissingCount(uint32_t end) const {
  size_t have = 0;
  for (const auto& [first, last] : intervals_) {
    if (first >= end) break;
    have += static_cast<size_t>(std::min<uint64_t>(last, end) - first);
  }
  return static_cast<size_t>(end) - have;
}

}  // namespace cartomatic
