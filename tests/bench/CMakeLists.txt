# Benchmarks (Google Benchmark). Each is also a CTest smoke run labelled
# `bench` (a few milliseconds per case) so CI builds and runs them; run the
# binaries from bin/ directly for real figures. Benchmark 1.7.1 (Debian 12)
# takes --benchmark_min_time as plain seconds.
if(NOT BUILD_TESTING)
  return()
endif()

foreach(_bench raycast_bench distance_map_bench)
  add_executable(${_bench} ${_bench}.cpp)
  target_compile_options(${_bench} PRIVATE ${CARTOMATIC_WARNINGS})
  target_link_libraries(${_bench} PRIVATE cartomatic_core benchmark::benchmark ${OpenCV_LIBS})
  add_test(NAME ${_bench} COMMAND ${_bench} --benchmark_min_time=0.01)
  set_tests_properties(${_bench} PROPERTIES
    ENVIRONMENT "CARTOMATIC_DATA=${CARTOMATIC_DATA}" LABELS bench TIMEOUT 300)
endforeach()

add_executable(scan_matcher_bench scan_matcher_bench.cpp)
target_compile_options(scan_matcher_bench PRIVATE ${CARTOMATIC_WARNINGS})
target_link_libraries(scan_matcher_bench PRIVATE cartomatic_slam benchmark::benchmark ${OpenCV_LIBS})
add_test(NAME scan_matcher_bench COMMAND scan_matcher_bench --benchmark_min_time=0.01)
set_tests_properties(scan_matcher_bench PROPERTIES
  ENVIRONMENT "CARTOMATIC_DATA=${CARTOMATIC_DATA}" LABELS bench TIMEOUT 300)

add_executable(minpos_bench minpos_bench.cpp)
target_compile_options(minpos_bench PRIVATE ${CARTOMATIC_WARNINGS})
target_link_libraries(minpos_bench PRIVATE cartomatic_exploration cartomatic_mapping cartomatic_sim
                      benchmark::benchmark)
add_test(NAME minpos_bench COMMAND minpos_bench --benchmark_min_time=0.01)
set_tests_properties(minpos_bench PROPERTIES
  ENVIRONMENT "CARTOMATIC_DATA=${CARTOMATIC_DATA}" LABELS bench TIMEOUT 300)

# Not a Google Benchmark: one 5-minute simulated drive per seed, printing its
# accuracy (docs/benchmarks.md). The smoke run drives 20 s.
add_executable(slam_drive_bench slam_drive_bench.cpp)
target_compile_options(slam_drive_bench PRIVATE ${CARTOMATIC_WARNINGS})
target_link_libraries(slam_drive_bench PRIVATE cartomatic_sim cartomatic_slam cartomatic_control
  cartomatic_evaluation cartomatic_io ${OpenCV_LIBS})
add_test(NAME slam_drive_bench COMMAND slam_drive_bench --seconds 20 --seeds 1)
set_tests_properties(slam_drive_bench PROPERTIES
  ENVIRONMENT "CARTOMATIC_DATA=${CARTOMATIC_DATA}" LABELS bench TIMEOUT 300)
