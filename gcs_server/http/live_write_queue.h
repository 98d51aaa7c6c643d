// The write queue of one live WebSocket session (docs/api.md "WebSocket",
// style §13 "a bounded write queue"): one frame in flight at a time, fleet
// frames coalesced, every other live frame bounded. The session
// (websocket_session.h) owns the socket; this class only decides what is sent
// next, so that the policy is tested without one.
//
// The policy server.h promises its callers:
// - A newer fleet frame replaces the fleet frame still waiting; the frame in
//   flight is never touched. A slow client sees fewer, but always the newest,
//   fleet states.
// - Live frames (events, mission, coverage, frontiers, tiles, errors, pongs)
//   are never dropped: with `live_limit` of them queued, PushLive refuses and
//   the session disconnects the client, which resynchronises by reconnecting.
// - Snapshot frames (the answer to a subscribe) count too (issue 18: a client
//   that subscribes again and again without reading grew the server): their
//   texts against `live_limit` like live frames, their tile frames (one
//   snapshot of a large map may hold many) against `byte_limit` only.
// - Every queued frame, fleet frames included, counts against `byte_limit`;
//   beyond it PushLive and PushSnapshot refuse as well.
//
// Not thread-safe: owned by one session and used on its strand only.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_LIVE_WRITE_QUEUE_H_
#define CARTOMATIC_GCS_SERVER_HTTP_LIVE_WRITE_QUEUE_H_

#include <cstddef>
#include <deque>
#include <memory>
#include <string>

namespace cartomatic::gcs {

class LiveWriteQueue {
 public:
  enum class Kind {
    kFleet,     // Coalesced: a newer one replaces it while it waits.
    kLive,      // Counted against the limit.
    kSnapshot,  // The answer to a subscribe: texts counted, tiles in bytes only.
  };
  struct Frame {
    std::shared_ptr<const std::string> data;
    bool binary = false;
    Kind kind = Kind::kLive;
  };

  // `live_limit`: live frames and snapshot texts that may be queued (in
  // flight included); `byte_limit`: bytes of every frame queued.
  explicit LiveWriteQueue(size_t live_limit, size_t byte_limit = 64u << 20)
      : live_limit_(live_limit), byte_limit_(byte_limit) {}

  void PushFleet(std::shared_ptr<const std::string> json_text);
  // False, and nothing queued, when `live_limit` counted frames or
  // `byte_limit` bytes are queued already (the session then disconnects).
  [[nodiscard]] bool PushLive(std::shared_ptr<const std::string> data, bool binary);
  [[nodiscard]] bool PushSnapshot(std::shared_ptr<const std::string> data, bool binary);

  // A new subscription supersedes the tiles and the fleet frame still waiting
  // (the client asked from its own tiles_since); other texts stay queued.
  void DropSuperseded();
  // Drops every frame but the one in flight (the session is closing).
  void DropWaiting();

  // The next frame to write, now in flight; nullptr when a frame is in flight
  // already or none waits. The frame stays valid until FinishWrite().
  const Frame* StartWrite();
  // The frame in flight is done (written or failed) and leaves the queue.
  // REQUIRES: writing().
  void FinishWrite();

  bool writing() const { return writing_; }
  // Counted frames (live, snapshot texts) queued, the one in flight included
  // (for the log line), and the bytes of every frame queued.
  size_t live_queued() const { return live_queued_; }
  size_t bytes_queued() const { return bytes_queued_; }
  bool empty() const { return frames_.empty(); }

 private:
  // Index of the first frame that may still change: the front is fixed while in flight.
  size_t FirstWaiting() const { return writing_ ? 1 : 0; }
  void CountLive();
  static bool Counted(const Frame& f) {
    return f.kind == Kind::kLive || (f.kind == Kind::kSnapshot && !f.binary);
  }

  const size_t live_limit_;
  const size_t byte_limit_;
  std::deque<Frame> frames_;  // front() is in flight when writing_.
  size_t live_queued_ = 0;    // Counted entries in frames_.
  size_t bytes_queued_ = 0;   // Bytes of every entry in frames_.
  bool writing_ = false;
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_LIVE_WRITE_QUEUE_H_
