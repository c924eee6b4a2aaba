# cmake -DSOURCE_DIR= -DPROJECT_VERSION= -DGIT_EXECUTABLE= -DIN= -DOUT= -P WriteVersion.cmake
set(TIDEPILE_VERSION_STRING "${PROJECT_VERSION}")
if(GIT_EXECUTABLE AND EXISTS ${SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty --tags
    WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE describe
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(rc EQUAL 0 AND describe)
    set(TIDEPILE_VERSION_STRING "${PROJECT_VERSION}+${describe}")
  endif()
endif()
configure_file(${IN} ${OUT} @ONLY)  # rewrites OUT only when its text changes
