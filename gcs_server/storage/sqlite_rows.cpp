// Row helpers of the SQLite mission store (see sqlite_rows.h).
#include "gcs_server/storage/sqlite_rows.h"

#include <cstring>
#include <string>

namespace cartomatic::gcs::internal {

std::string Describe(const KeyframeRow& r) {
  return "keyframe (mission " + std::to_string(r.mission) + ", robot " + std::to_string(r.robot) +
         ", seq " + std::to_string(r.seq) + ")";
}
std::string Describe(const TileRow& r) {
  return "tile (mission " + std::to_string(r.mission) + ", layer '" + r.layer + "', level " +
         std::to_string(r.level) + ", tile " + std::to_string(r.tx) + "," + std::to_string(r.ty) +
         ", version " + std::to_string(r.version) + ")";
}
std::string Describe(const std::unique_ptr<TileRow>& r) { return Describe(*r); }
std::string Describe(const PoseRow& r) {
  return "pose (mission " + std::to_string(r.mission) + ", robot " + std::to_string(r.robot) +
         ", t " + std::to_string(r.t) + ")";
}
std::string Describe(const CoverageRow& r) {
  return "coverage (mission " + std::to_string(r.mission) + ", t " + std::to_string(r.t) + ")";
}
std::string Describe(const EventRow& r) {
  return "event " + std::to_string(r.id) + " (mission " + std::to_string(r.mission) + ")";
}
std::string Describe(const RgbdKeyframeRow& r) {
  return "RGB-D keyframe (mission " + std::to_string(r.mission) + ", robot " +
         std::to_string(r.robot) + ", seq " + std::to_string(r.seq) + ")";
}
std::string Describe(const std::unique_ptr<RgbdKeyframeRow>& r) { return Describe(*r); }

std::vector<uint8_t> CameraToLittleEndian(const std::array<double, 12>& m) {
  std::vector<uint8_t> out;
  out.reserve(8 * m.size());
  for (double v : m) {
    uint64_t bits = 0;
    std::memcpy(&bits, &v, sizeof bits);
    for (int b = 0; b < 8; ++b) out.push_back(static_cast<uint8_t>(bits >> (8 * b)));
  }
  return out;
}

Result<std::array<double, 12>> CameraFromLittleEndian(std::span<const uint8_t> bytes) {
  std::array<double, 12> m{};
  if (bytes.size() != 8 * m.size()) {
    return DataLossError("camera: " + std::to_string(bytes.size()) + " bytes, want " +
                         std::to_string(8 * m.size()));
  }
  for (size_t i = 0; i < m.size(); ++i) {
    uint64_t bits = 0;
    for (int b = 0; b < 8; ++b) bits |= uint64_t{bytes[8 * i + b]} << (8 * b);
    std::memcpy(&m[i], &bits, sizeof bits);
  }
  return m;
}

std::vector<uint8_t> RgbdPixelsToBytes(const RgbdKeyframeRow& r) {
  std::vector<uint8_t> out;
  out.reserve(2 * r.depth_mm.size() + r.rgb.size());
  for (uint16_t d : r.depth_mm) {
    out.push_back(static_cast<uint8_t>(d & 0xff));
    out.push_back(static_cast<uint8_t>(d >> 8));
  }
  out.insert(out.end(), r.rgb.begin(), r.rgb.end());
  return out;
}

void RgbdPixelsFromBytes(std::span<const uint8_t> bytes, bool has_rgb, RgbdKeyframeRow* r) {
  const size_t pixels = bytes.size() / (has_rgb ? 5 : 2);
  r->depth_mm.resize(pixels);
  for (size_t i = 0; i < pixels; ++i) {
    r->depth_mm[i] = static_cast<uint16_t>(bytes[2 * i] | (bytes[2 * i + 1] << 8));
  }
  if (has_rgb) {
    r->rgb.assign(bytes.begin() + 2 * static_cast<std::ptrdiff_t>(pixels), bytes.end());
  } else {
    r->rgb.clear();
  }
}

// Binds the mission's columns ?1..?9 (all but id).
void BindMission(Stmt& s, const MissionRow& m) {
  s.Bind(1, m.state);
  s.Bind(2, m.time_limit_s);
  s.Bind(3, m.strategy);
  s.Bind(4, m.created_wall_ms);
  s.Bind(5, m.started_t);
  s.Bind(6, m.ended_t);
  if (m.end_reason) {
    s.Bind(7, std::string_view(*m.end_reason));
  } else {
    s.BindNull(7);
  }
  s.Bind(8, m.explored_m2);
  s.Bind(9, m.coverage);
  s.Bind(10, m.adopted_t);
}

MissionRow ReadMission(const Stmt& s) {
  MissionRow m;
  m.id = s.Int(0);
  m.state = s.Text(1);
  m.time_limit_s = s.Double(2);
  m.strategy = s.Text(3);
  m.created_wall_ms = s.Int(4);
  m.started_t = s.OptionalDouble(5);
  m.ended_t = s.OptionalDouble(6);
  if (!s.IsNull(7)) m.end_reason = s.Text(7);
  m.explored_m2 = s.Double(8);
  m.coverage = s.OptionalDouble(9);
  m.adopted_t = s.OptionalDouble(10);
  return m;
}

}  // namespace cartomatic::gcs::internal
