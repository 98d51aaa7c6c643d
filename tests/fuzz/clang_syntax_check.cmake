# CTest fuzz_clang_syntax (issue 18 §5): keeps every fuzz target compiling
# with clang on each CI run without the cost of the sanitizer build
# (deploy/fuzz.sh). For each tests/fuzz/*_fuzz.cpp it takes the normal build's
# own compile command (compile_commands.json: the same include paths,
# definitions, -std and -Werror warnings), swaps the compiler for clang++ and
# runs it with -fsyntax-only. Prints "fuzz_clang_syntax: SKIPPED ..." (a CTest
# skip) when clang++ is missing.
# Usage: cmake -DCOMMANDS=<build>/compile_commands.json -DSOURCE_DIR=<tests/fuzz>
#              [-DCLANGXX=clang++] [-DPART=k -DPARTS=n] -P clang_syntax_check.cmake
#   PART/PARTS: check only the k-th of n shares (the sorted targets whose index
#   mod n is k), so CTest runs the shares in parallel, each well within 60 s.
cmake_minimum_required(VERSION 3.19)  # string(JSON).

if(NOT DEFINED COMMANDS OR NOT DEFINED SOURCE_DIR)
  message(FATAL_ERROR "fuzz_clang_syntax: needs -DCOMMANDS=<compile_commands.json> -DSOURCE_DIR=<tests/fuzz>")
endif()
if(NOT DEFINED CLANGXX OR CLANGXX STREQUAL "")
  find_program(CLANGXX NAMES clang++-14 clang++)
endif()
if(NOT CLANGXX)
  message("fuzz_clang_syntax: SKIPPED: clang++ not found (apt-get install clang-14; deploy/fuzz.sh installs it)")
  return()
endif()
if(NOT EXISTS "${COMMANDS}")
  message(FATAL_ERROR "fuzz_clang_syntax: ${COMMANDS} not found (configure with CMAKE_EXPORT_COMPILE_COMMANDS)")
endif()

file(GLOB _all "${SOURCE_DIR}/*_fuzz.cpp")
list(SORT _all)
if(NOT _all)
  message(FATAL_ERROR "fuzz_clang_syntax: no *_fuzz.cpp in ${SOURCE_DIR}")
endif()
if(NOT DEFINED PARTS)
  set(PART 0)
  set(PARTS 1)
endif()
if(NOT PARTS MATCHES "^[1-9][0-9]*$" OR NOT PART MATCHES "^[0-9]+$" OR NOT PART LESS PARTS)
  message(FATAL_ERROR "fuzz_clang_syntax: PART=${PART} of PARTS=${PARTS} is not 0 <= PART < PARTS")
endif()
set(_sources "")
set(_index 0)
foreach(_source IN LISTS _all)
  math(EXPR _share "${_index} % ${PARTS}")
  if(_share EQUAL PART)
    list(APPEND _sources "${_source}")
  endif()
  math(EXPR _index "${_index} + 1")
endforeach()

file(READ "${COMMANDS}" _json)
string(JSON _entries LENGTH "${_json}")
math(EXPR _last "${_entries} - 1")
set(_checked 0)
set(_failed "")
foreach(_k RANGE ${_last})
  string(JSON _file GET "${_json}" ${_k} file)
  if(NOT _file IN_LIST _sources)
    continue()
  endif()
  string(JSON _dir GET "${_json}" ${_k} directory)
  string(JSON _command GET "${_json}" ${_k} command)
  separate_arguments(_args UNIX_COMMAND "${_command}")
  # The compiler (and a launcher such as ccache) go; so do the output, the
  # dependency file and GCC's precompiled header, which clang cannot read.
  set(_clang_args "")
  set(_skip_next FALSE)
  set(_seen_compiler FALSE)
  foreach(_arg IN LISTS _args)
    if(_skip_next)
      set(_skip_next FALSE)
    elseif(NOT _seen_compiler)
      if(NOT _arg MATCHES "ccache$")
        set(_seen_compiler TRUE)
      endif()
    elseif(_arg MATCHES "^-(o|MF|MT|MQ|include)$")
      set(_skip_next TRUE)
    elseif(_arg MATCHES "^-(MD|MMD|Winvalid-pch|c)$")
    else()
      list(APPEND _clang_args "${_arg}")
    endif()
  endforeach()
  get_filename_component(_name "${_file}" NAME)
  execute_process(COMMAND "${CLANGXX}" -fsyntax-only ${_clang_args}
                  WORKING_DIRECTORY "${_dir}" RESULT_VARIABLE _rc
                  OUTPUT_VARIABLE _out ERROR_VARIABLE _out)
  if(NOT _rc EQUAL 0)
    message("${_out}")
    message("fuzz_clang_syntax: ${_name} does not compile with ${CLANGXX}")
    list(APPEND _failed "${_name}")
  endif()
  math(EXPR _checked "${_checked} + 1")
  list(REMOVE_ITEM _sources "${_file}")
endforeach()

if(_sources)
  message(FATAL_ERROR "fuzz_clang_syntax: no compile command for ${_sources} in ${COMMANDS}")
endif()
if(_failed)
  message(FATAL_ERROR "fuzz_clang_syntax: ${_failed} fail with clang (of ${_checked})")
endif()
message("fuzz_clang_syntax: all ${_checked} fuzz targets of share ${PART}/${PARTS} compile with ${CLANGXX}")
