// Live fan-out latency of /api/v1/live: a Server over the fake backend on
// 127.0.0.1:0, N Beast WebSocket clients subscribed, fleet frames (~2 KB, the
// size of a 5-robot fleet message) published at a fixed rate with a
// steady_clock send time inside; each client records arrival - send.
//
// A run fails (exit 1) when a client fails or misses the last message (the
// hub never drops the newest fleet frame). With --check it also fails unless
// every client received every message, once and in order, naming the client
// and the messages it missed: fleet frames coalesce behind a write that
// stalls longer than the publish period, so the CTest smoke run publishes
// slowly enough (--rate 10) that only a lost frame, not a loaded machine,
// fails it.
//
//   gcs_live_bench --clients 1,10,50 --messages 200 --rate 50 [--check] [--json]
#include <algorithm>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "gcs_server/http/server.h"
#include "gcs_server/http/testing/fake_backend.h"
#include "shared/testing/bench_stats.h"

namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using Clock = std::chrono::steady_clock;
using json = nlohmann::json;
using cartomatic::gcs::Authenticator;
using cartomatic::gcs::Server;
using cartomatic::gcs::ServerOptions;

constexpr char kToken[] = "0123456789abcdef0123456789abcdef";

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// One subscribed client; its handlers run on the client io_context's single
// thread. last_seq_ and failed_ are atomics for the publisher to poll; the
// latencies are read after that thread is joined.
class BenchClient : public std::enable_shared_from_this<BenchClient> {
 public:
  BenchClient(net::io_context& ioc, uint16_t port, std::atomic<int>& ready)
      : ws_(net::make_strand(ioc)), port_(port), ready_(ready) {}

  void Start() {
    beast::get_lowest_layer(ws_).async_connect(
        tcp::endpoint(net::ip::make_address("127.0.0.1"), port_),
        [self = shared_from_this()](beast::error_code ec) {
          if (ec) return self->Fail("connect", ec);
          self->ws_.set_option(websocket::stream_base::decorator([](websocket::request_type& r) {
            r.set(beast::http::field::authorization, std::string("Bearer ") + kToken);
          }));
          self->ws_.async_handshake("127.0.0.1:" + std::to_string(self->port_), "/api/v1/live",
                                    [self](beast::error_code hec) {
                                      if (hec) return self->Fail("handshake", hec);
                                      self->Subscribe();
                                    });
        });
  }

  void Stop() {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().close(ignored);
    });
  }

  const std::vector<int64_t>& latencies_ns() const { return latencies_ns_; }
  // The seq of every fleet message received, in arrival order.
  const std::vector<int64_t>& seqs() const { return seqs_; }
  int64_t last_seq() const { return last_seq_; }
  bool failed() const { return failed_; }

 private:
  void Subscribe() {
    ws_.async_write(net::buffer(subscribe_),
                    [self = shared_from_this()](beast::error_code ec, size_t) {
                      if (ec) return self->Fail("subscribe", ec);
                      self->Read();
                    });
  }

  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec) {
        if (ec != net::error::operation_aborted && ec != websocket::error::closed) {
          self->Fail("read", ec);
        }
        return;
      }
      self->OnMessage(beast::buffers_to_string(self->buffer_.data()));
      self->buffer_.consume(self->buffer_.size());
      self->Read();
    });
  }

  void OnMessage(const std::string& text) {
    const int64_t now = NowNs();
    // A dashboard parses every fleet message; so does the benchmark.
    const json message = json::parse(text, nullptr, false);
    if (message.is_discarded()) return;
    const std::string type = message.value("type", "");
    if (type == "hello") {
      ++ready_;
    } else if (type == "fleet" && message.contains("sent_ns")) {
      latencies_ns_.push_back(now - message["sent_ns"].get<int64_t>());
      seqs_.push_back(message["seq"].get<int64_t>());
      last_seq_ = seqs_.back();
    }
  }

  void Fail(const char* what, beast::error_code ec) {
    failed_ = true;
    std::fprintf(stderr, "gcs_live_bench: client %s: %s\n", what, ec.message().c_str());
  }

  websocket::stream<beast::tcp_stream> ws_;
  uint16_t port_;
  std::atomic<int>& ready_;
  const std::string subscribe_ = R"({"type":"subscribe"})";
  beast::flat_buffer buffer_;
  std::vector<int64_t> latencies_ns_;
  std::vector<int64_t> seqs_;
  std::atomic<int64_t> last_seq_{-1};  // Read by the publishing thread.
  std::atomic<bool> failed_{false};
};

// A fleet message of five robots with short paths: ~2 KB like the real one.
std::string FleetMessage(int64_t seq, int64_t sent_ns) {
  json robots = json::array();
  for (int id = 0; id < 5; ++id) {
    json path = json::array();
    for (int k = 0; k < 12; ++k) path.push_back({1.0 + 0.25 * k, 2.0 + 0.125 * k});
    robots.push_back({{"id", id},
                      {"x", 1.25 * id},
                      {"y", 3.5},
                      {"theta", 0.5},
                      {"v", 0.31},
                      {"w", 0.0},
                      {"battery", 0.87},
                      {"mode", "exploring"},
                      {"alive", true},
                      {"last_seen_s", 0.1},
                      {"target", {4.0, 5.5}},
                      {"path", path},
                      {"distance", 41.2},
                      {"frontiers", 12},
                      {"detail", ""}});
  }
  return json{{"type", "fleet"},    {"seq", seq},
              {"sent_ns", sent_ns}, {"t", 0.1 * static_cast<double>(seq)},
              {"wall_ms", 0},       {"mission", nullptr},
              {"robots", robots}}
      .dump();
}

struct Figures {
  int clients = 0;
  int messages = 0;
  size_t samples = 0;
  size_t expected = 0;
  double p50_ms = 0;
  double p99_ms = 0;
  double max_ms = 0;
  size_t message_bytes = 0;
  bool ok = true;
  std::vector<std::string> problems;  // --check: what a client missed.
};

// "3, 17-46": seqs as ranges.
std::string Ranges(const std::vector<int64_t>& seqs) {
  std::string text;
  for (size_t i = 0; i < seqs.size();) {
    size_t j = i;
    while (j + 1 < seqs.size() && seqs[j + 1] == seqs[j] + 1) ++j;
    text += (text.empty() ? "" : ", ") + std::to_string(seqs[i]);
    if (j > i) text += "-" + std::to_string(seqs[j]);
    i = j + 1;
  }
  return text;
}

// --check: client `index` received seq 0..messages-1, each once, in order.
// Returns "" or what went wrong.
std::string CheckEveryMessage(int index, const std::vector<int64_t>& seqs, int messages) {
  std::vector<int64_t> missing, wrong;
  int64_t next = 0;
  for (const int64_t seq : seqs) {
    if (seq < next) {
      wrong.push_back(seq);  // Repeated or out of order.
      continue;
    }
    for (; next < seq; ++next) missing.push_back(next);
    next = seq + 1;
  }
  for (; next < messages; ++next) missing.push_back(next);
  if (missing.empty() && wrong.empty()) return "";
  std::string text = "client " + std::to_string(index) + " received " +
                     std::to_string(seqs.size()) + " of " + std::to_string(messages) + " messages";
  if (!missing.empty()) text += "; missed seq " + Ranges(missing);
  if (!wrong.empty()) text += "; repeated or out of order: seq " + Ranges(wrong);
  return text;
}

Figures RunOnce(int clients, int messages, double rate_hz, bool check) {
  Figures figures;
  figures.clients = clients;
  figures.messages = messages;
  cartomatic::gcs::testing::FakeBackend backend;
  Authenticator auth(kToken);
  ServerOptions options;
  options.port = 0;
  options.ws_write_queue_limit = 256;
  Server server(options, backend, auth);
  if (auto status = server.Start(); !status.ok()) {
    std::fprintf(stderr, "gcs_live_bench: %s\n", status.ToString().c_str());
    figures.ok = false;
    return figures;
  }

  net::io_context ioc;
  auto guard = net::make_work_guard(ioc);
  std::thread client_thread([&] { ioc.run(); });
  std::atomic<int> ready{0};
  std::vector<std::shared_ptr<BenchClient>> all;
  for (int i = 0; i < clients; ++i) {
    all.push_back(std::make_shared<BenchClient>(ioc, server.port(), ready));
    all.back()->Start();
  }
  const auto connect_deadline = Clock::now() + std::chrono::seconds(20);
  while (ready < clients && Clock::now() < connect_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (ready < clients) {
    std::fprintf(stderr, "gcs_live_bench: only %d of %d clients subscribed\n", ready.load(),
                 clients);
    figures.ok = false;
  }

  const auto period =
      std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
  auto next = Clock::now();
  for (int seq = 0; seq < messages; ++seq) {
    std::this_thread::sleep_until(next);
    next += period;
    std::string message = FleetMessage(seq, NowNs());
    figures.message_bytes = message.size();
    server.hub().PublishFleet(std::move(message));
  }
  // Wait for the last frame everywhere (coalescing guarantees the newest arrives).
  const auto drain_deadline = Clock::now() + std::chrono::seconds(20);
  for (;;) {
    int done = 0;
    for (const auto& client : all) {
      if (client->last_seq() == messages - 1 || client->failed()) ++done;
    }
    if (done == clients || Clock::now() > drain_deadline) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  for (const auto& client : all) client->Stop();
  guard.reset();
  server.Stop();
  ioc.stop();
  client_thread.join();

  std::vector<int64_t> latencies;
  for (size_t i = 0; i < all.size(); ++i) {
    const auto& client = all[i];
    if (client->failed() || client->last_seq() != messages - 1) figures.ok = false;
    if (check) {
      const std::string problem = CheckEveryMessage(static_cast<int>(i), client->seqs(), messages);
      if (!problem.empty()) {
        figures.problems.push_back(problem);
        figures.ok = false;
      }
    }
    latencies.insert(latencies.end(), client->latencies_ns().begin(), client->latencies_ns().end());
  }
  figures.samples = latencies.size();
  figures.expected = static_cast<size_t>(clients) * static_cast<size_t>(messages);
  figures.p50_ms = static_cast<double>(cartomatic::testing::Percentile(latencies, 0.50)) / 1e6;
  figures.p99_ms = static_cast<double>(cartomatic::testing::Percentile(latencies, 0.99)) / 1e6;
  figures.max_ms =
      latencies.empty()
          ? 0.0
          : static_cast<double>(*std::max_element(latencies.begin(), latencies.end())) / 1e6;
  return figures;
}

void Usage() {
  std::fprintf(stderr,
               "usage: gcs_live_bench [--clients 1,10,50] [--messages 200] [--rate 50] [--check] "
               "[--json]\n");
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<int> clients = {1, 10, 50};
  int messages = 200;
  double rate_hz = 50.0;
  bool as_json = false;
  bool check = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--clients" && has_value) {
      clients = cartomatic::testing::ParsePositiveList(argv[++i]);
    } else if (arg == "--messages" && has_value) {
      messages = std::atoi(argv[++i]);
    } else if (arg == "--rate" && has_value) {
      rate_hz = std::atof(argv[++i]);
    } else if (arg == "--json") {
      as_json = true;
    } else if (arg == "--check") {
      check = true;
    } else {
      Usage();
      return 2;
    }
  }
  if (clients.empty() || messages <= 0 || !(rate_hz > 0.0)) {
    Usage();
    return 2;
  }

  bool ok = true;
  json results = json::array();
  if (!as_json) {
    std::printf("%8s %9s %10s %9s %9s %9s %7s\n", "clients", "messages", "received", "p50_ms",
                "p99_ms", "max_ms", "bytes");
  }
  for (int n : clients) {
    const Figures f = RunOnce(n, messages, rate_hz, check);
    ok = ok && f.ok;
    if (as_json) {
      results.push_back({{"clients", f.clients},
                         {"messages", f.messages},
                         {"rate_hz", rate_hz},
                         {"received", f.samples},
                         {"expected", f.expected},
                         {"p50_ms", f.p50_ms},
                         {"p99_ms", f.p99_ms},
                         {"max_ms", f.max_ms},
                         {"message_bytes", f.message_bytes},
                         {"problems", f.problems},
                         {"ok", f.ok}});
    } else {
      std::printf("%8d %9d %4zu/%-5zu %9.3f %9.3f %9.3f %7zu%s\n", f.clients, f.messages, f.samples,
                  f.expected, f.p50_ms, f.p99_ms, f.max_ms, f.message_bytes,
                  f.ok ? "" : "  FAILED");
    }
    for (const std::string& p : f.problems) {
      std::fprintf(stderr, "gcs_live_bench: FAILED: %d clients at %g Hz: %s\n", f.clients, rate_hz,
                   p.c_str());
    }
  }
  if (as_json) std::printf("%s\n", json{{"gcs_live_bench", results}}.dump(2).c_str());
  return ok ? 0 : 1;
}
