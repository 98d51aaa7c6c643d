// map3d_bench --ply (issue 14 §4 target over DDS): a mission's map3d.ply
// (the bundle's, e.g. a 5-robot hospital mission of `cartomatic mission`)
// against the scenario's true surfaces, with the wall area the robots passed
// within sensor range from their trajectories.json.
#ifndef CARTOMATIC_TESTS_BENCH_MAP3D_MISSION_H_
#define CARTOMATIC_TESTS_BENCH_MAP3D_MISSION_H_

#include <string>

namespace cartomatic::bench {

// Prints the figures (JSON); with `check`, returns 1 unless they meet the
// issue's targets (mean <= 2 cm, p95 <= 5 cm, coverage >= 90 %).
int EvaluateMissionPly(const std::string& ply, const std::string& scenario,
                       const std::string& trajectories, bool check);

}  // namespace cartomatic::bench

#endif  // CARTOMATIC_TESTS_BENCH_MAP3D_MISSION_H_
