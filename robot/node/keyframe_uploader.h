// The robot's side of the keyframe upload (issue 13 item 5, docs/node.md
// "Keeping the keyframes"): the station's KeyframeRequests become a queue of
// sequence numbers to re-send from the journal, each queued once however
// often it is asked for, drained by a token bucket at a bounded rate so that
// an upload never floods the link (the budget is in docs/protocol.md). Pure:
// driven by the times it is given (the adapter passes its wall clock, the
// link's time), no I/O, not thread-safe.
#ifndef CARTOMATIC_ROBOT_NODE_KEYFRAME_UPLOADER_H_
#define CARTOMATIC_ROBOT_NODE_KEYFRAME_UPLOADER_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <set>
#include <vector>

#include "shared/core/keyframe_ranges.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct KeyframeUploaderOptions {
  double rate = 10.0;       // Keyframes per second (≈ 22 kB/s of 2.2 kB keyframes).
  double burst = 5.0;       // Bucket size: keyframes sent at once after a pause.
  size_t max_queue = 1024;  // Seqs waiting; more are refused (the station asks again).
};

Status ValidateKeyframeUploaderOptions(const KeyframeUploaderOptions& options);

// What a request did.
struct RequestOutcome {
  size_t queued = 0;      // New in the queue.
  size_t duplicates = 0;  // Already queued.
  size_t beyond = 0;      // At or above what the robot has recorded: refused.
  size_t overflow = 0;    // Refused because the queue was full.
};

class KeyframeUploader {
 public:
  // REQUIRES: ValidateKeyframeUploaderOptions(options).ok().
  explicit KeyframeUploader(const KeyframeUploaderOptions& options = {});

  // Queues the requested seqs below `recorded` (one past the robot's last).
  RequestOutcome OnRequest(const std::vector<SeqRange>& ranges, uint32_t recorded);
  // The seqs to send now, oldest request first, as many as the bucket allows.
  std::vector<uint32_t> Take(Time now);

  size_t queued() const { return queue_.size(); }
  uint64_t sent() const { return sent_; }

 private:
  KeyframeUploaderOptions options_;
  std::deque<uint32_t> queue_;
  std::set<uint32_t> queued_;
  double tokens_ = 0.0;
  bool started_ = false;
  Time last_{};
  uint64_t sent_ = 0;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_KEYFRAME_UPLOADER_H_
