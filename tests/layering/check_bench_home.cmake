# Benchmarks live in tests/bench/ only (docs/architecture.md "Build"): fails
# when a *_bench source sits in robot/, gcs_server/ or shared/, where it would
# be checked as product code. Input: ROOT (the source tree).
file(GLOB_RECURSE _stray RELATIVE ${ROOT}
     ${ROOT}/robot/*_bench.cpp ${ROOT}/robot/*_bench.h
     ${ROOT}/gcs_server/*_bench.cpp ${ROOT}/gcs_server/*_bench.h
     ${ROOT}/shared/*_bench.cpp ${ROOT}/shared/*_bench.h)
if(_stray)
  list(JOIN _stray ", " _list)
  message(FATAL_ERROR "Benchmark outside tests/bench/: ${_list} (move it there, docs/architecture.md)")
endif()
