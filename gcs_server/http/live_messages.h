// The messages a dashboard sends on /api/v1/live (docs/api.md "Live
// WebSocket"), parsed without a socket so the fuzzer (tests/fuzz/
// websocket_message_fuzz.cpp) and the tests drive every branch:
//   {"type":"ping"}
//   {"type":"subscribe","mission":N|null,"tiles_since":N|null}
#ifndef CARTOMATIC_GCS_SERVER_HTTP_LIVE_MESSAGES_H_
#define CARTOMATIC_GCS_SERVER_HTTP_LIVE_MESSAGES_H_

#include <cstdint>
#include <optional>
#include <string_view>

#include "shared/core/status.h"

namespace cartomatic::gcs {

struct LiveClientMessage {
  enum class Type { kPing, kSubscribe };
  Type type = Type::kPing;
  std::optional<int64_t> mission;  // kSubscribe: null or absent = the current mission.
  uint64_t tiles_since = 0;        // kSubscribe: tiles newer than this version.
};

// kInvalidArgument with the text the client is sent ("malformed JSON", "field
// 'mission': must be an integer >= 1 or null", ...) for anything else.
Result<LiveClientMessage> ParseLiveClientMessage(std::string_view text, bool binary);

}  // namespace cartomatic::gcs

#endif  // CARTOMATIC_GCS_SERVER_HTTP_LIVE_MESSAGES_H_
