#include "gcs_server/http/foxglove_write_queue.h"

#include <utility>

namespace cartomatic::gcs {

bool FoxgloveWriteQueue::Push(std::shared_ptr<const std::string> data, bool binary,
                              uint64_t coalesce_key, bool counted, std::string header) {
  if (coalesce_key != 0) {
    for (size_t i = FirstWaiting(); i < frames_.size(); ++i) {
      if (frames_[i].coalesce_key != coalesce_key) continue;
      frames_[i].data = std::move(data);
      frames_[i].binary = binary;
      frames_[i].header = std::move(header);
      return true;
    }
  }
  if (counted && counted_ >= limit_) return false;
  frames_.push_back({std::move(data), binary, coalesce_key, counted, std::move(header)});
  if (counted) ++counted_;
  return true;
}

void FoxgloveWriteQueue::DropKey(uint64_t coalesce_key) {
  for (size_t i = FirstWaiting(); i < frames_.size();) {
    if (frames_[i].coalesce_key == coalesce_key) {
      if (frames_[i].counted) --counted_;
      frames_.erase(frames_.begin() + static_cast<std::ptrdiff_t>(i));
    } else {
      ++i;
    }
  }
}

void FoxgloveWriteQueue::DropWaiting() {
  while (frames_.size() > FirstWaiting()) {
    if (frames_.back().counted) --counted_;
    frames_.pop_back();
  }
}

const FoxgloveWriteQueue::Frame* FoxgloveWriteQueue::StartWrite() {
  if (writing_ || frames_.empty()) return nullptr;
  writing_ = true;
  return &frames_.front();
}

void FoxgloveWriteQueue::FinishWrite() {
  if (frames_.front().counted) --counted_;
  frames_.pop_front();
  writing_ = false;
}

}  // namespace cartomatic::gcs
