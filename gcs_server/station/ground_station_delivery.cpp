// GroundStation's delivery: what a call built under the state lock goes out
// after it, in posting order (ground_station.h, Post and Deliver).
#include <cstdio>
#include <mutex>
#include <utility>

#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

namespace {
// The station whose outboxes this thread is delivering (a sink calling back).
thread_local const GroundStation* delivering = nullptr;
}  // namespace

void GroundStation::Post(Outbox* out) {
  if (!out->mission_update && out->commands.empty() && out->requests.empty() &&
      out->tiles.empty() && out->messages.empty() && !out->fleet) {
    return;
  }
  posted_.push_back(std::exchange(*out, Outbox{}));
}

void GroundStation::Deliver() {
  if (delivering == this) return;  // The loop below sends it next.
  std::lock_guard<std::mutex> send(send_mu_);
  struct Mark {  // This thread delivers this station's outboxes until the scope ends.
    explicit Mark(const GroundStation* station) : outer(delivering) { delivering = station; }
    ~Mark() { delivering = outer; }
    const GroundStation* outer;
  } mark(this);
  for (;;) {
    Outbox next;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (posted_.empty()) break;
      next = std::move(posted_.front());
      posted_.pop_front();
    }
    DeliverOne(std::move(next));
  }
}

void GroundStation::DeliverOne(Outbox outbox) {
  if (outbox.mission_update) {
    if (Status s = store_->UpdateMission(*outbox.mission_update); !s.ok()) {
      std::fprintf(stderr, "gcs-server: %s\n", s.ToString().c_str());
      if (s.code() == StatusCode::kUnavailable) {  // A full disk: tried again (WatchStore).
        std::lock_guard<std::mutex> lock(mu_);
        retry_update_ = *outbox.mission_update;
      }
    }
    (void)store_->Flush();  // The ended mission's last rows, before anyone reads them.
  }
  for (const MissionCommand& c : outbox.commands) {
    if (Status s = commands_(c); !s.ok()) {
      std::fprintf(stderr, "gcs-server: publishing a mission command failed: %s\n",
                   s.ToString().c_str());
    }
  }
  LiveOutput* sink;
  RequestSink requests;
  {
    std::lock_guard<std::mutex> lock(mu_);
    sink = live_;
    if (!outbox.requests.empty()) requests = requests_;
  }
  for (const KeyframeRequest& r : outbox.requests) {
    if (Status s = requests(r); !s.ok()) {
      std::fprintf(stderr, "gcs-server: publishing a keyframe request failed: %s\n",
                   s.ToString().c_str());
    }
  }
  if (sink == nullptr) return;
  for (const Outbox::Tiles& t : outbox.tiles) sink->PublishTiles(t.mission, t.batch);
  for (const LiveMessage& message : outbox.messages) sink->Publish(message);
  if (outbox.fleet) sink->PublishFleet(*outbox.fleet);
}

}  // namespace cartomatic::gcs
