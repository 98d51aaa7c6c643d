#include "gcs_server/app/ros2_messages.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace cartomatic::gcs {
namespace {

char* DupString(std::string_view s) {
  char* out = static_cast<char*>(dds_alloc(s.size() + 1));
  std::memcpy(out, s.data(), s.size());
  out[s.size()] = '\0';
  return out;
}

template <typename Seq, typename E>
void AssignFloats(Seq* seq, const std::vector<E>& values) {
  seq->_length = seq->_maximum = static_cast<uint32_t>(values.size());
  seq->_release = true;
  seq->_buffer = nullptr;
  if (values.empty()) return;
  seq->_buffer = static_cast<float*>(dds_alloc(values.size() * sizeof(float)));
  for (size_t i = 0; i < values.size(); ++i) seq->_buffer[i] = static_cast<float>(values[i]);
}

void SetYaw(geometry_msgs_msg_dds__Quaternion_* q, double yaw) {
  q->x = 0.0;
  q->y = 0.0;
  q->z = std::sin(0.5 * yaw);
  q->w = std::cos(0.5 * yaw);
}

}  // namespace

RosTime ToRosTime(Time t) {
  const int64_t us = t.time_since_epoch().count();
  int64_t sec = us >= 0 ? us / 1000000 : -((-us + 999999) / 1000000);
  int64_t rem_us = us - sec * 1000000;  // [0, 1e6).
  constexpr int64_t kMax = std::numeric_limits<int32_t>::max();
  constexpr int64_t kMin = std::numeric_limits<int32_t>::min();
  if (sec > kMax) {
    sec = kMax;
    rem_us = 999999;
  } else if (sec < kMin) {
    sec = kMin;
    rem_us = 0;
  }
  return RosTime{static_cast<int32_t>(sec), static_cast<uint32_t>(rem_us * 1000)};
}

RosClock ToRosClock(Time t) {
  RosClock c{};
  c.clock = ToRosTime(t);
  return c;
}

Time FromRosTime(const RosTime& t) {
  return Time(Duration(int64_t{t.sec} * 1000000 + int64_t{t.nanosec} / 1000));
}

std::string RosRobotTopic(int robot_id, std::string_view leaf) {
  return "rt/robot" + std::to_string(robot_id) + "/" + std::string(leaf);
}

std::string RosRobotFrame(int robot_id, std::string_view frame) {
  return "robot" + std::to_string(robot_id) + "/" + std::string(frame);
}

RosSample<RosLaserScan> ToRosScan(const LaserScan& scan, std::string_view frame_id,
                                  const RosScanOptions& options) {
  RosSample<RosLaserScan> out;
  RosLaserScan& m = out.get();
  m.header.stamp = ToRosTime(scan.stamp);
  m.header.frame_id = DupString(frame_id);
  const size_t n = scan.ranges.size();
  m.angle_min = static_cast<float>(scan.angle_min);
  m.angle_max = static_cast<float>(scan.angle_min +
                                   static_cast<double>(n > 0 ? n - 1 : 0) * scan.angle_increment);
  m.angle_increment = static_cast<float>(scan.angle_increment);
  m.time_increment = 0.0f;
  m.scan_time = static_cast<float>(options.scan_period);
  m.range_min = static_cast<float>(scan.range_min);
  m.range_max = static_cast<float>(scan.range_max);
  AssignFloats(&m.ranges, scan.ranges);
  AssignFloats(&m.intensities, scan.intensities);
  return out;
}

RosSample<RosPoseStamped> ToRosPose(const RobotStatus& status, std::string_view frame_id) {
  RosSample<RosPoseStamped> out;
  RosPoseStamped& m = out.get();
  m.header.stamp = ToRosTime(status.stamp);
  m.header.frame_id = DupString(frame_id);
  m.pose.position.x = status.pose.x();
  m.pose.position.y = status.pose.y();
  m.pose.position.z = 0.0;
  SetYaw(&m.pose.orientation, status.pose.theta());
  return out;
}

RosSample<RosTfMessage> ToRosTf(const std::vector<RosTransform>& transforms) {
  RosSample<RosTfMessage> out;
  auto& seq = out->transforms;
  seq._length = seq._maximum = static_cast<uint32_t>(transforms.size());
  seq._release = true;
  seq._buffer = nullptr;
  if (transforms.empty()) return out;
  using Stamped = geometry_msgs_msg_dds__TransformStamped_;
  seq._buffer = static_cast<Stamped*>(dds_alloc(transforms.size() * sizeof(Stamped)));
  for (size_t i = 0; i < transforms.size(); ++i) {
    Stamped& t = seq._buffer[i];
    t = Stamped{};
    t.header.stamp = ToRosTime(transforms[i].stamp);
    t.header.frame_id = DupString(transforms[i].parent);
    t.child_frame_id = DupString(transforms[i].child);
    t.transform.translation.x = transforms[i].pose.x();
    t.transform.translation.y = transforms[i].pose.y();
    t.transform.translation.z = 0.0;
    SetYaw(&t.transform.rotation, transforms[i].pose.theta());
  }
  return out;
}

Result<RosGoal> FromRosGoal(const RosPoseStamped& msg, std::string_view expected_frame,
                            double max_coordinate) {
  const std::string_view frame = msg.header.frame_id != nullptr ? msg.header.frame_id : "";
  if (!frame.empty() && frame != expected_frame) {
    return InvalidArgumentError("goal_pose: header.frame_id is '" + std::string(frame) +
                                "', expected '" + std::string(expected_frame) + "'");
  }
  if (msg.header.stamp.nanosec >= 1000000000u) {
    return InvalidArgumentError("goal_pose: header.stamp.nanosec " +
                                std::to_string(msg.header.stamp.nanosec) + " is not below 1e9");
  }
  const auto& p = msg.pose.position;
  const auto& q = msg.pose.orientation;
  for (double v : {p.x, p.y, p.z, q.x, q.y, q.z, q.w}) {
    if (!std::isfinite(v)) return InvalidArgumentError("goal_pose: a coordinate is not finite");
  }
  if (std::abs(p.x) > max_coordinate || std::abs(p.y) > max_coordinate) {
    return InvalidArgumentError("goal_pose: position (" + std::to_string(p.x) + ", " +
                                std::to_string(p.y) + ") is beyond " +
                                std::to_string(max_coordinate) + " m");
  }
  const double norm = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (std::abs(norm - 1.0) > 1e-3) {
    return InvalidArgumentError("goal_pose: orientation is not a unit quaternion (norm " +
                                std::to_string(norm) + ")");
  }
  // Roll and pitch: the rotated z axis must stay up (within ~2.6 degrees).
  const double up_z = 1.0 - 2.0 * (q.x * q.x + q.y * q.y) / (norm * norm);
  if (up_z < 0.999) {
    return InvalidArgumentError("goal_pose: orientation tilts out of the floor plane");
  }
  const double yaw = std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
  return RosGoal{FromRosTime(msg.header.stamp), Pose2(p.x, p.y, yaw)};
}

Result<bool> MapMosaic::Update(int robot_id, const MapTile& tile) {
  if (tile.level != 0) return false;
  if (tiles_.empty()) {
    resolution_ = tile.resolution;
  } else if (std::abs(tile.resolution - resolution_) > 1e-9 * resolution_) {
    return InvalidArgumentError("map tile of robot " + std::to_string(robot_id) +
                                " has resolution " + std::to_string(tile.resolution) +
                                " m, the map's is " + std::to_string(resolution_) + " m");
  }
  auto [it, inserted] = tiles_.try_emplace(Key{tile.key.tx, tile.key.ty, robot_id}, tile);
  if (inserted) return true;
  if (tile.version <= it->second.version) return false;
  it->second = tile;
  return true;
}

RosSample<RosOccupancyGrid> MapMosaic::ToRosGrid(Time stamp, std::string_view frame_id) const {
  CARTO_CHECK(!tiles_.empty());
  int tx0 = std::numeric_limits<int>::max(), ty0 = tx0;
  int tx1 = std::numeric_limits<int>::min(), ty1 = tx1;
  for (const auto& [key, tile] : tiles_) {
    tx0 = std::min(tx0, key.tx);
    ty0 = std::min(ty0, key.ty);
    tx1 = std::max(tx1, key.tx);
    ty1 = std::max(ty1, key.ty);
  }
  const size_t width = static_cast<size_t>(tx1 - tx0 + 1) * kTileSize;
  const size_t height = static_cast<size_t>(ty1 - ty0 + 1) * kTileSize;
  // Merge in the tiles' encoding (255 unknown sorts above every known value,
  // so "max over known" is taken with unknown as the lowest).
  std::vector<int8_t> cells(width * height, -1);
  for (const auto& [key, tile] : tiles_) {
    const size_t x0 = static_cast<size_t>(key.tx - tx0) * kTileSize;
    const size_t y0 = static_cast<size_t>(key.ty - ty0) * kTileSize;
    for (int r = 0; r < kTileSize; ++r) {
      int8_t* row = cells.data() + (y0 + r) * width + x0;
      const uint8_t* src = tile.cells.data() + r * kTileSize;
      for (int c = 0; c < kTileSize; ++c) {
        if (src[c] == kUnknownCell) continue;
        const int8_t v = static_cast<int8_t>(std::min<uint8_t>(src[c], 100));
        if (v > row[c]) row[c] = v;
      }
    }
  }
  RosSample<RosOccupancyGrid> out;
  RosOccupancyGrid& m = out.get();
  m.header.stamp = ToRosTime(stamp);
  m.header.frame_id = DupString(frame_id);
  m.info.map_load_time = m.header.stamp;
  m.info.resolution = static_cast<float>(resolution_);
  m.info.width = static_cast<uint32_t>(width);
  m.info.height = static_cast<uint32_t>(height);
  m.info.origin.position.x = tx0 * kTileSize * resolution_;
  m.info.origin.position.y = ty0 * kTileSize * resolution_;
  m.info.origin.orientation.w = 1.0;
  m.data._length = m.data._maximum = static_cast<uint32_t>(cells.size());
  m.data._release = true;
  m.data._buffer = static_cast<int8_t*>(dds_alloc(cells.size()));
  std::memcpy(m.data._buffer, cells.data(), cells.size());
  return out;
}

}  // namespace cartomatic::gcs
