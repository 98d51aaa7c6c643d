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
  DEPS cartomatic_io cartomatic_sim cartomatic_slam cartomatic_evaluation CLI11::CLI11 nlohmann_json::nlohmann_json)

cartomatic_executable(cartomatic-sim
  SOURCES
    sim_main.cpp
    map_loading.cpp
  DEPS cartomatic_io cartomatic_sim CLI11::CLI11 nlohmann_json::nlohmann_json)
