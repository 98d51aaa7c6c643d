# Layer 2: multi-robot frontier exploration (paper §V, docs/exploration.md). No I/O.
cartomatic_library(cartomatic_exploration LAYER algorithm
  SOURCES
    frontiers.cpp
    frontier_blacklist.cpp
    cost_matrix.cpp
    allocator.cpp
    minpos_allocator.cpp
    minpos_ranks.cpp
    nearest_frontier_allocator.cpp
    greedy_utility_allocator.cpp
    hungarian_allocator.cpp
    target_selection.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_mapping)

add_unit_test(NAME exploration_frontiers_test SOURCES frontiers_test.cpp
  DEPS cartomatic_exploration)
add_unit_test(NAME exploration_frontier_blacklist_test SOURCES frontier_blacklist_test.cpp
  DEPS cartomatic_exploration)
add_unit_test(NAME exploration_cost_matrix_test SOURCES cost_matrix_test.cpp
  DEPS cartomatic_exploration)
add_unit_test(NAME exploration_allocator_test SOURCES allocator_test.cpp
  DEPS cartomatic_exploration)
add_unit_test(NAME exploration_target_selection_test SOURCES target_selection_test.cpp
  DEPS cartomatic_exploration)

# The in-process exploration simulation (issue 4, paper Fig. 6): a target of its
# own so the robot's exploration library does not depend on the simulator.
cartomatic_library(cartomatic_exploration_sim LAYER algorithm
  SOURCES exploration_sim.cpp
  PUBLIC_DEPS cartomatic_exploration cartomatic_sim cartomatic_evaluation)
add_unit_test(NAME exploration_sim_test SOURCES exploration_sim_test.cpp
  DEPS cartomatic_exploration_sim)
