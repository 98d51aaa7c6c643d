# Layer 2: one robot's on-board software without transport (robot_node.h).
cartomatic_library(cartomatic_node LAYER algorithm
  SOURCES
    wheel_odometry.cpp
    fleet_map.cpp
    peer_table.cpp
    peer_filter.cpp
    map_broadcaster.cpp
    keyframe_uploader.cpp
    blocked_recovery.cpp
    mission_controller.cpp
    path_staging.cpp
    localisation_monitor.cpp
    relocaliser.cpp
    rgbd_keyframer.cpp
    rgbd_journal.cpp  # Issue 14 §4: the end-of-run upload.
    path_check.cpp
    parking.cpp  # Issue 17 §4: parking off a walled-in start.
    robot_node.cpp
    robot_node_keep_path.cpp
    robot_node_fleet.cpp
    robot_node_rgbd.cpp
    robot_node_options_json.cpp
    calibration_phase.cpp
    object_reporter.cpp
    object_outbox.cpp  # Issue 16 §4.
  PUBLIC_DEPS cartomatic_core cartomatic_mapping cartomatic_slam cartomatic_exploration cartomatic_planning
              cartomatic_control cartomatic_perception nlohmann_json::nlohmann_json)

add_unit_test(NAME node_fleet_map_test SOURCES fleet_map_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_peer_table_test SOURCES peer_table_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_peer_filter_test SOURCES peer_filter_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_map_broadcaster_test SOURCES map_broadcaster_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_blocked_recovery_test SOURCES blocked_recovery_test.cpp
  DEPS cartomatic_node)
add_unit_test(NAME node_mission_controller_test SOURCES mission_controller_test.cpp
  DEPS cartomatic_node)
add_unit_test(NAME node_localisation_monitor_test SOURCES localisation_monitor_test.cpp
  DEPS cartomatic_node)
add_unit_test(NAME node_relocaliser_test SOURCES relocaliser_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_path_staging_test SOURCES path_staging_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_parking_test SOURCES parking_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_path_check_test SOURCES path_check_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_robot_node_test SOURCES robot_node_test.cpp
  DEPS cartomatic_node cartomatic_sim cartomatic_evaluation)
# Issue 17 §4: robots meeting on the way (in-process, the simulator's bodies).
add_unit_test(NAME node_fleet_passing_test SOURCES fleet_passing_test.cpp
  DEPS cartomatic_node cartomatic_sim)
add_unit_test(NAME node_kidnap_test SOURCES kidnap_test.cpp DEPS cartomatic_node cartomatic_sim)
add_unit_test(NAME node_robot_node_options_json_test SOURCES robot_node_options_json_test.cpp
  DEPS cartomatic_node)
add_unit_test(NAME node_wheel_odometry_test SOURCES wheel_odometry_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_keyframe_uploader_test SOURCES keyframe_uploader_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_rgbd_keyframer_test SOURCES rgbd_keyframer_test.cpp DEPS cartomatic_node)
add_unit_test(NAME node_calibration_phase_test SOURCES calibration_phase_test.cpp
  DEPS cartomatic_node)
add_unit_test(NAME node_robot_node_calibration_test SOURCES robot_node_calibration_test.cpp
  DEPS cartomatic_node)
# Issue 16: object detection on the robot.
add_unit_test(NAME node_object_reporter_test SOURCES object_reporter_test.cpp
  DEPS cartomatic_node cartomatic_object_training)
add_unit_test(NAME node_object_outbox_test SOURCES object_outbox_test.cpp DEPS cartomatic_node)  # Issue 16 §4.
# Issue 14 §4: the full-resolution RGB-D journal and its end-of-run upload.
add_unit_test(NAME node_rgbd_journal_test SOURCES rgbd_journal_test.cpp DEPS cartomatic_node)
