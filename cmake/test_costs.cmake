# The order of the test phase (docs/benchmarks.md "Build time", branch buildtime).
#
# `ctest -j2` starts the tests in descending COST; without a COST it uses the
# durations of earlier runs (Testing/Temporary/CTestCostData.txt), and a clean
# clone (CI) has none: the tests start in declaration order, and the missions,
# declared last in tests/ and serialised by RESOURCE_LOCK cartomatic_mission,
# run one after another at the end while the other slot idles. Here every
# directory that uses the project's test and target functions gets, at the end
# of its processing (cmake_language(DEFER)), a COST for its long tests: the
# seconds below (the CI run of 2026-12-21 and the integrator's cost data), and
# for any other test holding the mission lock a default that puts it before the
# short unit tests. The mission chain (the critical path) then starts first,
# and the short tests fill the other slot. A COST set by a CMakeLists.txt is
# kept; ctest refines the estimate from its own runs after the first.

# name seconds, wall on the loaded 2-core CI machine.
set(CARTOMATIC_TEST_COSTS
    mission_dds_loss10 100
    mission_kill_robot 80
    mission_objects 78
    mission_radio_cut 61
    dds_security 61
    mission_cover 53
    dashboard_3d_e2e 49
    objects_mission_bench_smoke 33
    mission_dds_loss30_fleet 31
    mission_open_space 27
    objects_bench_smoke 24
    minpos_bench 19
    mission_topology 15
    objects_fusion_bench_smoke 14
    topology_layers_e2e 11
    map3d_bench_smoke 10
    dashboard_e2e 10
    slam_intel_test 9
    foxglove_e2e 8)
# A test on the mission lock that the table does not name.
set(CARTOMATIC_TEST_COST_MISSION_DEFAULT 20)

# Schedules cartomatic_apply_test_costs() for the end of the current directory (once).
function(cartomatic_schedule_test_costs)
  get_property(_scheduled DIRECTORY PROPERTY CARTOMATIC_TEST_COSTS_SCHEDULED)
  if(_scheduled)
    return()
  endif()
  set_property(DIRECTORY PROPERTY CARTOMATIC_TEST_COSTS_SCHEDULED ON)
  cmake_language(DEFER CALL cartomatic_apply_test_costs)
endfunction()

# Sets COST on the current directory's tests that have none (see above).
function(cartomatic_apply_test_costs)
  get_property(_tests DIRECTORY PROPERTY TESTS)
  foreach(_test IN LISTS _tests)
    get_test_property(${_test} COST _cost)
    if(_cost)
      continue()
    endif()
    list(FIND CARTOMATIC_TEST_COSTS ${_test} _index)
    if(_index GREATER_EQUAL 0)
      math(EXPR _index "${_index} + 1")
      list(GET CARTOMATIC_TEST_COSTS ${_index} _cost)
    else()
      get_test_property(${_test} RESOURCE_LOCK _lock)
      if(NOT _lock MATCHES "cartomatic_mission")
        continue()
      endif()
      set(_cost ${CARTOMATIC_TEST_COST_MISSION_DEFAULT})
    endif()
    set_tests_properties(${_test} PROPERTIES COST ${_cost})
  endforeach()
endfunction()
