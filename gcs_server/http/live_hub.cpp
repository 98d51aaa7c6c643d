#include "gcs_server/http/live_hub.h"

#include <algorithm>
#include <utility>

namespace cartomatic::gcs {

std::vector<std::shared_ptr<LiveSink>> LiveHub::LiveSinks() {
  std::vector<std::shared_ptr<LiveSink>> out;
  std::lock_guard<std::mutex> lock(mu_);
  out.reserve(sinks_.size());
  // Locking the weak_ptrs under the mutex and calling the sinks after it is
  // released keeps a slow or closing session from blocking publishers.
  size_t kept = 0;
  for (size_t i = 0; i < sinks_.size(); ++i) {
    if (auto sink = sinks_[i].lock()) {
      out.push_back(std::move(sink));
      // No self-move: libstdc++ empties a weak_ptr moved onto itself.
      if (kept != i) sinks_[kept] = std::move(sinks_[i]);
      ++kept;
    }
  }
  sinks_.resize(kept);
  return out;
}

void LiveHub::PublishFleet(std::string json_text) {
  auto shared = std::make_shared<const std::string>(std::move(json_text));
  for (const auto& sink : LiveSinks()) sink->DeliverFleet(shared);
}

void LiveHub::PublishText(std::string json_text) {
  auto shared = std::make_shared<const std::string>(std::move(json_text));
  for (const auto& sink : LiveSinks()) sink->DeliverText(shared);
}

void LiveHub::PublishTiles(int64_t mission, std::string binary_frame) {
  auto shared = std::make_shared<const std::string>(std::move(binary_frame));
  for (const auto& sink : LiveSinks()) sink->DeliverTiles(mission, shared);
}

void LiveHub::Add(std::weak_ptr<LiveSink> sink) {
  std::lock_guard<std::mutex> lock(mu_);
  sinks_.push_back(std::move(sink));
}

size_t LiveHub::session_count() { return LiveSinks().size(); }

}  // namespace cartomatic::gcs
