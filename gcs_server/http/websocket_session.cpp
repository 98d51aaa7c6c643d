#include "gcs_server/http/websocket_session.h"

#include <algorithm>
#include <boost/asio/post.hpp>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <exception>
#include <utility>

#include "gcs_server/http/auth_routes.h"
#include "gcs_server/http/live_messages.h"
#include "gcs_server/http/login_throttle.h"
#include "gcs_server/http/server.h"

namespace cartomatic::gcs {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using nlohmann::json;

std::string ToLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

bool IsLoopbackOrigin(std::string_view origin) {
  for (std::string_view prefix : {"http://127.0.0.1", "http://localhost", "http://[::1]"}) {
    if (origin.rfind(prefix, 0) != 0) continue;
    std::string_view rest = origin.substr(prefix.size());
    if (rest.empty()) return true;
    if (rest.front() != ':' || rest.size() < 2 || rest.size() > 6) continue;
    rest.remove_prefix(1);
    if (std::all_of(rest.begin(), rest.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      return true;
    }
  }
  return false;
}

std::shared_ptr<const std::string> Text(std::string s) {
  return std::make_shared<const std::string>(std::move(s));
}

// "2", "0.5": a rate for a message.
std::string FormatRate(double per_second) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", per_second);
  return text;
}

}  // namespace

// Declared in server.h, where callers and tests find the rule.
bool OriginAllowed(std::string_view origin, std::string_view host_header,
                   const std::vector<std::string>& extra) {
  if (origin.empty()) return true;
  const std::string lower = ToLower(origin);
  if (!host_header.empty() && lower == "http://" + ToLower(host_header)) return true;
  if (IsLoopbackOrigin(lower)) return true;
  return std::any_of(extra.begin(), extra.end(),
                     [&](const std::string& allowed) { return ToLower(allowed) == lower; });
}

std::optional<HttpResponse> ThrottledUpgrade(const HttpRequest& request, const SharedState& state,
                                             const std::string& peer) {
  const ThrottleVerdict verdict =
      state.auth.throttle().Check(PeerAddress(peer), std::chrono::steady_clock::now());
  if (verdict.allowed) return std::nullopt;
  const auto seconds = (verdict.retry_after.count() + 999) / 1000;
  HttpResponse response = MakeErrorResponse(
      request.version(), false, http::status::too_many_requests, "RESOURCE_EXHAUSTED",
      std::string(verdict.global ? "too many wrong tokens from all clients"
                                 : "too many wrong tokens from this address") +
          "; retry in " + std::to_string(seconds) + " s");
  response.set(http::field::retry_after, std::to_string(seconds));
  return response;
}

void RecordWrongUpgradeToken(const SharedState& state, const std::string& peer,
                             std::string_view how) {
  RequestContext context{state.backend, state.auth, state.handler_options, peer};
  http_internal::RecordWrongToken(context, how);
}

LiveUpgradeCheck CheckLiveUpgrade(const HttpRequest& request, const SharedState& state,
                                  const std::string& peer) {
  LiveUpgradeCheck check;
  const bool bearer = request.find(http::field::authorization) != request.end();
  if (bearer) {
    if (std::optional<HttpResponse> refused = ThrottledUpgrade(request, state, peer)) {
      check.refusal = std::move(*refused);
      return check;
    }
  }
  const auto who = Authenticate(request, state.auth);
  if (!who && bearer) RecordWrongUpgradeToken(state, peer, "websocket bearer");
  if (!who) {
    check.refusal =
        MakeErrorResponse(request.version(), false, http::status::unauthorized, "UNAUTHENTICATED",
                          "the live socket needs the session cookie or a bearer token");
    return check;
  }
  const auto origin = request[http::field::origin];
  const auto host = request[http::field::host];
  if (!OriginAllowed(std::string_view(origin.data(), origin.size()),
                     std::string_view(host.data(), host.size()),
                     state.options.extra_allowed_origins)) {
    state.Log(peer, "websocket origin refused: " + std::string(origin.substr(0, 100)));
    check.refusal = MakeErrorResponse(request.version(), false, http::status::forbidden,
                                      "PERMISSION_DENIED", "origin not allowed");
    return check;
  }
  check.who = *who;
  return check;
}

WebSocketSession::WebSocketSession(beast::tcp_stream&& stream, std::shared_ptr<SharedState> state,
                                   std::string peer, std::string who)
    : WsSessionBase(std::move(stream), std::move(state), std::move(peer), std::move(who),
                    "websocket", /*subprotocol=*/""),
      queue_(state_->options.ws_write_queue_limit, state_->options.ws_write_queue_bytes),
      subscribes_(state_->options.ws_subscribe_burst, state_->options.ws_subscribe_per_second) {}

void WebSocketSession::DeliverFleet(std::shared_ptr<const std::string> json_text) {
  net::post(executor_, [self = SelfAs<WebSocketSession>(), text = std::move(json_text)]() mutable {
    if (self->subscribed_) self->SendFleet(std::move(text));
  });
}

void WebSocketSession::DeliverText(std::shared_ptr<const std::string> json_text) {
  net::post(executor_, [self = SelfAs<WebSocketSession>(), text = std::move(json_text)]() mutable {
    if (self->subscribed_) self->SendLive(std::move(text), /*binary=*/false);
  });
}

void WebSocketSession::DeliverTiles(int64_t mission, std::shared_ptr<const std::string> frame) {
  net::post(executor_,
            [self = SelfAs<WebSocketSession>(), mission, frame = std::move(frame)]() mutable {
              if (!self->subscribed_) return;
              if (self->mission_ && *self->mission_ != mission) return;
              self->SendLive(std::move(frame), /*binary=*/true);
            });
}

void WebSocketSession::OnAccepted() {
  state_->hub.Add(std::weak_ptr<LiveSink>(SelfAs<WebSocketSession>()));
}

void WebSocketSession::OnHandlerError() { SendError("INTERNAL", "internal error (logged)"); }

WsSessionBase::OutFrame WebSocketSession::StartWrite() {
  const LiveWriteQueue::Frame* frame = queue_.StartWrite();
  if (frame == nullptr) return {};
  return {frame->data.get(), frame->binary, {}};
}

void WebSocketSession::HandleMessage(const std::string& text, bool binary) {
  const Result<LiveClientMessage> message = ParseLiveClientMessage(text, binary);
  if (!message.ok()) return SendError("INVALID_ARGUMENT", message.status().message());
  if (message->type == LiveClientMessage::Type::kPing) {
    return SendLive(Text(DumpJson({{"type", "pong"}})), /*binary=*/false);
  }
  Subscribe(*message);
}

void WebSocketSession::Subscribe(const LiveClientMessage& message) {
  if (!subscribes_.Take(SubscribeBudget::Clock::now())) {
    if (++refused_subscribes_ == 1) state_->Log(peer_, "subscribes refused: over the budget");
    return SendError("RESOURCE_EXHAUSTED",
                     "too many subscribes: at most " +
                         std::to_string(state_->options.ws_subscribe_burst) + " at once, then " +
                         FormatRate(state_->options.ws_subscribe_per_second) +
                         " per second; this one is ignored, retry in " +
                         std::to_string(subscribes_.RetryAfterSeconds()) + " s");
  }
  Result<LiveSnapshot> snapshot = state_->backend.Subscribe(message.mission, message.tiles_since);
  if (!snapshot.ok()) {
    const HttpError error = HttpErrorFor(snapshot.status().code());
    const std::string message = PublicMessage(snapshot.status());
    if (message != snapshot.status().message()) {
      state_->Log(peer_, "subscribe: " + snapshot.status().ToString());
    }
    return SendError(error.code, message);
  }
  // A new snapshot supersedes the tiles and fleet state still queued from a
  // previous subscription (the client asked from its own tiles_since).
  queue_.DropSuperseded();
  subscribed_ = true;
  mission_ = snapshot->mission;
  SendSnapshot(Text(std::move(snapshot->hello)), /*binary=*/false);
  for (auto& frame : snapshot->tile_frames) {
    if (closed()) return;
    SendSnapshot(Text(std::move(frame)), /*binary=*/true);
  }
  if (closed()) return;
  if (snapshot->fleet) SendFleet(Text(std::move(*snapshot->fleet)));
}

void WebSocketSession::SendError(std::string_view code, std::string_view text) {
  SendLive(Text(DumpJson({{"type", "error"}, {"code", code}, {"message", text}})),
           /*binary=*/false);
}

void WebSocketSession::SendFleet(std::shared_ptr<const std::string> json_text) {
  if (closed() || closing()) return;
  queue_.PushFleet(std::move(json_text));
  DoWrite();
}

void WebSocketSession::SendLive(std::shared_ptr<const std::string> data, bool binary) {
  if (closed() || closing()) return;
  if (!queue_.PushLive(std::move(data), binary)) return TooSlow();
  DoWrite();
}

void WebSocketSession::SendSnapshot(std::shared_ptr<const std::string> data, bool binary) {
  if (closed() || closing()) return;
  if (!queue_.PushSnapshot(std::move(data), binary)) return TooSlow();
  DoWrite();
}

void WebSocketSession::TooSlow() {
  state_->Log(peer_, "websocket client too slow (" + std::to_string(queue_.live_queued()) +
                         " messages, " + std::to_string(queue_.bytes_queued()) +
                         " bytes queued), disconnected");
  Close();
}

}  // namespace cartomatic::gcs
