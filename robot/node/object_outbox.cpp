#include "robot/node/object_outbox.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

namespace cartomatic::node {

Status ValidateObjectOutboxOptions(const ObjectOutboxOptions& o) {
  if (o.capacity == 0) return InvalidArgumentError("object outbox: capacity must be positive");
  if (!(o.crop_rate >= 0.0) || !std::isfinite(o.crop_rate)) {
    return InvalidArgumentError("object outbox: crop_rate must be finite and >= 0");
  }
  if (!(o.crop_burst >= 1.0) || !std::isfinite(o.crop_burst)) {
    return InvalidArgumentError("object outbox: crop_burst must be finite and >= 1");
  }
  return Status::Ok();
}

ObjectOutbox::ObjectOutbox(const ObjectOutboxOptions& options)
    : options_(options), tokens_(options.crop_burst) {
  CARTO_CHECK(ValidateObjectOutboxOptions(options).ok());
}

void ObjectOutbox::Push(ObjectDetection detection) {
  // Refill by the stamps' time; a stamp that goes back (a clock restart)
  // refills nothing.
  if (stamped_ && detection.stamp > last_stamp_) {
    tokens_ = std::min(options_.crop_burst,
                       tokens_ + options_.crop_rate * ToSeconds(detection.stamp - last_stamp_));
  }
  if (!stamped_ || detection.stamp > last_stamp_) last_stamp_ = detection.stamp;
  stamped_ = true;
  if (!detection.crop.empty()) {
    if (tokens_ >= 1.0) {
      tokens_ -= 1.0;
      ++stats_.crops;
    } else {
      detection.crop = RgbThumbnail{};
      ++stats_.crops_stripped;
    }
  }
  detection.seq = next_seq_++;
  ++stats_.pushed;
  queue_.push_back(std::move(detection));
  while (queue_.size() > options_.capacity) {
    queue_.pop_front();
    ++stats_.dropped;
  }
}

std::vector<ObjectDetection> ObjectOutbox::Take() {
  std::vector<ObjectDetection> out(std::make_move_iterator(queue_.begin()),
                                   std::make_move_iterator(queue_.end()));
  queue_.clear();
  return out;
}

}  // namespace cartomatic::node
