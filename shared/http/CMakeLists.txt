# Layer 3 (adapter): a blocking HTTP/1.1 client (Beast) for the programs that
# drive the ground station's REST API without a browser (`cartomatic mission`,
# the station's benchmarks). Below both robot/ and gcs_server/.
cartomatic_library(cartomatic_http_client LAYER adapter
  SOURCES http_client.cpp
  PUBLIC_DEPS cartomatic_core PRIVATE_DEPS Boost::headers Threads::Threads)

# Against a tiny blocking Beast server on 127.0.0.1 (ephemeral ports).
add_unit_test(NAME http_http_client_test SOURCES http_client_test.cpp
  DEPS cartomatic_http_client Boost::headers Threads::Threads)
