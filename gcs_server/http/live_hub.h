// Fan-out of live messages to the WebSocket clients of /api/v1/live
// (docs/api.md "WebSocket"). The app publishes from its DDS thread; each
// session receives the message on its own strand. Like Beast's chat-multi
// shared state, the hub holds weak_ptrs only: a closing session is never kept
// alive by the hub, and publishing never waits for a client.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_LIVE_HUB_H_
#define CARTOMATIC_GCS_SERVER_HTTP_LIVE_HUB_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace cartomatic::gcs {

// What a WebSocket session offers the hub. Every method only posts to the
// session's strand and returns at once; a session that has not subscribed
// drops what it gets.
class LiveSink {
 public:
  virtual ~LiveSink() = default;
  // A "fleet" text; replaces an older fleet text still queued for a slow client.
  virtual void DeliverFleet(std::shared_ptr<const std::string> json_text) = 0;
  // "event", "mission", "coverage", "frontiers" texts: queued, never dropped.
  virtual void DeliverText(std::shared_ptr<const std::string> json_text) = 0;
  // A binary tile frame of `mission`; only sessions subscribed to it send it.
  virtual void DeliverTiles(int64_t mission, std::shared_ptr<const std::string> frame) = 0;
};

// Thread-safety: safe for concurrent use; a mutex guards the sink list and is
// released before any sink is called.
//
// Ordering: messages published from one thread reach each session in the
// order published. Publish a tile only after the Backend's Subscribe snapshot
// can see it, so that a client subscribing meanwhile misses nothing (it may
// receive a tile twice, which is harmless: same version).
class LiveHub {
 public:
  LiveHub() = default;
  LiveHub(const LiveHub&) = delete;
  LiveHub& operator=(const LiveHub&) = delete;

  void PublishFleet(std::string json_text);
  void PublishText(std::string json_text);
  void PublishTiles(int64_t mission, std::string binary_frame);

  // Called by the server for each new WebSocket session.
  void Add(std::weak_ptr<LiveSink> sink);
  // Sessions still alive (expired entries are pruned here and on publish).
  size_t session_count();

 private:
  std::vector<std::shared_ptr<LiveSink>> LiveSinks();

  std::mutex mu_;
  std::vector<std::weak_ptr<LiveSink>> sinks_;  // Guarded by mu_.
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_LIVE_HUB_H_
