// Fleet-state latency end to end through the real `gcs-server` process: from
// the write of a RobotState sample on DDS to the arrival, in a WebSocket client
// of /api/v1/live, of the first "fleet" frame that reports it (its top-level
// `t`, the newest stamp the station has seen, is >= the sample's stamp).
//
//   gcs_latency_bench [--clients 1,10,50] [--samples 300] [--rate 25] [--tick-hz 10]
//                     [--domain 93] [--gcs PATH] [--json]
//
// The bench spawns `gcs-server --in-memory` on a free 127.0.0.1 port (ProcessGroup:
// SIGTERM at the end, SIGKILL by PDEATHSIG if the bench dies), publishes RobotState
// samples of robots 0..4 round-robin with strictly increasing stamps at --rate, and
// for each client count connects N bearer-authenticated clients on one or two
// client threads. Each fleet frame is located with a text search for its
// type, top-level "t" and "wall_ms" (the station's nlohmann::json objects keep
// their keys sorted, so the top-level ones follow "mission" and "robots"); the
// first frames of every client are also fully parsed to check that search.
//
// Per (client, sample) pair: latency = arrival of the first frame with t >= stamp
// minus the sample's send time (steady_clock). A sample is "superseded" when that
// frame's t is already a later sample's stamp (the tick coalesced it), and
// "overwritten" when even its robot's next sample made it into that frame first
// (its values were never shown). The frame's wall_ms (system clock, ms, taken when
// the station built it) splits the latency into sample -> frame built (DDS, the
// wait for the next tick) and frame built -> client (JSON fan-out, WebSocket).
//
// A run fails (exit 1, the problem printed) unless every client was shown every
// sample: each (client, sample) pair has a covering frame, since the newest
// fleet frame is never dropped and t never decreases. The CTest smoke run
// asserts that, not the latencies.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <boost/asio/executor_work_guard.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/strand.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "shared/dds/conversions.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"
#include "shared/http/http_client.h"
#include "shared/process/process_group.h"
#include "shared/process/shutdown_signal.h"
#include "shared/testing/bench_stats.h"

namespace cartomatic::gcs {
namespace {

namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
namespace fs = std::filesystem;
using tcp = net::ip::tcp;
using SteadyClock = std::chrono::steady_clock;
using json = nlohmann::json;

constexpr int kRobots = 5;
constexpr int64_t kStampStepUs = 1000;  // Mission time between two samples.
constexpr int kVerifiedFrames = 3;      // Per client, fully parsed to check the text search.

int64_t SteadyNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(SteadyClock::now().time_since_epoch())
      .count();
}

int64_t SystemUs() {
  return std::chrono::duration_cast<std::chrono::microseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

void Log(const std::string& text) { std::fprintf(stderr, "gcs_latency_bench: %s\n", text.c_str()); }

// --- fleet frames -----------------------------------------------------------

struct Frame {
  int64_t arrival_ns = 0;  // steady_clock.
  int64_t arrival_sys_us = 0;
  int64_t t_us = 0;  // Top-level t, in microseconds.
  int64_t wall_ms = 0;
};

// The number after the LAST occurrence of `key` (e.g. "\"t\":") in `text`.
std::optional<double> NumberAfterLast(std::string_view text, std::string_view key) {
  const size_t at = text.rfind(key);
  if (at == std::string_view::npos) return std::nullopt;
  const char* begin = text.data() + at + key.size();
  double value = 0.0;
  const auto [end, ec] = std::from_chars(begin, text.data() + text.size(), value);
  if (ec != std::errc() || end == begin) return std::nullopt;
  return value;
}

bool IsFleet(std::string_view text) { return text.find("\"type\":\"fleet\"") != text.npos; }

// --- one WebSocket client ---------------------------------------------------

// Its handlers run on its strand of the client io_context; frames() is read
// after the client threads are joined, the atomics meanwhile.
class LatencyClient : public std::enable_shared_from_this<LatencyClient> {
 public:
  LatencyClient(net::io_context& ioc, uint16_t port, std::string token)
      : ws_(net::make_strand(ioc)), port_(port), token_(std::move(token)) {
    frames_.reserve(4096);
  }

  void Start() {
    beast::get_lowest_layer(ws_).async_connect(
        tcp::endpoint(net::ip::make_address("127.0.0.1"), port_),
        [self = shared_from_this()](beast::error_code ec) {
          if (ec) return self->Fail("connect: " + ec.message());
          self->ws_.set_option(
              websocket::stream_base::decorator([token = self->token_](websocket::request_type& r) {
                r.set(beast::http::field::authorization, "Bearer " + token);
              }));
          self->ws_.async_handshake("127.0.0.1:" + std::to_string(self->port_), "/api/v1/live",
                                    [self](beast::error_code hec) {
                                      if (hec) return self->Fail("handshake: " + hec.message());
                                      self->Subscribe();
                                    });
        });
  }

  void Stop() {
    net::post(ws_.get_executor(), [self = shared_from_this()] {
      self->stopping_ = true;
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().close(ignored);
    });
  }

  // Subscribed: hello and the snapshot's fleet frame arrived.
  bool ready() const { return ready_; }
  bool failed() const { return failed_; }
  int64_t last_t_us() const { return last_t_us_; }
  const std::string& error() const { return error_; }
  const std::vector<Frame>& frames() const { return frames_; }

 private:
  void Subscribe() {
    ws_.text(true);
    ws_.async_write(net::buffer(subscribe_),
                    [self = shared_from_this()](beast::error_code ec, size_t) {
                      if (ec) return self->Fail("subscribe: " + ec.message());
                      self->Read();
                    });
  }

  void Read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, size_t) {
      if (ec) {
        if (!self->stopping_) self->Fail("read: " + ec.message());
        return;
      }
      const int64_t arrival_ns = SteadyNs();
      const int64_t arrival_sys_us = SystemUs();
      if (!self->ws_.got_binary()) {
        const auto data = self->buffer_.cdata();
        self->OnText(std::string_view(static_cast<const char*>(data.data()), data.size()),
                     arrival_ns, arrival_sys_us);
      }
      self->buffer_.consume(self->buffer_.size());
      self->Read();
    });
  }

  void OnText(std::string_view text, int64_t arrival_ns, int64_t arrival_sys_us) {
    if (!hello_) {
      hello_ = text.find("\"type\":\"hello\"") != text.npos;
      return;
    }
    if (!IsFleet(text)) return;  // event, mission, coverage...
    const std::optional<double> t = NumberAfterLast(text, "\"t\":");
    const std::optional<double> wall_ms = NumberAfterLast(text, "\"wall_ms\":");
    if (!t || !wall_ms) return Fail("fleet frame without t or wall_ms");
    Frame f{arrival_ns, arrival_sys_us, std::llround(*t * 1e6), std::llround(*wall_ms)};
    if (verified_ < kVerifiedFrames) {
      ++verified_;
      const json j = json::parse(text, nullptr, false);
      if (j.is_discarded() || !j.contains("t") || !j.contains("wall_ms") ||
          std::llround(j["t"].get<double>() * 1e6) != f.t_us ||
          j["wall_ms"].get<int64_t>() != f.wall_ms) {
        return Fail("text search disagrees with the JSON parse of a fleet frame");
      }
    }
    frames_.push_back(f);
    last_t_us_ = f.t_us;
    ready_ = true;
  }

  void Fail(const std::string& what) {
    if (failed_) return;
    error_ = what;
    failed_ = true;
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

  websocket::stream<beast::tcp_stream> ws_;
  const uint16_t port_;
  const std::string token_;
  const std::string subscribe_ = R"({"type":"subscribe"})";
  beast::flat_buffer buffer_;
  bool hello_ = false;
  bool stopping_ = false;
  int verified_ = 0;
  std::string error_;  // Set before failed_.
  std::vector<Frame> frames_;
  std::atomic<bool> ready_{false};
  std::atomic<bool> failed_{false};
  std::atomic<int64_t> last_t_us_{-1};
};

// --- the server -------------------------------------------------------------

// A scratch folder, removed with its contents.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (fs::temp_directory_path() / "gcs_latency_bench.XXXXXX").string();
    if (::mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    if (!path_.empty()) fs::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string ReadText(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string DefaultGcsPath() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  if (ec) return "gcs-server";
  return (self.parent_path() / "gcs-server").string();
}

struct ServerHandle {
  uint16_t port = 0;
  std::string token;
  std::string log_path;
};

// Spawns gcs-server in `group` and waits until /api/v1/health answers 200.
Result<ServerHandle> StartServer(process::ProcessGroup& group, const std::string& gcs,
                                 const std::string& dir, int domain, double tick_hz,
                                 const process::ShutdownSignal& shutdown) {
  Result<uint16_t> port = http::FreeLoopbackPort();
  if (!port.ok()) return port.status();
  ServerHandle server;
  server.port = *port;
  server.log_path = dir + "/gcs-server.log";
  std::ostringstream tick;
  tick << tick_hz;
  const std::vector<std::string> argv = {gcs,          "--in-memory",
                                         "--data-dir", dir + "/data",
                                         "--bind",     "127.0.0.1",
                                         "--port",     std::to_string(server.port),
                                         "--domain",   std::to_string(domain),
                                         "--tick-hz",  tick.str()};
  Result<pid_t> pid =
      group.Spawn({.name = "gcs-server", .argv = argv, .log_path = server.log_path});
  if (!pid.ok()) return pid.status();
  const auto deadline = SteadyClock::now() + std::chrono::seconds(20);
  for (;;) {
    if (std::optional<process::ChildExit> exit = group.Poll()) {
      return UnavailableError("gcs-server ended before it was ready: " + exit->ToString() +
                              "; its log:\n" + ReadText(server.log_path));
    }
    http::HttpClientRequest health;
    health.target = "/api/v1/health";
    Result<http::HttpClientReply> reply =
        http::HttpFetch("127.0.0.1", server.port, health, std::chrono::seconds(1));
    if (reply.ok() && reply->status == 200) break;
    if (SteadyClock::now() > deadline || shutdown.requested()) {
      return UnavailableError("gcs-server on port " + std::to_string(server.port) +
                              " did not answer /api/v1/health; its log:\n" +
                              ReadText(server.log_path));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  std::string token = ReadText(dir + "/data/token");
  while (!token.empty() && std::isspace(static_cast<unsigned char>(token.back()))) token.pop_back();
  if (token.empty()) return NotFoundError("no token in " + dir + "/data/token");
  server.token = std::move(token);
  return server;
}

// --- DDS publisher ----------------------------------------------------------

class StatePublisher {
 public:
  static Result<std::unique_ptr<StatePublisher>> Create(int domain) {
    std::unique_ptr<StatePublisher> p(new StatePublisher());
    Result<dds::Participant> participant = dds::Participant::Create(static_cast<uint32_t>(domain));
    if (!participant.ok()) return participant.status();
    p->participant_.emplace(std::move(participant).value());
    Result<dds::Topic<cartomatic_msgs_RobotState>> topic =
        dds::Topic<cartomatic_msgs_RobotState>::Create(*p->participant_);
    if (!topic.ok()) return topic.status();
    p->topic_.emplace(std::move(topic).value());
    Result<dds::Writer<cartomatic_msgs_RobotState>> writer =
        dds::Writer<cartomatic_msgs_RobotState>::Create(*p->participant_, *p->topic_);
    if (!writer.ok()) return writer.status();
    p->writer_.emplace(std::move(writer).value());
    return p;
  }

  int matched_readers() const { return writer_->MatchedReaders(); }

  Status Publish(int robot, int64_t stamp_us) {
    RobotStatus s;
    s.robot = robot;
    s.stamp = Time(Duration(stamp_us));
    s.pose = Pose2(1.0 + robot, 2.0, 0.0);
    s.mode = RobotMode::kIdle;
    return writer_->Write(dds::ToMessage(s));
  }

 private:
  StatePublisher() = default;
  // Declared in creation order: destroyed writer first, participant last.
  std::optional<dds::Participant> participant_;
  std::optional<dds::Topic<cartomatic_msgs_RobotState>> topic_;
  std::optional<dds::Writer<cartomatic_msgs_RobotState>> writer_;
};

// --- one client count -------------------------------------------------------

struct Options {
  std::vector<int> clients;
  int samples = 300;
  int warmup = 10;
  double rate_hz = 25.0;
  double tick_hz = 10.0;
  int domain = 93;
  int client_threads = 1;
  std::string gcs;
  bool as_json = false;
};

struct Figures {
  int clients = 0;
  int samples = 0;
  size_t measured = 0;  // (client, sample) pairs with a covering frame.
  size_t expected = 0;
  double min_ms = 0, p50_ms = 0, p99_ms = 0, max_ms = 0, mean_ms = 0;
  size_t superseded = 0;    // Covered first by a frame that already reports a later sample.
  size_t overwritten = 0;   // ... even a later sample of the same robot.
  double frames_per_s = 0;  // Per client, during the measurement.
  double build_p50_ms = 0, build_p99_ms = 0;  // Sample sent -> covering frame built.
  double send_p50_ms = 0, send_p99_ms = 0;    // Frame built -> client (±1 ms: wall_ms).
  std::vector<std::string> problems;
  bool ok() const { return problems.empty(); }
};

struct SentSample {
  int64_t stamp_us = 0;
  int64_t send_ns = 0;      // steady_clock, just before dds_write.
  int64_t send_sys_us = 0;  // system_clock, likewise.
};

// Measures one client count. `next_index` numbers samples across runs so that
// stamps keep increasing (the station's t is a max).
Figures RunOnce(int clients, const Options& o, const ServerHandle& server,
                StatePublisher& publisher, int64_t stamp_base_us, int64_t* next_index,
                const process::ShutdownSignal& shutdown) {
  Figures fig;
  fig.clients = clients;
  fig.samples = o.samples;
  fig.expected = static_cast<size_t>(clients) * static_cast<size_t>(o.samples);

  net::io_context ioc;
  auto guard = net::make_work_guard(ioc);
  std::vector<std::thread> threads;
  for (int i = 0; i < o.client_threads; ++i) threads.emplace_back([&ioc] { ioc.run(); });
  std::vector<std::shared_ptr<LatencyClient>> all;
  for (int i = 0; i < clients; ++i) {
    all.push_back(std::make_shared<LatencyClient>(ioc, server.port, server.token));
    all.back()->Start();
  }
  auto count = [&](auto predicate) {
    return static_cast<int>(std::count_if(all.begin(), all.end(), predicate));
  };
  const auto connect_deadline = SteadyClock::now() + std::chrono::seconds(20);
  while (count([](const auto& c) { return c->ready() || c->failed(); }) < clients &&
         SteadyClock::now() < connect_deadline && !shutdown.requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const int ready = count([](const auto& c) { return c->ready() && !c->failed(); });
  if (ready < clients) {
    fig.problems.push_back("only " + std::to_string(ready) + " of " + std::to_string(clients) +
                           " clients subscribed");
  }

  // Warm-up samples (not measured), then the measured ones, at one steady pace.
  std::vector<SentSample> sent;
  sent.reserve(static_cast<size_t>(o.samples));
  const auto period = std::chrono::duration_cast<SteadyClock::duration>(
      std::chrono::duration<double>(1.0 / o.rate_hz));
  auto next = SteadyClock::now();
  for (int k = -o.warmup; k < o.samples && fig.ok() && !shutdown.requested(); ++k) {
    std::this_thread::sleep_until(next);
    next += period;
    const int64_t index = (*next_index)++;
    const SentSample s{stamp_base_us + index * kStampStepUs, SteadyNs(), SystemUs()};
    if (Status st = publisher.Publish(static_cast<int>(index % kRobots), s.stamp_us); !st.ok()) {
      fig.problems.push_back("publish: " + st.ToString());
      break;
    }
    if (k >= 0) sent.push_back(s);
  }
  if (shutdown.requested()) fig.problems.push_back("interrupted");

  // Until every client has seen the last stamp (the newest fleet frame is never dropped).
  if (!sent.empty()) {
    const int64_t last = sent.back().stamp_us;
    const auto drain_deadline =
        SteadyClock::now() + std::chrono::seconds(5) + FromSeconds(3.0 / o.tick_hz);
    while (count([&](const auto& c) { return c->last_t_us() >= last || c->failed(); }) < clients &&
           SteadyClock::now() < drain_deadline && !shutdown.requested()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  for (const auto& c : all) c->Stop();
  guard.reset();
  for (std::thread& t : threads) t.join();

  // --- analysis ---
  std::vector<double> latency_ms, build_ms, send_ms;
  latency_ms.reserve(fig.expected);
  size_t frames_in_window = 0;
  size_t failed = 0, foreign = 0;
  double window_s = 0;
  if (sent.size() >= 2) window_s = static_cast<double>(sent.back().send_ns - sent[0].send_ns) / 1e9;
  for (const auto& c : all) {
    if (c->failed()) {
      if (failed++ == 0) fig.problems.push_back("client: " + c->error());
      continue;
    }
    const std::vector<Frame>& frames = c->frames();
    for (const Frame& f : frames) {
      if (f.t_us > stamp_base_us && (f.t_us - stamp_base_us) % kStampStepUs != 0) ++foreign;
      if (!sent.empty() && f.t_us >= sent.front().stamp_us && f.t_us <= sent.back().stamp_us) {
        ++frames_in_window;
        send_ms.push_back(static_cast<double>(f.arrival_sys_us) / 1000.0 -
                          static_cast<double>(f.wall_ms));
      }
    }
    size_t j = 0;  // Frames' t never decreases: one sweep.
    for (size_t k = 0; k < sent.size(); ++k) {
      while (j < frames.size() && frames[j].t_us < sent[k].stamp_us) ++j;
      if (j == frames.size()) break;
      const Frame& f = frames[j];
      latency_ms.push_back(static_cast<double>(f.arrival_ns - sent[k].send_ns) / 1e6);
      build_ms.push_back(static_cast<double>(f.wall_ms) -
                         static_cast<double>(sent[k].send_sys_us) / 1000.0);
      if (f.t_us > sent[k].stamp_us) ++fig.superseded;
      if (f.t_us >= sent[k].stamp_us + kRobots * kStampStepUs) ++fig.overwritten;
    }
  }
  if (failed > 1) fig.problems.push_back(std::to_string(failed) + " clients failed");
  if (foreign > 0) {
    fig.problems.push_back(std::to_string(foreign) +
                           " frames report a stamp this bench did not send (another RobotState "
                           "writer on domain " +
                           std::to_string(o.domain) + "?)");
  }
  fig.measured = latency_ms.size();
  if (fig.measured < fig.expected && fig.ok()) {
    fig.problems.push_back(std::to_string(fig.expected - fig.measured) +
                           " (client, sample) pairs never reported");
  }
  if (!latency_ms.empty()) {
    fig.min_ms = *std::min_element(latency_ms.begin(), latency_ms.end());
    fig.max_ms = *std::max_element(latency_ms.begin(), latency_ms.end());
    double sum = 0;
    for (double v : latency_ms) sum += v;
    fig.mean_ms = sum / static_cast<double>(latency_ms.size());
    fig.p50_ms = testing::Percentile(latency_ms, 0.50);
    fig.p99_ms = testing::Percentile(latency_ms, 0.99);
    fig.build_p50_ms = testing::Percentile(build_ms, 0.50);
    fig.build_p99_ms = testing::Percentile(build_ms, 0.99);
    fig.send_p50_ms = testing::Percentile(send_ms, 0.50);
    fig.send_p99_ms = testing::Percentile(send_ms, 0.99);
  }
  const size_t live_clients = all.size() - failed;
  if (window_s > 0 && live_clients > 0) {
    fig.frames_per_s =
        static_cast<double>(frames_in_window) / static_cast<double>(live_clients) / window_s;
  }
  return fig;
}

// --- main -------------------------------------------------------------------

json FiguresJson(const Figures& f) {
  return json{{"clients", f.clients},
              {"samples", f.samples},
              {"measured", f.measured},
              {"expected", f.expected},
              {"min_ms", f.min_ms},
              {"p50_ms", f.p50_ms},
              {"p99_ms", f.p99_ms},
              {"max_ms", f.max_ms},
              {"mean_ms", f.mean_ms},
              {"superseded", f.superseded},
              {"overwritten", f.overwritten},
              {"frames_per_s", f.frames_per_s},
              {"sample_to_frame_built_p50_ms", f.build_p50_ms},
              {"sample_to_frame_built_p99_ms", f.build_p99_ms},
              {"frame_built_to_client_p50_ms", f.send_p50_ms},
              {"frame_built_to_client_p99_ms", f.send_p99_ms},
              {"problems", f.problems},
              {"ok", f.ok()}};
}

int Main(int argc, char** argv) {
  process::ShutdownSignal shutdown;  // Before any thread starts.
  CLI::App app{"gcs_latency_bench: DDS RobotState -> WebSocket fleet frame latency"};
  Options o;
  std::string clients_text = "1,10,50";
  app.add_option("--clients", clients_text, "Client counts, comma-separated");
  app.add_option("--samples", o.samples, "Measured RobotState samples per client count")
      ->check(CLI::Range(1, 1000000));
  app.add_option("--warmup", o.warmup, "Unmeasured samples before them")
      ->check(CLI::Range(0, 100000));
  app.add_option("--rate", o.rate_hz, "RobotState samples per second (robots 0..4 round-robin)")
      ->check(CLI::Range(0.1, 10000.0));
  app.add_option("--tick-hz", o.tick_hz, "gcs-server --tick-hz (fleet frame rate)")
      ->check(CLI::Range(0.1, 100.0));
  app.add_option("--domain", o.domain, "DDS domain id")
      ->check(CLI::Range(0, static_cast<int>(dds::kMaxDomainId)));
  app.add_option("--client-threads", o.client_threads, "Threads running the clients")
      ->check(CLI::Range(1, 2));
  app.add_option("--gcs", o.gcs, "The gcs-server binary (default: beside this one)");
  app.add_flag("--json", o.as_json, "Print a JSON object instead of a table");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // Bad input exits 2, as every executable's.
  }
  o.clients = testing::ParsePositiveList(clients_text);
  if (o.clients.empty()) {
    Log("--clients: expected positive integers separated by commas, got '" + clients_text + "'");
    return 2;
  }
  if (o.gcs.empty()) o.gcs = DefaultGcsPath();

  TempDir dir;
  if (dir.path().empty()) {
    Log("cannot create a temporary folder");
    return 1;
  }
  process::ProcessGroup group;  // Its destructor stops the server on every path.
  Result<ServerHandle> server =
      StartServer(group, o.gcs, dir.path(), o.domain, o.tick_hz, shutdown);
  if (!server.ok()) {
    Log(server.status().ToString());
    return 1;
  }
  Result<std::unique_ptr<StatePublisher>> publisher = StatePublisher::Create(o.domain);
  if (!publisher.ok()) {
    Log(publisher.status().ToString());
    return 1;
  }
  const auto match_deadline = SteadyClock::now() + std::chrono::seconds(15);
  while ((*publisher)->matched_readers() < 1 && SteadyClock::now() < match_deadline &&
         !shutdown.requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if ((*publisher)->matched_readers() < 1) {
    Log("gcs-server's RobotState reader was not discovered on DDS domain " +
        std::to_string(o.domain));
    return 1;
  }
  if ((*publisher)->matched_readers() > 1) {
    Log("warning: " + std::to_string((*publisher)->matched_readers()) +
        " RobotState readers on domain " + std::to_string(o.domain) +
        " (another station is running there)");
  }

  // Stamps: 1000 s + a random offset below one step, so a foreign writer's stamps show.
  std::mt19937_64 random(std::random_device{}());
  const int64_t stamp_base_us =
      1'000'000'000 + static_cast<int64_t>(random() % static_cast<uint64_t>(kStampStepUs - 1)) + 1;
  int64_t next_index = 0;

  bool ok = true;
  json results = json::array();
  if (!o.as_json) {
    std::printf(
        "gcs_latency_bench: gcs-server --tick-hz %g, RobotState %g Hz (%d robots), %d "
        "samples per run\n",
        o.tick_hz, o.rate_hz, kRobots, o.samples);
    std::printf("%7s %11s %8s %8s %8s %8s %8s %11s %9s %7s %15s %15s\n", "clients", "pairs",
                "min_ms", "p50_ms", "p99_ms", "max_ms", "mean_ms", "superseded", "overwr.", "fps",
                "build p50/p99", "fanout p50/p99");
  }
  for (int n : o.clients) {
    if (shutdown.requested()) break;
    const Figures f = RunOnce(n, o, *server, **publisher, stamp_base_us, &next_index, shutdown);
    ok = ok && f.ok();
    results.push_back(FiguresJson(f));
    if (!o.as_json) {
      const double pairs = std::max<double>(1.0, static_cast<double>(f.measured));
      std::printf(
          "%7d %5zu/%-5zu %8.2f %8.2f %8.2f %8.2f %8.2f %6zu %3.0f%% %9zu %7.1f %7.1f/%-7.1f "
          "%7.1f/%-7.1f\n",
          f.clients, f.measured, f.expected, f.min_ms, f.p50_ms, f.p99_ms, f.max_ms, f.mean_ms,
          f.superseded, 100.0 * static_cast<double>(f.superseded) / pairs, f.overwritten,
          f.frames_per_s, f.build_p50_ms, f.build_p99_ms, f.send_p50_ms, f.send_p99_ms);
      for (const std::string& p : f.problems) std::printf("        FAILED: %s\n", p.c_str());
      std::fflush(stdout);
    }
  }

  // SIGTERM, then SIGKILL after 10 s; the exit must be clean.
  for (const process::ChildExit& exit : group.StopAll(std::chrono::seconds(10))) {
    if (!exit.clean()) {
      Log("gcs-server did not stop cleanly: " + exit.ToString() + "; its log:\n" +
          ReadText(server->log_path));
      ok = false;
    }
  }
  if (shutdown.requested()) {
    Log("interrupted");
    ok = false;
  }
  if (o.as_json) {
    std::printf("%s\n", json{{"gcs_latency_bench",
                              {{"tick_hz", o.tick_hz},
                               {"rate_hz", o.rate_hz},
                               {"robots", kRobots},
                               {"samples", o.samples},
                               {"warmup", o.warmup},
                               {"client_threads", o.client_threads},
                               {"parse", "text search for top-level t and wall_ms"},
                               {"results", results},
                               {"ok", ok}}}}
                            .dump(2)
                            .c_str());
  }
  return ok ? 0 : 1;
}

}  // namespace
}  // namespace cartomatic::gcs

int main(int argc, char** argv) {
  try {
    return cartomatic::gcs::Main(argc, argv);
  } catch (const std::exception& e) {  // Unwinding stops the server (ProcessGroup).
    std::fprintf(stderr, "gcs_latency_bench: error: %s\n", e.what());
    return 1;
  }
}
