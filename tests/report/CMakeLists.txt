tidepile_add_test(test_report LABELS physics SOURCES test_report.cpp DEPS tidepile::core tidepile::artifact tidepile::workflow)
add_dependencies(test_report tidepile-report tidepile-forcing tidepile-flyby tidepile-rubblepile tidepile-reshape)
