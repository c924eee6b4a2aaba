tidepile_add_test(test_restart LABELS unit physics SOURCES test_restart_state.cpp DEPS tidepile::restart)
