// A DDS waitset with its own guard condition, so that another thread can wake
// a blocked Wait (shutdown).
#ifndef CARTOMATIC_SHARED_DDS_WAITSET_H_
#define CARTOMATIC_SHARED_DDS_WAITSET_H_

#include <dds/dds.h>

#include <chrono>
#include <vector>

#include "shared/core/status.h"
#include "shared/dds/entities.h"
#include "shared/dds/participant.h"

namespace cartomatic::dds {

// Not thread-safe except Wake(), which any thread may call. Owned by the DDS
// thread; must not outlive its Participant. Move-only.
class WaitSet {
 public:
  // Token that Wait reports when Wake() was called.
  static constexpr dds_attach_t kWakeToken = -1;

  static Result<WaitSet> Create(const Participant& participant);

  // Attaches a condition (a reader's read_condition()) or an entity whose
  // status mask is set (a reader, for deadline and liveliness statuses);
  // Wait reports `token` when it triggers. REQUIRES: token != kWakeToken.
  Status Attach(dds_entity_t condition, dds_attach_t token);
  Status Detach(dds_entity_t condition);

  // Blocks until attached conditions trigger or `timeout` (wall time) passes.
  // Returns the tokens that triggered, empty on timeout; a Wake() is reported
  // once as kWakeToken and then cleared.
  Result<std::vector<dds_attach_t>> Wait(std::chrono::nanoseconds timeout);

  // Makes the current or next Wait return. Safe from any thread.
  void Wake();

 private:
  WaitSet(dds_entity_t waitset, dds_entity_t guard) : waitset_(waitset), guard_(guard) {}
  Entity waitset_;
  Entity guard_;
  size_t attached_ = 1;  // The guard condition.
};

}  // namespace cartomatic::dds

#endif  // CARTOMATIC_SHARED_DDS_WAITSET_H_
