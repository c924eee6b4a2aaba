# The main of every test executable (tests/support/test_main.cpp): a test whose fixture failed to
# set up fails, where gtest_main would have it skipped and ctest count it as passed.
add_library(tidepile_test_main STATIC support/test_main.cpp)
target_link_libraries(tidepile_test_main PUBLIC GTest::gtest tidepile_flags)
add_executable(test_harness_broken_fixture support/broken_fixture.cpp)
target_link_libraries(test_harness_broken_fixture PRIVATE tidepile_test_main)
add_test(NAME harness.a-broken-fixture-fails COMMAND test_harness_broken_fixture --gtest_filter=BrokenFixture.NeverRuns)
set_tests_properties(harness.a-broken-fixture-fails PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "NeverRuns: its fixture's SetUpTestSuite failed" FAIL_REGULAR_EXPRESSION "\\[  SKIPPED \\]")

# tidepile_add_test(name LABELS unit|physics|workflow|slow... SOURCES ... DEPS ... [PROPERTIES ...])
# One GoogleTest executable per call; every TEST is a CTest test carrying the labels (and the
# further CTest PROPERTIES, e.g. a fixture it needs).
function(tidepile_add_test name)
  cmake_parse_arguments(ARG "" "" "LABELS;SOURCES;DEPS;PROPERTIES" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} tidepile_test_main tidepile_flags)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE TIDEPILE_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    TIDEPILE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Passive OpenMP waiting: ctest -j runs several multi-threaded stages on few cores, where
  # spinning threads would starve each other (results do not depend on it).
  gtest_discover_tests(${name} PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive" DISCOVERY_TIMEOUT 60
    TEST_LIST ${name}_TESTS)
  # The labels are set by a file CTest includes after the discovered tests: passed through
  # gtest_discover_tests' PROPERTIES, a key-value list, a two-label list keeps only its first
  # label (checked by the test labels.select-what-they-declare).
  set(label_file ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  file(WRITE ${label_file} "foreach(test IN LISTS ${name}_TESTS)\n"
                           "  set_tests_properties(\"\${test}\" PROPERTIES LABELS \"${ARG_LABELS}\" ${ARG_PROPERTIES})\n"
                           "endforeach()\n")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${label_file})
endfunction()

# The fuzz batch and the store torture test run under Debian's own interpreter: python3-h5py,
# -numpy and -yaml are Debian packages (scripts/install-deps.sh), which another python3 on PATH lacks.
set(TIDEPILE_SYSTEM_PYTHON /usr/bin/python3)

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
  # Every label a test executable declares selects all of its tests (ctest -N -L), and -LE slow
  # leaves out exactly the executables declared slow.
  add_test(NAME labels.select-what-they-declare
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/check_labels.py ${CMAKE_SOURCE_DIR}/tests
            ${CMAKE_BINARY_DIR} ${CMAKE_CTEST_COMMAND})
  set_tests_properties(labels.select-what-they-declare PROPERTIES LABELS unit)
  # docs/architecture.md names every library, stage and test directory, and only paths that exist.
  add_test(NAME architecture.map-is-true-to-the-tree
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/tests/check_architecture.py ${CMAKE_SOURCE_DIR})
  set_tests_properties(architecture.map-is-true-to-the-tree PROPERTIES LABELS unit)
  # Its libraries' "depends on" column is CMake's: each library's direct links as configured
  # (scripts/architecture_deps.py --write regenerates the column from them).
  get_property(tidepile_libraries GLOBAL PROPERTY TIDEPILE_LIBRARIES)
  set(architecture_links "")
  foreach(lib IN LISTS tidepile_libraries)
    get_target_property(links tidepile_${lib} LINK_LIBRARIES)
    list(REMOVE_ITEM links tidepile_flags)
    list(JOIN links " " links)
    string(APPEND architecture_links "${lib}: ${links}\n")
  endforeach()
  file(WRITE ${CMAKE_BINARY_DIR}/architecture-links.txt "${architecture_links}")
  add_test(NAME architecture.dependencies-are-cmakes
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/architecture_deps.py
            ${CMAKE_BINARY_DIR}/architecture-links.txt ${CMAKE_SOURCE_DIR}/docs/architecture.md)
  set_tests_properties(architecture.dependencies-are-cmakes PROPERTIES LABELS unit)
  # Every workflow example in README.md and docs/ plans (issue 30: the README's campaign was invalid).
  add_test(NAME docs.workflow-examples-plan
    COMMAND ${TIDEPILE_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/tests/check_doc_examples.py ${CMAKE_SOURCE_DIR}
            ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(docs.workflow-examples-plan PROPERTIES LABELS workflow)
endif()
add_subdirectory(granular)
add_subdirectory(report)
add_subdirectory(campaign)
add_subdirectory(local)
add_subdirectory(avalanche)
add_subdirectory(numerics)
add_subdirectory(reshape)
add_subdirectory(restart)
add_subdirectory(fuzz)
