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
    mission_runner_place.cpp
    mission_runner_station.cpp
    calibrate_command.cpp
    objects_train_command.cpp
    walls_command.cpp  # Issue 15 §5.
  DEPS cartomatic_io cartomatic_sim cartomatic_slam cartomatic_evaluation cartomatic_planning cartomatic_perception cartomatic_object_training
       cartomatic_map_products cartomatic_exploration_sim cartomatic_mission_run cartomatic_sim_dds cartomatic_dds cartomatic_process
       CLI11::CLI11 nlohmann_json::nlohmann_json)
# Every command source includes CLI11 2.1, which is header-only: including it
# costs ~10 s of CPU per source at -O3 (its validators and inline functions are
# compiled again in each; docs/benchmarks.md "ci8"). The commands are compiled
# as two unity sources, so CLI11 is compiled twice for the executable instead
# of once per command, and the two still build in parallel.
set_target_properties(cartomatic PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE GROUP)
set_source_files_properties(
    cartomatic_main.cpp map_info_command.cpp gen_building_command.cpp sim_bench_command.cpp
    slam_command.cpp eval_command.cpp
  PROPERTIES UNITY_GROUP commands_a)
set_source_files_properties(
    bench_plan_command.cpp mission_command.cpp calibrate_command.cpp objects_train_command.cpp
    walls_command.cpp
  PROPERTIES UNITY_GROUP commands_b)
# The default map of bench-explore: $CARTOMATIC_DATA, else the configured folder.
# (A source with its own definitions stays out of the unity sources.)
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
# built: nothing committed, nothing downloaded (docs/objects.md). The target
# runs every build but trains only when the trainer's inputs changed (a SHA-256
# of its sources, command line and toolchain in objects_model.yml.inputs;
# cmake/train_objects_model.cmake), not on every relink of `cartomatic`.
set(CARTOMATIC_OBJECT_MODEL ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/objects_model.yml)
add_custom_target(objects_model ALL
  COMMAND ${CMAKE_COMMAND}
    -DTRAINER=$<TARGET_FILE:cartomatic>
    -DMODEL=${CARTOMATIC_OBJECT_MODEL}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DINPUT_DIRS=robot/perception,robot/sim,shared/core
    -DINPUT_FILES=robot/apps/objects_train_command.cpp,shared/io/file_util.h,shared/io/file_util.cpp
    -DTRAIN_ARGS=--seed,1
    "-DTOOLCHAIN=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION} ${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_RELEASE} OpenCV ${OpenCV_VERSION}"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/train_objects_model.cmake
  BYPRODUCTS ${CARTOMATIC_OBJECT_MODEL}
  COMMENT "The object classifier (cartomatic objects-train --seed 1, when its inputs changed)"
  VERBATIM)
# A target-level order: the trainer is linked before the step runs it.
add_dependencies(objects_model cartomatic)
# The objects model's stamp (issue 16): trained when its inputs change, not on a relink.
add_test(NAME objects_model_stamp_test
  COMMAND ${CMAKE_COMMAND} -DSCRIPT=${CMAKE_CURRENT_SOURCE_DIR}/cmake/train_objects_model.cmake
    -DWORK=${CMAKE_BINARY_DIR}/test-artifacts/objects_model_stamp
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/train_objects_model_test.cmake)
set_tests_properties(objects_model_stamp_test PROPERTIES LABELS unit TIMEOUT 60)
