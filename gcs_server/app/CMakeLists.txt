# The station (gcs_server/station) wired to the outside: the HTTP layer's
# Backend over it and the mission's downloads (one export function per file),
# the DDS bridge, and gcs-server.
cartomatic_library(cartomatic_gcs_station_backend LAYER adapter
  SOURCES station_backend.cpp mission_exports.cpp
    topology_export.cpp  # Issue 15 §3–4.
    mission_mcap.cpp  # Issue 19 §2.
    objects_export.cpp  # Issue 16 §4.
    walls_geojson.cpp  # Issue 15.
  PUBLIC_DEPS cartomatic_gcs_station cartomatic_gcs_http
  PRIVATE_DEPS cartomatic_io cartomatic_map_products nlohmann_json::nlohmann_json)

cartomatic_library(cartomatic_gcs_bridge LAYER adapter
  SOURCES gcs_bridge.cpp
  PUBLIC_DEPS cartomatic_gcs_station cartomatic_dds)

# Downloads of a mission run through the station, decoded and compared with
# what was inserted (PGM cells, YAML, PNG, JSON files, the bundle's entries).
add_unit_test(NAME gcs_station_exports_test SOURCES mission_exports_test.cpp
  DEPS cartomatic_gcs_station_backend cartomatic_gcs_storage cartomatic_io opencv_imgcodecs)

# gcs-server's options and the pure parse of its --config file (issue 18 §5:
# unit-tested here, fuzzed by tests/fuzz/gcs_config_fuzz.cpp).
cartomatic_library(cartomatic_gcs_server_options LAYER adapter
  SOURCES gcs_server_options.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_mapping
  PRIVATE_DEPS cartomatic_dds nlohmann_json::nlohmann_json)
add_unit_test(NAME gcs_server_options_test SOURCES gcs_server_options_test.cpp
  DEPS cartomatic_gcs_server_options)

cartomatic_executable(gcs-server
  SOURCES gcs_server_main.cpp
  DEPS cartomatic_gcs_server_options cartomatic_gcs_bridge cartomatic_gcs_station_backend cartomatic_gcs_http
       cartomatic_gcs_storage cartomatic_io cartomatic_process CLI11::CLI11)
# The dashboard the server serves by default (built by deploy/lib.sh: npm run build).
target_compile_definitions(gcs-server PRIVATE CARTOMATIC_WEB_ROOT="${CMAKE_SOURCE_DIR}/web/dist")

# Issue 16 §4: objects.json, the crops and the poll through the station.
add_unit_test(NAME gcs_objects_export_test SOURCES objects_export_test.cpp
  DEPS cartomatic_gcs_station_backend cartomatic_gcs_storage opencv_imgcodecs)

# Issue 19 §3: the ROS 2 wire-compatible bridge (ros2_bridge.h): its library,
# the cartomatic-ros2-bridge process, and its test (byte layouts, and the
# process's topics received by a subscriber of the same IDL on DDS domain 45, fox6).
cartomatic_library(cartomatic_gcs_ros2_bridge LAYER adapter
  SOURCES ros2_messages.cpp ros2_bridge.cpp
  PUBLIC_DEPS cartomatic_dds cartomatic_ros2_msgs)
cartomatic_executable(cartomatic-ros2-bridge
  SOURCES ros2_bridge_main.cpp
  DEPS cartomatic_gcs_ros2_bridge cartomatic_io cartomatic_process CLI11::CLI11
       nlohmann_json::nlohmann_json)
add_unit_test(NAME gcs_ros2_bridge_test SOURCES ros2_bridge_test.cpp
  DEPS cartomatic_gcs_ros2_bridge cartomatic_process)
if(TARGET gcs_ros2_bridge_test)
  # fox6: domain 45 (its own; 87 stays ros2_bridge_bench_smoke's).
  target_compile_definitions(gcs_ros2_bridge_test PRIVATE CARTOMATIC_TEST_DOMAIN=45
    CARTOMATIC_ROS2_BRIDGE="$<TARGET_FILE:cartomatic-ros2-bridge>")
  add_dependencies(gcs_ros2_bridge_test cartomatic-ros2-bridge)
endif()
if(TEST gcs_ros2_bridge_test)
  set_tests_properties(gcs_ros2_bridge_test PROPERTIES RESOURCE_LOCK dds_domain_45)
endif()
