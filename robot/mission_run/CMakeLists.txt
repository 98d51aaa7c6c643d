# Layer 3 (adapter): the parts of `cartomatic mission` that touch the machine —
# the mission's processes (fleet_launcher.h: ground station, simulator, nodes
# on a ProcessGroup), its DDS side (mission_bus.h: the fleet's topics into the
# supervisor) and its report (mission_report.h: summary.json, maps,
# trajectories, coverage). The stage machine is robot/mission's.
cartomatic_library(cartomatic_mission_run LAYER adapter
  SOURCES
    fleet_launcher.cpp
    mission_bus.cpp
    mission_report.cpp
  PUBLIC_DEPS cartomatic_mission cartomatic_sim_dds cartomatic_gcs_client cartomatic_process
              cartomatic_dds nlohmann_json::nlohmann_json
  PRIVATE_DEPS cartomatic_evaluation cartomatic_io cartomatic_http_client)

add_unit_test(NAME mission_run_fleet_launcher_test SOURCES fleet_launcher_test.cpp
  DEPS cartomatic_mission_run cartomatic_io LABELS process)
add_unit_test(NAME mission_run_mission_report_test SOURCES mission_report_test.cpp
  DEPS cartomatic_mission_run cartomatic_io)
# In-process against real DDS: the test plays the fleet (domain 97).
add_unit_test(NAME mission_run_mission_bus_test SOURCES mission_bus_test.cpp
  DEPS cartomatic_mission_run)
if(BUILD_TESTING)
  target_compile_definitions(mission_run_mission_bus_test PRIVATE CARTOMATIC_TEST_DOMAIN=97)
endif()
