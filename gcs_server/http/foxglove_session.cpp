#include "gcs_server/http/foxglove_session.h"

#include <boost/asio/ip/tcp.hpp>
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
using tcp = net::ip::tcp;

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
    : ws_(std::move(stream)),
      executor_(ws_.get_executor()),
      ping_timer_(executor_),
      state_(std::move(state)),
      peer_(std::move(peer)),
      who_(std::move(who)),
      queue_(state_->options.foxglove_write_queue_limit) {}

void FoxgloveSession::Run(HttpRequest request) {
  request_ = std::move(request);
  beast::get_lowest_layer(ws_).expires_never();
  websocket::stream_base::timeout timeout{};
  timeout.handshake_timeout = state_->options.ws_handshake_timeout;
  timeout.idle_timeout = websocket::stream_base::none();
  timeout.keep_alive_pings = false;
  ws_.set_option(timeout);
  ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
    response.set(http::field::server, std::string(kServerHeader));
    response.set(http::field::sec_websocket_protocol, std::string(kFoxgloveSubprotocol));
  }));
  ws_.read_message_max(state_->options.ws_max_message_bytes);
  ws_.control_callback(
      [this](websocket::frame_type, beast::string_view) { last_received_ = Clock::now(); });
  ws_.async_accept(request_,
                   beast::bind_front_handler(&FoxgloveSession::OnAccept, shared_from_this()));
}

void FoxgloveSession::DeliverAdvertise(std::shared_ptr<const std::string> json_text) {
  net::post(executor_, [self = shared_from_this(), text = std::move(json_text)]() mutable {
    self->Send(std::move(text), /*binary=*/false, 0, /*counted=*/true);
  });
}

void FoxgloveSession::DeliverMessage(const FoxgloveMessage& message) {
  net::post(executor_, [self = shared_from_this(), message] {
    auto [first, last] = self->subscribers_.equal_range(message.channel);
    for (auto it = first; it != last; ++it) self->SendMessage(it->second, message, false);
  });
}

bool FoxgloveSession::Wants(uint32_t channel) const {
  std::lock_guard<std::mutex> lock(wanted_mu_);
  return wanted_.count(channel) > 0;
}

void FoxgloveSession::Shutdown(bool hard) {
  net::post(executor_, [self = shared_from_this(), hard] {
    if (self->closed_) return;
    if (hard || self->queue_.writing() || !self->accepted_) return self->Close();
    if (self->closing_) return;
    self->closing_ = true;
    self->queue_.DropWaiting();
    self->ping_timer_.cancel();
    self->ws_.async_close(websocket::close_code::going_away,
                          [self](beast::error_code) { self->Close(); });
  });
}

void FoxgloveSession::OnAccept(beast::error_code ec) {
  if (ec) {
    state_->LogFailure(peer_, "foxglove handshake", ec);
    return Close();
  }
  accepted_ = true;
  if (state_->stopping) return Close();
  Send(Text(ServerInfoJson("cartomatic-gcs", peer_)), false, 0, /*counted=*/false);
  FoxgloveHub::Joined joined =
      state_->foxglove.Join(std::weak_ptr<FoxgloveSink>(shared_from_this()));
  if (!joined.advertise.empty()) Send(Text(std::move(joined.advertise)), false, 0, false);
  last_received_ = Clock::now();
  ArmPingTimer();
  DoRead();
}

void FoxgloveSession::DoRead() {
  ws_.async_read(buffer_, beast::bind_front_handler(&FoxgloveSession::OnRead, shared_from_this()));
}

void FoxgloveSession::OnRead(beast::error_code ec, size_t) {
  if (ec) {
    if (ec == websocket::error::message_too_big) {
      state_->Log(peer_, "foxglove message over " +
                             std::to_string(state_->options.ws_max_message_bytes) +
                             " bytes, closed (1009)");
    } else {
      state_->LogFailure(peer_, "foxglove read", ec);
    }
    return Close();
  }
  last_received_ = Clock::now();
  const bool binary = !ws_.got_text();
  std::string text = beast::buffers_to_string(buffer_.data());
  buffer_.consume(buffer_.size());
  try {
    HandleMessage(text, binary);
  } catch (const std::exception& e) {
    state_->Log(peer_, std::string("foxglove message handler: ") + e.what());
    SendStatus(2, "internal error (logged)");
  }
  if (!closed_) DoRead();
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
  Send(Text(MessageDataFrame(subscription, message.log_time_ns, *message.payload)),
       /*binary=*/true, message.latest_wins ? KeyOf(subscription) : 0, /*counted=*/!snapshot);
}

void FoxgloveSession::Send(std::shared_ptr<const std::string> data, bool binary, uint64_t key,
                           bool counted) {
  if (closed_ || closing_ || !accepted_) return;
  if (!queue_.Push(std::move(data), binary, key, counted)) {
    state_->Log(peer_, "foxglove client too slow (" + std::to_string(queue_.counted()) +
                           " messages queued), disconnected");
    return Close();
  }
  DoWrite();
}

void FoxgloveSession::DoWrite() {
  if (closed_ || closing_) return;
  const FoxgloveWriteQueue::Frame* frame = queue_.StartWrite();
  if (frame == nullptr) return;
  ws_.binary(frame->binary);
  ws_.async_write(net::buffer(*frame->data),
                  beast::bind_front_handler(&FoxgloveSession::OnWrite, shared_from_this()));
}

void FoxgloveSession::OnWrite(beast::error_code ec, size_t) {
  queue_.FinishWrite();
  if (ec) {
    state_->LogFailure(peer_, "foxglove write", ec);
    return Close();
  }
  DoWrite();
}

void FoxgloveSession::ArmPingTimer() {
  ping_timer_.expires_after(state_->options.ws_ping_interval);
  ping_timer_.async_wait(
      beast::bind_front_handler(&FoxgloveSession::OnPingTimer, shared_from_this()));
}

void FoxgloveSession::OnPingTimer(beast::error_code ec) {
  if (ec || closed_ || closing_) return;
  if (Clock::now() - last_received_ >= state_->options.ws_idle_timeout) {
    state_->Log(peer_, "foxglove client silent for " +
                           std::to_string(state_->options.ws_idle_timeout.count()) + " ms, closed");
    return Close();
  }
  if (!ping_outstanding_) {
    ping_outstanding_ = true;
    ws_.async_ping(
        {}, [self = shared_from_this()](beast::error_code) { self->ping_outstanding_ = false; });
  }
  ArmPingTimer();
}

void FoxgloveSession::Close() {
  if (closed_) return;
  closed_ = true;
  queue_.DropWaiting();
  ping_timer_.cancel();
  beast::error_code ignored;
  auto& socket = beast::get_lowest_layer(ws_).socket();
  socket.shutdown(tcp::socket::shutdown_both, ignored);
  socket.close(ignored);
}

}  // namespace cartomatic::gcs
