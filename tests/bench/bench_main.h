// main() of the Google Benchmarks here, with a --check flag: before timing,
// the benchmark verifies once, untimed, that what it times computes the right
// thing (the fast ray caster's ranges are the exact traversal's, say), so that
// a fast wrong result fails the CTest smoke run instead of looking good.
#ifndef CARTOMATIC_TESTS_BENCH_BENCH_MAIN_H_
#define CARTOMATIC_TESTS_BENCH_BENCH_MAIN_H_

#include <benchmark/benchmark.h>

#include <cstring>

namespace cartomatic::bench {

enum class CheckResult {
  kPassed,
  kFailed,   // Printed what differs; exit 1.
  kSkipped,  // The reference data is missing; exit 77 (CTest: skipped).
};

// Google Benchmark's flags, plus --check: runs `check` first and stops there
// unless it passed. Returns the exit code.
inline int BenchmarkMain(int argc, char** argv, CheckResult (*check)()) {
  benchmark::Initialize(&argc, argv);
  bool run_check = false;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--check") == 0) {
      run_check = true;
    } else {
      argv[kept++] = argv[i];
    }
  }
  if (benchmark::ReportUnrecognizedArguments(kept, argv)) return 2;
  if (run_check) {
    switch (check()) {
      case CheckResult::kPassed:
        break;
      case CheckResult::kFailed:
        return 1;
      case CheckResult::kSkipped:
        return 77;
    }
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace cartomatic::bench

#endif  // CARTOMATIC_TESTS_BENCH_BENCH_MAIN_H_
