# Layer 3 (adapter): the simulator's adapters — scenario files (JSON/YAML -> the
# world of robot/sim, scenario_loading.h) and the simulator behind the DDS
# sensor topics (sim_dds_runner.h); `cartomatic-sim run` is its executable.
cartomatic_library(cartomatic_sim_dds LAYER adapter
  SOURCES
    scenario_loading.cpp
    sim_dds_runner.cpp
  PUBLIC_DEPS cartomatic_sim cartomatic_dds cartomatic_process nlohmann_json::nlohmann_json
  PRIVATE_DEPS cartomatic_io yaml-cpp)

add_unit_test(NAME sim_dds_scenario_loading_test SOURCES scenario_loading_test.cpp
  DEPS cartomatic_sim_dds cartomatic_io)
# In-process against real DDS: the test plays the node (domain 96).
add_unit_test(NAME sim_dds_runner_test SOURCES sim_dds_runner_test.cpp DEPS cartomatic_sim_dds)
if(BUILD_TESTING)
  target_compile_definitions(sim_dds_runner_test PRIVATE CARTOMATIC_TEST_DOMAIN=96)
endif()
