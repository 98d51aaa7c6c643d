#include "gcs_server/station/keyframe_ledger.h"

#include <algorithm>

namespace cartomatic::gcs {

KeyframeLedger::KeyframeLedger(std::vector<int> robots, const KeyframeLedgerOptions& options)
    : options_(options) {
  for (int r : robots) robots_[r];
}

bool KeyframeLedger::Accept(int robot, uint32_t seq) {
  auto it = robots_.find(robot);
  if (it == robots_.end()) return false;
  if (!it->second.stored.Insert(seq)) {
    ++duplicates_;
    return false;
  }
  return true;
}

void KeyframeLedger::OnRecorded(int robot, uint32_t recorded) {
  auto it = robots_.find(robot);
  if (it == robots_.end()) return;
  it->second.recorded = std::max(it->second.recorded, recorded);
  it->second.reported = true;
}

std::vector<KeyframeRequest> KeyframeLedger::DueRequests(Time now) {
  std::vector<KeyframeRequest> out;
  for (auto& [id, r] : robots_) {
    if (now < r.next_request) continue;
    std::vector<SeqRange> missing =
        r.stored.Missing(r.recorded, std::min(options_.max_request_ranges, kMaxRequestRanges),
                         options_.max_request_keyframes);
    if (missing.empty()) continue;
    out.push_back(KeyframeRequest{id, std::move(missing)});
    r.next_request = now + options_.request_period;
    ++requests_;
  }
  return out;
}

std::vector<KeyframeCount> KeyframeLedger::Counts() const {
  std::vector<KeyframeCount> out;
  for (const auto& [id, r] : robots_) {
    out.push_back(
        KeyframeCount{id, r.recorded, r.stored.size(), r.stored.MissingCount(r.recorded)});
  }
  return out;
}

bool KeyframeLedger::Complete() const {
  return std::all_of(robots_.begin(), robots_.end(), [](const auto& entry) {
    return entry.second.reported && entry.second.stored.MissingCount(entry.second.recorded) == 0;
  });
}

}  // namespace cartomatic::gcs
