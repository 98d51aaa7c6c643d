#include "gcs_server/http/live_messages.h"

#include <nlohmann/json.hpp>
#include <string>

namespace cartomatic::gcs {

Result<LiveClientMessage> ParseLiveClientMessage(std::string_view text, bool binary) {
  using nlohmann::json;
  if (binary) return InvalidArgumentError("binary messages are not accepted");
  const json message = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (message.is_discarded()) return InvalidArgumentError("malformed JSON");
  if (!message.is_object() || !message.contains("type") || !message["type"].is_string()) {
    return InvalidArgumentError("a message is an object with a string field 'type'");
  }
  const std::string& type = message["type"].get_ref<const std::string&>();
  LiveClientMessage parsed;
  if (type == "ping") return parsed;
  if (type != "subscribe") {
    return InvalidArgumentError("unknown message type '" + type.substr(0, 64) +
                                "' (expected subscribe or ping)");
  }
  parsed.type = LiveClientMessage::Type::kSubscribe;
  if (auto it = message.find("mission"); it != message.end() && !it->is_null()) {
    if (!it->is_number_integer() || it->get<int64_t>() < 1) {
      return InvalidArgumentError("field 'mission': must be an integer >= 1 or null");
    }
    parsed.mission = it->get<int64_t>();
  }
  if (auto it = message.find("tiles_since"); it != message.end() && !it->is_null()) {
    if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<int64_t>() >= 0)) {
      return InvalidArgumentError("field 'tiles_since': must be an integer >= 0");
    }
    parsed.tiles_since = it->get<uint64_t>();
  }
  return parsed;
}

}  // namespace cartomatic::gcs
