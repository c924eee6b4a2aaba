tidepile_add_test(test_frames LABELS unit physics SOURCES test_frames.cpp DEPS tidepile::frames)
