#include "gcs_server/http/server.h"

#include <algorithm>
#include <atomic>
#include <boost/asio/io_context.hpp>
#include <condition_variable>
#include <cstdio>
#include <exception>
#include <mutex>
#include <thread>
#include <utility>

#include "gcs_server/http/listener.h"
#include "gcs_server/http/shared_state.h"

namespace cartomatic::gcs {

// The io_context, its threads and the listener; the sessions hang off the
// shared state (shared_state.h).
struct Server::Impl {
  Impl(ServerOptions options, Backend& backend, Authenticator& auth)
      : state(std::make_shared<SharedState>(std::move(options), backend, auth)),
        ioc(std::max(1, state->options.io_threads)) {}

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

  std::shared_ptr<SharedState> state;
  boost::asio::io_context ioc;
  std::unique_ptr<Listener> listener;  // Set by Start(); destroyed before ioc.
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
  const ServerOptions& options = impl_->state->options;
  Result<std::unique_ptr<Listener>> listener =
      Listener::Open(impl_->ioc, options.bind_address, options.port, impl_->state);
  if (!listener.ok()) return listener.status();
  impl_->listener = std::move(*listener);
  impl_->port = impl_->listener->port();
  impl_->started = true;
  impl_->listener->Run();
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
  impl.state->stopping = true;
  impl.listener->Close();
  // Polite first, then cut; the io_context stop is the last resort, so Stop()
  // is bounded even if a handler misbehaves.
  impl.state->sessions.ShutdownAll(/*hard=*/false);
  if (!impl.WaitThreads(std::chrono::milliseconds(1000))) {
    impl.state->sessions.ShutdownAll(/*hard=*/true);
    if (!impl.WaitThreads(std::chrono::milliseconds(1000))) impl.ioc.stop();
  }
  for (auto& thread : impl.threads) thread.join();
  impl.threads.clear();
}

uint16_t Server::port() const { return impl_->port; }

LiveHub& Server::hub() { return impl_->state->hub; }
FoxgloveHub& Server::foxglove() { return impl_->state->foxglove; }

}  // namespace cartomatic::gcs
