add_executable(tidepile-teststage teststage.cpp)
target_link_libraries(tidepile-teststage PRIVATE tidepile::cli tidepile::artifact tidepile::restart tidepile_flags)

tidepile_add_test(test_workflow_graph LABELS unit workflow SOURCES test_graph.cpp DEPS tidepile::workflow)
tidepile_add_test(test_workflow_runner LABELS workflow SOURCES test_runner.cpp DEPS tidepile::workflow tidepile::artifact)
add_dependencies(test_workflow_runner tidepile tidepile-teststage tidepile-params)

# Issue 29: kill -9 the runner and its stages at 50 random points of a small campaign, with gc and
# a second runner interleaved; the store must come out valid and give the undisturbed hashes.
add_test(NAME store.torture COMMAND ${TIDEPILE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/store_torture.py
                                    ${CMAKE_BINARY_DIR}/bin --kills 50 --seed 1)
set_tests_properties(store.torture PROPERTIES LABELS "workflow;slow" TIMEOUT 600)
