# Build-time layer check (see the top-level CMakeLists.txt).
# Inputs: LAYER (core|algorithm), FILES (list), STAMP (file to touch on success).
# Fails the build when a file includes a header its layer may not use.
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
else()
  message(FATAL_ERROR "check_layer: unknown layer '${LAYER}'")
endif()
set(_errors "")
foreach(_file IN LISTS FILES)
  file(STRINGS ${_file} _includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]")
  foreach(_line IN LISTS _includes)
    string(REGEX REPLACE "^[ \t]*#[ \t]*include[ \t]*[<\"]([^>\"]*)[>\"].*" "\\1" _hdr "${_line}")
    foreach(_bad IN LISTS _forbidden)
      string(FIND "${_hdr}" "${_bad}" _pos)
      if(_pos EQUAL 0)
        string(APPEND _errors "\n  ${_file}: includes <${_hdr}>, not allowed in layer '${LAYER}'")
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
