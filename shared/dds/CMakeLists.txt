# Layer 3 (adapter): a small RAII layer over the Cyclone DDS C API, the QoS
# profiles, the one-DDS-thread loop, and the conversions between the messages
# of shared/msgs and the core types (docs/protocol.md). endpoints.h (header
# only) declares a process's set of topics, readers and writers.
find_package(ZLIB REQUIRED)

cartomatic_library(cartomatic_dds LAYER adapter
  SOURCES
    participant.cpp
    qos.cpp
    entities.cpp
    waitset.cpp
    counters.cpp
    conversions.cpp
    rgbd_keyframe_conversions.cpp
    rgbd_conversions.cpp
    object_conversions.cpp  # Issue 16 §4.
    sample_checks.cpp
    sample_guards.cpp  # Issue 18 §3: stamps and UTF-8.
    dds_loop.cpp
    fault_config.cpp
  PUBLIC_DEPS cartomatic_core cartomatic_msgs CycloneDDS::ddsc
  PRIVATE_DEPS ZLIB::ZLIB)

if(BUILD_TESTING)
  # Every DDS test executable runs on its own domain id (docs/protocol.md:
  # 110..115 belong to these tests; dds_entities_test also uses 121), so parallel tests never see each
  # other nor the mission tests (60..99).
  function(dds_unit_test name domain)
    add_unit_test(NAME ${name} ${ARGN})
    target_compile_definitions(${name} PRIVATE CARTOMATIC_TEST_DOMAIN=${domain})
  endfunction()

  # The liveliness test SIGKILLs this peer process to prove lost-writer detection.
  add_executable(dds_test_peer dds_test_peer.cpp)
  target_compile_options(dds_test_peer PRIVATE ${CARTOMATIC_WARNINGS})
  target_link_libraries(dds_test_peer PRIVATE cartomatic_dds)

  dds_unit_test(dds_conversions_test 110 SOURCES conversions_test.cpp sample_guards_test.cpp
    DEPS cartomatic_dds ZLIB::ZLIB)
  dds_unit_test(dds_rgbd_keyframe_conversions_test 110 SOURCES rgbd_keyframe_conversions_test.cpp
    DEPS cartomatic_dds ZLIB::ZLIB)
  add_unit_test(NAME dds_rgbd_conversions_test SOURCES rgbd_conversions_test.cpp
    DEPS cartomatic_dds)
  add_unit_test(NAME dds_object_conversions_test SOURCES object_conversions_test.cpp
    DEPS cartomatic_dds ZLIB::ZLIB)  # Issue 16 §4.
  dds_unit_test(dds_entities_test 111 SOURCES entities_test.cpp DEPS cartomatic_dds)
  target_compile_definitions(dds_entities_test PRIVATE
    CARTOMATIC_DEPLOY_CYCLONEDDS_XML="${CMAKE_SOURCE_DIR}/deploy/cyclonedds.xml")
  dds_unit_test(dds_qos_test 112 SOURCES qos_test.cpp DEPS cartomatic_dds)
  dds_unit_test(dds_liveliness_test 113 SOURCES liveliness_test.cpp DEPS cartomatic_dds)
  target_compile_definitions(dds_liveliness_test PRIVATE
    CARTOMATIC_DDS_TEST_PEER="$<TARGET_FILE:dds_test_peer>")
  add_dependencies(dds_liveliness_test dds_test_peer)
  dds_unit_test(dds_loop_test 114 SOURCES dds_loop_test.cpp DEPS cartomatic_dds)
  dds_unit_test(dds_endpoints_test 115 SOURCES endpoints_test.cpp DEPS cartomatic_dds)
endif()

# DDS faults (issue 18 §6): the lossy loopback configuration; one participant on domain 82.
if(BUILD_TESTING)
  add_unit_test(NAME dds_fault_config_test SOURCES fault_config_test.cpp DEPS cartomatic_dds)
endif()
