# Layer 2: trajectory following (pure pursuit + safety stop). No I/O.
cartomatic_library(cartomatic_control LAYER algorithm
  SOURCES
    trajectory_follower.cpp
  PUBLIC_DEPS cartomatic_planning cartomatic_core)

add_unit_test(NAME control_trajectory_follower_test SOURCES trajectory_follower_test.cpp
  DEPS cartomatic_control)
