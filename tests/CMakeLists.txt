# tidepile_add_test(name LABELS unit|physics|workflow|slow... SOURCES ... DEPS ...)
# One GoogleTest executable per call; every TEST is a CTest test carrying the labels.
function(tidepile_add_test name)
  cmake_parse_arguments(ARG "" "" "LABELS;SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} GTest::gtest_main tidepile_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE TIDEPILE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    TIDEPILE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Passive OpenMP waiting: ctest -j runs several multi-threaded stages on few cores, where
  # spinning threads would starve each other (results do not depend on it).
  gtest_discover_tests(${name} PROPERTIES LABELS "${ARG_LABELS}" ENVIRONMENT "OMP_WAIT_POLICY=passive"
    DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(artifact)
add_subdirectory(cli)
add_subdirectory(dem)
add_subdirectory(workflow)
add_subdirectory(frames)
add_subdirectory(body)

# Every schema file must be valid JSON (they are written by hand or generated).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_FOUND)
  add_test(NAME schemas.valid-json
    COMMAND ${Python3_EXECUTABLE} -c "import json,pathlib,sys; [json.loads(p.read_text()) for p in pathlib.Path(sys.argv[1]).rglob('*.json')]"
            ${CMAKE_SOURCE_DIR}/schemas)
  set_tests_properties(schemas.valid-json PROPERTIES LABELS unit)
endif()
add_subdirectory(granular)
add_subdirectory(report)
add_subdirectory(local)
add_subdirectory(avalanche)
add_subdirectory(numerics)
add_subdirectory(reshape)
