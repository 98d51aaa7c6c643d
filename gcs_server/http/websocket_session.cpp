#include "gcs_server/http/websocket_session.h"

#include <algorithm>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <cctype>
#include <chrono>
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
using tcp = net::ip::tcp;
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
    : ws_(std::move(stream)),
      executor_(ws_.get_executor()),
      ping_timer_(executor_),
      state_(std::move(state)),
      peer_(std::move(peer)),
      who_(std::move(who)),
      queue_(state_->options.ws_write_queue_limit, state_->options.ws_write_queue_bytes) {}

void WebSocketSession::Run(HttpRequest request) {
  request_ = std::move(request);
  // The websocket stream times out by itself; the HTTP deadline must go.
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = state_->options.ws_handshake_timeout;
  // Idle detection is ours (OnPingTimer): Beast 1.74 only counts received
  // data when a read starts, so a client that answers pings but never
  // sends a message would be cut by its idle timer.
  timeout.idle_timeout = websocket::stream_base::none();
  timeout.keep_alive_pings = false;
  ws_.set_option(timeout);
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
    response.set(http::field::server, std::string(kServerHeader));
  }));
  ws_.read_message_max(state_->options.ws_max_message_bytes);
  // Pongs (and pings, closes) are frames from a live peer: they count as activity.
  ws_.control_callback(
      [this](websocket::frame_type, beast::string_view) { last_received_ = Clock::now(); });
  ws_.async_accept(request_,
                   beast::bind_front_handler(&WebSocketSession::OnAccept, shared_from_this()));
}

void WebSocketSession::DeliverFleet(std::shared_ptr<const std::string> json_text) {
  net::post(executor_, [self = shared_from_this(), text = std::move(json_text)]() mutable {
    if (self->subscribed_) self->SendFleet(std::move(text));
  });
}

void WebSocketSession::DeliverText(std::shared_ptr<const std::string> json_text) {
  net::post(executor_, [self = shared_from_this(), text = std::move(json_text)]() mutable {
    if (self->subscribed_) self->SendLive(std::move(text), /*binary=*/false);
  });
}

void WebSocketSession::DeliverTiles(int64_t mission, std::shared_ptr<const std::string> frame) {
  net::post(executor_, [self = shared_from_this(), mission, frame = std::move(frame)]() mutable {
    if (!self->subscribed_) return;
    if (self->mission_ && *self->mission_ != mission) return;
    self->SendLive(std::move(frame), /*binary=*/true);
  });
}

void WebSocketSession::Shutdown(bool hard) {
  net::post(executor_, [self = shared_from_this(), hard] {
    if (self->closed_) return;
    if (hard || self->queue_.writing() || !self->accepted_) {
      // A write in flight may never finish (the peer stopped reading), and a
      // close frame would queue behind it: cut the connection.
      self->Close();
      return;
    }
    if (self->closing_) return;
    self->closing_ = true;
    self->queue_.DropWaiting();
    self->ping_timer_.cancel();
    self->ws_.async_close(websocket::close_code::going_away,
                          [self](beast::error_code) { self->Close(); });
  });
}

void WebSocketSession::OnAccept(beast::error_code ec) {
  if (ec) {
    state_->LogFailure(peer_, "websocket handshake", ec);
    Close();
    return;
  }
  accepted_ = true;
  if (state_->stopping) {
    Close();
    return;
  }
  state_->hub.Add(std::weak_ptr<LiveSink>(shared_from_this()));
  last_received_ = Clock::now();
  ArmPingTimer();
  DoRead();
}

void WebSocketSession::DoRead() {
  ws_.async_read(buffer_, beast::bind_front_handler(&WebSocketSession::OnRead, shared_from_this()));
}

void WebSocketSession::OnRead(beast::error_code ec, size_t) {
  if (ec) {
    if (ec == websocket::error::message_too_big) {
      // Beast has already sent close 1009 before completing the read.
      state_->Log(peer_, "websocket message over " +
                             std::to_string(state_->options.ws_max_message_bytes) +
                             " bytes, closed (1009)");
    } else {
      state_->LogFailure(peer_, "websocket read", ec);
    }
    Close();
    return;
  }
  last_received_ = Clock::now();
  const bool binary = !ws_.got_text();
  std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  try {
    HandleMessage(text, binary);
  } catch (const std::exception& e) {
    state_->Log(peer_, std::string("websocket message handler: ") + e.what());
    SendError("INTERNAL", "internal error (logged)");
  }
  if (!closed_) DoRead();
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
    if (closed_) return;
    SendSnapshot(Text(std::move(frame)), /*binary=*/true);
  }
  if (closed_) return;
  if (snapshot->fleet) SendFleet(Text(std::move(*snapshot->fleet)));
}

void WebSocketSession::SendError(std::string_view code, std::string_view text) {
  SendLive(Text(DumpJson({{"type", "error"}, {"code", code}, {"message", text}})),
           /*binary=*/false);
}

void WebSocketSession::SendFleet(std::shared_ptr<const std::string> json_text) {
  if (closed_ || closing_) return;
  queue_.PushFleet(std::move(json_text));
  DoWrite();
}

void WebSocketSession::SendLive(std::shared_ptr<const std::string> data, bool binary) {
  if (closed_ || closing_) return;
  if (!queue_.PushLive(std::move(data), binary)) return TooSlow();
  DoWrite();
}

void WebSocketSession::SendSnapshot(std::shared_ptr<const std::string> data, bool binary) {
  if (closed_ || closing_) return;
  if (!queue_.PushSnapshot(std::move(data), binary)) return TooSlow();
  DoWrite();
}

void WebSocketSession::TooSlow() {
  state_->Log(peer_, "websocket client too slow (" + std::to_string(queue_.live_queued()) +
                         " messages, " + std::to_string(queue_.bytes_queued()) +
                         " bytes queued), disconnected");
  Close();
}

void WebSocketSession::DoWrite() {
  if (closed_ || closing_) return;
  const LiveWriteQueue::Frame* frame = queue_.StartWrite();
  if (frame == nullptr) return;
  ws_.text(!frame->binary);
  ws_.async_write(net::buffer(*frame->data),
                  beast::bind_front_handler(&WebSocketSession::OnWrite, shared_from_this()));
}

void WebSocketSession::OnWrite(beast::error_code ec, size_t) {
  queue_.FinishWrite();
  if (ec) {
    state_->LogFailure(peer_, "websocket write", ec);
    Close();
    return;
  }
  DoWrite();
}

void WebSocketSession::ArmPingTimer() {
  ping_timer_.expires_after(state_->options.ws_ping_interval);
  ping_timer_.async_wait(
      beast::bind_front_handler(&WebSocketSession::OnPingTimer, shared_from_this()));
}

void WebSocketSession::OnPingTimer(beast::error_code ec) {
  if (ec || closed_ || closing_) return;
  if (Clock::now() - last_received_ >= state_->options.ws_idle_timeout) {
    state_->Log(peer_, "websocket client silent for " +
                           std::to_string(state_->options.ws_idle_timeout.count()) + " ms, closed");
    Close();
    return;
  }
  if (!ping_outstanding_) {
    ping_outstanding_ = true;
    ws_.async_ping({}, [self = shared_from_this()](beast::error_code) {
      self->ping_outstanding_ = false;  // Failures show up on the read side too.
    });
  }
  ArmPingTimer();
}

// Cuts the TCP connection; outstanding operations complete with errors and
// release their references to the session.
void WebSocketSession::Close() {
  if (closed_) return;
  closed_ = true;
  queue_.DropWaiting();  // A write in flight completes with an error and leaves it.
  ping_timer_.cancel();
  beast::error_code ignored;
  auto& socket = beast::get_lowest_layer(ws_).socket();
  socket.shutdown(tcp::socket::shutdown_both, ignored);
  socket.close(ignored);
}

}  // namespace cartomatic::gcs
