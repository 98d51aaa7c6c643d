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
    calibrate_command.cpp
    objects_train_command.cpp
  DEPS cartomatic_io cartomatic_sim cartomatic_slam cartomatic_evaluation cartomatic_planning cartomatic_perception cartomatic_object_training
       cartomatic_exploration_sim cartomatic_mission_run cartomatic_sim_dds cartomatic_dds cartomatic_process
       CLI11::CLI11 nlohmann_json::nlohmann_json)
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

# Issue 16: the object classifier the robots load (minirex-node --object-model),
# trained by the project's own command from a fixed seed after `cartomatic` is
# built: nothing committed, nothing downloaded (docs/objects.md).
set(CARTOMATIC_OBJECT_MODEL ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/objects_model.yml)
add_custom_command(OUTPUT ${CARTOMATIC_OBJECT_MODEL}
  COMMAND cartomatic objects-train --seed 1 --out ${CARTOMATIC_OBJECT_MODEL}
  DEPENDS cartomatic
  COMMENT "Training the object classifier (cartomatic objects-train --seed 1)"
  VERBATIM)
add_custom_target(objects_model ALL DEPENDS ${CARTOMATIC_OBJECT_MODEL})
