# Layer 3 (adapter): a typed client of the ground station's REST API
# (station_client.h) for programs that drive the station: `cartomatic mission`.
# Built on the blocking HTTP client (shared/http).
cartomatic_library(cartomatic_gcs_client LAYER adapter
  SOURCES station_client.cpp
  PUBLIC_DEPS cartomatic_core
  PRIVATE_DEPS cartomatic_http_client cartomatic_io nlohmann_json::nlohmann_json)

add_unit_test(NAME gcs_client_station_client_test SOURCES station_client_test.cpp
  DEPS cartomatic_gcs_client cartomatic_io nlohmann_json::nlohmann_json)
