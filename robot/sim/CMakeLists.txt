# Layer 2: the MiniRex world simulator (docs/simulator.md). Deterministic, no
# I/O, no DDS; OpenCV for the floor-plan image conversions and rendering.
cartomatic_library(cartomatic_sim LAYER algorithm
  SOURCES
    geometry.cpp
    world.cpp
    minirex.cpp
    sensors.cpp
    simulator.cpp
    wander.cpp
    building_generator.cpp
    floor_plan_image.cpp
    render.cpp
    scenario.cpp
    world3d.cpp
    world3d_catalogue.cpp
    rgbd_camera.cpp
    scenario_3d.cpp
    calibration_sequence.cpp
  PUBLIC_DEPS cartomatic_core opencv_core opencv_imgproc nlohmann_json::nlohmann_json)

add_unit_test(NAME sim_geometry_test SOURCES geometry_test.cpp DEPS cartomatic_sim)
add_unit_test(NAME sim_world_test SOURCES world_test.cpp DEPS cartomatic_sim cartomatic_io)
add_unit_test(NAME sim_minirex_test SOURCES minirex_test.cpp DEPS cartomatic_sim)
add_unit_test(NAME sim_sensors_test SOURCES sensors_test.cpp DEPS cartomatic_sim)
add_unit_test(NAME sim_simulator_test SOURCES simulator_test.cpp DEPS cartomatic_sim)
add_unit_test(NAME sim_wander_test SOURCES wander_test.cpp DEPS cartomatic_sim ${OpenCV_LIBS})
add_unit_test(NAME sim_building_generator_test SOURCES building_generator_test.cpp
  DEPS cartomatic_sim)
add_unit_test(NAME sim_render_test SOURCES render_test.cpp DEPS cartomatic_sim)
add_unit_test(NAME sim_scenario_test SOURCES scenario_test.cpp
  DEPS cartomatic_sim cartomatic_exploration)
add_unit_test(NAME sim_world3d_test SOURCES world3d_test.cpp DEPS cartomatic_sim)
add_unit_test(NAME sim_rgbd_camera_test SOURCES rgbd_camera_test.cpp DEPS cartomatic_sim)
add_unit_test(NAME sim_scenario_3d_test SOURCES scenario_3d_test.cpp DEPS cartomatic_sim)
