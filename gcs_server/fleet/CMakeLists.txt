# Layer 2 (algorithm): the ground station's model of the fleet and the mission —
# the global map from keyframes, the fleet registry with alerts, mission end,
# the binary tile frame. No DDS, sockets or SQLite here.
cartomatic_library(cartomatic_gcs_fleet LAYER algorithm
  SOURCES
    global_map.cpp
    fleet_registry.cpp
    mission_tracker.cpp
    tile_frame.cpp
  PUBLIC_DEPS cartomatic_core
  PRIVATE_DEPS opencv_core opencv_imgproc)

add_unit_test(NAME gcs_fleet_global_map_test SOURCES global_map_test.cpp DEPS cartomatic_gcs_fleet)
add_unit_test(NAME gcs_fleet_registry_test SOURCES fleet_registry_test.cpp mission_tracker_test.cpp
  DEPS cartomatic_gcs_fleet)
add_unit_test(NAME gcs_fleet_tile_frame_test SOURCES tile_frame_test.cpp DEPS cartomatic_gcs_fleet)
