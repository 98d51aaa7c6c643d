# Layer 2: 4D A* trajectory planning (paper §VI). No I/O.
cartomatic_library(cartomatic_planning LAYER algorithm
  SOURCES
    trajectory.cpp
    motion_primitives.cpp
    lattice_planner.cpp
    free_space_heuristic.cpp  # Issue 17 §2.
    heading_bound.cpp         # Issue 17 §2.
  PUBLIC_DEPS cartomatic_core)

add_unit_test(NAME planning_motion_primitives_test SOURCES motion_primitives_test.cpp
  DEPS cartomatic_planning)
add_unit_test(NAME planning_lattice_planner_test SOURCES lattice_planner_test.cpp
  DEPS cartomatic_planning)
add_unit_test(NAME planning_heading_bound_test SOURCES heading_bound_test.cpp
  DEPS cartomatic_planning)
