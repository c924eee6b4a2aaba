# The producer version every artifact records: `git describe --always --dirty --tags` of the tree
# being built, or the project version when the tree is not a git checkout (a release tarball).
# It is computed at every build, not at configure time (cmake/WriteVersion.cmake rewrites the
# generated version.cpp only when the text changes), so an artifact never names an older commit
# than the code that wrote it.
find_package(Git QUIET)
set(TIDEPILE_VERSION_ARGS -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DPROJECT_VERSION=${PROJECT_VERSION}
    -DGIT_EXECUTABLE=${GIT_EXECUTABLE})
# tidepile_version_source(IN OUT): OUT is generated from IN (@TIDEPILE_VERSION_STRING@) now and at every build.
function(tidepile_version_source in out)
  execute_process(COMMAND ${CMAKE_COMMAND} ${TIDEPILE_VERSION_ARGS} -DIN=${in} -DOUT=${out}
                  -P ${CMAKE_SOURCE_DIR}/cmake/WriteVersion.cmake)
  add_custom_target(tidepile_version ALL
    COMMAND ${CMAKE_COMMAND} ${TIDEPILE_VERSION_ARGS} -DIN=${in} -DOUT=${out} -P ${CMAKE_SOURCE_DIR}/cmake/WriteVersion.cmake
    BYPRODUCTS ${out}
    COMMENT "tidepile version from git describe")
endfunction()
