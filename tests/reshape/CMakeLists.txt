# tests of dem::SelfGravity, libs/reshape and tidepile-reshape (issue 10); seconds in all.
tidepile_add_test(test_reshape_gravity LABELS unit physics SOURCES test_gravity.cpp DEPS tidepile::dem tidepile::body)
tidepile_add_test(test_reshape_pile LABELS physics SOURCES test_pile.cpp DEPS tidepile::reshape tidepile::dem tidepile::body)
tidepile_add_test(test_reshape_stage LABELS physics SOURCES test_stage.cpp DEPS tidepile::reshape tidepile::artifact)
add_dependencies(test_reshape_stage tidepile-rubblepile tidepile-reshape)
