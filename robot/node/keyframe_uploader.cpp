#include "robot/node/keyframe_uploader.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace cartomatic::node {

Status ValidateKeyframeUploaderOptions(const KeyframeUploaderOptions& o) {
  if (!(o.rate > 0.0) || !std::isfinite(o.rate)) {
    return InvalidArgumentError("upload rate " + std::to_string(o.rate) + " must be positive");
  }
  if (!(o.burst >= 1.0) || !std::isfinite(o.burst)) {
    return InvalidArgumentError("upload burst " + std::to_string(o.burst) + " must be >= 1");
  }
  if (o.max_queue == 0) return InvalidArgumentError("upload queue must hold at least one");
  return Status::Ok();
}

KeyframeUploader::KeyframeUploader(const KeyframeUploaderOptions& options) : options_(options) {
  CARTO_CHECK(ValidateKeyframeUploaderOptions(options).ok());
}

RequestOutcome KeyframeUploader::OnRequest(const std::vector<SeqRange>& ranges, uint32_t recorded) {
  RequestOutcome out;
  for (const SeqRange& r : ranges) {
    const uint64_t end = r.end();
    if (end > recorded)
      out.beyond += static_cast<size_t>(end - std::max<uint64_t>(r.first, recorded));
    for (uint64_t s = r.first; s < std::min<uint64_t>(end, recorded); ++s) {
      const uint32_t seq = static_cast<uint32_t>(s);
      if (queued_.count(seq)) {
        ++out.duplicates;
      } else if (queue_.size() >= options_.max_queue) {
        ++out.overflow;
      } else {
        queue_.push_back(seq);
        queued_.insert(seq);
        ++out.queued;
      }
    }
  }
  return out;
}

std::vector<uint32_t> KeyframeUploader::Take(Time now) {
  if (!started_) {
    started_ = true;
    tokens_ = options_.burst;
  } else if (now > last_) {
    tokens_ = std::min(options_.burst, tokens_ + options_.rate * ToSeconds(now - last_));
  }
  last_ = std::max(last_, now);
  std::vector<uint32_t> out;
  while (!queue_.empty() && tokens_ >= 1.0) {
    out.push_back(queue_.front());
    queued_.erase(queue_.front());
    queue_.pop_front();
    tokens_ -= 1.0;
  }
  sent_ += out.size();
  return out;
}

}  // namespace cartomatic::node
