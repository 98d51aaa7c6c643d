// The wall-type vocabulary (issue 15 §1–2): what the simulator's materials
// declare as ground truth, what the wall classifier (shared/mapping/walls.h)
// outputs and what walls.geojson carries (docs/api.md "walls.geojson").
#ifndef CARTOMATIC_SHARED_CORE_WALL_TYPES_H_
#define CARTOMATIC_SHARED_CORE_WALL_TYPES_H_

#include <algorithm>
#include <array>
#include <string_view>

namespace cartomatic {

// plaster: painted plaster / plasterboard / wallpaper, diffuse, remission
// 0.55..0.9; brick: bare brick or concrete blocks, 0.3..0.55; glass: panes
// the LIDAR partly sees through, weak returns (< 0.3); unknown: not enough
// evidence, or a material outside these.
inline constexpr std::array<std::string_view, 4> kWallTypes = {"plaster", "brick", "glass",
                                                               "unknown"};

inline bool IsWallType(std::string_view type) {
  return std::find(kWallTypes.begin(), kWallTypes.end(), type) != kWallTypes.end();
}

}  // namespace cartomatic

#endif  // CARTOMATIC_SHARED_CORE_WALL_TYPES_H_
