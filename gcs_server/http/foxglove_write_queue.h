// The write queue of one Foxglove WebSocket session: one frame in flight, a
// waiting frame of a latest-wins subscription replaced by its newer message
// (a slow client sees fewer poses, always the newest), every other frame
// bounded: with `limit` counted frames waiting, Push refuses and the session
// disconnects the client (the live socket's rule, live_write_queue.h).
// Snapshot frames (what a subscribe or the handshake sends) are not counted.
// A message data frame is the subscription's 13-byte header (`header`) in
// front of the message's payload, which every subscriber shares (`data`, the
// hub's buffer): one serialisation per message, no per-client copy.
//
// Not thread-safe: owned by one session and used on its strand only.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_WRITE_QUEUE_H_
#define CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_WRITE_QUEUE_H_

#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <string>

namespace cartomatic::gcs {

class FoxgloveWriteQueue {
 public:
  struct Frame {
    std::shared_ptr<const std::string> data;
    bool binary = false;
    uint64_t coalesce_key = 0;  // 0: never replaced.
    bool counted = true;
    std::string header;  // Written before data in the same message; may be empty.
  };

  explicit FoxgloveWriteQueue(size_t limit) : limit_(limit) {}

  // coalesce_key != 0 replaces a waiting frame of the same key in place.
  // False, nothing queued, when a counted frame would exceed the limit.
  [[nodiscard]] bool Push(std::shared_ptr<const std::string> data, bool binary,
                          uint64_t coalesce_key, bool counted, std::string header = {});
  // Drops waiting frames of `coalesce_key` (an unsubscribe).
  void DropKey(uint64_t coalesce_key);
  void DropWaiting();

  const Frame* StartWrite();  // nullptr when writing or empty.
  void FinishWrite();         // REQUIRES: writing().

  bool writing() const { return writing_; }
  size_t counted() const { return counted_; }
  size_t size() const { return frames_.size(); }

 private:
  size_t FirstWaiting() const { return writing_ ? 1 : 0; }

  const size_t limit_;
  std::deque<Frame> frames_;
  size_t counted_ = 0;
  bool writing_ = false;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_WRITE_QUEUE_H_
