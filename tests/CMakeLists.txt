# Layering: the build-time include check must reject a core file that
# includes a DDS, Beast or SQLite header.
foreach(_hdr "dds/dds.h" "boost/beast/http.hpp" "sqlite3.h")
  string(MAKE_C_IDENTIFIER ${_hdr} _id)
  set(_fixture ${CMAKE_CURRENT_BINARY_DIR}/layering/${_id}.cpp)
  file(WRITE ${_fixture} "#include <${_hdr}>\nint f() { return 0; }\n")
  add_test(NAME layering_core_rejects_${_id}
    COMMAND ${CMAKE_COMMAND} -DLAYER=core -DFILES=${_fixture} -P ${CARTOMATIC_LAYER_CHECK})
  set_tests_properties(layering_core_rejects_${_id} PROPERTIES
    PASS_REGULAR_EXPRESSION "Layer violation.*not allowed in layer 'core'" LABELS unit)
endforeach()
add_test(NAME layering_core_accepts_eigen
  COMMAND ${CMAKE_COMMAND} -DLAYER=core -DFILES=${CMAKE_SOURCE_DIR}/shared/core/pose2.h
          -P ${CARTOMATIC_LAYER_CHECK})
set_tests_properties(layering_core_accepts_eigen PROPERTIES LABELS unit)



# Cross-library checks that run in one process (no DDS).
add_unit_test(NAME slam_sim_drive_test SOURCES slam_sim_drive_test.cpp
  DEPS cartomatic_sim cartomatic_slam cartomatic_evaluation cartomatic_io LABELS integration)
add_unit_test(NAME slam_csail_test SOURCES slam_csail_test.cpp
  DEPS cartomatic_slam cartomatic_evaluation cartomatic_io LABELS integration)
add_subdirectory(bench)
