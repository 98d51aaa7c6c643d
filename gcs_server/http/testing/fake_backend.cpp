#include "gcs_server/http/testing/fake_backend.h"

#include <cstdio>
#include <cstring>

namespace cartomatic::gcs::testing {

HttpResponse CallHandler(RequestContext context, http::verb method, const std::string& target,
                         const std::string& body,
                         const std::vector<std::pair<std::string, std::string>>& headers) {
  HttpRequest request{method, target, 11};
  request.set(http::field::host, "127.0.0.1:8080");
  for (const auto& [name, value] : headers) request.set(name, value);
  request.body() = body;
  request.prepare_payload();
  return HandleRequest(request, context);
}
namespace {

using json = nlohmann::json;

constexpr uint32_t kMagic = 0x4C544D43;  // "CMTL" little-endian.
constexpr size_t kHeaderBytes = 16;
constexpr size_t kTileBytes = 4128;  // 32-byte tile header + 64 x 64 cells.

template <typename T>
void Put(std::string& out, T value) {
  // The frame is little-endian; so is every machine this project targets.
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

template <typename T>
T Get(const std::string& in, size_t offset) {
  T value;
  std::memcpy(&value, in.data() + offset, sizeof(T));
  return value;
}

}  // namespace

std::string MakeTileFrame(uint32_t mission, const std::vector<FakeTile>& tiles) {
  std::string out;
  out.reserve(kHeaderBytes + tiles.size() * kTileBytes);
  Put<uint32_t>(out, kMagic);
  Put<uint32_t>(out, mission);
  Put<uint32_t>(out, static_cast<uint32_t>(tiles.size()));
  Put<uint32_t>(out, 0);
  for (const FakeTile& tile : tiles) {
    Put<int32_t>(out, tile.tx);
    Put<int32_t>(out, tile.ty);
    Put<uint64_t>(out, tile.version);
    Put<float>(out, tile.resolution);
    Put<float>(out, tile.t);
    Put<uint32_t>(out, 0);
    Put<uint32_t>(out, 0);
    out.append(64 * 64, static_cast<char>(tile.fill));
  }
  return out;
}

std::optional<ParsedTileFrame> ParseTileFrame(const std::string& frame) {
  if (frame.size() < kHeaderBytes || Get<uint32_t>(frame, 0) != kMagic) return std::nullopt;
  ParsedTileFrame out;
  out.mission = Get<uint32_t>(frame, 4);
  const uint32_t count = Get<uint32_t>(frame, 8);
  if (frame.size() != kHeaderBytes + count * kTileBytes) return std::nullopt;
  for (uint32_t k = 0; k < count; ++k) {
    const size_t at = kHeaderBytes + k * kTileBytes;
    FakeTile tile;
    tile.tx = Get<int32_t>(frame, at);
    tile.ty = Get<int32_t>(frame, at + 4);
    tile.version = Get<uint64_t>(frame, at + 8);
    tile.resolution = Get<float>(frame, at + 16);
    tile.t = Get<float>(frame, at + 20);
    tile.fill = static_cast<uint8_t>(frame[at + 32]);
    out.tiles.push_back(tile);
  }
  return out;
}

FakeBackend::FakeBackend(int live_robots) : live_robots_(live_robots) {}

void FakeBackend::SetFleet(FleetState fleet) {
  std::lock_guard<std::mutex> lock(mu_);
  fleet_ = std::move(fleet);
}

void FakeBackend::SetFleet(const json& fleet) {
  FleetState state;
  if (auto it = fleet.find("t"); it != fleet.end() && it->is_number()) {
    state.t = TimeFromSeconds(it->get<double>());
  }
  SetFleet(std::move(state));
}

MissionInfo FakeBackend::NewMission(int64_t id, MissionState state) const {
  MissionInfo m;
  m.id = id;
  m.state = state;
  m.robots = {0, 1, 2};
  m.time_limit = std::chrono::minutes(30);
  m.strategy = "minpos";
  m.created = Time(std::chrono::milliseconds(1797000000000 + id));
  m.started = Time();
  return m;
}

int64_t FakeBackend::AddMission(const std::string& state) {
  std::lock_guard<std::mutex> lock(mu_);
  const int64_t id = missions_.empty() ? 1 : missions_.rbegin()->first + 1;
  missions_[id] = NewMission(id, MissionStateFromName(state).value());
  return id;
}

void FakeBackend::AddTile(int64_t mission, FakeTile tile) {
  std::lock_guard<std::mutex> lock(mu_);
  tiles_[mission].push_back(tile);
}

void FakeBackend::FailWith(Status status) {
  std::lock_guard<std::mutex> lock(mu_);
  failure_ = std::move(status);
}

void FakeBackend::RecordSecurityEvent(const std::string& message) {
  std::lock_guard<std::mutex> lock(mu_);
  calls_.push_back("SecurityEvent " + message);
}

Result<PlacementInfo> FakeBackend::PlaceStart(const PlacementRequest& request,
                                              const std::string& who) {
  std::lock_guard<std::mutex> lock(mu_);
  char call[160];
  std::snprintf(call, sizeof call, "PlaceStart x=%g y=%g theta=%s who=%s", request.point.x(),
                request.point.y(),
                request.heading ? std::to_string(*request.heading).c_str() : "none", who.c_str());
  calls_.push_back(call);
  if (failure_) return *failure_;
  if (AnyRunning()) return FailedPreconditionError("a mission is running");
  if (placement_ && placement_->state == PlacementState::kPlacing) {
    return FailedPreconditionError("a placement is under way");
  }
  PlacementInfo p;
  p.id = placement_ ? placement_->id + 1 : 1;
  p.request = request;
  placement_ = p;
  return p;
}

Result<PlacementInfo> FakeBackend::AnswerPlacement(uint32_t id, bool placed, std::string message,
                                                   std::vector<Pose2> starts,
                                                   const std::string& who) {
  std::lock_guard<std::mutex> lock(mu_);
  calls_.push_back("AnswerPlacement " + std::to_string(id) + " placed=" + std::to_string(placed) +
                   " starts=" + std::to_string(starts.size()) + " who=" + who);
  if (!placement_ || placement_->id != id)
    return NotFoundError("no placement " + std::to_string(id));
  placement_->state = placed ? PlacementState::kPlaced : PlacementState::kRefused;
  placement_->message = std::move(message);
  placement_->starts = std::move(starts);
  return *placement_;
}

std::optional<PlacementInfo> FakeBackend::Placement() const {
  std::lock_guard<std::mutex> lock(mu_);
  return placement_;
}

std::vector<std::string> FakeBackend::calls() const {
  std::lock_guard<std::mutex> lock(mu_);
  return calls_;
}

int FakeBackend::subscriptions() const {
  std::lock_guard<std::mutex> lock(mu_);
  return subscriptions_;
}

bool FakeBackend::AnyRunning() const {
  for (const auto& [id, mission] : missions_) {
    if (mission.state == MissionState::kRunning) return true;
  }
  return false;
}

FleetState FakeBackend::Fleet() const {
  std::lock_guard<std::mutex> lock(mu_);
  return fleet_.value_or(FleetState{});
}

Result<std::vector<MissionInfo>> FakeBackend::Missions() const {
  std::lock_guard<std::mutex> lock(mu_);
  if (failure_) return *failure_;
  std::vector<MissionInfo> list;
  for (auto it = missions_.rbegin(); it != missions_.rend(); ++it) list.push_back(it->second);
  return list;
}

Result<MissionInfo> FakeBackend::Mission(int64_t id) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (failure_) return *failure_;
  auto it = missions_.find(id);
  if (it == missions_.end()) return NotFoundError("mission " + std::to_string(id) + " not found");
  return it->second;
}

Result<MissionInfo> FakeBackend::StartMission(const StartMissionRequest& request,
                                              const std::string& who) {
  std::lock_guard<std::mutex> lock(mu_);
  if (failure_) return *failure_;
  // The station's default limit when none is asked for: 30 minutes.
  const Duration time_limit = request.time_limit.value_or(std::chrono::minutes(30));
  calls_.push_back("StartMission robots=" +
                   (request.robots ? std::to_string(*request.robots) : std::string("all")) +
                   " time_limit_s=" + std::to_string(static_cast<int>(ToSeconds(time_limit))) +
                   " strategy=" + request.strategy + " who=" + who);
  if (AnyRunning()) return FailedPreconditionError("a mission is already running");
  const int robots = request.robots.value_or(live_robots_);
  if (robots > live_robots_) {
    return UnavailableError("asked for " + std::to_string(robots) + " robots, " +
                            std::to_string(live_robots_) + " alive");
  }
  const int64_t id = missions_.empty() ? 1 : missions_.rbegin()->first + 1;
  MissionInfo m = NewMission(id, MissionState::kRunning);
  m.robots.clear();
  for (int r = 0; r < robots; ++r) m.robots.push_back(r);
  m.time_limit = time_limit;
  m.strategy = request.strategy.empty() ? "minpos" : request.strategy;
  missions_[id] = m;
  return m;
}

Result<MissionInfo> FakeBackend::AbortMission(int64_t id, const std::string& who) {
  std::lock_guard<std::mutex> lock(mu_);
  if (failure_) return *failure_;
  calls_.push_back("AbortMission " + std::to_string(id) + " who=" + who);
  auto it = missions_.find(id);
  if (it == missions_.end()) return NotFoundError("mission " + std::to_string(id) + " not found");
  MissionInfo& mission = it->second;
  if (mission.state != MissionState::kRunning) {
    return FailedPreconditionError("mission " + std::to_string(id) + " is not running");
  }
  mission.state = MissionState::kAborted;
  mission.end = MissionEnd::kAborted;
  return mission;
}

Status FakeBackend::StopRobot(int robot, const std::string& who) {
  std::lock_guard<std::mutex> lock(mu_);
  if (failure_) return *failure_;
  calls_.push_back("StopRobot " + std::to_string(robot) + " who=" + who);
  if (robot >= live_robots_) return NotFoundError("robot " + std::to_string(robot) + " unknown");
  if (!AnyRunning()) return FailedPreconditionError("no mission running");
  return Status::Ok();
}

Result<Download> FakeBackend::GetDownload(int64_t mission, std::string_view name) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (failure_) return *failure_;
  if (!missions_.count(mission)) {
    return NotFoundError("mission " + std::to_string(mission) + " not found");
  }
  static const std::map<std::string, std::string, std::less<>> kTypes = {
      {"map.pgm", "image/x-portable-graymap"},
      {"map.yaml", "application/yaml"},
      {"map.png", "image/png"},
      {"trajectories.json", "application/json"},
      {"coverage.json", "application/json"},
      {"events.json", "application/json"},
      {"bundle.zip", "application/zip"}};
  auto it = kTypes.find(name);
  if (it == kTypes.end()) return NotFoundError("no download '" + std::string(name) + "'");
  return Download{it->second, "mission-" + std::to_string(mission) + "-" + std::string(name),
                  "fake " + std::string(name) + " of mission " + std::to_string(mission)};
}

namespace {

mapping::VersionedTile Versioned(const FakeTile& tile) {
  mapping::VersionedTile v;
  v.tile.key = {tile.tx, tile.ty};
  v.tile.version = tile.version;
  v.tile.resolution = tile.resolution;
  v.tile.cells.fill(tile.fill);
  v.t = tile.t;
  return v;
}

}  // namespace

Result<std::vector<mapping::VersionedTile>> FakeBackend::Tiles(int64_t mission,
                                                               std::optional<Time> until) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (failure_) return *failure_;
  if (!missions_.count(mission)) {
    return NotFoundError("mission " + std::to_string(mission) + " not found");
  }
  std::vector<mapping::VersionedTile> selected;
  if (auto it = tiles_.find(mission); it != tiles_.end()) {
    for (const FakeTile& tile : it->second) {
      if (!until || tile.t <= ToSeconds(*until)) selected.push_back(Versioned(tile));
    }
  }
  return selected;
}

Result<SubscriptionState> FakeBackend::SubscriptionFor(std::optional<int64_t> mission,
                                                       uint64_t tiles_since) const {
  std::lock_guard<std::mutex> lock(mu_);
  ++subscriptions_;
  if (failure_) return *failure_;
  if (mission && !missions_.count(*mission)) {
    return NotFoundError("mission " + std::to_string(*mission) + " not found");
  }
  if (!mission && !missions_.empty()) mission = missions_.rbegin()->first;
  SubscriptionState out;
  if (mission) {
    out.mission = missions_.at(*mission);
    if (auto it = tiles_.find(*mission); it != tiles_.end()) {
      for (const FakeTile& tile : it->second) {
        if (tile.version > tiles_since) out.tiles.push_back({Versioned(tile)});
      }
    }
  }
  out.fleet = fleet_;
  out.wall = Time(std::chrono::milliseconds(1797000000000));
  return out;
}

}  // namespace cartomatic::gcs::testing
