#include "shared/dds/counters.h"

namespace cartomatic::dds {

void DropCounter::Count(std::string_view topic, const Status& why) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(topic);
  if (it == entries_.end()) it = entries_.emplace(std::string(topic), Entry{}).first;
  ++it->second.count;
  it->second.last_error = why.ToString();
  ++total_;
}

uint64_t DropCounter::count(std::string_view topic) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(topic);
  return it == entries_.end() ? 0 : it->second.count;
}

uint64_t DropCounter::total() const {
  std::lock_guard<std::mutex> lock(mu_);
  return total_;
}

std::map<std::string, DropCounter::Entry, std::less<>> DropCounter::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_;
}

std::string DropCounter::Summary() const {
  std::lock_guard<std::mutex> lock(mu_);
  std::string out;
  for (const auto& [topic, entry] : entries_) {
    if (!out.empty()) out += "; ";
    out += topic + ": " + std::to_string(entry.count) + " (last: " + entry.last_error + ")";
  }
  return out;
}

void BytesCounter::Add(std::string_view topic, size_t bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(topic);
  if (it == entries_.end()) it = entries_.emplace(std::string(topic), Entry{}).first;
  ++it->second.samples;
  it->second.bytes += bytes;
}

BytesCounter::Entry BytesCounter::Of(std::string_view topic) const {
  std::lock_guard<std::mutex> lock(mu_);
  auto it = entries_.find(topic);
  return it == entries_.end() ? Entry{} : it->second;
}

BytesCounter::Entry BytesCounter::Total() const {
  std::lock_guard<std::mutex> lock(mu_);
  Entry total;
  for (const auto& [topic, entry] : entries_) {
    total.samples += entry.samples;
    total.bytes += entry.bytes;
  }
  return total;
}

std::map<std::string, BytesCounter::Entry, std::less<>> BytesCounter::Snapshot() const {
  std::lock_guard<std::mutex> lock(mu_);
  return entries_;
}

}  // namespace cartomatic::dds
