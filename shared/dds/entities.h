// RAII C++ over the Cyclone DDS C API: owned samples, topics, writers and
// readers of the generated types in shared/msgs (T = the C struct, e.g.
// cartomatic_msgs_LaserScan; its facts come from TopicTraits<T>).
//
// Ownership: every owner deletes copy and allows move. A Topic, Reader or
// Writer must not outlive the Participant it was created from (deleting the
// participant deletes them in Cyclone).
// Threading: Cyclone entities are thread-safe; these wrappers add no state, so
// Write may be called from any thread. Take a reader from one thread only
// (the process's DDS thread, dds_loop.h).
#ifndef CARTOMATIC_SHARED_DDS_ENTITIES_H_
#define CARTOMATIC_SHARED_DDS_ENTITIES_H_

#include <dds/dds.h>

#include <algorithm>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "shared/core/status.h"
#include "shared/dds/counters.h"
#include "shared/dds/participant.h"
#include "shared/dds/qos.h"
#include "shared/dds/topic_names.h"
#include "shared/dds/topic_traits.h"

namespace cartomatic::dds {

// An owned message: a zero-initialised T whose sequences this object frees
// (dds_sample_free with DDS_FREE_CONTENTS, so buffers must come from dds_alloc
// with _release set; AssignSequence does that). Move-only.
template <typename T>
class Sample {
 public:
  Sample() = default;
  Sample(Sample&& other) noexcept : value_(other.value_) { other.value_ = T{}; }
  Sample& operator=(Sample&& other) noexcept {
    if (this != &other) {
      Free();
      value_ = other.value_;
      other.value_ = T{};
    }
    return *this;
  }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  ~Sample() { Free(); }

  T& get() { return value_; }
  const T& get() const { return value_; }
  T* operator->() { return &value_; }
  const T* operator->() const { return &value_; }

 private:
  void Free() { dds_sample_free(&value_, TopicTraits<T>::Descriptor(), DDS_FREE_CONTENTS); }
  T value_{};
};

// Replaces a generated sequence's contents with a copy of `values`, in a
// buffer the sample owns (freed by Sample<T> or dds_sample_free).
template <typename Seq, typename E>
void AssignSequence(Seq* seq, std::span<const E> values) {
  static_assert(std::is_same_v<std::remove_pointer_t<decltype(seq->_buffer)>, E>);
  if (seq->_release && seq->_buffer != nullptr) dds_free(seq->_buffer);
  seq->_buffer = nullptr;
  seq->_length = seq->_maximum = static_cast<uint32_t>(values.size());
  seq->_release = true;
  if (values.empty()) return;
  seq->_buffer = static_cast<E*>(dds_alloc(values.size() * sizeof(E)));
  std::copy(values.begin(), values.end(), seq->_buffer);
}

// Base of the entity owners: deletes the entity (and its children) once.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      Reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity() { Reset(); }

  dds_entity_t handle() const { return handle_; }

 private:
  void Reset() {
    if (handle_ > 0) dds_delete(handle_);
    handle_ = 0;
  }
  dds_entity_t handle_ = 0;
};

template <typename T>
class Topic {
 public:
  // The topic TopicName<T>(robot) (topic_names.h: a per-robot name for the
  // sensor topics when `robot` is set) with its profile's QoS.
  static Result<Topic> Create(const Participant& participant, const QosOptions& options = {},
                              std::optional<int> robot = std::nullopt) {
    const Qos qos = Qos::Profile(TopicTraits<T>::kProfile, options);
    const std::string name = TopicName<T>(robot);
    const dds_entity_t h = dds_create_topic(participant.handle(), TopicTraits<T>::Descriptor(),
                                            name.c_str(), qos.get(), nullptr);
    if (h < 0) return DdsError(h, "dds_create_topic(" + name + ")");
    return Topic(h);
  }

  dds_entity_t handle() const { return entity_.handle(); }

 private:
  explicit Topic(dds_entity_t h) : entity_(h) {}
  Entity entity_;
};

template <typename T>
class Writer {
 public:
  // `bytes` (borrowed, may be null, must outlive the writer) counts what Write
  // sends.
  static Result<Writer> Create(const Participant& participant, const Topic<T>& topic,
                               const QosOptions& options = {}, BytesCounter* bytes = nullptr) {
    const Qos qos = Qos::Profile(TopicTraits<T>::kProfile, options);
    const dds_entity_t h =
        dds_create_writer(participant.handle(), topic.handle(), qos.get(), nullptr);
    if (h < 0) return DdsError(h, "dds_create_writer(" + std::string(TopicTraits<T>::kName) + ")");
    return Writer(h, bytes);
  }

  // Fails with DEADLINE_EXCEEDED when a reliable history stays full for
  // QosOptions::max_blocking_time.
  Status Write(const T& sample) {
    const dds_return_t rc = dds_write(handle(), &sample);
    if (rc < 0) return DdsError(rc, "dds_write(" + std::string(TopicTraits<T>::kName) + ")");
    if (bytes_ != nullptr) bytes_->Add(TopicTraits<T>::kName, TopicTraits<T>::WireSize(sample));
    return Status::Ok();
  }
  Status Write(const Sample<T>& sample) { return Write(sample.get()); }

  // Ends the instance of `key`'s key fields: readers see it disposed.
  Status Dispose(const T& key) {
    const dds_return_t rc = dds_dispose(handle(), &key);
    if (rc < 0) return DdsError(rc, "dds_dispose(" + std::string(TopicTraits<T>::kName) + ")");
    return Status::Ok();
  }

  // Readers currently matched (for discovery waits).
  int MatchedReaders() const {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(handle(), &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }

  dds_entity_t handle() const { return entity_.handle(); }

 private:
  Writer(dds_entity_t h, BytesCounter* bytes) : entity_(h), bytes_(bytes) {}
  Entity entity_;
  BytesCounter* bytes_;
};

enum class InstanceState {
  kAlive,
  kDisposed,   // A writer disposed it (e.g. a node that shut down cleanly).
  kNoWriters,  // No live writer left: its process died or lost liveliness.
};

struct SampleInfo {
  bool valid_data = false;  // false: only the key fields of the sample are set.
  InstanceState instance_state = InstanceState::kAlive;
  int64_t source_timestamp_ns = 0;  // Writer's wall clock.
  dds_instance_handle_t instance_handle = 0;
  dds_instance_handle_t publication_handle = 0;
};

SampleInfo ToSampleInfo(const dds_sample_info_t& info);

// Samples on loan from a reader; the loan is returned on destruction, so the
// samples (and their sequences) are valid only while this object lives.
// Move-only.
template <typename T>
class LoanedSamples {
 public:
  LoanedSamples() = default;
  LoanedSamples(dds_entity_t reader, std::vector<void*> buffers,
                std::vector<dds_sample_info_t> infos, size_t n)
      : reader_(reader), buffers_(std::move(buffers)), infos_(std::move(infos)), n_(n) {}
  LoanedSamples(LoanedSamples&& other) noexcept
      : reader_(other.reader_),
        buffers_(std::move(other.buffers_)),
        infos_(std::move(other.infos_)),
        n_(std::exchange(other.n_, 0)) {}
  LoanedSamples& operator=(LoanedSamples&& other) noexcept {
    if (this != &other) {
      Return();
      reader_ = other.reader_;
      buffers_ = std::move(other.buffers_);
      infos_ = std::move(other.infos_);
      n_ = std::exchange(other.n_, 0);
    }
    return *this;
  }
  LoanedSamples(const LoanedSamples&) = delete;
  LoanedSamples& operator=(const LoanedSamples&) = delete;
  ~LoanedSamples() { Return(); }

  size_t size() const { return n_; }
  bool empty() const { return n_ == 0; }
  // REQUIRES: i < size().
  const T& data(size_t i) const { return *static_cast<const T*>(buffers_[i]); }
  SampleInfo info(size_t i) const { return ToSampleInfo(infos_[i]); }

 private:
  void Return() {
    if (n_ > 0) dds_return_loan(reader_, buffers_.data(), static_cast<int32_t>(n_));
    n_ = 0;
  }
  dds_entity_t reader_ = 0;
  std::vector<void*> buffers_;
  std::vector<dds_sample_info_t> infos_;
  size_t n_ = 0;
};

struct LivelinessChanged {
  uint32_t alive_count = 0;      // Writers currently alive.
  uint32_t not_alive_count = 0;  // Writers matched but not alive.
  int32_t alive_count_change = 0;
  int32_t not_alive_count_change = 0;
};

struct DeadlineMissed {
  uint32_t total_count = 0;
  int32_t total_count_change = 0;  // Since the last call.
  std::optional<int> robot_id;     // Of the last instance that missed it, when keyed by robot.
};

template <typename T>
class Reader {
 public:
  static Result<Reader> Create(const Participant& participant, const Topic<T>& topic,
                               const QosOptions& options = {}) {
    const Qos qos = Qos::Profile(TopicTraits<T>::kProfile, options);
    const std::string name(TopicTraits<T>::kName);
    const dds_entity_t h =
        dds_create_reader(participant.handle(), topic.handle(), qos.get(), nullptr);
    if (h < 0) return DdsError(h, "dds_create_reader(" + name + ")");
    Reader reader(h);
    // Triggers on any sample, valid or an instance-state change.
    const dds_entity_t cond = dds_create_readcondition(h, DDS_ANY_STATE);
    if (cond < 0) return DdsError(cond, "dds_create_readcondition(" + name + ")");
    reader.read_condition_ = cond;
    return reader;
  }

  // Takes up to `max` samples (valid ones and instance-state changes), on loan.
  Result<LoanedSamples<T>> Take(size_t max = 64) {
    std::vector<void*> buffers(max, nullptr);  // buffers[0] == null: Cyclone lends.
    std::vector<dds_sample_info_t> infos(max);
    const dds_return_t n =
        dds_take(handle(), buffers.data(), infos.data(), max, static_cast<uint32_t>(max));
    if (n < 0) return DdsError(n, "dds_take(" + std::string(TopicTraits<T>::kName) + ")");
    return LoanedSamples<T>(handle(), std::move(buffers), std::move(infos), static_cast<size_t>(n));
  }

  // Reading a status resets its "changed" flag (and the waitset trigger).
  Result<LivelinessChanged> GetLivelinessChanged() {
    dds_liveliness_changed_status_t st{};
    const dds_return_t rc = dds_get_liveliness_changed_status(handle(), &st);
    if (rc < 0) return DdsError(rc, "dds_get_liveliness_changed_status");
    return LivelinessChanged{st.alive_count, st.not_alive_count, st.alive_count_change,
                             st.not_alive_count_change};
  }
  Result<DeadlineMissed> GetDeadlineMissed() {
    dds_requested_deadline_missed_status_t st{};
    const dds_return_t rc = dds_get_requested_deadline_missed_status(handle(), &st);
    if (rc < 0) return DdsError(rc, "dds_get_requested_deadline_missed_status");
    DeadlineMissed out{st.total_count, st.total_count_change, std::nullopt};
    if (st.last_instance_handle != 0) out.robot_id = RobotIdOfInstance(st.last_instance_handle);
    return out;
  }

  // The robot key of an instance, if the topic has one and the instance is known.
  std::optional<int> RobotIdOfInstance(dds_instance_handle_t instance) const {
    Sample<T> key;
    if (dds_instance_get_key(handle(), instance, &key.get()) < 0) return std::nullopt;
    return TopicTraits<T>::RobotId(key.get());
  }

  int MatchedWriters() const {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(handle(), &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }

  dds_entity_t handle() const { return entity_.handle(); }
  // A read condition on any sample state, owned by the reader (for WaitSet).
  dds_entity_t read_condition() const { return read_condition_; }

 private:
  explicit Reader(dds_entity_t h) : entity_(h) {}
  Entity entity_;
  dds_entity_t read_condition_ = 0;  // Child of entity_, deleted with it.
};

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_ENTITIES_H_
