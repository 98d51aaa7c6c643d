#include "robot/planning/free_space_heuristic.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <mutex>
#include <queue>
#include <string>
#include <utility>

namespace cartomatic::planning {
namespace {

// Everything about a lattice that its primitives depend on, as text.
std::string LatticeKey(const LatticeOptions& o, int radius) {
  std::string key = std::to_string(radius);
  char buffer[48];
  const auto add = [&](double v) {
    std::snprintf(buffer, sizeof(buffer), " %.17g", v);
    key += buffer;
  };
  for (const double v :
       {o.resolution, o.turn_in_place_rate, o.min_turn_radius, o.max_primitive_length,
        o.sample_spacing, o.footprint_radius, o.limits.track_separation, o.limits.max_track_speed,
        o.limits.max_track_acceleration, o.limits.skid_factor}) {
    add(v);
  }
  add(o.max_turn_steps);
  key += " |";
  for (const double v : o.speeds) add(v);
  return key;
}

}  // namespace

FreeSpaceCostTable FreeSpaceCostTable::Build(const MotionPrimitiveSet& primitives, int radius) {
  CARTO_CHECK(radius >= 1);
  FreeSpaceCostTable table;
  table.radius_ = radius;
  table.side_ = 2 * radius + 1;
  table.num_speeds_ = primitives.num_speeds();
  const int speeds = table.num_speeds_;
  const int per_cell = kNumHeadings * speeds;
  const size_t num_states = static_cast<size_t>(table.side_) * table.side_ * per_cell;
  // Primitives by their end (heading, speed): the reversed edges.
  std::vector<std::vector<int>> by_end(per_cell);
  for (size_t id = 0; id < primitives.all().size(); ++id) {
    const MotionPrimitive& p = primitives.all()[id];
    by_end[p.end_heading * speeds + p.end_speed].push_back(static_cast<int>(id));
  }
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> cost(num_states, kInf);
  using Entry = std::pair<double, uint32_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> heap;
  const auto index = [&](int x, int y, int heading, int speed) {
    return static_cast<uint32_t>(
        ((static_cast<size_t>(y + radius) * table.side_ + (x + radius)) * kNumHeadings + heading) *
            speeds +
        speed);
  };
  for (int h = 0; h < kNumHeadings; ++h) {
    cost[index(0, 0, h, 0)] = 0.0;
    heap.push({0.0, index(0, 0, h, 0)});
  }
  while (!heap.empty()) {
    const auto [c, s] = heap.top();
    heap.pop();
    if (c > cost[s]) continue;
    const int speed = static_cast<int>(s % speeds);
    const int heading = static_cast<int>(s / speeds % kNumHeadings);
    const int cell = static_cast<int>(s / per_cell);
    const int x = cell % table.side_ - radius;
    const int y = cell / table.side_ - radius;
    for (const int id : by_end[heading * speeds + speed]) {
      const MotionPrimitive& p = primitives.primitive(id);
      const int px = x - p.dx, py = y - p.dy;
      if (px < -radius || px > radius || py < -radius || py > radius) continue;
      const uint32_t q = index(px, py, p.start_heading, p.start_speed);
      const double nc = c + p.duration;
      if (nc < cost[q]) {
        cost[q] = nc;
        heap.push({nc, q});
      }
    }
  }
  // Cap by the shortest path that leaves the window (file comment), round down.
  const double cell_seconds = primitives.options().resolution / primitives.top_speed();
  table.seconds_.resize(num_states);
  for (int y = -radius; y <= radius; ++y) {
    for (int x = -radius; x <= radius; ++x) {
      const int inf_norm = std::max(std::abs(x), std::abs(y));
      const double escape = (2.0 * (radius + 1) - inf_norm) * cell_seconds;
      for (int k = 0; k < per_cell; ++k) {
        const size_t s = static_cast<size_t>(index(x, y, 0, 0)) + k;
        const double bound = std::min(cost[s], escape);
        float f = static_cast<float>(bound);
        if (static_cast<double>(f) > bound) f = std::nextafter(f, 0.0f);
        table.seconds_[s] = f;
      }
    }
  }
  return table;
}

std::shared_ptr<const FreeSpaceCostTable> SharedFreeSpaceCostTable(
    const MotionPrimitiveSet& primitives, int radius) {
  static std::mutex mutex;
  static std::vector<std::pair<std::string, std::shared_ptr<const FreeSpaceCostTable>>> cache;
  const std::string key = LatticeKey(primitives.options(), radius);
  const std::lock_guard<std::mutex> lock(mutex);
  for (const auto& [k, table] : cache) {
    if (k == key) return table;
  }
  auto table =
      std::make_shared<const FreeSpaceCostTable>(FreeSpaceCostTable::Build(primitives, radius));
  cache.emplace_back(key, table);
  return table;
}

}  // namespace cartomatic::planning
