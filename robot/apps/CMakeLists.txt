# Layer 4: thin executables. flags -> options -> wire -> run.
cartomatic_executable(cartomatic
  SOURCES
    cartomatic_main.cpp
    map_loading.cpp
    map_info_command.cpp
    gen_building_command.cpp
    sim_bench_command.cpp
    slam_command.cpp
    eval_command.cpp
    bench_plan_command.cpp
    bench_explore_command.cpp
    mission_command.cpp
    mission_runner.cpp
  DEPS cartomatic_io cartomatic_sim cartomatic_slam cartomatic_evaluation cartomatic_planning
       cartomatic_exploration_sim cartomatic_mission_run cartomatic_sim_dds cartomatic_dds cartomatic_process
       CLI11::CLI11 nlohmann_json::nlohmann_json)
if(BUILD_TESTING)
  # Smoke run of the planning benchmark (paper §VI) on a small generated building.
  add_test(NAME bench_plan_smoke COMMAND cartomatic bench-plan --points 6 --none-points 3 --seed 1 --rooms 4 --length 16)
  set_tests_properties(bench_plan_smoke PROPERTIES LABELS bench TIMEOUT 300)
  # Smoke run of the exploration benchmark (paper §V, Fig. 6) on a small generated building.
  add_test(NAME bench_explore_smoke COMMAND cartomatic bench-explore --generated-rooms 4
    --robots 1,3 --runs 2 --threads 2 --out ${CMAKE_CURRENT_BINARY_DIR}/bench_explore_smoke)
  set_tests_properties(bench_explore_smoke PROPERTIES LABELS bench TIMEOUT 300)
endif()
# The default map of bench-explore: $CARTOMATIC_DATA, else the configured folder.
set_source_files_properties(bench_explore_command.cpp PROPERTIES
  COMPILE_DEFINITIONS "CARTOMATIC_DATA_DEFAULT=\"${CARTOMATIC_DATA}\"")

cartomatic_executable(cartomatic-sim
  SOURCES
    sim_main.cpp
    map_loading.cpp
  DEPS cartomatic_sim_dds cartomatic_io CLI11::CLI11 nlohmann_json::nlohmann_json)

cartomatic_executable(minirex-node
  SOURCES minirex_node_main.cpp
  DEPS cartomatic_node_dds CLI11::CLI11 nlohmann_json::nlohmann_json)
