add_executable(tidepile-teststage teststage.cpp)
target_link_libraries(tidepile-teststage PRIVATE tidepile::cli tidepile::artifact tidepile::restart tidepile_flags)

tidepile_add_test(test_workflow_graph LABELS unit workflow SOURCES test_graph.cpp DEPS tidepile::workflow)
tidepile_add_test(test_workflow_runner LABELS workflow SOURCES test_runner.cpp DEPS tidepile::workflow tidepile::artifact)
add_dependencies(test_workflow_runner tidepile tidepile-teststage tidepile-params)
