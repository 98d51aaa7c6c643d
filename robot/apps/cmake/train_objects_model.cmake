# Build step of the object classifier the robots load (issue 16, docs/objects.md
# "Training data and the command"): runs `cartomatic objects-train` only when
# what the model is made of changed — the trainer's sources (every .h/.cpp of
# INPUT_DIRS and INPUT_FILES, tests excluded), its command line and the
# toolchain — never because `cartomatic` was relinked for something else.
# The decision is a SHA-256 of those inputs kept next to the model
# (MODEL.inputs); a missing model or stamp trains.
#
#   cmake -DTRAINER=<cartomatic> -DMODEL=<out.yml> -DSOURCE_DIR=<repo>
#         -DINPUT_DIRS=a,b -DINPUT_FILES=c,d -DTRAIN_ARGS=--seed,1
#         -DTOOLCHAIN=<compiler, flags, OpenCV version> -P train_objects_model.cmake
foreach(var TRAINER MODEL SOURCE_DIR INPUT_DIRS TRAIN_ARGS)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "train_objects_model.cmake: ${var} is not set")
  endif()
endforeach()

# Comma-separated on the command line (a ';' does not survive VERBATIM).
foreach(var INPUT_DIRS INPUT_FILES TRAIN_ARGS)
  string(REPLACE "," ";" ${var} "${${var}}")
endforeach()

set(files)
foreach(dir IN LISTS INPUT_DIRS)
  if(NOT IS_DIRECTORY "${SOURCE_DIR}/${dir}")
    message(FATAL_ERROR "train_objects_model.cmake: input folder ${SOURCE_DIR}/${dir} is missing")
  endif()
  file(GLOB found RELATIVE "${SOURCE_DIR}" "${SOURCE_DIR}/${dir}/*.h" "${SOURCE_DIR}/${dir}/*.cpp")
  list(FILTER found EXCLUDE REGEX "_test\\.cpp$")
  list(APPEND files ${found})
endforeach()
foreach(f IN LISTS INPUT_FILES)
  if(NOT EXISTS "${SOURCE_DIR}/${f}")
    message(FATAL_ERROR "train_objects_model.cmake: input file ${SOURCE_DIR}/${f} is missing")
  endif()
  list(APPEND files "${f}")
endforeach()
list(SORT files)
list(REMOVE_DUPLICATES files)

set(manifest "args ${TRAIN_ARGS}\ntoolchain ${TOOLCHAIN}\n")
foreach(f IN LISTS files)
  file(SHA256 "${SOURCE_DIR}/${f}" h)
  string(APPEND manifest "${h} ${f}\n")
endforeach()
string(SHA256 digest "${manifest}")

set(stamp "${MODEL}.inputs")
if(EXISTS "${MODEL}" AND EXISTS "${stamp}")
  file(READ "${stamp}" previous)
  string(STRIP "${previous}" previous)
  if(previous STREQUAL digest)
    list(LENGTH files n)
    message(STATUS "objects model up to date (${n} input files unchanged): ${MODEL}")
    return()
  endif()
endif()

list(JOIN TRAIN_ARGS " " shown)
message(STATUS "Training the object classifier: ${TRAINER} objects-train ${shown}")
file(REMOVE "${stamp}")
execute_process(COMMAND "${TRAINER}" objects-train ${TRAIN_ARGS} --out "${MODEL}"
                RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR NOT EXISTS "${MODEL}")
  message(FATAL_ERROR "train_objects_model.cmake: objects-train failed (${rc}); no model")
endif()
file(WRITE "${stamp}" "${digest}\n")
