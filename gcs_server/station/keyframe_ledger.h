// Which keyframes of a mission the station has stored, per robot, and which
// it lacks (issue 13 item 5, docs/protocol.md "KeyframeRequest"): each
// keyframe is stored exactly once, duplicates by (robot, seq) ignored; the
// robots say how many they have recorded (RobotState.keyframes_recorded) and
// the ledger turns the gaps into bounded, rate-limited requests. Pure, driven
// by the times it is given (the station clock), no I/O, not thread-safe (the
// station's lock guards it).
#ifndef CARTOMATIC_GCS_SERVER_STATION_KEYFRAME_LEDGER_H_
#define CARTOMATIC_GCS_SERVER_STATION_KEYFRAME_LEDGER_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <vector>

#include "shared/core/keyframe_ranges.h"
#include "shared/core/time.h"

namespace cartomatic::gcs {

struct KeyframeLedgerOptions {
  // A robot is asked at most once per period (station clock): the answer to a
  // request (max_request_keyframes at the robot's upload rate, docs/node.md)
  // has arrived before the next one asks again.
  Duration request_period = std::chrono::seconds(2);
  size_t max_request_ranges = kMaxRequestRanges;
  size_t max_request_keyframes = 20;
};

// A robot's keyframes in a mission.
struct KeyframeCount {
  int robot = 0;
  uint32_t recorded = 0;  // What the robot says it has recorded (last seq + 1).
  size_t stored = 0;      // Distinct seqs stored.
  size_t missing = 0;     // Of [0, recorded) not stored.
};

class KeyframeLedger {
 public:
  explicit KeyframeLedger(std::vector<int> robots, const KeyframeLedgerOptions& options = {});

  // True if (robot, seq) is new and should be stored; false for a duplicate
  // or a robot outside the mission.
  bool Accept(int robot, uint32_t seq);
  // The robot's report (the highest one counts: a state may arrive late).
  void OnRecorded(int robot, uint32_t recorded);
  // A request for each robot with gaps whose period has passed, then not
  // again before `now + request_period`.
  std::vector<KeyframeRequest> DueRequests(Time now);

  bool TakesPart(int robot) const { return robots_.count(robot) > 0; }
  // Every robot of the mission, in id order.
  std::vector<KeyframeCount> Counts() const;
  // Every robot has stored all it reported (and reported at least once).
  bool Complete() const;
  uint64_t duplicates() const { return duplicates_; }
  uint64_t requests() const { return requests_; }

 private:
  struct Robot {
    SeqSet stored;
    uint32_t recorded = 0;
    bool reported = false;
    Time next_request{};
  };
  KeyframeLedgerOptions options_;
  std::map<int, Robot> robots_;
  uint64_t duplicates_ = 0;
  uint64_t requests_ = 0;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_STATION_KEYFRAME_LEDGER_H_
