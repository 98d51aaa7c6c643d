# Layer 3 (adapter): the node on DDS (minirex_node.h) — one RobotNode wired to
# the sensor, fleet and mission topics; `minirex-node` is its executable.
cartomatic_library(cartomatic_node_dds LAYER adapter
  SOURCES minirex_node.cpp minirex_node_rgbd.cpp
  PUBLIC_DEPS cartomatic_node cartomatic_dds cartomatic_io cartomatic_process
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

# In-process against real DDS: the test plays the simulator and the mission (domain 95).
add_unit_test(NAME node_dds_minirex_node_test SOURCES minirex_node_test.cpp DEPS cartomatic_node_dds)
if(BUILD_TESTING)
  target_compile_definitions(node_dds_minirex_node_test PRIVATE CARTOMATIC_TEST_DOMAIN=95)
endif()
