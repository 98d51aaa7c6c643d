#include "gcs_server/http/live_write_queue.h"

#include <algorithm>
#include <iterator>
#include <utility>

#include "shared/core/status.h"

namespace cartomatic::gcs {

void LiveWriteQueue::PushFleet(std::shared_ptr<const std::string> json_text) {
  // Any fleet frame that is not yet on the wire is stale now.
  for (size_t i = FirstWaiting(); i < frames_.size(); ++i) {
    if (frames_[i].kind == Kind::kFleet) {
      bytes_queued_ += json_text->size();
      bytes_queued_ -= frames_[i].data->size();
      frames_[i].data = std::move(json_text);
      return;
    }
  }
  bytes_queued_ += json_text->size();
  frames_.push_back({std::move(json_text), false, Kind::kFleet});
}

bool LiveWriteQueue::PushLive(std::shared_ptr<const std::string> data, bool binary) {
  if (live_queued_ >= live_limit_ || bytes_queued_ + data->size() > byte_limit_) return false;
  ++live_queued_;
  bytes_queued_ += data->size();
  frames_.push_back({std::move(data), binary, Kind::kLive});
  return true;
}

bool LiveWriteQueue::PushSnapshot(std::shared_ptr<const std::string> data, bool binary) {
  Frame frame{std::move(data), binary, Kind::kSnapshot};
  if (bytes_queued_ + frame.data->size() > byte_limit_) return false;
  if (Counted(frame)) {
    if (live_queued_ >= live_limit_) return false;
    ++live_queued_;
  }
  bytes_queued_ += frame.data->size();
  frames_.push_back(std::move(frame));
  return true;
}

void LiveWriteQueue::DropSuperseded() {
  const auto first =
      frames_.begin() + static_cast<std::ptrdiff_t>(std::min(FirstWaiting(), frames_.size()));
  frames_.erase(std::remove_if(first, frames_.end(),
                               [](const Frame& f) { return f.binary || f.kind == Kind::kFleet; }),
                frames_.end());
  CountLive();
}

void LiveWriteQueue::DropWaiting() {
  frames_.resize(std::min(FirstWaiting(), frames_.size()));
  CountLive();
}

const LiveWriteQueue::Frame* LiveWriteQueue::StartWrite() {
  if (writing_ || frames_.empty()) return nullptr;
  writing_ = true;
  return &frames_.front();
}

void LiveWriteQueue::FinishWrite() {
  CARTO_CHECK(writing_ && !frames_.empty());
  writing_ = false;
  if (Counted(frames_.front())) --live_queued_;
  bytes_queued_ -= frames_.front().data->size();
  frames_.pop_front();
}

void LiveWriteQueue::CountLive() {
  live_queued_ = static_cast<size_t>(std::count_if(frames_.begin(), frames_.end(), Counted));
  bytes_queued_ = 0;
  for (const Frame& f : frames_) bytes_queued_ += f.data->size();
}

}  // namespace cartomatic::gcs
