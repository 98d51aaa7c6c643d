#include "gcs_server/station/station_types.h"

#include <algorithm>
#include <array>

namespace cartomatic::gcs {
namespace {

constexpr std::array<std::string_view, 3> kStateNames = {"running", "finished", "aborted"};

}  // namespace

std::string_view MissionStateName(MissionState state) {
  const auto k = static_cast<size_t>(state);
  return k < kStateNames.size() ? kStateNames[k] : "invalid";
}

std::optional<MissionState> MissionStateFromName(std::string_view name) {
  for (size_t k = 0; k < kStateNames.size(); ++k) {
    if (kStateNames[k] == name) return static_cast<MissionState>(k);
  }
  return std::nullopt;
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
