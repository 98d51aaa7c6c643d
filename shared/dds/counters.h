// What a process dropped and what it sent, per topic, for its status report
// (RobotState.dropped_samples, the mission's DDS bytes per robot per second).
#ifndef CARTOMATIC_SHARED_DDS_COUNTERS_H_
#define CARTOMATIC_SHARED_DDS_COUNTERS_H_

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <string_view>

#include "shared/core/status.h"

namespace cartomatic::dds {

// Samples dropped because they failed validation (conversions.h) or a handler
// failed, per topic, with the last error. Safe for concurrent use.
class DropCounter {
 public:
  struct Entry {
    uint64_t count = 0;
    std::string last_error;  // Status::ToString() of the last drop.
  };

  void Count(std::string_view topic, const Status& why);
  uint64_t count(std::string_view topic) const;
  uint64_t total() const;
  std::map<std::string, Entry, std::less<>> Snapshot() const;
  // "LaserScan: 2 (last: DATA_LOSS: ...); MapTile: 1 (...)"; empty when none.
  std::string Summary() const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, Entry, std::less<>> entries_;  // Guarded by mu_.
  uint64_t total_ = 0;                                 // Guarded by mu_.
};

// Samples and estimated serialized payload bytes written per topic (CDR size
// from TopicTraits<T>::WireSize; RTPS/UDP headers, about 60 bytes a sample,
// and retransmissions are not included). Safe for concurrent use.
class BytesCounter {
 public:
  struct Entry {
    uint64_t samples = 0;
    uint64_t bytes = 0;
  };

  void Add(std::string_view topic, size_t bytes);
  Entry Of(std::string_view topic) const;
  Entry Total() const;
  std::map<std::string, Entry, std::less<>> Snapshot() const;

 private:
  mutable std::mutex mu_;
  std::map<std::string, Entry, std::less<>> entries_;  // Guarded by mu_.
};

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_COUNTERS_H_
