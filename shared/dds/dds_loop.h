// The one DDS thread of a process (docs/protocol.md, "Threading"): it waits on
// a waitset, takes samples, converts and validates them (conversions.h) and
// hands core values to handlers; invalid samples are dropped and counted.
// Nothing is done in Cyclone listeners: no entity is created and nothing is
// written from a Cyclone thread.
#ifndef CARTOMATIC_SHARED_DDS_DDS_LOOP_H_
#define CARTOMATIC_SHARED_DDS_DDS_LOOP_H_

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "shared/core/status.h"
#include "shared/dds/conversions.h"
#include "shared/dds/counters.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"
#include "shared/dds/waitset.h"

namespace cartomatic::dds {

// An instance that ended: its writer disposed it, or no live writer is left
// (the writing process died or lost liveliness). For RobotState this is how a
// node learns that another robot is gone.
struct InstanceChange {
  std::string_view topic;
  InstanceState state = InstanceState::kAlive;
  std::optional<int> robot_id;  // The instance's robot key, when the topic has one.
};

struct DdsLoopOptions {
  MessageLimits limits;              // What conversions accept.
  size_t max_samples_per_take = 32;  // Loan size; a reader is drained in several takes.
  // How long one Wait blocks when nothing happens (wall time); bounds how late
  // Stop() is noticed if a wake-up were lost.
  std::chrono::milliseconds wait_timeout{500};
};

// Threading: Subscribe*/Watch* are called before Start() (or between RunOnce
// calls on the thread that runs them); handlers then run on the loop's thread,
// one at a time, and may write (dds_write is thread-safe) but should not block.
// Stop() may be called from any thread. A handler that throws is caught and
// counted as a drop. Readers, `drops` and the Participant are borrowed and
// must outlive the loop.
class DdsLoop {
 public:
  // `drops` may be null (drops are then not counted).
  // Heap-allocated because handlers refer to the loop. Not movable.
  static Result<std::unique_ptr<DdsLoop>> Create(const Participant& participant, DropCounter* drops,
                                                 DdsLoopOptions options = {});

  DdsLoop(const DdsLoop&) = delete;
  DdsLoop& operator=(const DdsLoop&) = delete;
  ~DdsLoop() { Stop(); }

  // Valid samples of `reader` are converted with FromMessage(msg, limits) and
  // passed to on_value (the converted type: RobotSample<LaserScan>,
  // RobotStatus, ...); instances that end are passed to on_instance (once per
  // taken sample in a not-alive state, so possibly more than once).
  template <typename T, typename OnValue>
  Status Subscribe(Reader<T>* reader, OnValue on_value,
                   std::function<void(const InstanceChange&)> on_instance = {}) {
    auto dispatch = [this, reader, on_value = std::move(on_value),
                     on_instance = std::move(on_instance)]() {
      Drain(reader, [&](const T& msg, const SampleInfo& info) {
        if (info.valid_data) {
          auto value = FromMessage(msg, options_.limits);
          if (value.ok()) {
            on_value(std::move(value).value());
          } else {
            CountDrop(TopicTraits<T>::kName, value.status());
          }
        }
        // The end of an instance comes as an invalid (key-only) sample, or
        // rides on the last valid one when that was not taken yet.
        if (on_instance && info.instance_state != InstanceState::kAlive) {
          on_instance(InstanceChange{TopicTraits<T>::kName, info.instance_state,
                                     TopicTraits<T>::RobotId(msg)});
        }
      });
    };
    return Add(reader->read_condition(), std::move(dispatch));
  }

  // Raw access: every sample (valid or not) with its info, on loan during the call.
  template <typename T>
  Status SubscribeRaw(Reader<T>* reader,
                      std::function<void(const T&, const SampleInfo&)> on_sample) {
    return Add(reader->read_condition(),
               [this, reader, on_sample = std::move(on_sample)]() { Drain(reader, on_sample); });
  }

  // Reader statuses: a missed requested deadline (TrackCommand: stop the
  // tracks) and liveliness changes of matched writers. Either may be empty.
  template <typename T>
  Status WatchStatus(Reader<T>* reader, std::function<void(const DeadlineMissed&)> on_deadline,
                     std::function<void(const LivelinessChanged&)> on_liveliness = {}) {
    uint32_t mask = 0;
    if (on_deadline) mask |= DDS_REQUESTED_DEADLINE_MISSED_STATUS;
    if (on_liveliness) mask |= DDS_LIVELINESS_CHANGED_STATUS;
    const dds_return_t rc = dds_set_status_mask(reader->handle(), mask);
    if (rc < 0) return DdsError(rc, "dds_set_status_mask");
    return Add(reader->handle(), [this, reader, on_deadline = std::move(on_deadline),
                                  on_liveliness = std::move(on_liveliness)]() {
      Guarded(TopicTraits<T>::kName, [&] {
        if (on_deadline) {
          auto st = reader->GetDeadlineMissed();
          if (st.ok() && st->total_count_change > 0) on_deadline(*st);
        }
        if (on_liveliness) {
          auto st = reader->GetLivelinessChanged();
          if (st.ok() && (st->alive_count_change != 0 || st->not_alive_count_change != 0)) {
            on_liveliness(*st);
          }
        }
      });
    });
  }

  // Runs the loop on a new thread until Stop(). REQUIRES: not running.
  void Start();
  // Wakes and joins the thread. Idempotent; safe from any thread but the loop's own.
  void Stop();
  bool running() const { return thread_.joinable(); }

  // One wait-and-dispatch round on the caller's thread (for owners that run
  // their own loop, and tests). Returns the number of conditions handled.
  Result<int> RunOnce(std::chrono::nanoseconds timeout);

 private:
  DdsLoop(WaitSet waitset, DropCounter* drops, DdsLoopOptions options)
      : waitset_(std::move(waitset)), drops_(drops), options_(options) {}

  Status Add(dds_entity_t condition, std::function<void()> dispatch);
  void CountDrop(std::string_view topic, const Status& why);
  // Runs fn, counting an exception as a drop of `topic`.
  void Guarded(std::string_view topic, const std::function<void()>& fn);

  template <typename T, typename Fn>
  void Drain(Reader<T>* reader, const Fn& fn) {
    for (;;) {
      auto samples = reader->Take(options_.max_samples_per_take);
      if (!samples.ok()) {
        CountDrop(TopicTraits<T>::kName, samples.status());
        return;
      }
      for (size_t i = 0; i < samples->size(); ++i) {
        Guarded(TopicTraits<T>::kName, [&] { fn(samples->data(i), samples->info(i)); });
      }
      if (samples->size() < options_.max_samples_per_take) return;
    }
  }

  WaitSet waitset_;
  DropCounter* drops_;
  DdsLoopOptions options_;
  std::vector<std::function<void()>> dispatch_;  // Index = attach token.
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_DDS_LOOP_H_
