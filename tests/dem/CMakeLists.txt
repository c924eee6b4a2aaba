tidepile_add_test(test_dem_params LABELS unit physics SOURCES test_contact_params.cpp DEPS tidepile::dem)
