#include "robot/node/rgbd_journal.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <utility>

namespace cartomatic::node {

Status ValidateRgbdJournalOptions(const RgbdJournalOptions& o) {
  if (o.max_bytes == 0) return InvalidArgumentError("rgbd_journal.max_bytes must be positive");
  if (!(std::isfinite(o.upload_bytes_per_s) && o.upload_bytes_per_s > 0.0)) {
    return InvalidArgumentError("rgbd_journal.upload_bytes_per_s must be positive and finite");
  }
  if (!(std::isfinite(o.burst_bytes) && o.burst_bytes >= 0.0)) {
    return InvalidArgumentError("rgbd_journal.burst_bytes must be finite and not negative");
  }
  return Status::Ok();
}

size_t RgbdFrameBytes(const RgbdFrame& frame) {
  return frame.depth_mm.size() * sizeof(uint16_t) + frame.rgb.size();
}

RgbdJournal::RgbdJournal(const RgbdJournalOptions& options) : options_(options) {}

void RgbdJournal::Keep(RgbdKeyframe full, int sent_width) {
  if (!options_.enabled || full.frame.intrinsics.width <= sent_width) return;
  const size_t bytes = RgbdFrameBytes(full.frame);
  if (bytes > options_.max_bytes) {
    ++stats_.dropped;
    return;
  }
  while (!held_.empty() && stats_.held_bytes + bytes > options_.max_bytes) {
    stats_.held_bytes -= RgbdFrameBytes(held_.front().frame);
    held_.pop_front();
    ++stats_.dropped;
  }
  held_.push_back(std::move(full));
  stats_.held_bytes += bytes;
  stats_.held = held_.size();
  ++stats_.kept;
}

std::vector<RgbdKeyframe> RgbdJournal::TakeUpload(Time now) {
  if (!last_) {
    tokens_ = options_.burst_bytes;
  } else if (now > *last_) {
    const double dt = std::chrono::duration<double>(now - *last_).count();
    tokens_ = std::min(options_.burst_bytes, tokens_ + dt * options_.upload_bytes_per_s);
  }
  if (!last_ || now > *last_) last_ = now;
  std::vector<RgbdKeyframe> out;
  while (!held_.empty() && tokens_ >= 0.0) {
    const size_t bytes = RgbdFrameBytes(held_.front().frame);
    tokens_ -= static_cast<double>(bytes);
    stats_.held_bytes -= bytes;
    stats_.uploaded_bytes += bytes;
    ++stats_.uploaded;
    out.push_back(std::move(held_.front()));
    held_.pop_front();
  }
  stats_.held = held_.size();
  return out;
}

}  // namespace cartomatic::node
