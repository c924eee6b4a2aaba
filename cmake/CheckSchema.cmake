# cmake -DEXE=... -DKIND=params|artifact -DFILE=... [-DUPDATE=ON] -P CheckSchema.cmake
# Compares what an executable emits for its schema with the committed file (the drift check),
# or rewrites the file with -DUPDATE=ON (the update-schemas target).
execute_process(COMMAND ${EXE} --emit-schema ${KIND} OUTPUT_VARIABLE emitted RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${EXE} --emit-schema ${KIND} failed (${rc})")
endif()
if(UPDATE)
  file(WRITE ${FILE} "${emitted}")
  return()
endif()
if(NOT EXISTS ${FILE})
  message(FATAL_ERROR "schema file ${FILE} is missing: run `cmake --build <build> --target update-schemas`")
endif()
file(READ ${FILE} committed)
if(NOT committed STREQUAL emitted)
  message(FATAL_ERROR "schema drift: ${FILE} differs from what ${EXE} declares; "
    "run `cmake --build <build> --target update-schemas` and commit the result")
endif()
