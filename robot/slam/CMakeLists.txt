# Layer 2: Slam-O-matic (paper §II). No I/O.
cartomatic_library(cartomatic_slam LAYER algorithm
  SOURCES
    slam_o_matic.cpp
    graph_slam.cpp
    slam_options_json.cpp
    graph_slam_options_json.cpp
    weak_direction.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_mapping nlohmann_json::nlohmann_json)

add_unit_test(NAME slam_slam_o_matic_test SOURCES slam_o_matic_test.cpp
  DEPS cartomatic_slam cartomatic_evaluation)
add_unit_test(NAME slam_options_json_test SOURCES slam_options_json_test.cpp DEPS cartomatic_slam)
add_unit_test(NAME slam_weak_direction_test SOURCES weak_direction_test.cpp DEPS cartomatic_slam)
add_unit_test(NAME slam_graph_slam_options_json_test SOURCES graph_slam_options_json_test.cpp
  DEPS cartomatic_slam)
