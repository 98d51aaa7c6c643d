# Layer 3 (adapter): the ground station's HTTP/WebSocket layer (docs/api.md) on
# Boost.Beast, in the layout of Beast's examples: HandleRequest and
# LiveWriteQueue are socket-free for tests; Listener, HttpSession and
# WebSocketSession own the sockets; SharedState and LiveHub are what they
# share; Server owns the io_context, its threads and the listener.
# The station's typed answers become JSON and tile frames here (json_views,
# backend's Subscribe, hub_output), in one place.
cartomatic_library(cartomatic_gcs_http LAYER adapter
  SOURCES
    auth.cpp
    backend.cpp
    hub_output.cpp
    json_views.cpp
    request_handler.cpp
    auth_routes.cpp
    download_routes.cpp
    http_errors.cpp
    mission_routes.cpp
    request_parsing.cpp
    static_files.cpp
    live_hub.cpp
    live_messages.cpp
    live_write_queue.cpp
    login_throttle.cpp
    shared_state.cpp
    websocket_session.cpp
    ws_session_base.cpp  # Issue 19: the WebSocket plumbing both sessions share.
    http_session.cpp
    listener.cpp
    server.cpp
    # Issue 19: the Foxglove WebSocket endpoint.
    foxglove_protocol.cpp
    foxglove_hub.cpp
    foxglove_write_queue.cpp
    foxglove_output.cpp
    foxglove_session.cpp
    foxglove_scene.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_gcs_station Boost::headers nlohmann_json::nlohmann_json
              Threads::Threads)

# An in-memory Backend for the tests and the benchmark (not for production).
cartomatic_library(cartomatic_gcs_http_testing LAYER adapter
  SOURCES testing/fake_backend.cpp
  PUBLIC_DEPS cartomatic_gcs_http)

add_unit_test(NAME gcs_http_auth_test SOURCES auth_test.cpp DEPS cartomatic_gcs_http)
add_unit_test(NAME gcs_http_request_handler_test SOURCES request_handler_test.cpp
  DEPS cartomatic_gcs_http_testing)
# Issue 17 §6: the start dialog's routes.
add_unit_test(NAME gcs_http_placement_routes_test SOURCES placement_routes_test.cpp
  DEPS cartomatic_gcs_http_testing)
# Issue 18 §4: login throttling, security events, the error-path audit.
add_unit_test(NAME gcs_http_hardening_test SOURCES hardening_test.cpp
  DEPS cartomatic_gcs_http_testing)
add_unit_test(NAME gcs_http_live_hub_test SOURCES live_hub_test.cpp DEPS cartomatic_gcs_http)
add_unit_test(NAME gcs_http_live_write_queue_test SOURCES live_write_queue_test.cpp
  subscribe_budget_test.cpp  # Issue 18: subscribe storms.
  DEPS cartomatic_gcs_http)
# The JSON of docs/api.md and web/src/types.ts, field by field, from typed values.
add_unit_test(NAME gcs_http_json_views_test SOURCES json_views_test.cpp DEPS cartomatic_gcs_http)
# Real sockets on 127.0.0.1 (ephemeral ports): HTTP, WebSocket, fuzzing.
add_unit_test(NAME gcs_http_server_test SOURCES server_test.cpp testing/test_clients.cpp
  DEPS cartomatic_gcs_http_testing)
add_unit_test(NAME gcs_http_fuzz_test SOURCES fuzz_test.cpp testing/test_clients.cpp
  DEPS cartomatic_gcs_http_testing)

# Issue 19: the Foxglove protocol's messages, hub and write queue, socket-free.
add_unit_test(NAME gcs_http_foxglove_test SOURCES foxglove_test.cpp foxglove_scene_test.cpp
  DEPS cartomatic_gcs_http)
