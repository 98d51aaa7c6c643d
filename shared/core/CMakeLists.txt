# Layer 1: core types, no I/O. Standard library and Eigen only.
cartomatic_library(cartomatic_core LAYER core
  SOURCES
    status.cpp
    pose2.cpp
    map_limits.cpp
    map_tiles.cpp
    occupancy_grid.cpp
    distance_map.cpp
    ray_casting.cpp
    wavefront.cpp
    fleet.cpp
    keyframe_ranges.cpp
    rgbd.cpp
  PUBLIC_DEPS Eigen3::Eigen)

add_unit_test(NAME core_status_test SOURCES status_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_time_test SOURCES time_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_exit_codes_test SOURCES exit_codes_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_text_format_test SOURCES text_format_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_pose2_test SOURCES pose2_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_map_limits_test SOURCES map_limits_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_grid_traversal_test SOURCES grid_traversal_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_occupancy_grid_test SOURCES occupancy_grid_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_distance_map_test SOURCES distance_map_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_map_tiles_test SOURCES map_tiles_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_ray_casting_test SOURCES ray_casting_test.cpp DEPS cartomatic_core ${OpenCV_LIBS})
add_unit_test(NAME core_wavefront_test SOURCES wavefront_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_fleet_test SOURCES fleet_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_epoch_clock_test SOURCES epoch_clock_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_range_encoding_test SOURCES range_encoding_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_keyframe_ranges_test SOURCES keyframe_ranges_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_rgbd_test SOURCES rgbd_test.cpp DEPS cartomatic_core)
add_unit_test(NAME core_objects_test SOURCES objects_test.cpp DEPS cartomatic_core)
