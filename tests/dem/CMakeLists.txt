tidepile_add_test(test_dem_params LABELS unit physics SOURCES test_contact_params.cpp DEPS tidepile::dem)
    tidepile_add_test(test_dem_collisions LABELS physics SOURCES test_collisions.cpp DEPS tidepile::dem)
        tidepile_add_test(test_dem_friction LABELS physics SOURCES test_friction.cpp DEPS tidepile::dem)
            tidepile_add_test(test_dem_conservation LABELS physics SOURCES test_conservation.cpp DEPS tidepile::dem)
