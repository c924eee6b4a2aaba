tidepile_add_test(test_artifact LABELS unit SOURCES test_artifact.cpp DEPS tidepile::artifact)
