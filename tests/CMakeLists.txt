# Layering: the build-time include check must reject a core file that
# includes a DDS, Beast or SQLite header.
foreach(_hdr "dds/dds.h" "boost/beast/http.hpp" "sqlite3.h")
  string(MAKE_C_IDENTIFIER ${_hdr} _id)
  set(_fixture ${CMAKE_CURRENT_BINARY_DIR}/layering/${_id}.cpp)
  file(WRITE ${_fixture} "#include <${_hdr}>\nint f() { return 0; }\n")
  add_test(NAME layering_core_rejects_${_id}
    COMMAND ${CMAKE_COMMAND} -DLAYER=core -DFILES=${_fixture} -P ${CARTOMATIC_LAYER_CHECK})
  set_tests_properties(layering_core_rejects_${_id} PROPERTIES
    PASS_REGULAR_EXPRESSION "Layer violation.*not allowed in layer 'core'" LABELS unit)
endforeach()
add_test(NAME layering_core_accepts_eigen
  COMMAND ${CMAKE_COMMAND} -DLAYER=core -DFILES=${CMAKE_SOURCE_DIR}/shared/core/pose2.h
          -P ${CARTOMATIC_LAYER_CHECK})
set_tests_properties(layering_core_accepts_eigen PROPERTIES LABELS unit)
# Sides: robot/ and gcs_server/ never include each other, shared/ includes
# neither, whatever the layer (adapters and executables too).
foreach(_case "robot;gcs_server/http/server.h" "gcs_server;robot/node/robot_node.h"
              "shared;robot/slam/slam_o_matic.h" "shared;gcs_server/storage/mission_store.h")
  list(GET _case 0 _side)
  list(GET _case 1 _hdr)
  string(MAKE_C_IDENTIFIER "${_side}_${_hdr}" _id)
  set(_fixture ${CMAKE_CURRENT_BINARY_DIR}/layering/${_id}.cpp)
  file(WRITE ${_fixture} "#include \"${_hdr}\"\nint f() { return 0; }\n")
  add_test(NAME layering_side_rejects_${_id}
    COMMAND ${CMAKE_COMMAND} -DLAYER=adapter -DSIDE=${_side} -DFILES=${_fixture}
            -P ${CARTOMATIC_LAYER_CHECK})
  set_tests_properties(layering_side_rejects_${_id} PROPERTIES
    PASS_REGULAR_EXPRESSION "Layer violation.*not allowed on the ${_side} side" LABELS unit)
endforeach()
# Benchmarks in one place: none under robot/, gcs_server/ or shared/.
add_test(NAME layering_benchmarks_live_in_tests_bench
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_bench_home.cmake)
set_tests_properties(layering_benchmarks_live_in_tests_bench PROPERTIES LABELS unit)
set(_stray_root ${CMAKE_CURRENT_BINARY_DIR}/layering/stray_bench)
file(WRITE ${_stray_root}/robot/node/stray_bench.cpp "int main() { return 0; }\n")
add_test(NAME layering_benchmarks_rejects_a_stray_bench
  COMMAND ${CMAKE_COMMAND} -DROOT=${_stray_root}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_bench_home.cmake)
set_tests_properties(layering_benchmarks_rejects_a_stray_bench PROPERTIES
  PASS_REGULAR_EXPRESSION "Benchmark outside tests/bench/: robot/node/stray_bench.cpp" LABELS unit)



# Cross-library checks that run in one process (no DDS).
add_unit_test(NAME slam_sim_drive_test SOURCES slam_sim_drive_test.cpp
  DEPS cartomatic_sim cartomatic_slam cartomatic_control cartomatic_evaluation cartomatic_io
  LABELS integration)
add_unit_test(NAME slam_csail_test SOURCES slam_csail_test.cpp
  DEPS cartomatic_slam cartomatic_evaluation cartomatic_io LABELS integration)
add_unit_test(NAME slam_intel_test SOURCES slam_intel_test.cpp
  DEPS cartomatic_slam cartomatic_evaluation cartomatic_io LABELS integration)
# Multi-process: the built cartomatic-sim on DDS, driven by the test as a fake
# fleet (docs/simulator.md). Domains 40..42 (--domain per case).
add_unit_test(NAME sim_dds_test SOURCES sim_dds_test.cpp
  DEPS cartomatic_dds cartomatic_process nlohmann_json::nlohmann_json LABELS integration)
if(BUILD_TESTING)
  add_dependencies(sim_dds_test cartomatic-sim)
  set_tests_properties(sim_dds_test PROPERTIES TIMEOUT 120
    ENVIRONMENT "CARTOMATIC_DDS_DOMAIN=40;CARTOMATIC_DATA=${CARTOMATIC_DATA}")
endif()
# Multi-process: whole missions through the built `cartomatic mission` (the
# simulator and 3 minirex-node processes, lockstep; tests/mission_*test.cpp). One
# CTest case per scenario, each on its own DDS domain (60..64). They share one
# RESOURCE_LOCK: each mission runs five busy processes, so two at once on a
# 2-core machine would only make both slower.
# The objects of a mission scored against the simulated world (issue 16; the
# 3-robot mission case and objects_mission_bench share it).
if(BUILD_TESTING)
  add_library(cartomatic_objects_scoring STATIC scoring/objects_scoring.cpp)
  target_compile_options(cartomatic_objects_scoring PRIVATE ${CARTOMATIC_WARNINGS})
  target_link_libraries(cartomatic_objects_scoring PUBLIC cartomatic_sim cartomatic_core
    nlohmann_json::nlohmann_json)
  # Which entry is the object and which its double, whatever the list's order.
  add_unit_test(NAME objects_scoring_test SOURCES scoring/objects_scoring_test.cpp
    DEPS cartomatic_objects_scoring)
endif()
if(BUILD_TESTING)
  # One executable for every mission case (mission_fixture.h): the runner and
  # faults, the station's cases, the RGB-D products'.
  add_executable(mission_test mission_test.cpp mission_station_test.cpp mission_products_test.cpp
    mission_place_test.cpp  # Issue 17 §6: the start dialog's placement.
    mission_fixture.cpp)
  target_compile_options(mission_test PRIVATE ${CARTOMATIC_WARNINGS} ${CARTOMATIC_TEST_OPTIMIZATION})
  target_link_libraries(mission_test PRIVATE cartomatic_io cartomatic_process
    nlohmann_json::nlohmann_json GTest::gmock_main)
  target_link_libraries(mission_test PRIVATE cartomatic_sim)  # Issue 15: the world's rooms.
  target_link_libraries(mission_test PRIVATE cartomatic_objects_scoring)  # Issue 16.
  # Issue 14 §4: the RGB-D mission's map3d.ply against the scenario's true surfaces.
  target_link_libraries(mission_test PRIVATE cartomatic_sim_dds cartomatic_evaluation)
  target_link_libraries(mission_test PRIVATE cartomatic_http_client)  # Issue 17 §6.
  add_dependencies(mission_test cartomatic cartomatic-sim minirex-node gcs-server)
  # Issue 16: the objects case loads the build's classifier (bin/objects_model.yml).
  add_dependencies(mission_test objects_model)
  set(_mission_cases
    "cover:ThreeRobotsCoverTheBuilding:60"
    "abort:AbortStopsEveryRobotWithinASecond:61"
    "interrupt:InterruptAbortsStopsEverythingAndWritesTheOutputs:62"
    "kill_robot:KilledRobotIsRecordedAndTheOthersFinishTheMap:63"
    "bad_scenario:BadScenarioFailsWithAClearMessage:64"
    "gcs:GroundStationStartsRecordsAndServesTheMission:66"
    "gcs_restart:RestartedStationEndsWithEveryKeyframe:68"
    "gcs_late:LateStationAdoptsTheMissionWithEveryKeyframe:71"
    "open_space:OpenStartAreaStaysLocalisedOrReportsTheLoss:70"
    "walls:StationWritesWallsOnTheTrueWalls:75"
    "topology:ThreeRobotsWriteATopology:76"
    "dds_loss10:TenPercentPacketLossStillCoversTheBuilding:82"
    "radio_cut:RobotCutOffForAMinuteComesBackWithEveryKeyframe:82"
    "gcs_crash:CrashedStationIsRestartedAndTheMissionGoesOn:80"
    "rgbd_surfaces:RgbdMissionMapsPointsOnTheTrueSurfaces:73"
    # Issue 17 §3 (helper ddspath): two lockstep runs, the same outcome.
    "reproducible:LockstepMissionIsReproducible:88"
    # Issue 16: the objects of the world found, classified and placed.
    "objects:ThreeRobotsFindTheObjectsOfTheWorld:77"
    # Issue 17 §6 (helper start7): the start area moved through the station.
    "place:PlaceCommandMovesTheRobotsStarts:108")
  foreach(_case IN LISTS _mission_cases)
    string(REPLACE ":" ";" _parts ${_case})
    list(GET _parts 0 _name)
    list(GET _parts 1 _gtest)
    list(GET _parts 2 _domain)
    add_test(NAME mission_${_name} COMMAND mission_test --gtest_filter=MissionTest.${_gtest})
    set_tests_properties(mission_${_name} PROPERTIES LABELS mission TIMEOUT 600
      RESOURCE_LOCK cartomatic_mission ENVIRONMENT "CARTOMATIC_TEST_DOMAIN=${_domain}")
  endforeach()
  # Issue 18 leftovers (helper harden3): 30 % loss on the fleet links only,
  # 45 simulated seconds of 3 robots, domain 86.
  add_test(NAME mission_dds_loss30_fleet
    COMMAND mission_test --gtest_filter=MissionTest.ThirtyPercentLossOnTheFleetLinksStillExplores)
  set_tests_properties(mission_dds_loss30_fleet PROPERTIES LABELS mission TIMEOUT 600
    RESOURCE_LOCK cartomatic_mission ENVIRONMENT "CARTOMATIC_TEST_DOMAIN=86")
  # Issue 18 leftovers (helper harden3): a crashed simulator ends the mission
  # with a clear outcome (sim_crashed, exit 1), domain 81.
  add_test(NAME mission_sim_crash
    COMMAND mission_test --gtest_filter=MissionTest.CrashedSimulatorEndsTheMissionWithAClearOutcome)
  set_tests_properties(mission_sim_crash PROPERTIES LABELS mission TIMEOUT 600
    RESOURCE_LOCK cartomatic_mission ENVIRONMENT "CARTOMATIC_TEST_DOMAIN=81")
  # A node survives the simulator's exit and restart (issue 5 §4), domain 65.
  add_test(NAME node_sim_restart COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/node_sim_restart_test.sh
    $<TARGET_FILE_DIR:minirex-node> ${CMAKE_CURRENT_BINARY_DIR}/node_sim_restart 65)
  set_tests_properties(node_sim_restart PROPERTIES LABELS mission TIMEOUT 300)
  # The operator's dashboard in headless Chromium against the real processes
  # (issue 6 §7), domain 67; screenshots in test-artifacts/dashboard_e2e.
  # Skips (77) without chromium or a built web/dist.
  find_program(NODE_EXECUTABLE node)
  if(NODE_EXECUTABLE)
    add_test(NAME dashboard_e2e COMMAND ${NODE_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/e2e/dashboard_e2e.mjs --bin $<TARGET_FILE_DIR:cartomatic>
      --out ${CMAKE_BINARY_DIR}/test-artifacts/dashboard_e2e --domain 67)
    set_tests_properties(dashboard_e2e PROPERTIES LABELS "mission;e2e" TIMEOUT 600
      SKIP_RETURN_CODE 77 RESOURCE_LOCK cartomatic_mission)
    # The dashboard's 3D view against the real stack with RGB-D on (issue 14 §4),
    # domain 74: the view shows the station's map3d.ply during the mission, its
    # points change >= 2 % of the canvas, it grows on later refreshes, and
    # map3d.ply is offered and parses afterwards. Screenshots in
    # test-artifacts/dashboard_3d_e2e.
    add_test(NAME dashboard_3d_e2e COMMAND ${NODE_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/e2e/dashboard_e2e.mjs --bin $<TARGET_FILE_DIR:cartomatic>
      --out ${CMAKE_BINARY_DIR}/test-artifacts/dashboard_3d_e2e --domain 74 --rgbd on --view3d 1)
    set_tests_properties(dashboard_3d_e2e PROPERTIES LABELS "mission;e2e" TIMEOUT 600
      SKIP_RETURN_CODE 77 RESOURCE_LOCK cartomatic_mission)
    # Issue 19 §1: the station's Foxglove WebSocket endpoint with the npm
    # client @foxglove/ws-protocol against a real mission, domain 79.
    # Skips (77) without web/node_modules.
    add_test(NAME foxglove_e2e COMMAND ${NODE_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/e2e/foxglove_e2e.mjs --bin $<TARGET_FILE_DIR:cartomatic>
      --out ${CMAKE_BINARY_DIR}/test-artifacts/foxglove_e2e --domain 79)
    set_tests_properties(foxglove_e2e PROPERTIES LABELS "mission;e2e" TIMEOUT 600
      SKIP_RETURN_CODE 77 RESOURCE_LOCK cartomatic_mission)
    # Issue 17 §6 (helper start7): the start dialog — a pick on the floor plan
    # with a dragged heading, "placed", then the mission from the UI at the
    # placed starts — against the real processes, domain 109.
    add_test(NAME dashboard_start_dialog_e2e COMMAND ${NODE_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/e2e/start_dialog_e2e.mjs --bin $<TARGET_FILE_DIR:cartomatic>
      --out ${CMAKE_BINARY_DIR}/test-artifacts/start_dialog_e2e --domain 109)
    set_tests_properties(dashboard_start_dialog_e2e PROPERTIES LABELS "mission;e2e" TIMEOUT 600
      SKIP_RETURN_CODE 77 RESOURCE_LOCK cartomatic_mission)
    # Issue 16 §4: the dashboard's objects (web/src/objects.ts) in headless
    # Chromium against a stub API serving a fixed objects.json: footprints on
    # the map, the list, the poll, the crop on a click. No mission, no DDS.
    add_test(NAME dashboard_objects_e2e COMMAND ${NODE_EXECUTABLE}
      ${CMAKE_CURRENT_SOURCE_DIR}/e2e/objects_panel_e2e.mjs
      --out ${CMAKE_BINARY_DIR}/test-artifacts/dashboard_objects_e2e)
    set_tests_properties(dashboard_objects_e2e PROPERTIES LABELS "e2e" TIMEOUT 120
      SKIP_RETURN_CODE 77)
  endif()
endif()
add_subdirectory(bench)

# One CTest `exit_code_NAME` per case "NAME|CODE|TEXT|COMMAND|ARG|...":
# tests/exit_codes/expect_exit.sh runs the command and expects exit CODE with
# TEXT in its output. A case that reads the reference data (an argument under
# CARTOMATIC_DATA) skips (77) where it is missing.
function(carto_add_exit_code_tests)
  foreach(_case IN LISTS ARGN)
    string(REPLACE "|" ";" _parts "${_case}")
    list(POP_FRONT _parts _name _code _text)
    set(_needs)
    foreach(_arg IN LISTS _parts)
      string(FIND "${_arg}" "${CARTOMATIC_DATA}/" _at)
      if(_at EQUAL 0)
        set(_needs --needs ${_arg})
      endif()
    endforeach()
    add_test(NAME exit_code_${_name}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes/expect_exit.sh ${_code} ${_text}
              ${_needs} -- ${_parts})
    set_tests_properties(exit_code_${_name} PROPERTIES LABELS unit TIMEOUT 90)
    if(_needs)
      set_tests_properties(exit_code_${_name} PROPERTIES SKIP_RETURN_CODE 77)
    endif()
  endforeach()
endfunction()

# The exit-code table (docs/operations.md "Exit codes", shared/core/exit_codes.h):
# one CTest per row, each running a command on an input that produces it (issue
# 18 "Contracts"). Row 3 (a robot node crashed) is MissionExitCode in
# core_exit_codes_test; row 128 + signal is mission_interrupt.
if(BUILD_TESTING)
  set(_expect ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes/expect_exit.sh)
  set(_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes)
  set(_tmp ${CMAKE_CURRENT_BINARY_DIR}/exit_codes)
  set(_exit_cases
    "ok_map_info|0|cells|$<TARGET_FILE:cartomatic>|map-info|${CARTOMATIC_DATA}/maps/cave.yaml"
    "failure_cannot_write|1|cannot create|$<TARGET_FILE:cartomatic>|gen-building|--out|/proc/cartomatic_exit_test"
    "bad_flag|2|--no-such-flag|$<TARGET_FILE:cartomatic>|map-info|--no-such-flag|x.yaml"
    "bad_map_device|2|not a regular file|$<TARGET_FILE:cartomatic>|map-info|/dev/zero"
    "bad_map_missing|2|no_such_map.yaml|$<TARGET_FILE:cartomatic>|mission|--headless|--out|${_tmp}/mission_missing|--map|${_tmp}/no_such_map.yaml"
    "bad_map_resolution|2|resolution|$<TARGET_FILE:cartomatic>|mission|--headless|--out|${_tmp}/mission_resolution|--map|${_fixtures}/huge_resolution.yaml"
    "bad_map_origin|2|origin|$<TARGET_FILE:cartomatic>|map-info|${_fixtures}/far_origin.yaml"
    "bad_config_device|2|/dev/zero|$<TARGET_FILE:cartomatic>|slam|--log|${CARTOMATIC_DATA}/slam/mines-exp2.dat|--config|/dev/zero|--out|${_tmp}/slam"
    "bad_log_device|2|/dev/zero|$<TARGET_FILE:cartomatic>|slam|--log|/dev/zero|--out|${_tmp}/slam"
    "node_bad_flag|2|--no-such-flag|$<TARGET_FILE:minirex-node>|--robot|0|--start|0,0,0|--no-such-flag"
    "node_bad_config|2|/dev/zero|$<TARGET_FILE:minirex-node>|--robot|0|--start|0,0,0|--config|/dev/zero"
    "sim_bad_flag|2|--no-such-flag|$<TARGET_FILE:cartomatic-sim>|run|--no-such-flag"
    "gcs_bad_flag|2|--no-such-flag|$<TARGET_FILE:gcs-server>|--no-such-flag")
  carto_add_exit_code_tests(${_exit_cases})
  add_test(NAME exit_code_bad_map_fifo COMMAND bash ${_expect} 2 FIFO --fifo ${_tmp}/fifo.yaml --
    $<TARGET_FILE:cartomatic> map-info ${_tmp}/fifo.yaml)
  set_tests_properties(exit_code_bad_map_fifo PROPERTIES LABELS unit TIMEOUT 90)

  # harden5 (issue 18 §3 "a mission's --domain"): the DDS domain id's edges.
  # The highest id Cyclone accepts, 232 (shared/dds/participant.h
  # kMaxDomainId), passes the flag check (the run then stops at the missing
  # map, before any DDS entity exists); 233 and -1 are refused with exit 2 by
  # every executable, and by a gcs-server config file.
  set(_domain_cases
    "mission_domain_max_accepted|2|no_such_map.yaml|$<TARGET_FILE:cartomatic>|mission|--headless|--domain|232|--out|${_tmp}/mission_domain|--map|${_tmp}/no_such_map.yaml"
    "mission_domain_zero_accepted|2|no_such_map.yaml|$<TARGET_FILE:cartomatic>|mission|--headless|--domain|0|--out|${_tmp}/mission_domain|--map|${_tmp}/no_such_map.yaml"
    "mission_domain_over|2|233 not in range 0 to 232|$<TARGET_FILE:cartomatic>|mission|--headless|--domain|233|--out|${_tmp}/mission_domain|--map|${_tmp}/no_such_map.yaml"
    "mission_domain_negative|2|-1 not in range 0 to 232|$<TARGET_FILE:cartomatic>|mission|--headless|--domain|-1|--out|${_tmp}/mission_domain|--map|${_tmp}/no_such_map.yaml"
    "node_domain_over|2|233 not in range 0 to 232|$<TARGET_FILE:minirex-node>|--robot|0|--start|0,0,0|--domain|233"
    "node_domain_negative|2|-1 not in range 0 to 232|$<TARGET_FILE:minirex-node>|--robot|0|--start|0,0,0|--domain|-1"
    "sim_domain_over|2|233 not in range 0 to 232|$<TARGET_FILE:cartomatic-sim>|run|--scenario|x.json|--domain|233"
    "gcs_domain_over|2|233 not in range 0 to 232|$<TARGET_FILE:gcs-server>|--in-memory|--domain|233"
    "gcs_config_domain_negative|2|a DDS domain id in 0..232|$<TARGET_FILE:gcs-server>|--in-memory|--config|${_fixtures}/gcs_domain_negative.json"
    "gcs_config_port_wraps|2|expected an integer within 32 bits|$<TARGET_FILE:gcs-server>|--in-memory|--config|${_fixtures}/gcs_port_wraps.json"
    # fuzz7: an unknown key threw CLI::OptionNotFound out of main (abort,
    # exit 134); a fleet rate of 0 was never checked.
    "gcs_config_unknown_key|2|unknown key 'no_such_key'|$<TARGET_FILE:gcs-server>|--in-memory|--config|${_fixtures}/gcs_unknown_key.json"
    "gcs_config_fleet_hz_zero|2|--fleet-hz must be in|$<TARGET_FILE:gcs-server>|--in-memory|--config|${_fixtures}/gcs_fleet_hz_zero.json")
  carto_add_exit_code_tests(${_domain_cases})
  add_test(NAME exit_code_env_domain_over COMMAND ${CMAKE_COMMAND} -E env CARTOMATIC_DDS_DOMAIN=233
    bash ${_expect} 2 "expected a domain id in 0..232" -- $<TARGET_FILE:minirex-node> --robot 0
    --start 0,0,0)
  set_tests_properties(exit_code_env_domain_over PROPERTIES LABELS unit TIMEOUT 90)
endif()
# `cartomatic calibrate` (issue 14 §3, docs/perception.md): a mis-mounted robot
# in a generated building calibrates (status ok); a robot the scenario does not
# have is a clear error.
add_test(NAME cartomatic_calibrate_smoke
  COMMAND cartomatic calibrate --generate-building 4 --roll-deg 2 --pitch-deg -3 --yaw-deg 4
          --dx-cm 3 --dy-cm -2 --dz-cm 1)
set_tests_properties(cartomatic_calibrate_smoke PROPERTIES
  PASS_REGULAR_EXPRESSION "\"status\": \"ok\"" TIMEOUT 120)
add_test(NAME cartomatic_calibrate_rejects_bad_robot COMMAND cartomatic calibrate --robot 3)
set_tests_properties(cartomatic_calibrate_rejects_bad_robot PROPERTIES
  PASS_REGULAR_EXPRESSION "--robot 3: the scenario has robots 0..0" TIMEOUT 120)

# Issue 15 §4: the dashboard's semantic layers (walls by type, rooms, doors, the
# graph, the room panel) in headless Chromium against a served web/dist and an
# API answered in the page (no process, no DDS). Skips (77) without Chromium, a
# built web/dist or playwright-core.
find_program(NODE_EXECUTABLE node)
if(BUILD_TESTING AND NODE_EXECUTABLE)
  add_test(NAME topology_layers_e2e COMMAND ${NODE_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/e2e/topology_layers.mjs
    --out ${CMAKE_BINARY_DIR}/test-artifacts/topology_layers)
  set_tests_properties(topology_layers_e2e PROPERTIES LABELS e2e TIMEOUT 180
    SKIP_RETURN_CODE 77)
  # The same layers against a real station (walls5): a 30 simulated s lockstep
  # mission of 3 robots with the station (domain 100) writes its store, a fresh
  # gcs-server serves it, and Chromium checks the layers, the toggles and the
  # room panel against the station's own walls.geojson and topology.json.
  add_test(NAME topology_layers_station_e2e COMMAND ${NODE_EXECUTABLE}
    ${CMAKE_CURRENT_SOURCE_DIR}/e2e/topology_layers_station.mjs --bin $<TARGET_FILE_DIR:cartomatic>
    --out ${CMAKE_BINARY_DIR}/test-artifacts/topology_layers_station --domain 100 --abort-after 30)
  set_tests_properties(topology_layers_station_e2e PROPERTIES LABELS "mission;e2e" TIMEOUT 300
    SKIP_RETURN_CODE 77 RESOURCE_LOCK cartomatic_mission)
endif()

# libFuzzer targets and their corpus replay (issue 18 §5, tests/fuzz/CMakeLists.txt).
add_subdirectory(fuzz)

# DDS Security (issue 18 §6, docs/operations.md "DDS Security"), domain 83: the
# test makes its own CAs (deploy/dds_security.sh) and shows that a participant
# from another CA, an unsecured one or one with a forged certificate neither
# joins nor delivers a MissionCommand, while the secured ones talk.
add_executable(dds_security_probe dds_security_probe.cpp)
target_compile_options(dds_security_probe PRIVATE ${CARTOMATIC_WARNINGS})
target_link_libraries(dds_security_probe PRIVATE cartomatic_msgs)
if(BUILD_TESTING)
  add_test(NAME dds_security COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dds_security_test.sh
    $<TARGET_FILE:dds_security_probe> ${CMAKE_SOURCE_DIR}/deploy/dds_security.sh
    ${CMAKE_CURRENT_BINARY_DIR}/dds_security 83)
  set_tests_properties(dds_security PROPERTIES LABELS "integration" TIMEOUT 240)
endif()

# Issue 17 §5, several hosts (docs/operations.md "Several hosts"), domain 90:
# the station, the simulator and two robots in their own network namespaces
# on a veth/bridge LAN (10.91.0.0/24, made and removed by the test), DDS over
# the hosts' real interfaces with unicast peers. Skips (77) without the
# rights for namespaces. `hosts_netns_test.sh BIN OUT 91 multicast` runs the
# multicast variant by hand.
if(BUILD_TESTING)
  add_test(NAME hosts_netns COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hosts_netns_test.sh
    $<TARGET_FILE_DIR:cartomatic> ${CMAKE_CURRENT_BINARY_DIR}/hosts_netns 90 peers)
  set_tests_properties(hosts_netns PROPERTIES LABELS "mission;integration" TIMEOUT 300
    SKIP_RETURN_CODE 77 RESOURCE_LOCK cartomatic_mission)
endif()
# Issue 19 leftovers (helper interop2): a goal sent over DDS (what the ROS 2
# bridge forwards) moves a robot there; a goal outside the map is refused.
# One robot, 70 simulated seconds, domain 91.
if(BUILD_TESTING)
  add_test(NAME mission_operator_goal
    COMMAND mission_test --gtest_filter=MissionTest.RobotDrivesToAGoalSentOverDds)
  set_tests_properties(mission_operator_goal PROPERTIES LABELS mission TIMEOUT 600
    RESOURCE_LOCK cartomatic_mission ENVIRONMENT "CARTOMATIC_TEST_DOMAIN=91")
endif()
# Issue 15 §5 (walls4): `cartomatic walls` writes walls.geojson and
# topology.json of a map file (it prints each after writing it); a missing
# map is a clear error (exit 2, the path named). Without the reference data
# ($CARTOMATIC_DATA, else the configured folder) the smoke is skipped (77).
add_test(NAME cartomatic_walls_smoke
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/walls_smoke.sh $<TARGET_FILE:cartomatic>
          ${CARTOMATIC_DATA} ${CMAKE_BINARY_DIR}/test-artifacts/cartomatic_walls)
set_tests_properties(cartomatic_walls_smoke PROPERTIES LABELS unit TIMEOUT 120
  SKIP_RETURN_CODE 77 SKIP_REGULAR_EXPRESSION "SKIP: no reference map"
  PASS_REGULAR_EXPRESSION "walls +[1-9][0-9]*, [0-9.]+ m -> [^\n]*walls.geojson\ntopology +[1-9][0-9]* spaces")
add_test(NAME cartomatic_walls_rejects_missing_map
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes/expect_exit.sh 2 no_such_map.yaml --
          $<TARGET_FILE:cartomatic> walls ${CMAKE_CURRENT_BINARY_DIR}/no_such_map.yaml
          --out ${CMAKE_BINARY_DIR}/test-artifacts/cartomatic_walls_missing)
set_tests_properties(cartomatic_walls_rejects_missing_map PROPERTIES LABELS unit TIMEOUT 90)

# harden5 (issue 18 §3, docs/operations.md "New probes of the same classes"):
# a real gcs-server probed as an attacker and an unlucky operator would (token
# not in the log, folder modes, a second station on the folder, chunked,
# pipelined, header flood, oversized, deep and non-UTF-8 bodies), domain 92;
# and a symlink loop, a folder and empty files as a map and a config.
if(BUILD_TESTING)
  add_test(NAME gcs_probe COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gcs_probe_test.sh
    $<TARGET_FILE:gcs-server> ${CMAKE_CURRENT_BINARY_DIR}/gcs_probe 92)
  set_tests_properties(gcs_probe PROPERTIES LABELS "integration" TIMEOUT 180)
  set(_h5_fixtures ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes)
  set(_h5_cases
    "map_symlink_loop|2|not a usable path|$<TARGET_FILE:cartomatic>|map-info|${_h5_fixtures}/loop.yaml"
    "map_folder|2|not a regular file|$<TARGET_FILE:cartomatic>|map-info|${_h5_fixtures}"
    "map_empty|2|expected a YAML mapping|$<TARGET_FILE:cartomatic>|map-info|${_h5_fixtures}/empty.yaml"
    "config_empty|2|empty.json|$<TARGET_FILE:minirex-node>|--robot|0|--start|0,0,0|--config|${_h5_fixtures}/empty.json")
  carto_add_exit_code_tests(${_h5_cases})
endif()

# fox6 (issue 19 leftovers): the two DDS benches take every domain id the
# executables take (0..232, shared/dds/participant.h kMaxDomainId): 232 passes
# the flag check (the run then stops at the missing binary), 233 exits 2.
if(BUILD_TESTING AND TARGET gcs_latency_bench AND TARGET ros2_bridge_bench)
  set(_fox6_cases
    "gcs_latency_bench_domain_max_accepted|1|no_such_gcs_server|$<TARGET_FILE:gcs_latency_bench>|--domain|232|--gcs|${CMAKE_CURRENT_BINARY_DIR}/no_such_gcs_server"
    "gcs_latency_bench_domain_over|2|233 not in range 0 to 232|$<TARGET_FILE:gcs_latency_bench>|--domain|233"
    "ros2_bridge_bench_domain_max_accepted|1|no_such_bridge|$<TARGET_FILE:ros2_bridge_bench>|--bridge|${CMAKE_CURRENT_BINARY_DIR}/no_such_bridge|--domain|232|--seconds|1"
    "ros2_bridge_bench_domain_over|2|233 not in range 0 to 232|$<TARGET_FILE:ros2_bridge_bench>|--bridge|x|--domain|233")
  carto_add_exit_code_tests(${_fox6_cases})
endif()
