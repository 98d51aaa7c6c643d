// The in-memory mission store: the same semantics as the SQLite store (rows of
// a mission that does not exist are refused as its foreign keys refuse them,
// a row with the key of a stored one replaces it), with every row "committed"
// as soon as it is appended. For tests and the server's no-data-dir mode.
#include <algorithm>
#include <map>
#include <mutex>
#include <tuple>
#include <utility>

#include "gcs_server/storage/mission_store.h"

namespace cartomatic::gcs {
namespace {

// (level, tx, ty) of a tile within one (mission, layer).
using TileKey3 = std::tuple<int, int, int>;

struct MissionData {
  MissionRow row;
  std::map<std::pair<int, uint32_t>, KeyframeRow> keyframes;                     // (robot, seq).
  std::map<std::string, std::map<TileKey3, std::map<uint64_t, TileRow>>> tiles;  // By layer.
  std::vector<PoseRow> poses;                                                    // Appended order.
  std::vector<CoverageRow> coverage;
  // (robot, seq, t): a restarted node numbers from 0 again.
  std::map<std::tuple<int, uint32_t, double>, RgbdKeyframeRow> rgbd_keyframes;
};

// The tiles in the order of LatestTiles and TilesSince: by version, ties by key.
void SortByVersion(std::vector<TileRow>* tiles) {
  std::sort(tiles->begin(), tiles->end(), [](const TileRow& a, const TileRow& b) {
    return std::tie(a.version, a.level, a.tx, a.ty) < std::tie(b.version, b.level, b.tx, b.ty);
  });
}

// Thread-safety: safe for concurrent use; one mutex guards everything.
class MemoryMissionStore final : public MissionStore {
 public:
  Result<int64_t> CreateMission(const MissionRow& mission) override {
    std::lock_guard lock(mu_);
    int64_t id = missions_.empty() ? 1 : missions_.rbegin()->first + 1;
    if (mission.id != 0) {
      if (missions_.count(mission.id) != 0) {
        return FailedPreconditionError("mission " + std::to_string(mission.id) + " exists");
      }
      id = mission.id;
    }
    MissionData& data = missions_[id];
    data.row = mission;
    data.row.id = id;
    return id;
  }

  Status UpdateMission(const MissionRow& mission) override {
    std::lock_guard lock(mu_);
    auto it = missions_.find(mission.id);
    if (it == missions_.end()) return NotFoundError(MissingMission(mission.id));
    it->second.row = mission;
    return Status::Ok();
  }

  void AppendKeyframe(KeyframeRow row) override {
    std::lock_guard lock(mu_);
    if (MissionData* data = Accept(row.mission, "keyframe")) {
      data->keyframes[{row.robot, row.seq}] = std::move(row);
    }
  }

  void AppendRgbdKeyframe(RgbdKeyframeRow row) override {
    std::lock_guard lock(mu_);
    if (MissionData* data = Accept(row.mission, "RGB-D keyframe")) {
      data->rgbd_keyframes[{row.robot, row.seq, row.t}] = std::move(row);
    }
  }

  void AppendTile(TileRow row) override {
    std::lock_guard lock(mu_);
    if (MissionData* data = Accept(row.mission, "tile")) {
      const uint64_t version = row.version;
      data->tiles[row.layer][{row.level, row.tx, row.ty}][version] = std::move(row);
    }
  }

  void AppendPose(PoseRow row) override {
    std::lock_guard lock(mu_);
    if (MissionData* data = Accept(row.mission, "pose")) data->poses.push_back(std::move(row));
  }

  void AppendCoverage(CoverageRow row) override {
    std::lock_guard lock(mu_);
    if (MissionData* data = Accept(row.mission, "coverage")) {
      data->coverage.push_back(std::move(row));
    }
  }

  int64_t AppendEvent(EventRow row) override {
    // Events may name no mission (0) or one that is gone: they are the log.
    std::lock_guard lock(mu_);
    ++stats_.queued;
    ++stats_.committed;
    row.id = static_cast<int64_t>(events_.size()) + 1;
    events_.push_back(std::move(row));
    return events_.back().id;
  }

  Status Flush() override {
    std::lock_guard lock(mu_);
    if (stats_.failed == failed_reported_) return Status::Ok();
    const uint64_t failed = stats_.failed - failed_reported_;
    failed_reported_ = stats_.failed;
    return Status(last_error_code_,
                  std::to_string(failed) +
                      " row(s) not stored since the last flush; last error: " + stats_.last_error);
  }

  Result<std::vector<MissionRow>> ListMissions() const override {
    std::lock_guard lock(mu_);
    std::vector<MissionRow> out;
    for (auto it = missions_.rbegin(); it != missions_.rend(); ++it) out.push_back(it->second.row);
    return out;
  }

  Result<MissionRow> GetMission(int64_t id) const override {
    std::lock_guard lock(mu_);
    auto it = missions_.find(id);
    if (it == missions_.end()) return NotFoundError(MissingMission(id));
    return it->second.row;
  }

  Result<std::vector<TileRow>> LatestTiles(int64_t mission, std::string_view layer,
                                           std::optional<double> until) const override {
    std::lock_guard lock(mu_);
    std::vector<TileRow> out;
    ForEachTile(mission, layer, [&](const std::map<uint64_t, TileRow>& versions) {
      for (auto it = versions.rbegin(); it != versions.rend(); ++it) {
        if (!until || it->second.t <= *until) {
          out.push_back(it->second);
          return;
        }
      }
    });
    SortByVersion(&out);
    return out;
  }

  Result<std::vector<TileRow>> TilesSince(int64_t mission, std::string_view layer,
                                          uint64_t since) const override {
    std::lock_guard lock(mu_);
    std::vector<TileRow> out;
    ForEachTile(mission, layer, [&](const std::map<uint64_t, TileRow>& versions) {
      if (versions.rbegin()->first > since) out.push_back(versions.rbegin()->second);
    });
    SortByVersion(&out);
    return out;
  }

  Result<std::vector<KeyframeRow>> Keyframes(int64_t mission,
                                             std::optional<int> robot) const override {
    std::lock_guard lock(mu_);
    std::vector<KeyframeRow> out;
    if (const MissionData* data = Find(mission)) {
      for (const auto& [key, row] : data->keyframes) {
        if (!robot || key.first == *robot) out.push_back(row);
      }
    }
    return out;
  }

  Result<std::vector<EventRow>> Events(int64_t mission) const override {
    std::lock_guard lock(mu_);
    std::vector<EventRow> out;
    for (const EventRow& e : events_) {
      if (e.mission == mission) out.push_back(e);
    }
    return out;
  }

  Result<std::vector<PoseRow>> Poses(int64_t mission) const override {
    std::lock_guard lock(mu_);
    std::vector<PoseRow> out;
    if (const MissionData* data = Find(mission)) out = data->poses;
    // Stable: samples with equal (robot, t) keep their append order, as the
    // SQLite store's ORDER BY robot, t, rowid does.
    std::stable_sort(out.begin(), out.end(), [](const PoseRow& a, const PoseRow& b) {
      return std::tie(a.robot, a.t) < std::tie(b.robot, b.t);
    });
    return out;
  }

  Result<std::vector<CoverageRow>> Coverage(int64_t mission) const override {
    std::lock_guard lock(mu_);
    std::vector<CoverageRow> out;
    if (const MissionData* data = Find(mission)) out = data->coverage;
    std::stable_sort(out.begin(), out.end(),
                     [](const CoverageRow& a, const CoverageRow& b) { return a.t < b.t; });
    return out;
  }

  Result<std::vector<RgbdKeyframeRow>> RgbdKeyframes(int64_t mission) const override {
    std::lock_guard lock(mu_);
    std::vector<RgbdKeyframeRow> out;
    if (const MissionData* data = Find(mission)) {
      for (const auto& [key, row] : data->rgbd_keyframes) out.push_back(row);
    }
    return out;
  }

  StoreStats stats() const override {
    std::lock_guard lock(mu_);
    return stats_;
  }

 private:
  static std::string MissingMission(int64_t id) {
    return "memory store: no mission " + std::to_string(id);
  }

  // Counts an appended row and returns its mission, or counts it as failed.
  MissionData* Accept(int64_t mission, const char* kind) {
    ++stats_.queued;
    auto it = missions_.find(mission);
    if (it == missions_.end()) {
      ++stats_.failed;
      stats_.last_error = std::string(kind) + " of mission " + std::to_string(mission) + ": " +
                          MissingMission(mission);
      last_error_code_ = StatusCode::kInvalidArgument;  // As a violated foreign key.
      return nullptr;
    }
    ++stats_.committed;
    return &it->second;
  }

  const MissionData* Find(int64_t mission) const {
    auto it = missions_.find(mission);
    return it == missions_.end() ? nullptr : &it->second;
  }

  template <typename Fn>
  void ForEachTile(int64_t mission, std::string_view layer, Fn&& fn) const {
    const MissionData* data = Find(mission);
    if (!data) return;
    auto it = data->tiles.find(std::string(layer));
    if (it == data->tiles.end()) return;
    for (const auto& [key, versions] : it->second) fn(versions);
  }

  mutable std::mutex mu_;
  std::map<int64_t, MissionData> missions_;
  std::vector<EventRow> events_;
  StoreStats stats_;
  uint64_t failed_reported_ = 0;  // stats_.failed already returned by a Flush.
  StatusCode last_error_code_ = StatusCode::kOk;
};

}  // namespace

std::unique_ptr<MissionStore> NewMemoryMissionStore() {
  return std::make_unique<MemoryMissionStore>();
}

}  // namespace cartomatic::gcs
