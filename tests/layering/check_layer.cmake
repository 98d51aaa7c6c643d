# Build-time layer check (see the top-level CMakeLists.txt).
# Inputs: LAYER (core|algorithm|adapter|executable), FILES (list), SIDE (robot,
# gcs_server or shared: the tree the files belong to; empty = none), STAMP (file
# to touch on success).
# Fails the build when a file includes a header its layer may not use, or a
# header of the other side: robot/ never includes gcs_server/, gcs_server/ never
# includes robot/, and shared/ (below both) includes neither. Tests and
# benchmarks are not checked (they may wire both sides together).
set(_forbidden_core
    "dds/" "ddsc/" "boost/beast" "boost/asio" "sqlite3" "opencv2/" "fstream" "yaml-cpp/"
    "nlohmann/" "iostream" "filesystem" "shared/io/" "shared/dds/" "shared/msgs/")
set(_forbidden_algorithm
    "dds/" "ddsc/" "boost/beast" "boost/asio" "sqlite3" "fstream" "yaml-cpp/" "iostream"
    "filesystem" "shared/io/" "shared/dds/" "shared/msgs/" "gcs_server/storage" "gcs_server/http")
if(LAYER STREQUAL "core")
  set(_forbidden ${_forbidden_core})
elseif(LAYER STREQUAL "algorithm")
  set(_forbidden ${_forbidden_algorithm})
elseif(LAYER STREQUAL "adapter" OR LAYER STREQUAL "executable")
  set(_forbidden "")
else()
  message(FATAL_ERROR "check_layer: unknown layer '${LAYER}'")
endif()
if(SIDE STREQUAL "robot")
  list(APPEND _forbidden "gcs_server/")
elseif(SIDE STREQUAL "gcs_server")
  list(APPEND _forbidden "robot/")
elseif(SIDE STREQUAL "shared")
  list(APPEND _forbidden "robot/" "gcs_server/")
endif()
set(_errors "")
foreach(_file IN LISTS FILES)
  file(STRINGS ${_file} _includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  foreach(_line IN LISTS _includes)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"].*" "\\1" _hdr "${_line}")
    foreach(_bad IN LISTS _forbidden)
      string(FIND "${_hdr}" "${_bad}" _pos)
      if(_pos EQUAL 0)
        if(_bad MATCHES "^(robot|gcs_server)/$" AND SIDE)
          string(APPEND _errors
                 "\n  ${_file}: includes <${_hdr}>, not allowed on the ${SIDE} side")
        else()
          string(APPEND _errors
                 "\n  ${_file}: includes <${_hdr}>, not allowed in layer '${LAYER}'")
        endif()
      endif()
    endforeach()
  endforeach()
endforeach()
if(_errors)
  message(FATAL_ERROR "Layer violation (docs/architecture.md, 'Layers'):${_errors}")
endif()
if(STAMP)
  file(TOUCH ${STAMP})
endif()
