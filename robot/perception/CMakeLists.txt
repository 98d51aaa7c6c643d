# Layer 2: perception on the robot (issue 14 §3): robust plane and line fits
# and the LIDAR–Kinect calibration (paper §IV). No I/O.
cartomatic_library(cartomatic_perception LAYER algorithm
  SOURCES
    plane_fit.cpp
    line_fit.cpp
    kinect_calibration.cpp
    calibration_json.cpp
    object_detection.cpp
    footprint_fit.cpp
    object_classifier.cpp
  PUBLIC_DEPS cartomatic_core opencv_core opencv_imgproc nlohmann_json::nlohmann_json)

add_unit_test(NAME perception_plane_fit_test SOURCES plane_fit_test.cpp DEPS cartomatic_perception)
add_unit_test(NAME perception_line_fit_test SOURCES line_fit_test.cpp DEPS cartomatic_perception)
add_unit_test(NAME perception_kinect_calibration_test SOURCES kinect_calibration_test.cpp
  DEPS cartomatic_perception)
add_unit_test(NAME perception_kinect_calibration_sim_test SOURCES kinect_calibration_sim_test.cpp
  DEPS cartomatic_perception cartomatic_sim)

# Objects (issue 16 §1-2): detection and classification from RGB-D; the
# classifier's training data rendered by the simulator.
find_package(OpenCV REQUIRED COMPONENTS ml)
target_link_libraries(cartomatic_perception PUBLIC opencv_ml)
cartomatic_library(cartomatic_object_training LAYER algorithm
  SOURCES object_training.cpp
  PUBLIC_DEPS cartomatic_perception cartomatic_sim)
add_unit_test(NAME perception_object_detection_test SOURCES object_detection_test.cpp
  DEPS cartomatic_perception cartomatic_sim)
add_unit_test(NAME perception_object_classifier_test SOURCES object_classifier_test.cpp
  DEPS cartomatic_object_training)
