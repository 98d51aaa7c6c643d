// map3d_bench --db: a mission's stored RGB-D keyframes at the station's and
// at the true poses, error per keyframe against its pose error (issue 14 §4;
// evaluation only, map3d_keyframes.cpp).
#ifndef CARTOMATIC_TESTS_BENCH_MAP3D_KEYFRAMES_H_
#define CARTOMATIC_TESTS_BENCH_MAP3D_KEYFRAMES_H_

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "shared/core/pose2.h"
#include "shared/core/status.h"

namespace cartomatic::bench {

using Track = std::vector<std::pair<double, Pose2>>;  // (t, pose), sorted.

// A trajectories/robot_N_{truth,estimated}.txt file ("t x y theta" lines).
Result<Track> ReadTruth(const std::string& path);
// The pose at `t`, interpolated (clamped at the ends).
Pose2 At(const Track& track, double t);

// Prints the figures (JSON) and writes out_prefix_{served,truth}.ply and
// out_prefix_keyframes.json; 2 on bad input (the message names it).
// align_gauge: the station's poses with gcs::GaugeAlignment on (pose_corrections.h).
// solve_every > 0: the graph is also solved after every solve_every keyframes
// of the replay (as the live station solves while the graph grows), not only
// once at the end (gcs::ReplayStoredGraph).
int AnalyzeStoredKeyframes(const std::string& db, int64_t mission, const std::string& scenario,
                           const std::string& truth_dir, const std::string& out_prefix,
                           bool align_gauge, int solve_every = 0);

// map3d_bench --keyframer-replay DIR (rgbd5): the node's RGB-D keyframe rule
// (robot/node/rgbd_keyframer.h) replayed on a mission's estimated
// trajectories (DIR/robot_N_estimated.txt, interpolated to 40 Hz scan poses;
// frames at the scenario's RGB-D rate), with the rule's options as given and
// without keyframes on fast turns; per rule the keyframes and too_fast
// counts, and the true poses of the keyframes written as
// OUT_{rule}_views.json (a trajectories.json for map3d_bench --ply: the wall
// area the keyframes saw). Evaluation only.
int ReplayKeyframer(const std::string& traj_dir, const std::string& scenario,
                    const std::string& out_prefix);

}  // namespace cartomatic::bench

#endif  // CARTOMATIC_TESTS_BENCH_MAP3D_KEYFRAMES_H_
