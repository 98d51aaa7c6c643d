cmake_minimum_required(VERSION 3.25)
project(cartomatic VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the benchmarks and the simulator are only meaningful optimised.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

include(CTest)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CycloneDDS 0.10 REQUIRED)
find_package(Boost 1.74 REQUIRED)  # Header-only: Asio and Beast (gcs_server/http).
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(Threads REQUIRED)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
endif()

# Warnings are errors on project code only (third-party headers are SYSTEM).
set(CARTOMATIC_WARNINGS -Wall -Wextra -Wpedantic -Werror)

# ---------------------------------------------------------------------------
# Layers (docs/architecture.md). Every library declares its layer; a build-time
# check rejects includes that the layer may not use, so a core file that
# includes a DDS, Beast or SQLite header fails to build.
#   core      : standard library + Eigen only
#   algorithm : core + OpenCV, still no I/O transports
#   adapter   : anything (files, DDS, SQLite, HTTP)
#   app       : executables
# ---------------------------------------------------------------------------
set(CARTOMATIC_LAYER_CHECK ${CMAKE_SOURCE_DIR}/tests/layering/check_layer.cmake)

# The build step that checks a target's includes (tests/layering/check_layer.cmake):
# the layer's forbidden headers, and the other side of the tree (robot/ and
# gcs_server/ never include each other; shared/ includes neither). Targets under
# tests/ (benchmarks, integration tests) are not checked; benchmarks live in
# tests/bench/ only (CTest layering_benchmarks_live_in_tests_bench).
function(cartomatic_check_includes name layer sources)
  file(RELATIVE_PATH _rel ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  string(REGEX MATCH "^[^/]+" _side "${_rel}")
  if(NOT _side MATCHES "^(robot|gcs_server|shared)$")
    return()
  endif()
  file(GLOB _headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  set(_checked ${sources} ${_headers})
  list(FILTER _checked EXCLUDE REGEX "_test\\.(cpp|h)$")
  list(TRANSFORM _checked PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/ REGEX "^[^/]")
  set(_stamp ${CMAKE_CURRENT_BINARY_DIR}/${name}.layer_ok)
  add_custom_command(
    OUTPUT ${_stamp}
    COMMAND ${CMAKE_COMMAND} -DLAYER=${layer} "-DFILES=${_checked}" -DSIDE=${_side}
            -DSTAMP=${_stamp} -P ${CARTOMATIC_LAYER_CHECK}
    DEPENDS ${_checked} ${CARTOMATIC_LAYER_CHECK}
    COMMENT "Checking layer '${layer}' includes of ${name}"
    VERBATIM)
  add_custom_target(${name}_layer_check DEPENDS ${_stamp})
  add_dependencies(${name} ${name}_layer_check)
endfunction()

function(cartomatic_library name)
  cmake_parse_arguments(ARG "NO_PCH" "LAYER" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_LAYER MATCHES "^(core|algorithm|adapter)$")
    message(FATAL_ERROR "cartomatic_library(${name}): LAYER must be core, algorithm or adapter")
  endif()
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${CARTOMATIC_WARNINGS})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(${name} PROPERTIES CARTOMATIC_LAYER ${ARG_LAYER})
  cartomatic_check_includes(${name} ${ARG_LAYER} "${ARG_SOURCES}")
  if(NOT ARG_NO_PCH)
    cartomatic_pch_set_for(${ARG_LAYER} _pch)
    cartomatic_use_pch(${name} ${_pch})
  endif()
  cartomatic_schedule_test_costs()
endfunction()

function(cartomatic_executable name)
  cmake_parse_arguments(ARG "NO_PCH" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${CARTOMATIC_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
  cartomatic_check_includes(${name} executable "${ARG_SOURCES}")
  if(NOT ARG_NO_PCH)
    cartomatic_use_pch(${name} adapter)
  endif()
  cartomatic_schedule_test_costs()
endfunction()

# Unit-test sources are compiled at -O1, not the build type's -O3: their cost is
# the test framework's and the test bodies' templates, their run time is the
# libraries' (compiled at -O3 as usual). -O1 halves their compile time
# (docs/benchmarks.md "Build time"), which is most of a cold build. Set it to
# the empty string to compile them like everything else.
set(CARTOMATIC_TEST_OPTIMIZATION "-O1" CACHE STRING
    "Optimisation flag for unit-test sources (empty: the build type's)")

# Precompiled headers, one per flag set (cmake/precompiled_headers.cmake): the
# three functions above and add_unit_test below reuse them.
include(${CMAKE_SOURCE_DIR}/cmake/precompiled_headers.cmake)
# The long tests' COST, so that ctest -j2 on a clean clone starts them first
# (cmake/test_costs.cmake): every directory that uses the functions gets it.
include(${CMAKE_SOURCE_DIR}/cmake/test_costs.cmake)

# add_unit_test(NAME foo_test SOURCES foo_test.cpp DEPS lib...)
function(add_unit_test)
  if(NOT BUILD_TESTING)
    return()
  endif()
  cmake_parse_arguments(ARG "NO_PCH" "NAME" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_compile_options(${ARG_NAME} PRIVATE ${CARTOMATIC_WARNINGS} ${CARTOMATIC_TEST_OPTIMIZATION})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} cartomatic_testing GTest::gmock_main)
  if(NOT ARG_NO_PCH)
    cartomatic_pch_set_for(unit _pch)
    cartomatic_use_pch(${ARG_NAME} ${_pch})
  endif()
  cartomatic_schedule_test_costs()
  # Tests that read ../shared/data get it through one setting.
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  set_tests_properties(${ARG_NAME} PROPERTIES
    ENVIRONMENT "CARTOMATIC_DATA=${CARTOMATIC_DATA}"
    LABELS "unit;${ARG_LABELS}" TIMEOUT 300)
endfunction()

# Reference data (../shared/data) lives outside the repository; one setting.
if(DEFINED ENV{CARTOMATIC_DATA})
  set(_data_default $ENV{CARTOMATIC_DATA})
else()
  get_filename_component(_data_default ${CMAKE_SOURCE_DIR}/../shared/data ABSOLUTE)
endif()
set(CARTOMATIC_DATA ${_data_default} CACHE PATH "Reference data folder (floor plans, SLAM logs)")

# Fuzzing (issue 18 §5, deploy/fuzz.sh): -DCARTOMATIC_FUZZ=ON with clang builds
# every library with ASan + UBSan and libFuzzer's coverage, and tests/fuzz's
# targets as libFuzzer binaries (target cartomatic_fuzzers).
option(CARTOMATIC_FUZZ "Build the libFuzzer targets (clang; -fsanitize=fuzzer,address,undefined)" OFF)
if(CARTOMATIC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CARTOMATIC_FUZZ needs clang (CXX=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(shared)
add_subdirectory(robot)
add_subdirectory(gcs_server)
add_subdirectory(tests)
# Precompiled headers for the tests/ targets made without the functions above.
cartomatic_pch_tests_tree()
