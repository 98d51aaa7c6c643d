# Layer 2: what a mission supervisor learns from the fleet's samples (merged map,
# coverage over time, trajectories and their error, when the mission is over).
cartomatic_library(cartomatic_mission LAYER algorithm
  SOURCES
    mission_monitor.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_node
  PRIVATE_DEPS cartomatic_evaluation)

add_unit_test(NAME mission_monitor_test SOURCES mission_monitor_test.cpp DEPS cartomatic_mission)
