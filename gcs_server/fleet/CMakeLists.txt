# Layer 2 (algorithm): the ground station's model of the fleet and the mission —
# the fleet registry with alerts, mission end, the binary tile frame of the
# global map (shared/mapping). No DDS, sockets or SQLite here.
cartomatic_library(cartomatic_gcs_fleet LAYER algorithm
  SOURCES
    fleet_registry.cpp
    mission_tracker.cpp
    tile_frame.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_mapping)

add_unit_test(NAME gcs_fleet_registry_test SOURCES fleet_registry_test.cpp mission_tracker_test.cpp
  DEPS cartomatic_gcs_fleet)
add_unit_test(NAME gcs_fleet_tile_frame_test SOURCES tile_frame_test.cpp DEPS cartomatic_gcs_fleet)
