# tests of libs/body and the rubblepile/flyby stages (issue 5); the whole suite runs in seconds.
tidepile_add_test(test_body_integrator LABELS unit physics SOURCES test_integrator.cpp DEPS tidepile::body)
tidepile_add_test(test_body_orbit LABELS physics SOURCES test_orbit.cpp DEPS tidepile::body)
tidepile_add_test(test_body_rotation LABELS physics SOURCES test_rotation.cpp DEPS tidepile::body)
tidepile_add_test(test_body_packing LABELS physics SOURCES test_packing.cpp DEPS tidepile::body)
tidepile_add_test(test_body_stages LABELS physics SOURCES test_stages.cpp DEPS tidepile::body tidepile::artifact)
add_dependencies(test_body_stages tidepile-rubblepile tidepile-flyby)
