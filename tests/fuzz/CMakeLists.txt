# Fuzz targets (issue 18 §5, docs/operations.md "Fuzzing"): one
# LLVMFuzzerTestOneInput per parser or decoder, tests/fuzz/<name>_fuzz.cpp,
# seeds in tests/fuzz/corpus/<name>/.
#   - Normal build (GCC): <name>_fuzz_replay links the plain driver
#     replay_main.cpp; CTest fuzz_replay_<name> replays the corpus and a
#     bounded set of its variants (deploy/test.sh).
#   - -DCARTOMATIC_FUZZ=ON with clang (deploy/fuzz.sh, build-fuzz/): <name>_fuzz
#     is a libFuzzer binary with ASan and UBSan; target `cartomatic_fuzzers`.
set(_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)
add_custom_target(cartomatic_fuzzers)

# The plain driver is compiled once and linked into every replay (it was
# compiled once per target: 14 times ~4 s of CPU in a cold build).
if(NOT CARTOMATIC_FUZZ)
  add_library(cartomatic_fuzz_replay_main OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
  target_compile_options(cartomatic_fuzz_replay_main PRIVATE ${CARTOMATIC_WARNINGS})
endif()

function(cartomatic_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  set(_src ${CMAKE_CURRENT_SOURCE_DIR}/${name}_fuzz.cpp)
  if(CARTOMATIC_FUZZ)
    set(_exe ${name}_fuzz)
    add_executable(${_exe} ${_src})
    target_link_options(${_exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(_exe ${name}_fuzz_replay)
    add_executable(${_exe} ${_src} $<TARGET_OBJECTS:cartomatic_fuzz_replay_main>)
    if(BUILD_TESTING)
      add_test(NAME fuzz_replay_${name} COMMAND ${_exe} ${_corpus}/${name})
      set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS "unit;fuzz" TIMEOUT 120)
    endif()
  endif()
  target_compile_options(${_exe} PRIVATE ${CARTOMATIC_WARNINGS})
  target_include_directories(${_exe} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(${_exe} PRIVATE ${ARG_DEPS})
  add_dependencies(cartomatic_fuzzers ${_exe})
endfunction()

cartomatic_fuzz_target(carmen_log DEPS cartomatic_io)
cartomatic_fuzz_target(mines_log DEPS cartomatic_io)
cartomatic_fuzz_target(relations DEPS cartomatic_io)
cartomatic_fuzz_target(trajectory DEPS cartomatic_io)
cartomatic_fuzz_target(g2o DEPS cartomatic_io)
cartomatic_fuzz_target(map_yaml DEPS cartomatic_io)
cartomatic_fuzz_target(map_image DEPS cartomatic_io)
cartomatic_fuzz_target(ply DEPS cartomatic_io)
cartomatic_fuzz_target(keyframe_journal DEPS cartomatic_io)
cartomatic_fuzz_target(scenario DEPS cartomatic_sim_dds cartomatic_sim)
cartomatic_fuzz_target(node_options DEPS cartomatic_node)
cartomatic_fuzz_target(http_request DEPS cartomatic_gcs_http_testing)
cartomatic_fuzz_target(websocket_message DEPS cartomatic_gcs_http_testing)
cartomatic_fuzz_target(dds_conversions DEPS cartomatic_dds cartomatic_msgs)
cartomatic_fuzz_target(gcs_config DEPS cartomatic_gcs_server_options)

# Writes the binary seeds (run by hand; see seed_writer.cpp).
add_executable(fuzz_seed_writer ${CMAKE_CURRENT_SOURCE_DIR}/seed_writer.cpp)
target_compile_options(fuzz_seed_writer PRIVATE ${CARTOMATIC_WARNINGS})
target_link_libraries(fuzz_seed_writer PRIVATE cartomatic_io cartomatic_msgs)

# Every fuzz target still compiles with clang (fuzz6, issue 18 §5): clang++
# -fsyntax-only with the normal build's compile commands, so a clang-only
# error shows on each CI run, not first in the hour-long sanitizer build.
# Skips (with the reason) when clang++ is missing.
if(NOT CARTOMATIC_FUZZ AND BUILD_TESTING)
  # Three shares of ~20 s CPU each, run in parallel by ctest -j; the timeout
  # is for a machine loaded many times over (190-300 s wall each at load 30).
  foreach(_part RANGE 2)
    add_test(NAME fuzz_clang_syntax_${_part}
             COMMAND ${CMAKE_COMMAND} -DCOMMANDS=${CMAKE_BINARY_DIR}/compile_commands.json
                     -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR} -DPART=${_part} -DPARTS=3
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/clang_syntax_check.cmake)
    set_tests_properties(fuzz_clang_syntax_${_part} PROPERTIES LABELS "unit;fuzz" TIMEOUT 600
                         SKIP_REGULAR_EXPRESSION "fuzz_clang_syntax: SKIPPED")
  endforeach()
endif()
