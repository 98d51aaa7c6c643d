// map3d_bench --db: a mission's stored RGB-D keyframes at the station's and
// at the true poses, error per keyframe against its pose error (issue 14 §4;
// evaluation only, map3d_keyframes.cpp).
#ifndef CARTOMATIC_TESTS_BENCH_MAP3D_KEYFRAMES_H_
#define CARTOMATIC_TESTS_BENCH_MAP3D_KEYFRAMES_H_

#include <cstdint>
#include <string>

namespace cartomatic::bench {

// Prints the figures (JSON) and writes out_prefix_{served,truth}.ply and
// out_prefix_keyframes.json; 2 on bad input (the message names it).
// align_gauge: the station's poses with gcs::GaugeAlignment on (pose_corrections.h).
int AnalyzeStoredKeyframes(const std::string& db, int64_t mission, const std::string& scenario,
                           const std::string& truth_dir, const std::string& out_prefix,
                           bool align_gauge);

}  // namespace cartomatic::bench

#endif  // CARTOMATIC_TESTS_BENCH_MAP3D_KEYFRAMES_H_
