# The ground station: its state and behaviour (adapter: it calls the store and
# speaks the HTTP layer's Backend interface), the DDS bridge, and gcs-server.
cartomatic_library(cartomatic_gcs_station LAYER adapter
  SOURCES ground_station.cpp
  PUBLIC_DEPS cartomatic_gcs_fleet cartomatic_gcs_storage cartomatic_gcs_http nlohmann_json::nlohmann_json
  PRIVATE_DEPS cartomatic_io)

cartomatic_library(cartomatic_gcs_bridge LAYER adapter
  SOURCES gcs_bridge.cpp
  PUBLIC_DEPS cartomatic_gcs_station cartomatic_dds)

add_unit_test(NAME gcs_station_test SOURCES ground_station_test.cpp DEPS cartomatic_gcs_station)

cartomatic_executable(gcs-server
  SOURCES gcs_server_main.cpp
  DEPS cartomatic_gcs_bridge cartomatic_gcs_http cartomatic_gcs_storage cartomatic_io
       cartomatic_process CLI11::CLI11)
# The dashboard the server serves by default (built by deploy/lib.sh: npm run build).
target_compile_definitions(gcs-server PRIVATE CARTOMATIC_WEB_ROOT="${CMAKE_SOURCE_DIR}/web/dist")
