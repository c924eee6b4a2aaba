tidepile_add_test(test_dem_params LABELS unit physics SOURCES test_contact_params.cpp DEPS tidepile::dem)
tidepile_add_test(test_dem_collisions LABELS physics SOURCES test_collisions.cpp DEPS tidepile::dem)
tidepile_add_test(test_dem_friction LABELS physics SOURCES test_friction.cpp DEPS tidepile::dem)
tidepile_add_test(test_dem_conservation LABELS physics SOURCES test_conservation.cpp DEPS tidepile::dem)
tidepile_add_test(test_dem_pitfalls LABELS physics SOURCES test_pitfalls.cpp DEPS tidepile::dem)
# ThreadShare is private to libs/dem: this test reads its header from the library's sources.
tidepile_add_test(test_dem_thread_share LABELS unit SOURCES test_thread_share.cpp DEPS tidepile::dem)
target_include_directories(test_dem_thread_share PRIVATE ${CMAKE_SOURCE_DIR}/libs/dem/src)
# The lane copies are private to libs/dem too, and must be compiled with the library's rounding
# flags so that the scalar reference here rounds as the library's does.
tidepile_add_test(test_dem_contact_lanes LABELS unit physics SOURCES test_contact_lanes.cpp DEPS tidepile::dem)
target_include_directories(test_dem_contact_lanes PRIVATE ${CMAKE_SOURCE_DIR}/libs/dem/src)
target_compile_options(test_dem_contact_lanes PRIVATE -ffp-contract=off -fno-math-errno)
tidepile_add_test(test_dem_thread_governor LABELS unit SOURCES test_thread_governor.cpp DEPS tidepile::dem)
tidepile_add_test(test_dem_free_spin LABELS unit physics SOURCES test_free_spin.cpp DEPS tidepile::dem)
