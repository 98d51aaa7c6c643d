#include "gcs_server/station/station_types.h"

#include <algorithm>
#include <array>

#include "shared/core/enum_names.h"

namespace cartomatic::gcs {
namespace {

constexpr std::array<std::string_view, 3> kStateNames = {"running", "finished", "aborted"};

}  // namespace

std::string_view MissionStateName(MissionState state) { return EnumName(kStateNames, state); }

std::optional<MissionState> MissionStateFromName(std::string_view name) {
  return EnumFromName<MissionState>(kStateNames, name);
}

std::vector<TileBatch> SplitIntoBatches(const std::vector<mapping::VersionedTile>& tiles) {
  std::vector<TileBatch> batches;
  for (size_t k = 0; k < tiles.size(); k += kMaxTilesPerBatch) {
    const size_t end = std::min(tiles.size(), k + kMaxTilesPerBatch);
    batches.emplace_back(tiles.begin() + static_cast<std::ptrdiff_t>(k),
                         tiles.begin() + static_cast<std::ptrdiff_t>(end));
  }
  return batches;
}

}  // namespace cartomatic::gcs
