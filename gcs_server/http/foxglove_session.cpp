#include "gcs_server/http/foxglove_session.h"

#include <boost/asio/post.hpp>
#include <exception>
#include <utility>
#include <variant>

#include "gcs_server/http/server.h"

namespace cartomatic::gcs {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;

std::shared_ptr<const std::string> Text(std::string s) {
  return std::make_shared<const std::string>(std::move(s));
}

// The value of `name` in the target's query string ("/foxglove?token=ab").
std::string QueryValue(std::string_view target, std::string_view name) {
  const size_t q = target.find('?');
  if (q == std::string_view::npos) return {};
  std::string_view query = target.substr(q + 1);
  while (!query.empty()) {
    const size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const size_t eq = pair.find('=');
    if (eq != std::string_view::npos && pair.substr(0, eq) == name) {
      return std::string(pair.substr(eq + 1));
    }
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return {};
}

bool OffersSubprotocol(std::string_view header) {
  while (!header.empty()) {
    const size_t comma = header.find(',');
    std::string_view item = header.substr(0, comma);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item == kFoxgloveSubprotocol) return true;
    if (comma == std::string_view::npos) break;
    header.remove_prefix(comma + 1);
  }
  return false;
}

// Subscription keys in the write queue: never 0.
uint64_t KeyOf(uint32_t subscription) { return uint64_t{subscription} + 1; }

}  // namespace

LiveUpgradeCheck CheckFoxgloveUpgrade(const HttpRequest& request, const SharedState& state,
                                      const std::string& peer) {
  const auto protocols = request[http::field::sec_websocket_protocol];
  if (!OffersSubprotocol(std::string_view(protocols.data(), protocols.size()))) {
    LiveUpgradeCheck check;
    check.refusal = MakeErrorResponse(
        request.version(), false, http::status::bad_request, "INVALID_ARGUMENT",
        "the Foxglove endpoint needs the subprotocol " + std::string(kFoxgloveSubprotocol));
    return check;
  }
  const std::string_view target(request.target().data(), request.target().size());
  const std::string token = QueryValue(target, "token");
  if (!token.empty()) {
    // A token is a guess like a login (issue 18 leftovers): throttled alike.
    if (std::optional<HttpResponse> refused = ThrottledUpgrade(request, state, peer)) {
      LiveUpgradeCheck check;
      check.refusal = std::move(*refused);
      return check;
    }
    if (state.auth.CheckToken(token)) {
      // The token stands for the cookie; the Origin rule still applies.
      HttpRequest copy = request;
      copy.set(http::field::authorization, "Bearer " + token);
      return CheckLiveUpgrade(copy, state, peer);
    }
    RecordWrongUpgradeToken(state, peer, "foxglove token");
  }
  return CheckLiveUpgrade(request, state, peer);
}

FoxgloveSession::FoxgloveSession(beast::tcp_stream&& stream, std::shared_ptr<SharedState> state,
                                 std::string peer, std::string who)
    : WsSessionBase(std::move(stream), std::move(state), std::move(peer), std::move(who),
                    "foxglove", std::string(kFoxgloveSubprotocol)),
      queue_(state_->options.foxglove_write_queue_limit) {}

void FoxgloveSession::DeliverAdvertise(std::shared_ptr<const std::string> json_text) {
  net::post(executor_, [self = SelfAs<FoxgloveSession>(), text = std::move(json_text)]() mutable {
    self->Send(std::move(text), /*binary=*/false, 0, /*counted=*/true);
  });
}

void FoxgloveSession::DeliverMessage(const FoxgloveMessage& message) {
  net::post(executor_, [self = SelfAs<FoxgloveSession>(), message] {
    auto [first, last] = self->subscribers_.equal_range(message.channel);
    for (auto it = first; it != last; ++it) self->SendMessage(it->second, message, false);
  });
}

bool FoxgloveSession::Wants(uint32_t channel) const {
  std::lock_guard<std::mutex> lock(wanted_mu_);
  return wanted_.count(channel) > 0;
}

void FoxgloveSession::OnAccepted() {
  Send(Text(ServerInfoJson("cartomatic-gcs", peer_)), false, 0, /*counted=*/false);
  FoxgloveHub::Joined joined =
      state_->foxglove.Join(std::weak_ptr<FoxgloveSink>(SelfAs<FoxgloveSession>()));
  if (!joined.advertise.empty()) Send(Text(std::move(joined.advertise)), false, 0, false);
}

void FoxgloveSession::HandleMessage(const std::string& text, bool binary) {
  if (binary) return SendStatus(2, "binary client messages are not supported (no capabilities)");
  Result<FoxgloveClientMessage> message = ParseFoxgloveClientMessage(text);
  if (!message.ok()) return SendStatus(2, message.status().message());
  if (const auto* subscribe = std::get_if<FoxgloveSubscribe>(&*message)) {
    for (const FoxgloveSubscribe::Entry& entry : subscribe->subscriptions) {
      if (channel_of_.count(entry.subscription) > 0) {
        SendStatus(2, "subscription id " + std::to_string(entry.subscription) + " is in use");
        continue;
      }
      if (!state_->foxglove.HasChannel(entry.channel)) {
        SendStatus(2, "channel " + std::to_string(entry.channel) + " is not advertised");
        continue;
      }
      channel_of_[entry.subscription] = entry.channel;
      subscribers_.emplace(entry.channel, entry.subscription);
      {
        std::lock_guard<std::mutex> lock(wanted_mu_);
        wanted_.insert(entry.channel);
      }
      if (auto latest = state_->foxglove.Latest(entry.channel)) {
        SendMessage(entry.subscription, *latest, /*snapshot=*/true);
      }
    }
    return;
  }
  for (uint32_t subscription : std::get<FoxgloveUnsubscribe>(*message).subscriptions) {
    auto it = channel_of_.find(subscription);
    if (it == channel_of_.end()) continue;  // The spec: unknown ids are ignored.
    auto [first, last] = subscribers_.equal_range(it->second);
    for (auto s = first; s != last; ++s) {
      if (s->second == subscription) {
        subscribers_.erase(s);
        std::lock_guard<std::mutex> lock(wanted_mu_);
        wanted_.erase(wanted_.find(it->second));
        break;
      }
    }
    channel_of_.erase(it);
    queue_.DropKey(KeyOf(subscription));
  }
}

void FoxgloveSession::SendStatus(int level, const std::string& message) {
  Send(Text(StatusJson(level, message)), false, 0, true);
}

void FoxgloveSession::SendMessage(uint32_t subscription, const FoxgloveMessage& message,
                                  bool snapshot) {
  // The payload is the hub's buffer, shared by every subscriber; only the
  // 13-byte header is this subscription's.
  Send(message.payload, /*binary=*/true, message.latest_wins ? KeyOf(subscription) : 0,
       /*counted=*/!snapshot, MessageDataHeader(subscription, message.log_time_ns));
}

void FoxgloveSession::Send(std::shared_ptr<const std::string> data, bool binary, uint64_t key,
                           bool counted, std::string header) {
  if (sending_stopped()) return;
  if (!queue_.Push(std::move(data), binary, key, counted, std::move(header))) {
    state_->Log(peer_, "foxglove client too slow (" + std::to_string(queue_.counted()) +
                           " messages queued), disconnected");
    return Close();
  }
  DoWrite();
}

WsSessionBase::OutFrame FoxgloveSession::StartWrite() {
  const FoxgloveWriteQueue::Frame* frame = queue_.StartWrite();
  if (frame == nullptr) return {};
  return {frame->data.get(), frame->binary, frame->header};
}

}  // namespace cartomatic::gcs
