// The robot's journal of full-resolution RGB-D keyframes and their
// end-of-run upload (issue 14 §4, docs/map3d.md "The end-of-run flush"):
// during the mission the robot sends each RGB-D keyframe decimated
// (rgbd_keyframer.h, ≈ 40 kB/s); it keeps the same keyframe at the camera's
// full resolution here and, once the mission is over (a final mode), sends
// them all at a bounded byte rate, so the station builds the mission's final
// 3D map from them at its best poses. The upload is a token bucket in bytes
// (the keyframe uploader's scheme, keyframe_uploader.h, counted in bytes
// because a 640 x 480 keyframe is ~1 MB): a keyframe goes out when the bucket
// is not in debt, and its size is then taken from it, so a frame bigger
// than the burst still goes out and the average rate holds.
//
// Bounded memory: at most max_bytes of frames; beyond, the oldest keyframe
// is dropped and counted (its decimated copy reached the station already).
// Only keyframes the keyframer decimated are journaled (a camera at or below
// the sent width has nothing more to give).
//
// Pure: no I/O, driven by the times it is given; not thread-safe.
#ifndef CARTOMATIC_ROBOT_NODE_RGBD_JOURNAL_H_
#define CARTOMATIC_ROBOT_NODE_RGBD_JOURNAL_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "shared/core/rgbd.h"
#include "shared/core/status.h"
#include "shared/core/time.h"

namespace cartomatic::node {

struct RgbdJournalOptions {
  bool enabled = true;
  // Frame bytes kept (depth 2 B + colour 3 B a pixel: 1.5 MB at 640 x 480).
  size_t max_bytes = size_t{256} << 20;
  double upload_bytes_per_s = 1.0e6;  // End-of-run upload, average (8 Mbit/s).
  double burst_bytes = 2.0e6;         // Bucket size.
};

Status ValidateRgbdJournalOptions(const RgbdJournalOptions& options);

// Raw bytes of a keyframe's images (what max_bytes counts).
size_t RgbdFrameBytes(const RgbdFrame& frame);

struct RgbdJournalStats {
  uint64_t kept = 0;      // Journaled.
  uint64_t dropped = 0;   // Oldest, over max_bytes.
  uint64_t uploaded = 0;  // Handed out by TakeUpload.
  uint64_t uploaded_bytes = 0;
  size_t held = 0;  // Waiting.
  size_t held_bytes = 0;
};

class RgbdJournal {
 public:
  // REQUIRES: ValidateRgbdJournalOptions(options).ok().
  explicit RgbdJournal(const RgbdJournalOptions& options = {});

  // Keeps `full` (the keyframer's full-resolution copy of a keyframe) when
  // it is wider than the `sent_width` image the station got.
  void Keep(RgbdKeyframe full, int sent_width);
  // The keyframes to send now (oldest first), as many as the byte bucket
  // allows at `now` (the first call starts the bucket full).
  std::vector<RgbdKeyframe> TakeUpload(Time now);
  bool empty() const { return held_.empty(); }
  const RgbdJournalStats& stats() const { return stats_; }

 private:
  RgbdJournalOptions options_;
  std::deque<RgbdKeyframe> held_;
  double tokens_ = 0.0;
  std::optional<Time> last_;
  RgbdJournalStats stats_;
};

}  // namespace cartomatic::node

#endif  // CARTOMATIC_ROBOT_NODE_RGBD_JOURNAL_H_
