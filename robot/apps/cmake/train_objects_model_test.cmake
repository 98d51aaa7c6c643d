# Test of train_objects_model.cmake (CTest objects_model_stamp_test): with a
# stand-in trainer on a scratch source tree, the model is trained when missing,
# not again when nothing changed (a relink of the trainer changes nothing), not
# for a test file, and again when a source, a new header or the command line
# changes.   cmake -DSCRIPT=<train_objects_model.cmake> -DWORK=<dir> -P this
if(NOT SCRIPT OR NOT WORK)
  message(FATAL_ERROR "train_objects_model_test.cmake: SCRIPT and WORK must be set")
endif()
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/src/lib" "${WORK}/bin")
file(WRITE "${WORK}/src/lib/a.cpp" "int a() { return 1; }\n")
file(WRITE "${WORK}/src/lib/a.h" "int a();\n")
file(WRITE "${WORK}/src/main.cpp" "int main() {}\n")
# The stand-in trainer counts its runs and writes the model.
file(WRITE "${WORK}/trainer.cmake"
  "file(APPEND \"${WORK}/runs\" \"x\")\nfile(WRITE \"${WORK}/bin/model.yml\" \"model\")\n")

function(train args expected_runs what)
  execute_process(
    COMMAND ${CMAKE_COMMAND} -DTRAINER=${CMAKE_COMMAND} -DMODEL=${WORK}/bin/model.yml
      -DSOURCE_DIR=${WORK}/src -DINPUT_DIRS=lib -DINPUT_FILES=main.cpp
      "-DTRAIN_ARGS=-P,${WORK}/trainer.cmake,${args}" -DTOOLCHAIN=test
      -P ${SCRIPT}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what}: the script failed (${rc}): ${out}${err}")
  endif()
  set(runs "")
  if(EXISTS "${WORK}/runs")
    file(READ "${WORK}/runs" runs)
  endif()
  string(LENGTH "${runs}" n)
  if(NOT n EQUAL expected_runs)
    message(FATAL_ERROR "${what}: the trainer ran ${n} times, expected ${expected_runs}")
  endif()
  message(STATUS "ok: ${what} (${n} runs)")
endfunction()

# `-P trainer.cmake objects-train --seed 1 --out M`: cmake ignores what follows -P's script.
train("--seed,1" 1 "no model: trains")
train("--seed,1" 1 "nothing changed: no training")
file(TOUCH "${WORK}/src/lib/a.cpp")
train("--seed,1" 1 "a source touched (a relink), content unchanged: no training")
file(WRITE "${WORK}/src/lib/a_test.cpp" "// a test\n")
train("--seed,1" 1 "a test file added: no training")
file(APPEND "${WORK}/src/lib/a.cpp" "// changed\n")
train("--seed,1" 2 "a source changed: trains")
file(WRITE "${WORK}/src/lib/b.h" "int b();\n")
train("--seed,1" 3 "a new header: trains")
train("--seed,2" 4 "the command line changed: trains")
file(REMOVE "${WORK}/bin/model.yml")
train("--seed,2" 5 "the model deleted: trains")
