tidepile_add_test(test_report LABELS physics SOURCES test_report.cpp DEPS tidepile::core tidepile::artifact tidepile::workflow)
add_dependencies(test_report tidepile-report tidepile-forcing tidepile-flyby tidepile-rubblepile tidepile-reshape
  tidepile-campaign-stats)
# ReportStage.InstalledAndMovedItFindsItsScript installs the tree into a temporary prefix.
target_compile_definitions(test_report PRIVATE TIDEPILE_CMAKE_COMMAND="${CMAKE_COMMAND}"
  TIDEPILE_BUILD_DIR="${CMAKE_BINARY_DIR}")

# Issue 30, item 8: the run index and the report index in headless Chromium (every image loads,
# every link resolves, from a copied store), and what they must hold. Without chromium
# (scripts/install-deps.sh --test installs it) the test fails and says so.
find_program(TIDEPILE_CHROMIUM chromium)
if(TIDEPILE_CHROMIUM)
  add_test(NAME report.pages-in-a-browser
    COMMAND ${TIDEPILE_SYSTEM_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_in_browser.py --bin ${CMAKE_BINARY_DIR}/bin)
else()
  add_test(NAME report.pages-in-a-browser
    COMMAND ${CMAKE_COMMAND} -E echo "chromium is not installed: run scripts/install-deps.sh --test")
  set_tests_properties(report.pages-in-a-browser PROPERTIES WILL_FAIL TRUE)
endif()
set_tests_properties(report.pages-in-a-browser PROPERTIES LABELS workflow TIMEOUT 900
                     ENVIRONMENT "OMP_WAIT_POLICY=passive")
