# Precompiled headers (docs/benchmarks.md "Build time", helper buildtime).
#
# A cold build spends much of its CPU parsing the same third-party headers in
# every source: gtest + gmock + nlohmann-json + Eigen cost ~8-10 s of CPU per
# unit-test source at -O1, Boost.Beast ~6 s, Eigen alone ~2.5 s, the standard
# library ~1 s. Each flag set below parses them once into a GCC PCH (a .gch),
# owned by a tiny object library (cartomatic_pch_<set>); the project's targets
# reuse it (target_precompile_headers(REUSE_FROM)), so there is one PCH per
# set, not one per target. Loading a PCH is not free (an empty source pays
# 0.5 s with the core set, 1.4 s adapter, 2.3 s unit, 3 s http: the .gch is
# 136-372 MB), which is why the sets are per layer, not one for all.
#
# The sets follow the flags (a PCH is valid only for the flags it was built
# with: GCC checks them, and CMake adds -Winvalid-pch, an error under -Werror,
# so a mismatch fails the build instead of silently parsing twice) and the
# layers: a set holds only headers its layer may include
# (tests/layering/check_layer.cmake, which reads each source's own #include
# lines, is unchanged), so a core source cannot lean on a precompiled JSON or
# Beast header it could not include itself.
#   core      : -O3, std (no iostream/fstream/filesystem) + Eigen   core and algorithm libraries
#   adapter   : -O3, core + those three + nlohmann-json             adapter libraries, executables
#   http      : -O3, adapter + Boost.Asio/Beast (BOOST_ALL_NO_LIB)  gcs_server/http libraries
#   unit      : the unit-test flags (-O1), adapter + gtest + gmock  add_unit_test, mission_test
#   unit_http : unit + Boost.Asio/Beast                             gcs_server/http tests
# CLI11 (2.1, header-only) is not precompiled: with it in the PCH an empty
# source costs 10.7 s at -O3 instead of 1.4 s (the header-only build compiles
# its code again in every source), so it would cost the executables' sources
# that do not use it more than it saves the few that do.
#
# ccache: a PCH build hits the cache only with sloppiness
# pch_defines,time_macros (ccache manual, "Precompiled headers") and, as the .gch
# is newer than the compile that reads it, include_file_mtime,include_file_ctime.
# When CMAKE_<LANG>_COMPILER_LAUNCHER is ccache, the launcher is wrapped to set
# CCACHE_SLOPPINESS for the build's compiles only. GCC needs no -fpch-preprocess
# here: CMake includes the PCH with -include, which ccache follows.
#
# -DCARTOMATIC_PCH=ON builds with them (off by default, below; never with the
# clang fuzz build); add_unit_test(... NO_PCH) and
# cartomatic_library/cartomatic_executable(... NO_PCH) opt one target out.

# OFF by default until a whole cold build with it has passed the test suite:
# measured so far on the core library and its tests (-32 % CPU) and on a sample
# of 14 sources (-28 %), never on the whole tree (docs/benchmarks.md "Build
# time"). -DCARTOMATIC_PCH=ON turns it on (GCC only; not with the fuzz build).
set(_pch_default OFF)
option(CARTOMATIC_PCH "Precompiled headers shared per flag set (cmake/precompiled_headers.cmake)"
       ${_pch_default})

# Standard headers every layer may include (check_layer.cmake forbids iostream,
# fstream and filesystem below the adapter layer).
set(CARTOMATIC_PCH_STD
    <algorithm> <array> <atomic> <chrono> <cmath> <condition_variable> <cstddef> <cstdint>
    <cstdio> <cstdlib> <cstring> <deque> <functional> <limits> <map> <memory> <mutex>
    <numeric> <optional> <queue> <random> <set> <span> <sstream> <string> <string_view>
    <thread> <tuple> <unordered_map> <unordered_set> <utility> <variant> <vector>)
set(CARTOMATIC_PCH_EIGEN <Eigen/Core> <Eigen/Geometry>)
set(CARTOMATIC_PCH_IO <filesystem> <fstream> <iostream> <nlohmann/json.hpp>)
set(CARTOMATIC_PCH_BEAST <boost/asio.hpp> <boost/beast.hpp>)
set(CARTOMATIC_PCH_GTEST <gtest/gtest.h> <gmock/gmock.h>)

# The ccache launcher with the sloppiness PCH needs (see above).
function(_cartomatic_pch_ccache lang)
  set(_launcher "${CMAKE_${lang}_COMPILER_LAUNCHER}")
  if(_launcher MATCHES "(^|/)ccache$" AND NOT _launcher MATCHES "CCACHE_SLOPPINESS")
    set(CMAKE_${lang}_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env
        "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
        ${_launcher}
        PARENT_SCOPE)
  endif()
endfunction()

# cartomatic_pch_set(NAME set OPTIONS flags... DEPS targets... HEADERS headers...)
# The object library cartomatic_pch_<set> that owns the set's PCH.
function(cartomatic_pch_set)
  cmake_parse_arguments(ARG "" "NAME" "OPTIONS;DEPS;HEADERS" ${ARGN})
  set(_owner cartomatic_pch_${ARG_NAME})
  set(_src ${CMAKE_BINARY_DIR}/pch/${ARG_NAME}.cpp)
  file(CONFIGURE OUTPUT ${_src}
       CONTENT "// The owner of the '${ARG_NAME}' precompiled header (cmake/precompiled_headers.cmake).\n")
  add_library(${_owner} OBJECT ${_src})
  target_compile_options(${_owner} PRIVATE ${ARG_OPTIONS})
  target_link_libraries(${_owner} PRIVATE ${ARG_DEPS})
  target_precompile_headers(${_owner} PRIVATE ${ARG_HEADERS})
endfunction()

if(CARTOMATIC_PCH)
  _cartomatic_pch_ccache(CXX)
  _cartomatic_pch_ccache(C)
  set(_lib_opts ${CARTOMATIC_WARNINGS})
  set(_unit_opts ${CARTOMATIC_WARNINGS} ${CARTOMATIC_TEST_OPTIMIZATION})
  cartomatic_pch_set(NAME core OPTIONS ${_lib_opts} DEPS Eigen3::Eigen
                     HEADERS ${CARTOMATIC_PCH_STD} ${CARTOMATIC_PCH_EIGEN})
  cartomatic_pch_set(NAME adapter OPTIONS ${_lib_opts} DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
                     HEADERS ${CARTOMATIC_PCH_STD} ${CARTOMATIC_PCH_EIGEN} ${CARTOMATIC_PCH_IO})
  cartomatic_pch_set(NAME http OPTIONS ${_lib_opts}
                     DEPS Eigen3::Eigen nlohmann_json::nlohmann_json Boost::headers
                     HEADERS ${CARTOMATIC_PCH_STD} ${CARTOMATIC_PCH_EIGEN} ${CARTOMATIC_PCH_IO}
                             ${CARTOMATIC_PCH_BEAST})
  if(BUILD_TESTING)
    cartomatic_pch_set(NAME unit OPTIONS ${_unit_opts}
                       DEPS Eigen3::Eigen nlohmann_json::nlohmann_json GTest::gmock
                       HEADERS ${CARTOMATIC_PCH_STD} ${CARTOMATIC_PCH_EIGEN} ${CARTOMATIC_PCH_IO}
                               ${CARTOMATIC_PCH_GTEST})
    cartomatic_pch_set(NAME unit_http OPTIONS ${_unit_opts}
                       DEPS Eigen3::Eigen nlohmann_json::nlohmann_json GTest::gmock Boost::headers
                       HEADERS ${CARTOMATIC_PCH_STD} ${CARTOMATIC_PCH_EIGEN} ${CARTOMATIC_PCH_IO}
                               ${CARTOMATIC_PCH_GTEST} ${CARTOMATIC_PCH_BEAST})
  endif()
endif()

# cartomatic_use_pch(target set): target reuses set's PCH. C sources (the
# idlc-generated ones) are skipped: the sets are C++ headers.
function(cartomatic_use_pch target set)
  if(NOT CARTOMATIC_PCH)
    return()
  endif()
  if(NOT TARGET cartomatic_pch_${set})
    message(FATAL_ERROR "cartomatic_use_pch(${target}): no precompiled-header set '${set}'")
  endif()
  get_target_property(_sources ${target} SOURCES)
  set(_cxx ${_sources})
  list(FILTER _cxx INCLUDE REGEX "\\.(cpp|cc|cxx)$")
  if(NOT _cxx)
    return()
  endif()
  set(_c ${_sources})
  list(FILTER _c INCLUDE REGEX "\\.c$")
  if(_c)
    set_source_files_properties(${_c} PROPERTIES SKIP_PRECOMPILE_HEADERS ON)
  endif()
  target_precompile_headers(${target} REUSE_FROM cartomatic_pch_${set})
endfunction()

# The set a target of the given kind (core, algorithm, adapter, executable,
# unit) in the current source directory uses.
function(cartomatic_pch_set_for kind out)
  file(RELATIVE_PATH _rel ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  set(_http OFF)
  if(_rel MATCHES "^gcs_server/http")
    set(_http ON)
  endif()
  if(kind MATCHES "^(core|algorithm)$")
    set(_set core)
  elseif(kind STREQUAL "adapter")
    if(_http)
      set(_set http)
    else()
      set(_set adapter)
    endif()
  elseif(kind STREQUAL "executable")
    set(_set adapter)
  elseif(kind STREQUAL "unit")
    if(_http)
      set(_set unit_http)
    else()
      set(_set unit)
    endif()
  else()
    message(FATAL_ERROR "cartomatic_pch_set_for: unknown kind '${kind}'")
  endif()
  set(${out} ${_set} PARENT_SCOPE)
endfunction()

# cartomatic_pch_tests_tree(): after add_subdirectory(tests), the targets there
# that are made with add_executable (not the functions above) and share a set's
# flags: mission_test (unit-test flags, gtest) and the fuzz corpus replays
# (tests/fuzz, -O3 and the warnings, the 'adapter' set). Called from the top level.
function(cartomatic_pch_tests_tree)
  if(NOT CARTOMATIC_PCH)
    return()
  endif()
  if(TARGET mission_test)
    cartomatic_use_pch(mission_test unit)
  endif()
  if(NOT CARTOMATIC_FUZZ)
    get_property(_fuzz DIRECTORY ${CMAKE_SOURCE_DIR}/tests/fuzz PROPERTY BUILDSYSTEM_TARGETS)
    list(FILTER _fuzz INCLUDE REGEX "(_fuzz_replay|_fuzz_replay_main)$")
    foreach(_target IN LISTS _fuzz)
      cartomatic_use_pch(${_target} adapter)
    endforeach()
  endif()
endfunction()
