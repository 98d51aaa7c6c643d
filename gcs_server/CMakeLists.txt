# Ground station (docs/architecture.md): fleet model and station domain (algorithm), storage
# (SQLite adapter), http (Beast adapter), app (gcs-server executable).
foreach(sub fleet station storage http app)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
