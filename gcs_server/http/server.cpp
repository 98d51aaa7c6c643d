#include "gcs_server/http/server.h"

#include <algorithm>
#include <atomic>
#include <boost/asio/dispatch.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <cctype>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "gcs_server/http/live_write_queue.h"
#include "gcs_server/http/request_handler.h"

namespace cartomatic::gcs {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

constexpr std::string_view kServerHeader = "cartomatic-gcs";

std::string ToLower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string EndpointText(const tcp::endpoint& endpoint) {
  const auto address = endpoint.address();
  std::string host = address.is_v6() ? "[" + address.to_string() + "]" : address.to_string();
  return host + ":" + std::to_string(endpoint.port());
}

// The errors a peer causes by simply going away: not worth a log line.
bool IsBenign(const beast::error_code& ec) {
  return ec == net::error::operation_aborted || ec == net::error::eof ||
         ec == net::error::connection_reset || ec == net::error::broken_pipe ||
         ec == net::error::not_connected || ec == net::error::bad_descriptor ||
         ec == websocket::error::closed || ec == beast::error::timeout ||
         ec == http::error::end_of_stream;
}

// What every session can reach; shared so that a handler destroyed late (with
// the io_context) never dangles.
struct Shared {
  Shared(ServerOptions o, Backend& b, Authenticator& a)
      : options(std::move(o)), backend(b), auth(a) {
    handler_options.web_root = options.web_root;
    handler_options.max_body_bytes = options.max_body_bytes;
    handler_options.version = options.version;
  }

  void Log(const std::string& peer, const std::string& what) const {
    if (!options.log_client_errors) return;
    std::fprintf(stderr, "gcs-server: %s: %s\n", peer.c_str(), what.c_str());
  }

  const ServerOptions options;
  HandlerOptions handler_options;
  Backend& backend;
  Authenticator& auth;
  LiveHub hub;
  std::atomic<bool> stopping{false};
};

// A connection the server can close on Stop().
class Closable {
 public:
  virtual ~Closable() = default;
  // hard = false: a polite close (WebSocket 1001) when possible; true: cut now.
  virtual void Shutdown(bool hard) = 0;
};

// All sessions, by weak_ptr, for Stop(). Thread-safe.
class SessionRegistry {
 public:
  void Add(std::weak_ptr<Closable> session) {
    std::lock_guard<std::mutex> lock(mu_);
    if (sessions_.size() >= prune_at_) {
      std::erase_if(sessions_, [](const auto& w) { return w.expired(); });
      prune_at_ = std::max<size_t>(64, 2 * sessions_.size());
    }
    sessions_.push_back(std::move(session));
  }
  void ShutdownAll(bool hard) {
    std::vector<std::shared_ptr<Closable>> live;
    {
      std::lock_guard<std::mutex> lock(mu_);
      for (const auto& weak : sessions_) {
        if (auto s = weak.lock()) live.push_back(std::move(s));
      }
    }
    for (const auto& s : live) s->Shutdown(hard);
  }

 private:
  std::mutex mu_;
  std::vector<std::weak_ptr<Closable>> sessions_;  // Guarded by mu_.
  size_t prune_at_ = 64;                           // Guarded by mu_.
};

// ---------------------------------------------------------------------------
// WebSocket session. Every member is touched on the strand only (handlers of
// ws_ run there, and Deliver*/Shutdown post there).

class WsSession : public std::enable_shared_from_this<WsSession>, public LiveSink, public Closable {
 public:
  WsSession(beast::tcp_stream&& stream, std::shared_ptr<Shared> shared, std::string peer,
            std::string who)
      : ws_(std::move(stream)),
        executor_(ws_.get_executor()),
        ping_timer_(executor_),
        shared_(std::move(shared)),
        peer_(std::move(peer)),
        who_(std::move(who)),
        queue_(shared_->options.ws_write_queue_limit) {}

  void Run(HttpRequest request) {
    request_ = std::move(request);
    // The websocket stream times out by itself; the HTTP deadline must go.
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout timeout{};
    timeout.handshake_timeout = shared_->options.ws_handshake_timeout;
    // Idle detection is ours (OnPingTimer): Beast 1.74 only counts received
    // data when a read starts, so a client that answers pings but never
    // sends a message would be cut by its idle timer.
    timeout.idle_timeout = websocket::stream_base::none();
    timeout.keep_alive_pings = false;
    ws_.set_option(timeout);
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& response) {
      response.set(http::field::server, std::string(kServerHeader));
    }));
    ws_.read_message_max(shared_->options.ws_max_message_bytes);
    // Pongs (and pings, closes) are frames from a live peer: they count as activity.
    ws_.control_callback(
        [this](websocket::frame_type, beast::string_view) { last_received_ = Clock::now(); });
    ws_.async_accept(request_, beast::bind_front_handler(&WsSession::OnAccept, shared_from_this()));
  }

  void DeliverFleet(std::shared_ptr<const std::string> text) override {
    net::post(executor_, [self = shared_from_this(), text = std::move(text)]() mutable {
      if (self->subscribed_) self->SendFleet(std::move(text));
    });
  }

  void DeliverText(std::shared_ptr<const std::string> text) override {
    net::post(executor_, [self = shared_from_this(), text = std::move(text)]() mutable {
      if (self->subscribed_) self->SendLive(std::move(text), /*binary=*/false);
    });
  }

  void DeliverTiles(int64_t mission, std::shared_ptr<const std::string> frame) override {
    net::post(executor_, [self = shared_from_this(), mission, frame = std::move(frame)]() mutable {
      if (!self->subscribed_) return;
      if (self->mission_ && *self->mission_ != mission) return;
      self->SendLive(std::move(frame), /*binary=*/true);
    });
  }

  void Shutdown(bool hard) override {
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

 private:
  void OnAccept(beast::error_code ec) {
    if (ec) {
      if (!IsBenign(ec)) shared_->Log(peer_, "websocket handshake: " + ec.message());
      Close();
      return;
    }
    accepted_ = true;
    if (shared_->stopping) {
      Close();
      return;
    }
    shared_->hub.Add(std::weak_ptr<LiveSink>(shared_from_this()));
    last_received_ = Clock::now();
    ArmPingTimer();
    DoRead();
  }

  void DoRead() {
    ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::OnRead, shared_from_this()));
  }

  void OnRead(beast::error_code ec, size_t) {
    if (ec) {
      if (ec == websocket::error::message_too_big) {
        // Beast has already sent close 1009 before completing the read.
        shared_->Log(peer_, "websocket message over " +
                                std::to_string(shared_->options.ws_max_message_bytes) +
                                " bytes, closed (1009)");
      } else if (!IsBenign(ec)) {
        shared_->Log(peer_, "websocket read: " + ec.message());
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
      shared_->Log(peer_, std::string("websocket message handler: ") + e.what());
      SendError("INTERNAL", "internal error (logged)");
    }
    if (!closed_) DoRead();
  }

  void HandleMessage(const std::string& text, bool binary) {
    if (binary) return SendError("INVALID_ARGUMENT", "binary messages are not accepted");
    const json message = json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (message.is_discarded()) return SendError("INVALID_ARGUMENT", "malformed JSON");
    if (!message.is_object() || !message.contains("type") || !message["type"].is_string()) {
      return SendError("INVALID_ARGUMENT", "a message is an object with a string field 'type'");
    }
    const std::string& type = message["type"].get_ref<const std::string&>();
    if (type == "ping") return SendLive(Text(DumpJson({{"type", "pong"}})), /*binary=*/false);
    if (type == "subscribe") return Subscribe(message);
    SendError("INVALID_ARGUMENT",
              "unknown message type '" + type.substr(0, 64) + "' (expected subscribe or ping)");
  }

  void Subscribe(const json& message) {
    std::optional<int64_t> mission;
    if (auto it = message.find("mission"); it != message.end() && !it->is_null()) {
      if (!it->is_number_integer() || it->get<int64_t>() < 1) {
        return SendError("INVALID_ARGUMENT", "field 'mission': must be an integer >= 1 or null");
      }
      mission = it->get<int64_t>();
    }
    uint64_t tiles_since = 0;
    if (auto it = message.find("tiles_since"); it != message.end() && !it->is_null()) {
      if (!it->is_number_unsigned() && !(it->is_number_integer() && it->get<int64_t>() >= 0)) {
        return SendError("INVALID_ARGUMENT", "field 'tiles_since': must be an integer >= 0");
      }
      tiles_since = it->get<uint64_t>();
    }
    Result<LiveSnapshot> snapshot = shared_->backend.Subscribe(mission, tiles_since);
    if (!snapshot.ok()) {
      const HttpError error = HttpErrorFor(snapshot.status().code());
      return SendError(error.code, snapshot.status().message());
    }
    // A new snapshot supersedes the tiles and fleet state still queued from a
    // previous subscription (the client asked from its own tiles_since).
    queue_.DropSuperseded();
    subscribed_ = true;
    mission_ = snapshot->mission;
    SendSnapshot(Text(std::move(snapshot->hello)), /*binary=*/false);
    for (auto& frame : snapshot->tile_frames) SendSnapshot(Text(std::move(frame)), /*binary=*/true);
    if (snapshot->fleet) SendFleet(Text(std::move(*snapshot->fleet)));
  }

  static std::shared_ptr<const std::string> Text(std::string s) {
    return std::make_shared<const std::string>(std::move(s));
  }

  void SendError(std::string_view code, std::string_view text) {
    SendLive(Text(DumpJson({{"type", "error"}, {"code", code}, {"message", text}})),
             /*binary=*/false);
  }

  // The three ways into the write queue (live_write_queue.h); nothing is
  // queued once the session is closing.
  void SendFleet(std::shared_ptr<const std::string> text) {
    if (closed_ || closing_) return;
    queue_.PushFleet(std::move(text));
    DoWrite();
  }

  void SendLive(std::shared_ptr<const std::string> data, bool binary) {
    if (closed_ || closing_) return;
    if (!queue_.PushLive(std::move(data), binary)) {
      shared_->Log(peer_, "websocket client too slow (" + std::to_string(queue_.live_queued()) +
                              " messages queued), disconnected");
      Close();
      return;
    }
    DoWrite();
  }

  void SendSnapshot(std::shared_ptr<const std::string> data, bool binary) {
    if (closed_ || closing_) return;
    queue_.PushSnapshot(std::move(data), binary);
    DoWrite();
  }

  void DoWrite() {
    if (closed_ || closing_) return;
    const LiveWriteQueue::Frame* frame = queue_.StartWrite();
    if (frame == nullptr) return;
    ws_.text(!frame->binary);
    ws_.async_write(net::buffer(*frame->data),
                    beast::bind_front_handler(&WsSession::OnWrite, shared_from_this()));
  }

  void OnWrite(beast::error_code ec, size_t) {
    queue_.FinishWrite();
    if (ec) {
      if (!IsBenign(ec)) shared_->Log(peer_, "websocket write: " + ec.message());
      Close();
      return;
    }
    DoWrite();
  }

  void ArmPingTimer() {
    ping_timer_.expires_after(shared_->options.ws_ping_interval);
    ping_timer_.async_wait(beast::bind_front_handler(&WsSession::OnPingTimer, shared_from_this()));
  }

  void OnPingTimer(beast::error_code ec) {
    if (ec || closed_ || closing_) return;
    if (Clock::now() - last_received_ >= shared_->options.ws_idle_timeout) {
      shared_->Log(peer_, "websocket client silent for " +
                              std::to_string(shared_->options.ws_idle_timeout.count()) +
                              " ms, closed");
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
  void Close() {
    if (closed_) return;
    closed_ = true;
    queue_.DropWaiting();  // A write in flight completes with an error and leaves it.
    ping_timer_.cancel();
    beast::error_code ignored;
    auto& socket = beast::get_lowest_layer(ws_).socket();
    socket.shutdown(tcp::socket::shutdown_both, ignored);
    socket.close(ignored);
  }

  websocket::stream<beast::tcp_stream> ws_;
  net::any_io_executor executor_;  // The connection's strand.
  net::steady_timer ping_timer_;
  std::shared_ptr<Shared> shared_;
  const std::string peer_;
  const std::string who_;
  HttpRequest request_;  // The upgrade request; kept until the handshake is done.
  beast::flat_buffer buffer_;
  LiveWriteQueue queue_;
  bool accepted_ = false;
  bool closing_ = false;  // async_close in progress.
  bool closed_ = false;
  bool ping_outstanding_ = false;
  bool subscribed_ = false;
  std::optional<int64_t> mission_;  // Tiles of this mission only; nullopt = any.
  Clock::time_point last_received_ = Clock::now();
};

// ---------------------------------------------------------------------------
// HTTP session: reads requests one at a time (keep-alive), answers through
// HandleRequest, hands /api/v1/live upgrades to a WsSession.

class HttpSession : public std::enable_shared_from_this<HttpSession>, public Closable {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<Shared> shared, SessionRegistry& registry)
      : stream_(std::move(socket)),
        executor_(stream_.get_executor()),
        shared_(std::move(shared)),
        registry_(registry) {
    beast::error_code ec;
    // Live frames are small and latency-bound: Nagle plus the peer's delayed
    // ACK would hold each one back by up to 40 ms.
    stream_.socket().set_option(tcp::no_delay(true), ec);
    const auto remote = stream_.socket().remote_endpoint(ec);
    peer_ = ec ? std::string("unknown peer") : EndpointText(remote);
  }

  void Run() {
    net::dispatch(executor_, beast::bind_front_handler(&HttpSession::DoRead, shared_from_this()));
  }

  void Shutdown(bool) override {
    net::post(executor_, [self = shared_from_this()] {
      if (self->upgraded_) return;  // The WsSession owns the socket now.
      self->CloseSocket();
    });
  }

 private:
  void DoRead() {
    if (shared_->stopping) return CloseSocket();
    parser_.emplace();
    parser_->body_limit(shared_->options.max_body_bytes);
    parser_->header_limit(shared_->options.max_header_bytes);
    stream_.expires_after(shared_->options.http_read_timeout);
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::OnRead, shared_from_this()));
  }

  void OnRead(beast::error_code ec, size_t) {
    if (ec == http::error::end_of_stream || ec == http::error::partial_message ||
        ec == beast::error::timeout) {
      return CloseSocket();
    }
    if (ec && ec.category() != http::make_error_code(http::error::bad_target).category()) {
      if (!IsBenign(ec)) shared_->Log(peer_, "http read: " + ec.message());
      return CloseSocket();
    }
    if (ec) {
      // A malformed request: answer and hang up, the byte stream is lost.
      http::status status = http::status::bad_request;
      std::string_view code = "INVALID_ARGUMENT";
      if (ec == http::error::body_limit) {
        status = http::status::payload_too_large;
        code = "PAYLOAD_TOO_LARGE";
      } else if (ec == http::error::header_limit) {
        status = http::status::request_header_fields_too_large;
        code = "INVALID_ARGUMENT";
      }
      shared_->Log(peer_, "malformed request: " + ec.message());
      return Write(
          MakeErrorResponse(11, false, status, code, "malformed request: " + ec.message()));
    }
    HttpRequest request = parser_->release();
    const std::string_view target(request.target().data(), request.target().size());
    if (websocket::is_upgrade(request) && target.substr(0, target.find('?')) == kLivePath) {
      return Upgrade(std::move(request));
    }
    RequestContext context{shared_->backend, shared_->auth, shared_->handler_options, peer_};
    HttpResponse response = HandleRequest(request, context);
    response.set(http::field::server, std::string(kServerHeader));
    Write(std::move(response));
  }

  void Upgrade(HttpRequest request) {
    const auto who = Authenticate(request, shared_->auth);
    if (!who) {
      return Write(MakeErrorResponse(request.version(), false, http::status::unauthorized,
                                     "UNAUTHENTICATED",
                                     "the live socket needs the session cookie or a bearer token"));
    }
    const auto origin = request[http::field::origin];
    const auto host = request[http::field::host];
    if (!OriginAllowed(std::string_view(origin.data(), origin.size()),
                       std::string_view(host.data(), host.size()),
                       shared_->options.extra_allowed_origins)) {
      shared_->Log(peer_, "websocket origin refused: " + std::string(origin.substr(0, 100)));
      return Write(MakeErrorResponse(request.version(), false, http::status::forbidden,
                                     "PERMISSION_DENIED", "origin not allowed"));
    }
    upgraded_ = true;
    auto session = std::make_shared<WsSession>(std::move(stream_), shared_, peer_, *who);
    registry_.Add(std::weak_ptr<Closable>(session));
    session->Run(std::move(request));
  }

  void Write(HttpResponse response) {
    response_ = std::move(response);
    stream_.expires_after(shared_->options.http_read_timeout);
    http::async_write(stream_, response_,
                      beast::bind_front_handler(&HttpSession::OnWrite, shared_from_this()));
  }

  void OnWrite(beast::error_code ec, size_t) {
    if (ec) {
      if (!IsBenign(ec)) shared_->Log(peer_, "http write: " + ec.message());
      return CloseSocket();
    }
    if (response_.need_eof()) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
      return;  // The last reference goes: the socket closes.
    }
    DoRead();
  }

  void CloseSocket() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.close();
  }

  beast::tcp_stream stream_;
  net::any_io_executor executor_;  // The connection's strand (outlives a move of stream_).
  std::shared_ptr<Shared> shared_;
  SessionRegistry& registry_;
  std::string peer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  HttpResponse response_;
  bool upgraded_ = false;
};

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

}  // namespace

bool OriginAllowed(std::string_view origin, std::string_view host_header,
                   const std::vector<std::string>& extra) {
  if (origin.empty()) return true;
  const std::string lower = ToLower(origin);
  if (!host_header.empty() && lower == "http://" + ToLower(host_header)) return true;
  if (IsLoopbackOrigin(lower)) return true;
  return std::any_of(extra.begin(), extra.end(),
                     [&](const std::string& allowed) { return ToLower(allowed) == lower; });
}

// ---------------------------------------------------------------------------

struct Server::Impl {
  Impl(ServerOptions options, Backend& backend, Authenticator& auth)
      : shared(std::make_shared<Shared>(std::move(options), backend, auth)),
        ioc(std::max(1, shared->options.io_threads)),
        acceptor(net::make_strand(ioc)),
        accept_retry(acceptor.get_executor()) {}

  void DoAccept() {
    acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket socket) {
      if (ec == net::error::operation_aborted || !acceptor.is_open()) return;
      if (ec) {
        // EMFILE and the like: wait a little instead of spinning on the error.
        std::fprintf(stderr, "gcs-server: accept: %s\n", ec.message().c_str());
        accept_retry.expires_after(std::chrono::milliseconds(100));
        accept_retry.async_wait([this](beast::error_code wait_ec) {
          if (!wait_ec && acceptor.is_open()) DoAccept();
        });
        return;
      }
      auto session = std::make_shared<HttpSession>(std::move(socket), shared, registry);
      registry.Add(std::weak_ptr<Closable>(session));
      session->Run();
      DoAccept();
    });
  }

  void ThreadMain() {
    for (;;) {
      try {
        ioc.run();
        break;
      } catch (const std::exception& e) {
        std::fprintf(stderr, "gcs-server: exception in an I/O thread: %s\n", e.what());
      } catch (...) {
        std::fprintf(stderr, "gcs-server: unknown exception in an I/O thread\n");
      }
    }
    std::lock_guard<std::mutex> lock(run_mu);
    --running;
    run_cv.notify_all();
  }

  bool WaitThreads(std::chrono::milliseconds timeout) {
    std::unique_lock<std::mutex> lock(run_mu);
    return run_cv.wait_for(lock, timeout, [this] { return running == 0; });
  }

  std::shared_ptr<Shared> shared;
  SessionRegistry registry;
  net::io_context ioc;
  tcp::acceptor acceptor;
  net::steady_timer accept_retry;
  std::vector<std::thread> threads;
  std::atomic<uint16_t> port{0};
  std::mutex run_mu;
  std::condition_variable run_cv;
  int running = 0;  // Guarded by run_mu.
  std::mutex state_mu;
  bool started = false;  // Guarded by state_mu.
  bool stopped = false;  // Guarded by state_mu.
};

Server::Server(ServerOptions options, Backend& backend, Authenticator& auth)
    : impl_(std::make_unique<Impl>(std::move(options), backend, auth)) {}

Server::~Server() { Stop(); }

Status Server::Start() {
  std::lock_guard<std::mutex> lock(impl_->state_mu);
  if (impl_->started) return FailedPreconditionError("server already started");
  const ServerOptions& options = impl_->shared->options;
  const std::string where = options.bind_address + ":" + std::to_string(options.port);
  beast::error_code ec;
  const auto address = net::ip::make_address(options.bind_address, ec);
  if (ec) {
    return InvalidArgumentError("bind address '" + options.bind_address + "': " + ec.message());
  }
  const tcp::endpoint endpoint(address, options.port);
  tcp::acceptor& acceptor = impl_->acceptor;
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (ec) return UnavailableError("cannot open a socket for " + where + ": " + ec.message());
  acceptor.bind(endpoint, ec);
  if (ec) {
    acceptor.close(ec);
    return UnavailableError("cannot bind " + where + ": " + ec.message());
  }
  acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    acceptor.close(ec);
    return UnavailableError("cannot listen on " + where + ": " + ec.message());
  }
  impl_->port = acceptor.local_endpoint(ec).port();
  impl_->started = true;
  impl_->DoAccept();
  const int threads = std::max(1, options.io_threads);
  {
    std::lock_guard<std::mutex> run_lock(impl_->run_mu);
    impl_->running = threads;
  }
  for (int i = 0; i < threads; ++i) {
    impl_->threads.emplace_back([impl = impl_.get()] { impl->ThreadMain(); });
  }
  return Status::Ok();
}

void Server::Stop() {
  {
    std::lock_guard<std::mutex> lock(impl_->state_mu);
    if (impl_->stopped) return;
    impl_->stopped = true;
    if (!impl_->started) return;
  }
  Impl& impl = *impl_;
  impl.shared->stopping = true;
  net::post(impl.acceptor.get_executor(), [&impl] {
    beast::error_code ignored;
    impl.acceptor.close(ignored);
    impl.accept_retry.cancel();
  });
  // Polite first, then cut; the io_context stop is the last resort, so Stop()
  // is bounded even if a handler misbehaves.
  impl.registry.ShutdownAll(/*hard=*/false);
  if (!impl.WaitThreads(std::chrono::milliseconds(1000))) {
    impl.registry.ShutdownAll(/*hard=*/true);
    if (!impl.WaitThreads(std::chrono::milliseconds(1000))) impl.ioc.stop();
  }
  for (auto& thread : impl.threads) thread.join();
  impl.threads.clear();
}

uint16_t Server::port() const { return impl_->port; }

LiveHub& Server::hub() { return impl_->shared->hub; }

}  // namespace cartomatic::gcs
