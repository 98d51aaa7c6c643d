// Issue 19 §2: what the station hands the mission's MCAP recording beyond the
// other downloads' inputs (gcs_server/app/mission_mcap.h).
#include "gcs_server/station/ground_station.h"

namespace cartomatic::gcs {

Result<std::vector<KeyframeRow>> GroundStation::StoredKeyframes(int64_t mission) const {
  AwaitFinalMap(mission);  // The late uploads are in the store once the final map is.
  return store_->Keyframes(mission);
}

}  // namespace cartomatic::gcs
