# Layer 3 (adapter): the DDS wire types (docs/protocol.md). idlc generates the C
# types and their topic descriptors from cartomatic.idl; the generated .c is
# compiled once, into this static library, and included as
# "shared/msgs/cartomatic.h" (the build tree is on the include path).
idlc_generate(TARGET cartomatic_msgs_idl FILES cartomatic.idl WARNINGS no-implicit-extensibility)

cartomatic_library(cartomatic_msgs LAYER adapter
  SOURCES ${CMAKE_CURRENT_BINARY_DIR}/cartomatic.c
  PUBLIC_DEPS CycloneDDS::ddsc)
target_include_directories(cartomatic_msgs
  PUBLIC ${CMAKE_BINARY_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(cartomatic_msgs cartomatic_msgs_idl_generate)

# Issue 19 §3: the ROS 2 messages the bridge speaks (ros2_msgs.idl), as their
# own library so that only the bridge and its tests link them.
idlc_generate(TARGET cartomatic_ros2_msgs_idl FILES ros2_msgs.idl WARNINGS no-implicit-extensibility)
cartomatic_library(cartomatic_ros2_msgs LAYER adapter
  SOURCES ${CMAKE_CURRENT_BINARY_DIR}/ros2_msgs.c
  PUBLIC_DEPS CycloneDDS::ddsc)
target_include_directories(cartomatic_ros2_msgs
  PUBLIC ${CMAKE_BINARY_DIR}
  PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
add_dependencies(cartomatic_ros2_msgs cartomatic_ros2_msgs_idl_generate)
