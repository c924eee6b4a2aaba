tidepile_add_test(test_report LABELS physics SOURCES test_report.cpp DEPS tidepile::core tidepile::artifact tidepile::workflow)
add_dependencies(test_report tidepile-report tidepile-forcing tidepile-flyby tidepile-rubblepile tidepile-reshape)
# ReportStage.InstalledAndMovedItFindsItsScript installs the tree into a temporary prefix.
target_compile_definitions(test_report PRIVATE TIDEPILE_CMAKE_COMMAND="${CMAKE_COMMAND}"
  TIDEPILE_BUILD_DIR="${CMAKE_BINARY_DIR}")
