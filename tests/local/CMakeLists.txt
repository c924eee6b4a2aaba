tidepile_add_test(test_local LABELS physics SOURCES test_local.cpp DEPS tidepile::local tidepile::granular tidepile::artifact)
add_dependencies(test_local tidepile-local tidepile-sandpile tidepile-forcing tidepile-flyby tidepile-rubblepile)
