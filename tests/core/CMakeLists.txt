tidepile_add_test(test_core LABELS unit SOURCES test_core.cpp DEPS tidepile::core)
