# Layer 2: what a mission supervisor learns from the fleet's samples (merged map,
# coverage over time, trajectories and their error, when the mission is over:
# mission_monitor.h) and its stage machine (start, follow, abort, end:
# mission_supervisor.h).
cartomatic_library(cartomatic_mission LAYER algorithm
  SOURCES
    mission_monitor.cpp
    mission_supervisor.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_node
  PRIVATE_DEPS cartomatic_evaluation)

add_unit_test(NAME mission_monitor_test SOURCES mission_monitor_test.cpp DEPS cartomatic_mission)
add_unit_test(NAME mission_supervisor_test SOURCES mission_supervisor_test.cpp
  DEPS cartomatic_mission)
