tidepile_add_test(test_frames LABELS unit physics SOURCES test_frames.cpp DEPS tidepile::frames)
tidepile_add_test(test_site_forcing LABELS physics SOURCES test_site_forcing.cpp DEPS tidepile::frames tidepile::body)
tidepile_add_test(test_forcing_stage LABELS physics SOURCES test_forcing_stage.cpp DEPS tidepile::frames)
add_dependencies(test_forcing_stage tidepile-forcing tidepile-flyby tidepile-rubblepile)
