#include "gcs_server/http/foxglove_hub.h"

#include <algorithm>
#include <utility>

namespace cartomatic::gcs {

std::vector<std::shared_ptr<FoxgloveSink>> FoxgloveHub::LiveSinksLocked() {
  std::vector<std::shared_ptr<FoxgloveSink>> live;
  live.reserve(sinks_.size());
  std::erase_if(sinks_, [&](const std::weak_ptr<FoxgloveSink>& weak) {
    auto sink = weak.lock();
    if (!sink) return true;
    live.push_back(std::move(sink));
    return false;
  });
  return live;
}

uint32_t FoxgloveHub::ChannelLocked(std::string_view topic, std::string_view schema_name,
                                    const std::vector<std::shared_ptr<FoxgloveSink>>& sinks) {
  if (auto it = by_topic_.find(topic); it != by_topic_.end()) return it->second;
  const uint32_t id = next_id_++;
  by_topic_.emplace(std::string(topic), id);
  Entry& entry = channels_[id];
  entry.channel = {id, std::string(topic), std::string(schema_name)};
  auto advertise = std::make_shared<const std::string>(AdvertiseJson({entry.channel}));
  for (const auto& sink : sinks) sink->DeliverAdvertise(advertise);
  return id;
}

void FoxgloveHub::Advertise(std::string_view topic, std::string_view schema_name) {
  std::lock_guard<std::mutex> lock(mu_);
  ChannelLocked(topic, schema_name, LiveSinksLocked());
}

bool FoxgloveHub::Subscribed(std::string_view topic) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = by_topic_.find(topic);
  if (it == by_topic_.end()) return false;
  for (const auto& sink : LiveSinksLocked()) {
    if (sink->Wants(it->second)) return true;
  }
  return false;
}

bool FoxgloveHub::Due(std::string_view topic, uint64_t now_ns, uint64_t idle_refresh_ns) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = by_topic_.find(topic);
  if (it == by_topic_.end()) return true;
  for (const auto& sink : LiveSinksLocked()) {
    if (sink->Wants(it->second)) return true;
  }
  Entry& entry = channels_[it->second];
  if (entry.latest.has_value() && entry.idle_refreshed_ns != 0 &&
      now_ns >= entry.idle_refreshed_ns && now_ns - entry.idle_refreshed_ns < idle_refresh_ns) {
    return false;
  }
  entry.idle_refreshed_ns = now_ns;
  return true;
}

void FoxgloveHub::Publish(std::string_view topic, std::string_view schema_name,
                          uint64_t log_time_ns, std::string payload, bool latest_wins) {
  std::lock_guard<std::mutex> lock(mu_);
  const std::vector<std::shared_ptr<FoxgloveSink>> sinks = LiveSinksLocked();
  const uint32_t id = ChannelLocked(topic, schema_name, sinks);
  FoxgloveMessage message{id, log_time_ns, std::make_shared<const std::string>(std::move(payload)),
                          latest_wins};
  channels_[id].latest = message;
  for (const auto& sink : sinks) {
    if (sink->Wants(id)) sink->DeliverMessage(message);
  }
}

FoxgloveHub::Joined FoxgloveHub::Join(std::weak_ptr<FoxgloveSink> sink) {
  std::lock_guard<std::mutex> lock(mu_);
  sinks_.push_back(std::move(sink));
  std::vector<FoxgloveChannel> all;
  for (const auto& [id, entry] : channels_) all.push_back(entry.channel);
  return {all.empty() ? std::string() : AdvertiseJson(all)};
}

std::optional<FoxgloveMessage> FoxgloveHub::Latest(uint32_t channel) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = channels_.find(channel);
  if (it == channels_.end()) return std::nullopt;
  return it->second.latest;
}

bool FoxgloveHub::HasChannel(uint32_t channel) {
  std::lock_guard<std::mutex> lock(mu_);
  return channels_.count(channel) > 0;
}

std::vector<FoxgloveChannel> FoxgloveHub::Channels() {
  std::lock_guard<std::mutex> lock(mu_);
  std::vector<FoxgloveChannel> all;
  for (const auto& [id, entry] : channels_) all.push_back(entry.channel);
  return all;
}

size_t FoxgloveHub::session_count() {
  std::lock_guard<std::mutex> lock(mu_);
  return LiveSinksLocked().size();
}

}  // namespace cartomatic::gcs
