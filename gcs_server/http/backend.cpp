#include "gcs_server/http/backend.h"

#include "gcs_server/http/json_views.h"

namespace cartomatic::gcs {

Result<LiveSnapshot> Backend::Subscribe(std::optional<int64_t> mission,
                                        uint64_t tiles_since) const {
  Result<SubscriptionState> state = SubscriptionFor(mission, tiles_since);
  if (!state.ok()) return state.status();
  return SnapshotOf(*state);
}

}  // namespace cartomatic::gcs
