# The producer version every artifact records: `git describe` at configure time,
# or the project version when the tree is not a git checkout (a release tarball).
find_package(Git QUIET)
set(TIDEPILE_VERSION_STRING "${PROJECT_VERSION}")
if(GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE _describe
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _rc)
  if(_rc EQUAL 0 AND _describe)
    set(TIDEPILE_VERSION_STRING "${PROJECT_VERSION}+${_describe}")
  endif()
endif()
message(STATUS "tidepile version: ${TIDEPILE_VERSION_STRING}")
