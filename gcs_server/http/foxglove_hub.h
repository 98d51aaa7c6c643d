// Fan-out of the Foxglove WebSocket endpoint (docs/api.md "Foxglove
// WebSocket"): the channel registry (ids assigned on a topic's first message,
// advertised to every session then), the latest message of each channel (sent
// to a client when it subscribes, so a tile or a state is seen at once), and
// the sessions, by weak_ptr as LiveHub holds its own.
//
// Thread-safety: safe for concurrent use. One mutex guards the registry and
// the sink list and is held while the sinks are called: they only post to
// their strands, and holding it keeps "advertise before the channel's first
// message" and the join snapshot gap-free for every session.
#ifndef CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_HUB_H_
#define CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_HUB_H_

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gcs_server/http/foxglove_protocol.h"

namespace cartomatic::gcs {

struct FoxgloveMessage {
  uint32_t channel = 0;
  uint64_t log_time_ns = 0;  // Station clock (Unix epoch).
  std::shared_ptr<const std::string> payload;
  // A newer message of the channel replaces this one while it waits in a
  // slow client's queue (poses, states, tiles); false: every one is sent.
  bool latest_wins = true;
};

class FoxgloveSink {
 public:
  virtual ~FoxgloveSink() = default;
  // An "advertise" text of channels new since the session joined.
  virtual void DeliverAdvertise(std::shared_ptr<const std::string> json_text) = 0;
  virtual void DeliverMessage(const FoxgloveMessage& message) = 0;
  // Whether the session subscribes to `channel` now (any thread; the hub
  // posts a message only to the sessions that want it).
  virtual bool Wants(uint32_t channel) const = 0;
};

class FoxgloveHub {
 public:
  FoxgloveHub() = default;
  FoxgloveHub(const FoxgloveHub&) = delete;
  FoxgloveHub& operator=(const FoxgloveHub&) = delete;

  // Publishes on `topic`, advertising it first when new.
  void Publish(std::string_view topic, std::string_view schema_name, uint64_t log_time_ns,
               std::string payload, bool latest_wins = true);

  // Creates the channel without a message (issue 19: the scene channels, so
  // that a client can subscribe before the first scene is computed); a no-op
  // for a known topic.
  void Advertise(std::string_view topic, std::string_view schema_name);
  // Whether any session subscribes to `topic` now.
  bool Subscribed(std::string_view topic);
  // fox6: whether a new message of `topic` is worth building at station time
  // `now_ns`: a session subscribes to it, or the topic is new, or nobody
  // subscribes and the last idle refresh is `idle_refresh_ns` old (it is then
  // claimed: the caller publishes). A channel nobody subscribes to keeps a
  // latest message (what a subscriber gets first) at most that old, and the
  // station serialises at its full rates only what is watched.
  bool Due(std::string_view topic, uint64_t now_ns, uint64_t idle_refresh_ns);

  struct Joined {
    std::string advertise;  // Every channel so far (an "advertise" text); empty if none.
  };
  // Adds a session; what it advertises first.
  Joined Join(std::weak_ptr<FoxgloveSink> sink);
  // The latest message of `channel`, if it exists and has one.
  std::optional<FoxgloveMessage> Latest(uint32_t channel);
  bool HasChannel(uint32_t channel);
  std::vector<FoxgloveChannel> Channels();
  size_t session_count();

 private:
  struct Entry {
    FoxgloveChannel channel;
    std::optional<FoxgloveMessage> latest;
    uint64_t idle_refreshed_ns = 0;  // Due()'s last unsubscribed refresh; 0: none.
  };
  std::vector<std::shared_ptr<FoxgloveSink>> LiveSinksLocked();
  // The channel id of `topic`, advertising it to `sinks` when new.
  uint32_t ChannelLocked(std::string_view topic, std::string_view schema_name,
                         const std::vector<std::shared_ptr<FoxgloveSink>>& sinks);

  std::mutex mu_;
  uint32_t next_id_ = 1;                                   // Guarded by mu_.
  std::map<std::string, uint32_t, std::less<>> by_topic_;  // Guarded by mu_.
  std::map<uint32_t, Entry> channels_;                     // Guarded by mu_.
  std::vector<std::weak_ptr<FoxgloveSink>> sinks_;         // Guarded by mu_.
};

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_FOXGLOVE_HUB_H_
